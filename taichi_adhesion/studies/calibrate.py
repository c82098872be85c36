"""Calibration as a search (issue 14): a seeded, resumable optuna search over readings ×
parameters for the best total margin of the paper's claims (``validation.total_margin``).

    taichi-adhesion calibrate SPACE.toml [--out DIR] [--table docs/calibration.md] [--trials N]
        [--confirm K] [--table-only] [--quiet]
    python -m taichi_adhesion.studies.calibrate SPACE.toml ...      # the same

Every trial is one point of the space: the base preset with the file's ``[set]`` and the
trial's values, run on the cheap screening protocol (the paper scene cut at ``t_end``, a subset
of the loads, overrides for speed such as f32 and a shorter dissipation cutoff), one process
per load (``jobs`` processes of ``threads`` Taichi threads, each through
``simulate.sweep.run_or_resume``), and scored claim by claim (``validation.evaluate_directory``). Then
the ``confirm`` best points run the confirmation protocol (the full paper scene at all nine
loads in f64, the field runs of Figures 4–5) and are scored again. The table of every point
tried goes to ``table`` (default docs/calibration.md), rewritten after every batch.

A space file::

    [search]
    preset = "calibrated"       # the base: presets.preset(NAME) (default: presets.DEFAULT)
    sampler = "tpe"             # tpe (optuna's seeded TPE) or random
    seed = 0
    trials = 120                # screening trials
    confirm = 3                 # the best screened points confirmed on the full protocol
    batch = 2                   # trials run at once (their loads share the processes)
    out = "runs/calibrate/x"    # default runs/calibrate/<file stem> (relative to the cwd)
    table = "docs/calibration.md"
    reference = "paper values"  # optional: a [[points]] name; the table lists what flips against it

    [set]                       # fixed overrides of the preset: GROUP.FIELD = value
    "adhesion.rule" = "glue"

    [space]                     # GROUP.FIELD = [choices] or {low, high[, log][, step]}
    "adhesion.detach" = ["displacement", "shear"]
    "adhesion.f_shear" = { low = 0.5, high = 4.0, log = true }
    "adhesion.seed" = { low = 0, high = 4 }          # integer bounds: an integer range

    [screen]                    # every key optional (defaults: SCREEN)
    t_end = 40.0
    loads = [-45, -10, -5, 25, 100]
    precision = "f32"
    jobs = 2
    threads = 1
    set = { "dissipation.cutoff" = 4.0 }

    [confirm]                   # every key optional (defaults: CONFIRM); fields = the Fig. 4–5 and hold runs
    t_end = 60.0
    loads = [-50, -45, -30, -20, -10, -5, 0, 25, 50, 75, 100]
    precision = "f64"
    fields = true

    [readings.glue_origin]      # optional: named readings, a searched choice "reading"
    "adhesion.rule" = "glue"
    "adhesion.detach" = "origin"

    [[points]]                  # optional: points screened first and always confirmed
    name = "paper values"
    reading = "glue_origin"
    "adhesion.f_shear" = 1.0    # a value for every [space] key, inside its range

With ``[readings]`` the space has one more choice, ``reading`` (every reading, in file order,
unless [space] lists some as ``reading = [...]``): each a set of GROUP.FIELD values that go
together (a rule and the keys it needs), so that the search draws no invalid combination of
them. ``[search] confirm_each = KEY`` also confirms the best screened point of each choice of
that searched key (``"reading"``: of each reading); ``[search] joint = [["carried",
"far_field"], …]`` reports for each set of claims how many points pass them all; ``[search]
reference = NAME`` (a [[points]] name) lists for every other confirmed point the claims whose
pass or fail differs from that point's: with the points a preset's values moved one at a time,
a sensitivity table.

Resumable: the optuna study lives in ``<out>/optuna.journal`` (or ``[search] journal``, a path
that can be committed so that a fresh clone resumes the search); each point's runs in
``<out>/<screen|confirm>/<id>/`` (id: a hash of the point's model parameters, scene and
precision), complete runs reused and interrupted ones resumed from their checkpoints. A search
killed and started again with the same file and out directory continues: finished trials are
not redone, a trial that was running is asked again with the same values (its finished runs
reused). Another space in the same out directory is refused, and so is the same file once
the base's values changed under it (a preset edited since the search began: the error names the
values; pinning the old ones in [set] resumes it).
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import hashlib
import json
import math
import os
import platform
import shlex
import signal
import sys
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from ..analysis import validation
from ..params import ModelParams, _is_number
from ..presets import DEFAULT, PRESETS, preset
from ..scene import Scene, indent, lift, paper
from ..scene import hold as scene_hold
from ..scene import still as scene_still
from .study import _flat, _Source

SAMPLERS = ("tpe", "random")
SEARCH_KEYS = ("preset", "sampler", "seed", "trials", "confirm", "confirm_each", "joint", "batch",
               "out", "journal", "table", "reference")
TABLES = ("search", "set", "readings", "space", "screen", "confirm", "points")
READING = "reading"
"""The searched choice among the space file's [readings]."""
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
SLAB_FTOL = 1e-3  # the starting slab's force tolerance (simulate.driver.run's default slab_ftol)
PENALTY = -validation.CLIP * len(validation.SPECS)
"""The value of a trial whose point is invalid or whose runs failed: every claim a full failure."""
FIELD_SCENES: dict[str, tuple[Callable[..., Scene], float]] = {"4": (indent, 100.0), "5": (lift, -40.0)}
FIELD_EVERY = 20
"""The field runs of Figures 4–5: scene and load, a snapshot every FIELD_EVERY steps, as
scripts/make_figures.py makes them (validation.FIELD_RUNS names their files)."""


