"""The space file of a calibration search: its TOML read and checked (``load_space``) into a
``Space`` — the base preset and [set], the searched ``Dimension``s, named [readings], listed
[[points]], and the screening and confirmation ``Protocol``s. Bad keys and values raise
ValueError naming the file, line, key, value and what is allowed.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from ...analysis import validation
from ...params import SETTING_KEYS, ModelParams, flat_settings, is_number, setting_problem
from ...presets import DEFAULT, PRESETS, preset
from ...scene import Scene, paper
from ..study import TomlSource

SAMPLERS = ("tpe", "random")
SEARCH_KEYS = ("preset", "sampler", "seed", "trials", "confirm", "confirm_each", "joint", "batch",
               "out", "journal", "table", "reference")
TABLES = ("search", "set", "readings", "space", "screen", "confirm", "points")
READING = "reading"
"""The searched choice among the space file's [readings]."""
LISTED = "listed"
"""The user attribute of the journal's trials naming a [[points]] point's trial."""
PROTOCOL_KEYS = ("t_end", "loads", "precision", "arch", "jobs", "threads", "set", "fields")
RANGE_KEYS = ("low", "high", "log", "step")
PAPER_LOADS = (-50.0, -45.0, *validation.LEVITATION_LOADS, -10.0, -5.0, 0.0, 25.0, 50.0, 75.0,
               100.0)
SCREEN = {"t_end": 40.0, "loads": [-45.0, -10.0, -5.0, 25.0, 100.0], "precision": "f32",
          "arch": "cpu", "jobs": 2, "threads": 1, "set": {"dissipation.cutoff": 4.0},
          "fields": False}
"""The screening defaults. f32 and the dissipation cut at 4 are docs/performance.md's 1.47× and
1.39× that moved no observable beyond noise; the confirmation (f64, cut 6) checks each candidate
without them. Measured on an idle 2-core x86_64 (2026-12-16, the engine of commit db64e56): two
such runs side by side (N = 8000, t = 40, one thread each) 12 s, so ~30 s a trial of five loads
and ~1 h for 100 trials; the table's "cpu s" column says what each trial cost."""
CONFIRM = {"t_end": 60.0, "loads": list(PAPER_LOADS), "precision": "f64", "arch": "cpu",
           "jobs": 2, "threads": 1, "set": {}, "fields": True}
"""The confirmation defaults: the paper's protocol as validation.py reads it."""


@dataclass(frozen=True)
class Dimension:
    """One searched parameter: ``choices``, or a range [low, high] (``log``, ``step``;
    ``integer`` when both bounds are integers)."""

    key: str
    choices: tuple[Any, ...] = ()
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    step: float | None = None
    integer: bool = False

    def distribution(self):
        import optuna

        d = optuna.distributions
        if self.choices:
            return d.CategoricalDistribution(self.choices)
        if self.integer:
            return d.IntDistribution(int(self.low), int(self.high), log=self.log,
                                     step=int(self.step or 1))
        return d.FloatDistribution(self.low, self.high, log=self.log, step=self.step)

    def describe(self) -> str:
        if self.choices:
            return f"one of {', '.join(map(repr, self.choices))}"
        kind = "integer" if self.integer else ("log-uniform" if self.log else "uniform")
        step = f", step {self.step:g}" if self.step else ""
        return f"{kind} in [{self.low:g}, {self.high:g}]{step}"


@dataclass(frozen=True)
class Protocol:
    """How a point is run: the paper scene cut at ``t_end`` at ``loads``, in ``precision`` on
    ``arch``, ``jobs`` processes of ``threads`` threads, with ``settings`` (GROUP.FIELD = value)
    on top of the point; ``fields``: also the indent and lift runs of Figures 4–5 and the hold
    runs (`settled`'s D_eq, the field claims' null set)."""

    name: str
    t_end: float
    loads: tuple[float, ...]
    precision: str
    arch: str
    jobs: int
    threads: int
    settings: dict[str, Any]
    fields: bool

    def scene(self) -> Scene:
        return paper().truncated(self.t_end)

    def describe(self) -> str:
        sets = ", ".join(f"{k} = {v!r}" for k, v in self.settings.items()) or "none"
        return (f"the paper scene to t = {self.t_end:g} at P = {', '.join(f'{p:g}' for p in self.loads)}"
                f"{' and the field runs of Figs. 4–5 and the hold runs' if self.fields else ''}; {self.precision} on "
                f"{self.arch}, {self.jobs} processes × {self.threads} threads; overrides: {sets}")


@dataclass(frozen=True)
class Space:
    source: Path
    text: str
    preset: str
    fixed: dict[str, Any]
    dimensions: tuple[Dimension, ...]
    screen: Protocol
    confirm: Protocol
    sampler: str
    seed: int
    trials: int
    top: int
    batch: int
    out: Path
    table: Path
    readings: dict[str, dict[str, Any]] = field(default_factory=dict)
    points: tuple[tuple[str, dict[str, Any]], ...] = ()  # [[points]]: (name, values)
    confirm_each: str | None = None
    journal: Path | None = None  # default <out>/optuna.journal
    joint: tuple[tuple[str, ...], ...] = ()  # claim sets whose joint pass counts are reported
    reference: str | None = None  # a [[points]] name: the table lists the claims that flip against it

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(d.key for d in self.dimensions)

    def distributions(self) -> dict[str, Any]:
        return {d.key: d.distribution() for d in self.dimensions}

    def base(self) -> dict[str, Any]:
        """The values every point shares: the preset's with [set], as GROUP.FIELD, less the
        searched keys and those a reading sets (they never reach a point from the preset)."""
        drawn = set(self.keys) | {k for r in self.readings.values() for k in r}
        values = apply(preset(self.preset), self.fixed).to_dict()
        return {f"{g}.{f}": v for g, group in values.items() for f, v in group.items()
                if f"{g}.{f}" not in drawn}

    def _blob(self, head: dict[str, Any]) -> str:
        blob = json.dumps({**head, "sampler": self.sampler,
                           **({"readings": self.readings} if self.readings else {}),
                           "seed": self.seed, "space": [dataclasses.asdict(d) for d in self.dimensions],
                           "screen": {k: v for k, v in dataclasses.asdict(self.screen).items()
                                      if k not in ("jobs", "threads")}},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def fingerprint(self) -> str:
        """What defines the screened points: a search resumed in the same out directory must
        have the same (the number of trials, the confirmation, the table and the processes
        may change). The base enters by its values (``base``), not the preset's name: a preset
        whose values change no longer resumes a search begun on the old ones, and a search that
        pins the old values in [set] still does."""
        return self._blob({"base": self.base()})

    def named_fingerprint(self) -> str:
        """The fingerprint of searches begun before ``fingerprint`` read the base's values (the
        preset's name and [set]): such a search resumes, and its journal is brought up to date."""
        return self._blob({"preset": self.preset, "fixed": self.fixed})

    def params(self, values: dict[str, Any], protocol: Protocol) -> ModelParams:
        """The point's model parameters: the preset, [set], the values, the protocol's settings."""
        return apply(preset(self.preset),
                     {**self.fixed, **expand(self.readings, values), **protocol.settings})


def expand(readings: dict[str, dict[str, Any]], values: dict[str, Any]) -> dict[str, Any]:
    """``values`` with a ``reading`` replaced by that reading's GROUP.FIELD settings."""
    out = {k: v for k, v in values.items() if k not in (READING, "trial")}
    if READING in values:
        out.update(readings[values[READING]])
    return out


def apply(params: ModelParams, settings: dict[str, Any]) -> ModelParams:
    """``params`` with GROUP.FIELD settings (ValueError naming a bad group, field or value)."""
    return params.with_settings(settings)


def _entries(src: TomlSource, name: str) -> dict[str, Any]:
    """[space]'s GROUP.FIELD entries, written as ``"group.field" = …`` or ``group.field = …``
    (TOML nests the latter); a table value is a range, not a further level."""
    return flat_settings(src.table(name), {f.name for f in dataclasses.fields(ModelParams)})


def _check_key(src: TomlSource, key: str, value: Any) -> None:
    """Refuse a key that is not GROUP.FIELD of the model, naming its line (params' wording)."""
    group, dot, name = key.partition(".")
    if not (dot and group and name) or "." in name:
        src.fail(key, value, f"keys are {SETTING_KEYS}")
    problem = setting_problem(group, name)
    if problem:
        src.fail(key, value, problem)


def _try(src: TomlSource, key: str, base: ModelParams, settings: dict[str, Any]) -> None:
    """Refuse settings the model refuses, naming the key's line."""
    try:
        apply(base, settings)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{src.where(key)}: {e}") from None


MAX_COMBINATIONS = 1000
"""How many combinations of the other choices a searched value is tried with (below)."""


def _possible(src: TomlSource, base: ModelParams, fixed: dict[str, Any], dims: Sequence[Dimension],
              dim: Dimension, value: Any, readings: dict[str, dict[str, Any]]) -> None:
    """Refuse a searched value (a choice, a range's bound) that the model refuses together with
    every combination of the other dimensions' choices (the other ranges left at the preset's
    value): no trial could use it. One valid only with some choices of another (adhesion.rule = 'glue' needs a
    detach other than 'stretch') is kept: a trial that draws a refused combination is scored
    invalid."""
    import itertools

    others = [d for d in dims if d is not dim and d.choices]
    combos = itertools.islice(itertools.product(*[d.choices for d in others]), MAX_COMBINATIONS)
    for combo in combos:
        try:
            values = {**dict(zip((d.key for d in others), combo)), dim.key: value}
            apply(base, {**fixed, **expand(readings, values)})
            return
        except (ValueError, TypeError):
            continue
    _try(src, dim.key, base, {**fixed, **expand(readings, {dim.key: value})})  # raises, naming the line
    raise ValueError(f"{src.where(dim.key)}: {dim.key} = {value!r} is invalid with every "
                     f"combination of the other searched choices")


def _dimension(src: TomlSource, key: str, value: Any) -> Dimension:
    if isinstance(value, list):
        if not value or not all(isinstance(v, (str, int, float, bool)) for v in value) or \
                len(set(map(repr, value))) != len(value):
            src.fail(key, value, "a list of choices must be non-empty, of distinct strings, "
                                 "numbers or booleans")
        return Dimension(key, choices=tuple(value))
    if not isinstance(value, dict):
        src.fail(key, value, "a [space] entry is a list of choices or a table {low, high[, log]"
                             "[, step]}; a fixed value belongs in [set]")
    for k in value:
        if k not in RANGE_KEYS:
            src.fail(key, value, f"unknown range key {k!r}; allowed: {', '.join(RANGE_KEYS)}")
    if "low" not in value or "high" not in value:
        src.fail(key, value, "a range needs low and high")
    low, high, log, step = value["low"], value["high"], value.get("log", False), value.get("step")
    if not (is_number(low) and is_number(high) and math.isfinite(low) and math.isfinite(high)
            and low < high):
        src.fail(key, value, "low and high must be finite numbers with low < high")
    if not isinstance(log, bool):
        src.fail(key, value, "log must be true or false")
    if step is not None and not (is_number(step) and step > 0):
        src.fail(key, value, "step must be a number > 0")
    if log and (low <= 0 or step is not None):
        src.fail(key, value, "a log range needs low > 0 and no step")
    integer = all(isinstance(v, int) and not isinstance(v, bool) for v in (low, high)) and \
        (step is None or isinstance(step, int))
    return Dimension(key, low=low, high=high, log=log, step=step, integer=integer)


def _protocol(src: TomlSource, name: str, defaults: dict[str, Any]) -> Protocol:
    from ...runtime import ARCHS, PRECISIONS

    table = src.table(name)
    for k, v in table.items():
        if k not in PROTOCOL_KEYS:
            src.fail(k, v, f"unknown key in [{name}]; keys are {', '.join(PROTOCOL_KEYS)}")
    d = {**defaults, **table}
    if not (is_number(d["t_end"]) and d["t_end"] > 0):
        src.fail("t_end", d["t_end"], "must be a number > 0 (simulated time)")
    loads = d["loads"]
    if not (isinstance(loads, list) and loads and all(is_number(p) and math.isfinite(p) for p in loads)
            and len(set(loads)) == len(loads)):
        src.fail("loads", loads, "must be a non-empty list of distinct numbers")
    for k, allowed in (("precision", PRECISIONS), ("arch", ARCHS)):
        if d[k] not in allowed:
            src.fail(k, d[k], f"allowed values are {', '.join(allowed)}")
    for k in ("jobs", "threads"):
        if not (isinstance(d[k], int) and not isinstance(d[k], bool) and d[k] >= 1):
            src.fail(k, d[k], "must be an integer >= 1")
    if not isinstance(d["fields"], bool):
        src.fail("fields", d["fields"], "must be true or false")
    if not isinstance(d["set"], dict):
        src.fail("set", d["set"], "must be a table of GROUP.FIELD = value")
    settings = flat_settings(d["set"])
    for k, v in settings.items():
        _check_key(src, k, v)
    return Protocol(name, float(d["t_end"]), tuple(float(p) for p in loads), d["precision"],
                    d["arch"], d["jobs"], d["threads"], settings, d["fields"])


def _count(src: TomlSource, head: dict[str, Any], key: str, default: int, least: int) -> int:
    v = head.get(key, default)
    if not (isinstance(v, int) and not isinstance(v, bool) and v >= least):
        src.fail(key, v, f"must be an integer >= {least}")
    return v


def load_space(path: str | Path, out: str | Path | None = None, table: str | Path | None = None,
               trials: int | None = None, top: int | None = None) -> Space:
    """Read and check a space file; the keyword values override its own. Bad keys and values
    raise ValueError naming the file, line, key, value and what is allowed."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"cannot read space file {path}: no such file")
    src = TomlSource(path, "space file")
    for key in src.doc:
        if key not in TABLES:
            src.fail(key, src.doc[key], f"allowed tables are {', '.join(f'[{t}]' for t in TABLES)}")
    head = src.table("search")
    for key, value in head.items():
        if key not in SEARCH_KEYS:
            src.fail(key, value, f"unknown key in [search]; keys are {', '.join(SEARCH_KEYS)}")
    name = head.get("preset", DEFAULT)
    if name not in PRESETS:
        src.fail("preset", name, f"allowed values are {', '.join(PRESETS)}")
    sampler = head.get("sampler", "tpe")
    if sampler not in SAMPLERS:
        src.fail("sampler", sampler, f"allowed values are {', '.join(SAMPLERS)}")
    for key in ("out", "journal", "table"):
        if key in head and not isinstance(head[key], str):
            src.fail(key, head[key], "must be a string (a path)")
    seed = _count(src, head, "seed", 0, 0)
    n_trials = _count(src, head, "trials", 100, 1)
    n_top = _count(src, head, "confirm", 3, 0)
    batch = _count(src, head, "batch", 2, 1)
    fixed = flat_settings(src.table("set"))
    raw = _entries(src, "space")
    base = preset(name)
    for key, value in fixed.items():
        _check_key(src, key, value)
    _try(src, next(iter(fixed), "set"), base, fixed)
    readings = _readings(src, base, fixed)
    if READING in raw:
        if not readings:
            src.fail(READING, raw[READING], "a searched reading needs [readings.NAME] tables")
        if not (isinstance(raw[READING], list) and raw[READING]
                and all(r in readings for r in raw[READING])):
            src.fail(READING, raw[READING], f"must be a list of readings among "
                                            f"{', '.join(readings)}")
    elif readings:
        raw = {READING: list(readings), **raw}
    if not raw:
        raise ValueError(f"{src.path}: [space] names no parameter to search")
    for key, value in raw.items():
        if key == READING:
            continue
        _check_key(src, key, value)
        for reading, settings in readings.items():
            if key in settings:
                src.fail(key, value, f"this key is searched in [space]; reading {reading!r} "
                                     "sets it too")
    dims = []
    for key, value in raw.items():
        if key in fixed:
            src.fail(key, fixed[key], "this key is searched in [space]; it cannot also be fixed "
                                      "in [set]")
        dims.append(_dimension(src, key, value))
    for dim in dims:
        for v in dim.choices or (dim.low, dim.high):
            _possible(src, base, fixed, dims, dim, v, readings)
    each = head.get("confirm_each")
    if each is not None and each not in [d.key for d in dims if d.choices]:
        src.fail("confirm_each", each, "must name a searched key with choices: "
                                       + ", ".join(d.key for d in dims if d.choices))
    points = _points(src, base, fixed, dims, readings)
    keys = [spec.key for spec in validation.SPECS]
    joint = head.get("joint", [])
    if not (isinstance(joint, list) and all(isinstance(j, list) and len(j) >= 2 and
                                            all(k in keys for k in j) for j in joint)):
        src.fail("joint", joint, f"must be a list of lists of two or more claims among "
                                 f"{', '.join(keys)}")
    reference = head.get("reference")
    if reference is not None and reference not in [n for n, _ in points]:
        src.fail("reference", reference, "must name one of the [[points]]: "
                                         + (", ".join(n for n, _ in points) or "there are none"))
    screen, confirm = _protocol(src, "screen", SCREEN), _protocol(src, "confirm", CONFIRM)
    for protocol in (screen, confirm):
        for key in protocol.settings:
            if key in raw:
                src.fail(key, protocol.settings[key], f"this key is searched; [{protocol.name}] "
                                                      "cannot override it")
        _try(src, next(iter(protocol.settings), protocol.name), base, {**fixed, **protocol.settings})
    return Space(source=path, text=src.text, preset=name, fixed=fixed, dimensions=tuple(dims),
                 screen=screen, confirm=confirm, sampler=sampler, seed=seed,
                 trials=n_trials if trials is None else trials, top=n_top if top is None else top,
                 batch=batch, out=Path(out if out is not None else head.get("out", f"runs/calibrate/{path.stem}")),
                 table=Path(table if table is not None else head.get("table", "docs/calibration.md")),
                 readings=readings, points=points, confirm_each=each,
                 journal=Path(head["journal"]) if "journal" in head else None,
                 joint=tuple(tuple(j) for j in joint), reference=reference)


def _readings(src: TomlSource, base: ModelParams, fixed: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """[readings.NAME] tables: each a non-empty set of GROUP.FIELD values the model accepts
    on top of the preset and [set], none of them a key [set] fixes."""
    out = {}
    for name, entries in src.table("readings").items():
        if not isinstance(entries, dict) or not entries:
            src.fail(name, entries, "a reading is a table [readings.NAME] of GROUP.FIELD = value")
        settings = flat_settings(entries)
        for key, value in settings.items():
            _check_key(src, key, value)
            if key in fixed:
                src.fail(key, value, f"reading {name!r} sets a key that [set] fixes")
        _try(src, name, base, {**fixed, **settings})
        out[name] = settings
    return out


def _inside(dim: Dimension, value: Any) -> bool:
    if dim.choices:
        return any(value == c and isinstance(value, bool) == isinstance(c, bool)
                   for c in dim.choices)
    return is_number(value) and dim.low <= value <= dim.high and \
        (not dim.integer or isinstance(value, int))


def _points(src: TomlSource, base: ModelParams, fixed: dict[str, Any], dims: Sequence[Dimension],
            readings: dict[str, dict[str, Any]]) -> tuple[tuple[str, dict[str, Any]], ...]:
    """[[points]]: each a ``name`` and a value inside its dimension for every searched key."""
    table = src.doc.get("points", [])
    if not isinstance(table, list) or not all(isinstance(p, dict) for p in table):
        src.fail("points", table, "write each listed point as a [[points]] table")
    out, names = [], set()
    for k, entry in enumerate(table):
        name = entry.get("name")
        if not isinstance(name, str) or not name or name in names:
            src.fail("name", name, "each [[points]] needs its own name (a non-empty string)", k)
        names.add(name)
        values = flat_settings({key: v for key, v in entry.items() if key != "name"})
        keys = [d.key for d in dims]
        for key, value in values.items():
            if key not in keys:
                src.fail(key, value, f"point {name!r}: not a searched key; keys are "
                                     f"{', '.join(keys)}")
        for d in dims:
            if d.key not in values:
                src.fail("name", name, f"point {name!r} lacks a value for {d.key}", k)
            if not _inside(d, values[d.key]):
                src.fail(d.key, values[d.key], f"point {name!r}: outside the searched "
                                               f"{d.describe()}")
        _try(src, "name", base, {**fixed, **expand(readings, values)})
        out.append((name, {d.key: values[d.key] for d in dims}))
    return tuple(out)