# ----------------------------------------------------------------------------- the space file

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
    groups: dict[str, dict[str, Any]] = {}
    for key, value in settings.items():
        group, dot, name = key.partition(".")
        if not (dot and group and name) or "." in name:
            raise ValueError(f"{key} = {value!r} is invalid: keys are GROUP.FIELD of the model "
                             f"parameters (e.g. adhesion.f_shear)")
        groups.setdefault(group, {})[name] = value
    return params.replace(**groups)


def _entries(src: _Source, name: str) -> dict[str, Any]:
    """[space]'s GROUP.FIELD entries, written as ``"group.field" = …`` or ``group.field = …``
    (TOML nests the latter); a table value is a range, not a further level."""
    groups = {f.name for f in dataclasses.fields(ModelParams)}
    out = {}
    for key, value in src.table(name).items():
        if "." not in key and isinstance(value, dict) and key in groups:
            out.update({f"{key}.{field_}": v for field_, v in value.items()})
        else:
            out[key] = value
    return out


def _check_key(src: _Source, key: str, value: Any) -> None:
    groups = {f.name: f.type for f in dataclasses.fields(ModelParams)}
    group, dot, name = key.partition(".")
    if not (dot and name) or group not in groups:
        src.fail(key, value, f"keys are GROUP.FIELD with GROUP one of {', '.join(groups)}")
    known = [f.name for f in dataclasses.fields(getattr(ModelParams(), group))]
    if name not in known:
        src.fail(key, value, f"unknown field of {group}; fields are {', '.join(known)}")


def _try(src: _Source, key: str, base: ModelParams, settings: dict[str, Any]) -> None:
    """Refuse settings the model refuses, naming the key's line."""
    try:
        apply(base, settings)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{src.where(key)}: {e}") from None


MAX_COMBINATIONS = 1000
"""How many combinations of the other choices a searched value is tried with (below)."""


def _possible(src: _Source, base: ModelParams, fixed: dict[str, Any], dims: Sequence[Dimension],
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


def _dimension(src: _Source, key: str, value: Any) -> Dimension:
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
    if not (_is_number(low) and _is_number(high) and math.isfinite(low) and math.isfinite(high)
            and low < high):
        src.fail(key, value, "low and high must be finite numbers with low < high")
    if not isinstance(log, bool):
        src.fail(key, value, "log must be true or false")
    if step is not None and not (_is_number(step) and step > 0):
        src.fail(key, value, "step must be a number > 0")
    if log and (low <= 0 or step is not None):
        src.fail(key, value, "a log range needs low > 0 and no step")
    integer = all(isinstance(v, int) and not isinstance(v, bool) for v in (low, high)) and \
        (step is None or isinstance(step, int))
    return Dimension(key, low=low, high=high, log=log, step=step, integer=integer)


def _protocol(src: _Source, name: str, defaults: dict[str, Any]) -> Protocol:
    from ..runtime import ARCHS, PRECISIONS

    table = src.table(name)
    for k, v in table.items():
        if k not in PROTOCOL_KEYS:
            src.fail(k, v, f"unknown key in [{name}]; keys are {', '.join(PROTOCOL_KEYS)}")
    d = {**defaults, **table}
    if not (_is_number(d["t_end"]) and d["t_end"] > 0):
        src.fail("t_end", d["t_end"], "must be a number > 0 (simulated time)")
    loads = d["loads"]
    if not (isinstance(loads, list) and loads and all(_is_number(p) and math.isfinite(p) for p in loads)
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
    settings = _flat(d["set"])
    for k, v in settings.items():
        _check_key(src, k, v)
    return Protocol(name, float(d["t_end"]), tuple(float(p) for p in loads), d["precision"],
                    d["arch"], d["jobs"], d["threads"], settings, d["fields"])


def _count(src: _Source, head: dict[str, Any], key: str, default: int, least: int) -> int:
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
    src = _Source(path)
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
    fixed = _flat(src.table("set"))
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


def _readings(src: _Source, base: ModelParams, fixed: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """[readings.NAME] tables: each a non-empty set of GROUP.FIELD values the model accepts
    on top of the preset and [set], none of them a key [set] fixes."""
    out = {}
    for name, entries in src.table("readings").items():
        if not isinstance(entries, dict) or not entries:
            src.fail(name, entries, "a reading is a table [readings.NAME] of GROUP.FIELD = value")
        settings = _flat(entries)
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
    return _is_number(value) and dim.low <= value <= dim.high and \
        (not dim.integer or isinstance(value, int))


def _points(src: _Source, base: ModelParams, fixed: dict[str, Any], dims: Sequence[Dimension],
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
        values = _flat({key: v for key, v in entry.items() if key != "name"})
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


# ------------------------------------------------------------------------------- points

@dataclass
class Point:
    """One setting run on one protocol: its values, parameters (None: invalid, ``error`` says
    why), directory, and after running its claims and status."""

    values: dict[str, Any]
    protocol: Protocol
    params: ModelParams | None
    directory: Path | None
    error: str = ""
    claims: list[validation.Claim] = field(default_factory=list)
    run_s: float = 0.0  # the wall time of its runs, added up (runs reused: 0)
    cpu_s: float = 0.0  # their CPU time

    @property
    def total(self) -> float:
        return validation.total_margin(self.claims) if self.ok else PENALTY

    @property
    def ok(self) -> bool:
        return not self.error

    @property
    def status(self) -> str:
        if self.error:
            return self.error
        evaluated = [c for c in self.claims if c.evaluated]
        return f"complete: {sum(c.passed for c in evaluated)}/{len(evaluated)} pass"


def point_id(params: ModelParams, protocol: Protocol) -> str:
    """The run directory's name: a hash of what the runs depend on."""
    blob = json.dumps({"model": params.to_dict(), "scene": protocol.scene().to_dict(),
                       "precision": protocol.precision, "arch": protocol.arch},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def make_point(space: Space, values: dict[str, Any], protocol: Protocol) -> Point:
    try:
        params = space.params(values, protocol)
    except (ValueError, TypeError) as e:
        return Point(values, protocol, None, None, f"invalid: {e}")
    directory = space.out / protocol.name / point_id(params, protocol)
    return Point(values, protocol, params, directory)


def field_runs(directory: Path) -> list[tuple[Path, Scene]]:
    """(file, scene) of the indent and lift runs of Figures 4–5 in ``directory``."""
    from ..simulate.sweep import run_path

    out = []
    for fig, (make, load) in FIELD_SCENES.items():
        scene = dataclasses.replace(make(load), snapshot_every=FIELD_EVERY)
        path = run_path(directory, scene, load)
        path = path.with_name(f"{path.stem}_snap{FIELD_EVERY}.h5")
        if path.name != validation.FIELD_RUNS[fig][0]:
            raise RuntimeError(f"Fig. {fig}'s run {path.name} is not validation.FIELD_RUNS's "
                               f"{validation.FIELD_RUNS[fig][0]}")
        out.append((path, scene))
    return out


def _reusable(path: Path, point: Point, scene: Scene) -> bool:
    """The run file is complete and of this point's inputs (simulate.sweep.reusable: a complete run of
    other inputs is a ValueError)."""
    from ..simulate.sweep import reusable

    return reusable(path, point.params, scene)


def _jobs(point: Point) -> list[tuple[Path, Scene]]:
    """The runs a point needs: (file, scene)."""
    from ..simulate.sweep import run_path

    scene = point.protocol.scene()
    runs = [(run_path(point.directory, scene, p), scene.with_load(p)) for p in point.protocol.loads]
    if point.protocol.fields:
        runs += field_runs(point.directory)
        runs += [(run_path(point.directory, scene_hold(), p), scene_hold(p))
                 for p in validation.HOLD_LOADS]
        runs.append((run_path(point.directory, scene_still(), 0.0), scene_still()))
    return runs


# ----------------------------------------------------------------------------- execution

def _init_worker(arch: str, precision: str, threads: int) -> None:
    from .. import runtime

    runtime.init(arch, precision, threads)


def _relax_task(params: ModelParams) -> str:
    """Minimise and cache the starting slab ('' or the error)."""
    from ..simulate.equilibrium import relaxed_slab

    try:
        relaxed_slab(params, ftol=SLAB_FTOL)
        return ""
    except Exception as e:  # noqa: BLE001 - the point's failure, the search goes on
        return f"{type(e).__name__}: {e}"


def _run_task(path: str, params: ModelParams, scene: Scene) -> tuple[str, float, float]:
    """One run (resumed if it was interrupted): ('' or the error, wall seconds, CPU seconds of
    this process: on a shared machine the wall time says little of what a run costs)."""
    from ..simulate.sweep import run_or_resume

    t0, c0 = time.monotonic(), time.process_time()
    try:
        status = run_or_resume(path, params, scene, progress=False)
        error = "" if status == "complete" else f"run {status}"
    except Exception as e:  # noqa: BLE001 - a run that blows up fails its point only
        error = f"{type(e).__name__}: {e}"
    return error, time.monotonic() - t0, time.process_time() - c0


class _Done:
    """A finished call made in this process, with a Future's ``result``."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def result(self) -> Any:
        return self.value


class Runner:
    """Runs points of one protocol: ``jobs`` worker processes (spawned once, each initialising
    Taichi with the protocol's runtime), or this process when jobs = 1."""

    def __init__(self, protocol: Protocol) -> None:
        self.protocol = protocol
        self.pool: ProcessPoolExecutor | None = None
        self.broken = False

    def _submit(self, fn: Callable, *args: Any) -> Future | _Done:
        p = self.protocol
        if p.jobs == 1:
            try:
                _init_worker(p.arch, p.precision, p.threads)
            except RuntimeError as e:
                raise ValueError(f"[{p.name}] jobs = 1 runs in this process, where {e}; use "
                                 f"jobs >= 2") from None
            return _Done(fn(*args))
        if self.pool is None:
            import multiprocessing as mp
            self.pool = ProcessPoolExecutor(p.jobs, mp_context=mp.get_context("spawn"),
                                            initializer=_init_worker,
                                            initargs=(p.arch, p.precision, p.threads))
        return self.pool.submit(fn, *args)

    def _result(self, future: Future | _Done, failed: Callable[[str], Any]) -> Any:
        """The task's result; for a worker process that died (a crash in Taichi, killed for
        memory) ``failed(the error)``, and the next batch starts new processes."""
        from concurrent.futures.process import BrokenProcessPool

        try:
            return future.result()
        except BrokenProcessPool as e:
            self.broken = True
            return failed(f"BrokenProcessPool: a worker process died ({e})")

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)
            self.pool = None

    def stop(self) -> None:
        """End the worker processes now (an interrupted search), where ``close`` would wait for
        their runs: each run marks its file interrupted and resumes from its checkpoint."""
        if self.pool is not None:
            for process in list((getattr(self.pool, "_processes", None) or {}).values()):
                process.terminate()
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None

    def run(self, points: Sequence[Point]) -> None:
        """Run every valid point's missing runs (first each new starting slab, once), then
        score it; a failure is the point's ``error``."""
        from ..simulate.equilibrium import cache_dir, cache_key

        live = [p for p in points if p.ok]
        slabs: dict[str, tuple[Future | _Done, list[Point]]] = {}
        for p in live:
            key = cache_key(p.params, SLAB_FTOL, self.protocol.precision)
            if not (cache_dir() / f"slab-{key}.npy").exists():
                if key not in slabs:
                    slabs[key] = (self._submit(_relax_task, p.params), [])
                slabs[key][1].append(p)
        for future, owners in slabs.values():
            error = self._result(future, lambda e: e)
            for p in owners:
                p.error = f"failed: the starting slab: {error}" if error else ""
        runs = []
        for p in (p for p in live if p.ok):
            p.directory.mkdir(parents=True, exist_ok=True)
            (p.directory / "point.json").write_text(json.dumps(
                {"values": p.values, "protocol": dataclasses.asdict(p.protocol),
                 "model": p.params.to_dict()}, indent=1, default=str) + "\n")
            try:
                todo = [(path, scene) for path, scene in _jobs(p) if not _reusable(path, p, scene)]
            except ValueError as e:  # a complete run of other inputs (simulate.sweep.reusable)
                p.error = f"failed: {e}"
                continue
            runs += [(p, path, self._submit(_run_task, str(path), p.params, scene))
                     for path, scene in todo]
        for p, path, future in runs:
            error, wall, cpu = self._result(future, lambda e: (e, 0.0, 0.0))
            p.run_s += wall
            p.cpu_s += cpu
            if error and p.ok:
                p.error = f"failed: {path.name}: {error}"
        for p in live:
            p.claims = validation.evaluate_directory(p.directory, p.protocol.loads)
        if self.broken:
            self.close()
            self.broken = False


# ------------------------------------------------------------------------------- search

def _study(space: Space):
    """The optuna study in the out directory (created, or loaded and checked)."""
    try:
        import optuna
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend
    except ImportError:
        raise ValueError("the search needs optuna >= 4: pip install 'taichi_adhesion[calibrate]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space.out.mkdir(parents=True, exist_ok=True)
    journal = space.journal or space.out / "optuna.journal"
    journal.parent.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(journal)))
    study = optuna.create_study(study_name="calibrate", storage=storage, direction="maximize",
                                load_if_exists=True)
    mark = study.user_attrs.get("fingerprint")
    if mark is None:
        study.set_user_attr("space", space.text)
    elif mark != space.fingerprint() and mark != space.named_fingerprint():
        was = study.user_attrs.get("base", {})
        changed = [f"{k} = {was[k]!r} then, {v!r} now" for k, v in space.base().items()
                   if k in was and was[k] != v]
        raise ValueError(f"{journal} holds a search of another space (its [search] preset, "
                         f"sampler or seed, [set], [readings], [space] or [screen] differ from "
                         f"{space.source}'s" + (f"; the base's values changed: {'; '.join(changed)}"
                                                f" — pin the old ones in [set] to resume it"
                                                if changed else "")
                         + f"): choose another --out or journal, or delete {journal}")
    if mark != space.fingerprint():
        study.set_user_attr("fingerprint", space.fingerprint())
        study.set_user_attr("base", space.base())
    n = len(study.get_trials(deepcopy=False))
    # Seeded by the history's length: a resumed search does not repeat its first proposals.
    seed = space.seed + n
    study.sampler = optuna.samplers.TPESampler(seed=seed) if space.sampler == "tpe" else \
        optuna.samplers.RandomSampler(seed=seed)
    return study


def _requeue_stale(study, log: Callable[[str], None]) -> None:
    """Trials left running by a killed search: closed as failed (the table calls them
    interrupted) and their values asked again (their finished runs are reused)."""
    from optuna.trial import TrialState

    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.enqueue_trial(t.params, user_attrs={k: v for k, v in t.user_attrs.items()
                                                  if k == LISTED})
        study.tell(t.number, state=TrialState.FAIL)
        log(f"trial {t.number} was interrupted: asked again with the same values")


LISTED = "listed"
"""The user attribute naming a [[points]] point's trial."""


def _enqueue_points(space: Space, study, log: Callable[[str], None]) -> None:
    """Queue each [[points]] point not queued before (they are screened first)."""
    queued = {t.user_attrs.get(LISTED) for t in study.get_trials(deepcopy=False)}
    for name, values in space.points:
        if name not in queued:
            study.enqueue_trial(values, user_attrs={LISTED: name})
            log(f"listed point {name!r} queued")


def _record(trial, point: Point) -> None:
    trial.set_user_attr("status", point.status)
    trial.set_user_attr("margins", {c.key: c.margin for c in point.claims})
    trial.set_user_attr("dir", str(point.directory or ""))
    trial.set_user_attr("run_s", round(point.run_s, 1))
    trial.set_user_attr("cpu_s", round(point.cpu_s, 1))
    if point.claims:
        trial.set_user_attr("thresholds", validation.thresholds(
            validation.paper_runs(point.directory, point.protocol.loads)))


def _listed_waiting(study) -> int:
    """Listed points still queued: they count among ``trials``, but each is screened even
    where that makes more than ``trials``."""
    from optuna.trial import TrialState

    return sum(LISTED in t.user_attrs
               for t in study.get_trials(deepcopy=False, states=(TrialState.WAITING,)))


def _done(study) -> int:
    from optuna.trial import TrialState

    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def search(space: Space, *, command: str = "", progress: bool = True) -> list[Point]:
    """Screen until ``space.trials`` trials are complete, then confirm the ``space.top`` best;
    returns the confirmed points. The table is rewritten after every batch."""
    def log(text: str) -> None:
        if progress:
            print(f"[calibrate] {text}", file=sys.stderr, flush=True)

    def on_term(signum, frame):  # SIGTERM: stop like Ctrl-C (the processes' runs are resumable)
        raise KeyboardInterrupt

    study = _study(space)
    _requeue_stale(study, log)
    _enqueue_points(space, study, log)
    old_term = signal.signal(signal.SIGTERM, on_term) \
        if threading.current_thread() is threading.main_thread() else None
    log(f"{space.source}: {_done(study)} of {space.trials} screening trials done; runs in "
        f"{space.out}; table {space.table}")
    started = time.monotonic()
    try:
        runner = Runner(space.screen)
        try:
            while (done := _done(study)) < space.trials or _listed_waiting(study):
                t0 = time.monotonic()
                left = max(space.trials - done, _listed_waiting(study))
                trials = [study.ask(space.distributions()) for _ in range(min(space.batch, left))]
                points = [make_point(space, t.params, space.screen) for t in trials]
                runner.run(points)
                for t, p in zip(trials, points):
                    _record(t, p)
                    study.tell(t, p.total)
                wall = time.monotonic() - t0
                best = study.best_trial
                for t, p in zip(trials, points):
                    done += 1
                    log(f"trial {t.number} ({done}/{space.trials}) {_values(p.values)}: total "
                        f"{p.total:+.2f}, {p.status} ({wall:.0f} s for the batch); best so far "
                        f"#{best.number} {best.value:+.2f}")
                write_table(space, study, [], command, time.monotonic() - started)
        except KeyboardInterrupt:
            runner.stop()
            raise
        finally:
            runner.close()
        confirmed = confirm(space, study, log)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
    write_table(space, study, confirmed, command, time.monotonic() - started)
    log(f"wrote {space.table}")
    return confirmed


def best_values(study, k: int) -> list[tuple[int, dict[str, Any]]]:
    """The ``k`` best complete, successful screening trials with distinct values: (number, values)."""
    from optuna.trial import TrialState

    ranked = sorted((t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
                     if str(t.user_attrs.get("status", "")).startswith("complete")),
                    key=lambda t: -t.value)
    out, seen = [], set()
    for t in ranked:
        key = json.dumps(t.params, sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append((t.number, dict(t.params)))
    return out[:k]


def chosen_values(space: Space, study) -> list[tuple[int, dict[str, Any]]]:
    """What is confirmed: the ``space.top`` best screened points, then each [[points]] point
    (whatever its rank) and the best of each ``confirm_each`` choice, without repeats; each
    value set carries ``why`` (for the table)."""
    from optuna.trial import TrialState

    chosen = [(n, {**v, "why": f"top {k + 1}"}) for k, (n, v) in enumerate(best_values(study, space.top))]
    trials = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
              if str(t.user_attrs.get("status", "")).startswith("complete")]
    for name, _ in space.points:
        mine = [t for t in trials if t.user_attrs.get(LISTED) == name]
        if mine:
            chosen.append((mine[0].number, {**mine[0].params, "why": f"listed: {name}"}))
    if space.confirm_each:
        for choice in next(d.choices for d in space.dimensions if d.key == space.confirm_each):
            mine = sorted((t for t in trials if t.params.get(space.confirm_each) == choice),
                          key=lambda t: -t.value)
            if mine:
                chosen.append((mine[0].number, {**mine[0].params,
                                                "why": f"best {space.confirm_each} = {choice}"}))
    out, seen = [], {}
    for number, values in chosen:
        key = json.dumps({k: v for k, v in values.items() if k != "why"}, sort_keys=True)
        if key in seen:
            seen[key]["why"] += f"; {values['why']}"
            continue
        seen[key] = values
        out.append((number, values))
    return out


def confirm(space: Space, study, log: Callable[[str], None], run: bool = True) -> list[Point]:
    """The chosen points (``chosen_values``) on the confirmation protocol (runs reused when
    complete); ``run`` False: only those whose runs are all complete, nothing run."""
    chosen = chosen_values(space, study)
    points = [make_point(space, {k: v for k, v in values.items() if k != "why"}, space.confirm)
              for _, values in chosen]
    if not run:
        def complete(p: Point) -> bool:
            try:
                return all(_reusable(path, p, scene) for path, scene in _jobs(p))
            except ValueError:
                return False

        kept = [k for k, p in enumerate(points) if p.ok and complete(p)]
        chosen, points = [chosen[k] for k in kept], [points[k] for k in kept]
        for p in points:
            p.claims = validation.evaluate_directory(p.directory, p.protocol.loads)
    elif points:
        log(f"confirming {len(points)} points on {space.confirm.describe()}")
        runner = Runner(space.confirm)
        try:
            runner.run(points)
        except KeyboardInterrupt:
            runner.stop()
            raise
        finally:
            runner.close()
    for (number, values), p in zip(chosen, points):
        p.values = {**p.values, "trial": number, "why": values["why"]}
        if run:
            log(f"confirmed trial {number} {_values(p.values)}: total {p.total:+.2f}, {p.status}")
    return list(points)


# -------------------------------------------------------------------------------- table

def _values(values: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {_value(v)}" for k, v in values.items() if k not in ("trial", "why"))


def _value(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _margin(m: float | None) -> str:
    return "—" if m is None else f"{m:+.2f}"


STATUS_CHARS = 200
"""A status longer than this (a run's diagnosis) is cut in the table; the run file keeps it."""


def _cell(text: str, limit: int | None = None) -> str:
    text = " ".join(str(text).split())
    if limit is not None and len(text) > limit:
        text = text[:limit - 1] + "…"
    return text.replace("|", "\\|")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    return f"{platform.platform()}, {cpu}, {os.cpu_count()} cores"


def write_table(space: Space, study, confirmed: Sequence[Point], command: str,
                wall_s: float | None = None) -> Path:
    """The generated table of every point tried: the confirmed points, then every screening
    trial (best first), each with its values, total margin, every claim's margin, status."""
    keys = [s.key for s in validation.SPECS]
    trials = sorted(study.get_trials(deepcopy=False), key=lambda t: (t.value is None, -(t.value or 0)))
    dims = space.keys
    head = "| " + " | ".join(("trial", *dims, "total", *(f"`{k}`" for k in keys), "status",
                              "run s", "cpu s")) + " |"
    rule = "|" + "---|" * (len(dims) + len(keys) + 5)
    when = datetime.datetime.now().isoformat(timespec="minutes")
    lines = ["# Calibration: every point tried", "",
             f"Generated by `{command or f'taichi-adhesion calibrate {space.source}'}` on {when}; "
             f"machine: {machine()}. Space file {space.source} (below); runs in {space.out}. "
             f"{sum(t.state.name == 'COMPLETE' for t in trials)} screening trials"
             + (f" and {len(confirmed)} confirmed" if confirmed else "")
             + (f" in {wall_s / 60:.1f} min of this invocation" if wall_s is not None else "")
             + ".", "",
             f"Base: preset `{space.preset}` with [set] "
             + (", ".join(f"{k} = {v!r}" for k, v in space.fixed.items()) or "nothing") + ". Searched: "
             + "; ".join(f"{d.key} {d.describe()}" for d in space.dimensions)
             + f". Sampler: {space.sampler}, seed {space.seed}.", "",
             f"- Screening: {space.screen.describe()}.",
             f"- Confirmation: {space.confirm.describe()}.", "",
             "Margins: > 0 passes, < 0 fails, in each claim's unit (docs/validation.md, \"The "
             f"claims\"); — not evaluated. The total adds the evaluated margins clipped to "
             f"±{validation.CLIP:g}; an invalid point or one whose runs failed scores {PENALTY:g}. "
             "\"run s\", \"cpu s\": the wall and CPU time of the point's runs, added up (0: "
             "its runs were reused).", ""]
    if confirmed:
        lines += ["## Confirmed (the best screened points, the listed points and the best of "
                  "each choice named by confirm_each, on the confirmation protocol)", "",
                  head.replace("| trial |", "| screened trial | why |"), rule + "---|"]
        for p in confirmed:
            margins = {c.key: c.margin for c in p.claims}
            lines.append("| " + " | ".join((str(p.values["trial"]), _cell(p.values.get("why", "")),
                                            *(_value(p.values.get(k)) for k in dims),
                                            f"{p.total:+.2f}", *(_margin(margins.get(k)) for k in keys),
                                            _cell(p.status, STATUS_CHARS), f"{p.run_s:.0f}",
                                            f"{p.cpu_s:.0f}")) + " |")
        lines += [""] + [f"- trial {p.values['trial']}: {_cell(validation.thresholds(validation.paper_runs(p.directory, p.protocol.loads)))}"
                         f"; {held_out(space, p)}" for p in confirmed if p.ok] + [""]
        lines += pass_counts("the confirmed points", [{c.key: c.margin for c in p.claims}
                                                      for p in confirmed if p.ok], space.joint)
        if space.reference:
            lines += flips(space, confirmed)
    screened = [t.user_attrs.get("margins", {}) for t in trials
                if str(t.user_attrs.get("status", "")).startswith("complete")]
    lines += pass_counts("the screened points", screened, space.joint)
    lines += ["## Screening (every trial, best first)", "", head, rule]
    for t in trials:
        margins = t.user_attrs.get("margins", {})
        total = "—" if t.value is None or not str(t.user_attrs.get("status", "")).startswith("complete") \
            else f"{t.value:+.2f}"
        status = t.user_attrs.get("status", "interrupted (asked again)" if t.state.name == "FAIL"
                                  else t.state.name.lower())
        name = t.user_attrs.get(LISTED)
        number = f"{t.number} ({name})" if name else str(t.number)
        lines.append("| " + " | ".join((_cell(number), *(_value(t.params.get(k)) for k in dims), total,
                                        *(_margin(margins.get(k)) for k in keys),
                                        _cell(status, STATUS_CHARS),
                                        str(t.user_attrs.get("run_s", "")),
                                        str(t.user_attrs.get("cpu_s", "")))) + " |")
    lines += ["", "## The space file", "", "```toml", space.text.rstrip(), "```", ""]
    space.table.parent.mkdir(parents=True, exist_ok=True)
    space.table.write_text("\n".join(lines))
    return space.table


def held_out(space: Space, point: Point) -> str:
    """The point's claims on the confirmation's loads that the screening never ran alone (an
    out-of-sample score: the search chose on the others)."""
    loads = [p for p in space.confirm.loads if p not in space.screen.loads]
    if not loads:
        return "no held-out loads"
    claims = validation.evaluate(validation.paper_runs(point.directory, loads))
    evaluated = [c for c in claims if c.evaluated]
    passed = [c.key for c in evaluated if c.passed]
    return (f"on the held-out loads alone (P = {', '.join(f'{p:g}' for p in loads)}): "
            f"{len(passed)}/{len(evaluated)} claims evaluated pass, total "
            f"{validation.total_margin(claims):+.2f}" + (f" ({', '.join(passed)})" if passed else ""))


def flips(space: Space, confirmed: Sequence[Point]) -> list[str]:
    """A section: for each confirmed point beside the reference point (``[search] reference``,
    a [[points]] name), the values it changes and the claims whose pass or fail differs from the
    reference's (a sensitivity table when the points are the reference's values moved one at a
    time); then the claims that flip at any of them."""
    name = space.reference
    ref = next((p for p in confirmed if p.ok and f"listed: {name}" in p.values.get("why", "").split("; ")), None)
    if ref is None:
        return [f"## Against the reference point `{name}`", "",
                "The reference point has no confirmed result yet.", ""]
    passed = {c.key: c.passed for c in ref.claims if c.evaluated}
    lines = [f"## Against the reference point `{name}`", "",
             f"The reference (trial {ref.values['trial']}, total {ref.total:+.2f}, {ref.status}) "
             "passes " + (", ".join(f"`{k}`" for k, v in passed.items() if v) or "nothing") + ".", "",
             "| trial | why | changed | total | fail at this point | pass at this point |",
             "|---|---|---|---|---|---|"]
    flipped: dict[str, list[str]] = {}
    for p in confirmed:
        if p is ref or not p.ok:
            continue
        changed = ", ".join(f"{k} = {_value(p.values.get(k))}" for k in space.keys
                            if p.values.get(k) != ref.values.get(k)) or "nothing"
        mine = {c.key: c.passed for c in p.claims if c.evaluated}
        lost = [k for k, v in passed.items() if v and mine.get(k) is False]
        won = [k for k, v in passed.items() if not v and mine.get(k) is True]
        for k in lost + won:
            flipped.setdefault(k, []).append(str(p.values["trial"]))
        lines.append(f"| {p.values['trial']} | {_cell(p.values.get('why', ''))} | {changed} | "
                     f"{p.total:+.2f} | {', '.join(f'`{k}`' for k in lost) or '—'} | "
                     f"{', '.join(f'`{k}`' for k in won) or '—'} |")
    lines += ["", "Claims that flip at one or more of these points: "
              + ("; ".join(f"`{k}` (trials {', '.join(v)})" for k, v in flipped.items()) or "none")
              + ".", ""]
    return lines


def pass_counts(what: str, margins: Sequence[dict[str, float | None]],
                joint: Sequence[Sequence[str]] = ()) -> list[str]:
    """A section: how many of the points pass each claim, of those that evaluate it; a claim
    every point passes is named (it tests nothing over this search); then for each set of
    ``joint`` claims how many points pass all of them and the best joint margin (the
    smallest of the set's margins, maximised over the points)."""
    if not margins:
        return []
    lines = [f"## How many of {what} pass each claim", "",
             f"Of {len(margins)} points (complete runs). A claim that every point evaluating it "
             "passes cannot fail over this search: it is marked **passes everywhere**.", "",
             "| claim | pass | evaluated | |", "|---|---|---|---|"]
    for spec in validation.SPECS:
        got = [m.get(spec.key) for m in margins if m.get(spec.key) is not None]
        passed = sum(v > 0 for v in got)
        note = "**passes everywhere**" if got and passed == len(got) else \
            ("never passes" if got and not passed else "")
        lines.append(f"| `{spec.key}` | {passed} | {len(got)} | {note} |")
    if joint:
        lines += ["", "| claims together | pass all | evaluate all | best joint margin |",
                  "|---|---|---|---|"]
    for keys in joint:
        both = [[m[k] for k in keys] for m in margins if all(m.get(k) is not None for k in keys)]
        best = max((min(v) for v in both), default=None)
        lines.append(f"| {' + '.join(f'`{k}`' for k in keys)} | "
                     f"{sum(min(v) > 0 for v in both)} | {len(both)} | {_margin(best)} |")
    return lines + [""]


# ----------------------------------------------------------------------------- command line

def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``calibrate`` subcommand to an argparse subparsers object."""
    from ..cli.args import count

    p = subparsers.add_parser("calibrate", help="search readings × parameters for the best total "
                                                "margin of the paper's claims; resumes")
    p.add_argument("space", metavar="SPACE.toml", help="the space file")
    p.add_argument("--out", default=None, help="directory of the search (default: the file's `out`)")
    p.add_argument("--table", default=None, help="the generated table (default: the file's `table`, "
                                                 "docs/calibration.md)")
    p.add_argument("--trials", type=count("--trials"), default=None,
                   help="screening trials in all (default: the file's `trials`)")
    p.add_argument("--confirm", type=int, default=None, help="points to confirm (default: the file's)")
    p.add_argument("--table-only", action="store_true",
                   help="rewrite the table from the search's records; run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(handler=cmd_calibrate)
    return p


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Bad input raises ``cli.UsageError`` (exit 2)."""
    from ..cli.args import UsageError

    if args.confirm is not None and args.confirm < 0:
        raise UsageError(f"--confirm must be a whole number >= 0, got {args.confirm}")
    command = shlex.join(["taichi-adhesion", "calibrate", args.space,
                          *[x for flag, v in (("--out", args.out), ("--table", args.table),
                                              ("--trials", args.trials), ("--confirm", args.confirm))
                            if v is not None for x in (flag, str(v))]])
    try:
        space = load_space(args.space, args.out, args.table, args.trials, args.confirm)
        if args.table_only:
            study = _study(space)
            print(write_table(space, study, confirm(space, study, print, run=False), command))
            return 0
        search(space, command=command, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if not args.quiet:
        print(space.table)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m taichi_adhesion.studies.calibrate``: the same as ``taichi-adhesion calibrate``."""
    from ..cli.args import standalone
    return standalone(register, "calibrate", argv)


if __name__ == "__main__":
    sys.exit(main())
