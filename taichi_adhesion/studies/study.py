"""Parameter studies: one run file per point of a grid or a list over any parameters, run on
Dask (sequentially in-process without it), summarised into a table and phase diagrams.

A study file::

    [study]
    scene = "paper"          # built-in scene or a scene .toml (relative to this file)
    preset = "sliding"       # paper | calibrated | sliding (default: presets.DEFAULT)
    out = "load_adhesion"    # run directory, relative to this file (default: the file's stem)
    window = 10.0            # final time window of the summary's means
    slide_skip = 5.0         # sliding distance skipped before the stick–slip columns
    plot = ["scene.load", "ball.U0adh"]  # phase-diagram axes (default: the first two swept keys)
    plot_by = []             # swept keys giving a PNG per value (default: every other swept key)

    [set]                    # fixed overrides
    "slab.columns" = 100

    [grid]                   # the cartesian product; or [[points]] tables, an explicit list
    "scene.load" = [-10, 25, 50]
    "ball.U0adh" = [-0.1, -0.2]

Keys are ``GROUP.FIELD`` of ModelParams (as ``--set``) or ``scene.KEY`` with KEY one of
SCENE_KEYS (``vx``: the speed of every pull phase; ``t_end``: the scene cut there). Each point
runs into ``<out>/<key=value>_....h5`` (swept keys only); complete runs are reused and runs
left by a killed worker or study resume from their last checkpoint, so a study resumes. A
point that fails is recorded with its error and the others go on.

The summary's stick–slip columns (FRICTION_COLUMNS, docs/friction.md) analyse the friction of
each run's last pull phase from ``slide_skip`` slid into it (a time of slide_skip / |Vx|: every
speed of a speed sweep skips the same distance); a run without a pull phase, or with too few
records after the skip, has NaN and '' there.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import logging
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, NamedTuple, Sequence
from urllib.parse import quote

import numpy as np

from ..analysis import stickslip
from ..io.h5md import Run, open_run
from ..io.tree import reusable
from ..params import ModelParams, flat_settings, is_number, split_setting
from ..presets import DEFAULT, preset
from ..scene import BUILTIN, Scene, line_of, resolve, tomllib
from ..simulate.equilibrium import SLAB_FTOL, cache_key

DRIVE_KEYS = ("k_drive", "ball_mass", "mobility")
"""The scene keys of the spring drive: k_drive (inf: rigid) turns every pull phase to a spring
drive with the ball's mass and mobility (``Scene.with_drive``)."""
SCENE_KEYS = ("load", "vx", "t_end", "ball_x", "ball_gap", "record_every", "snapshot_every",
              "contact_every", *DRIVE_KEYS)
KEYS = "GROUP.FIELD (e.g. bonds.K0) or scene.KEY"
"""What a study's setting keys are, as its errors say it."""
STUDY_KEYS = ("scene", "preset", "out", "window", "slide_skip", "plot", "plot_by")
FRICTION_COLUMNS = ("friction", "friction_std", "friction_sem", "regime", "regime_x0.5",
                    "regime_x2", "ss_events", "lattice_events", "ss_period", "ss_cv",
                    "drop_median", "peak_frequency", "peak_fraction", "washboard_fraction",
                    "resolved")
"""The stick–slip analysis of the last pull phase from ``slide_skip`` into it: the friction's
mean, standard deviation and mean's standard error (block averages); the classification at
×1, ×0.5 and ×2 the thresholds; the stick–slip and the lattice's intervals; the stick–slip
period and CV; the median drop; the spectrum's peak and the washboard lines' share of the
power; whether the record resolves a/V (docs/friction.md)."""
TEXT_COLUMNS = ("regime", "regime_x0.5", "regime_x2", "resolved")
COLUMNS = ("Fx", "A", "D_ind", "tau", "detached", *FRICTION_COLUMNS, "status", "error", "file")
"""Summary columns after the swept parameters: means over the final window of the friction
force, contact length and indentation, τ = Fx/A, whether contact was lost for the whole window;
the FRICTION_COLUMNS; the run's status and error, its file."""

Setting = tuple[str, str, Any]  # (group, field, value), as cli.args.setting parses ``--set``


@dataclass(frozen=True)
class Point:
    values: tuple[tuple[str, Any], ...]  # the swept (key, value) pairs, in the study's order
    params: ModelParams
    scene: Scene

    @property
    def name(self) -> str:
        """File stem: ``load=+25_ball.U0adh=-0.1`` (percent-encoded where not filesystem-safe)."""
        return "_".join(_label(key, v) for key, v in self.values)


@dataclass(frozen=True)
class Study:
    source: Path
    out: Path
    keys: tuple[str, ...]   # the swept parameters
    points: tuple[Point, ...]
    window: float
    slide_skip: float       # sliding distance skipped before the stick–slip analysis
    plot_axes: tuple[str, ...]
    plot_by: tuple[str, ...]  # the swept keys that split the phase diagrams into one PNG each

    def path(self, point: Point) -> Path:
        return self.out / f"{point.name}.h5"

    def complete_runs(self) -> tuple[list[tuple[Point, Run]], int]:
        """The points whose run files are complete, each with its open run, and how many
        points have none (not run, or unfinished)."""
        found = []
        for p in self.points:
            path = self.path(p)
            run = open_run(path) if path.exists() else None
            if run is not None and run.complete:
                found.append((p, run))
        return found, len(self.points) - len(found)


def _label(key: str, value: Any) -> str:
    """``load=+25``, ``ball.U0adh=-0.1``: a filesystem-safe ``key=value``."""
    return f"{key.removeprefix('scene.')}={quote(_text(value), safe='+=.-')}"


def _text(v: Any) -> str:
    """A value as text: numbers short (``+25``, ``-0.1``) but exact, booleans as TOML's."""
    if isinstance(v, bool):
        return str(v).lower()
    if is_number(v):
        short = f"{v:+g}"
        return short if float(short) == v else f"{v:+}"
    return str(v)


# ----------------------------------------------------------------------------- study files

class TomlSource:
    """A study or space file (``kind``) read: its text and TOML document, to name the line of a
    key in errors (as scene files do, scene.line_of)."""

    def __init__(self, path: Path, kind: str = "study file") -> None:
        self.path = path
        try:
            self.text = path.read_text()
            self.doc = tomllib.loads(self.text)
        except OSError as e:
            raise ValueError(f"cannot read {kind} {path}: {e.strerror}") from None
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{path}: not valid TOML: {e}") from None

    def where(self, key: str, occurrence: int = 0) -> str:
        headers = (i for i, text in enumerate(self.text.splitlines(), 1) if text.strip().strip("[]") == key)
        line = line_of(self.text, key, occurrence) or line_of(self.text, f'"{key}"', occurrence) \
            or next(headers, None)
        return f"{self.path}:{line}" if line else str(self.path)

    def fail(self, key: str, value: Any, allowed: str, occurrence: int = 0) -> None:
        raise ValueError(f"{self.where(key, occurrence)}: {key} = {value!r} is invalid: {allowed}")

    def table(self, name: str) -> dict[str, Any]:
        table = self.doc.get(name, {})
        if not isinstance(table, dict):
            self.fail(name, table, f"[{name}] must be a table")
        return table


def load_study(path: str | Path, out: str | Path | None = None,
               settings: Sequence[Setting] = ()) -> Study:
    """Read and check a study file; ``settings`` (from ``--set``) add to its fixed overrides.
    Bad keys and values raise ``ValueError`` naming the file, line, key, value and what is
    allowed; every point's parameters are built (so validated) before anything runs."""
    src = TomlSource(Path(path))
    for key in src.doc:
        if key not in ("study", "set", "grid", "points"):
            src.fail(key, src.doc[key], "allowed tables are [study], [set], [grid], [[points]]")
    head = src.table("study")
    for key, value in head.items():
        if key not in STUDY_KEYS:
            src.fail(key, value, f"unknown key in [study]; keys are {', '.join(STUDY_KEYS)}")
        if key in ("scene", "preset", "out") and not isinstance(value, str):
            src.fail(key, value, "must be a string")
    window = _number(src, head, "window", 10.0, lambda v: v > 0, "must be a number > 0")
    slide_skip = _number(src, head, "slide_skip", 5.0, lambda v: math.isfinite(v) and v >= 0,
                         "must be a finite number >= 0")
    params, scene = _base(src, head)
    fixed = {**flat_settings(src.table("set")), **{f"{g}.{f}": v for g, f, v in settings}}
    keys, combos, singles = _sweep(src)
    for key in keys:
        if key in fixed:
            src.fail(key, fixed[key], "this key is swept; it cannot also be fixed in [set] or by --set")
    # The fixed settings together, then each swept value on top of them, to name the bad line
    # (the errors of params and scene name the field and the value).
    error = _failure(params, scene, fixed)
    if error:
        key = next((k for k in fixed if _failure(params, scene, {k: fixed[k]})), "set")
        raise ValueError(f"{src.where(key)}: {error}")
    for key, value, occurrence in singles:
        error = _failure(params, scene, {**fixed, **_needed(key, keys, combos, occurrence),
                                         key: value})
        if error:
            raise ValueError(f"{src.where(key, occurrence)}: {error}")
    points = []
    for combo in combos:
        values = tuple(zip(keys, combo))
        try:
            points.append(Point(values, *_apply(params, scene, {**fixed, **dict(values)})))
        except ValueError as e:
            raise ValueError(f"{src.path}: point {dict(values)}: {e}") from None
    names = [p.name for p in points]
    if len(set(names)) != len(names):
        raise ValueError(f"{src.path}: two points share a run file name: {sorted(names)}")
    axes = head.get("plot", list(keys[:2]))
    if not (isinstance(axes, list) and 1 <= len(axes) <= 2 and all(a in keys for a in axes)):
        src.fail("plot", axes, f"one or two of the swept keys {', '.join(keys)}")
    others = [k for k in keys if k not in axes]
    by = head.get("plot_by", others)
    if not (isinstance(by, list) and all(k in others for k in by)):
        src.fail("plot_by", by, f"a list of the swept keys not on the plot axes: {', '.join(others)}")
    out = Path(out) if out is not None else src.path.parent / head.get("out", src.path.stem)
    return Study(src.path, out, keys, tuple(points), window, slide_skip, tuple(axes), tuple(by))


def _number(src: TomlSource, head: dict[str, Any], key: str, default: float,
            ok: Callable[[float], bool], allowed: str) -> float:
    """``[study]``'s number ``key`` (``default`` if absent), refused unless ``ok``."""
    value = head.get(key, default)
    if not (is_number(value) and ok(value)):
        src.fail(key, value, allowed)
    return float(value)


def _base(src: TomlSource, head: dict[str, Any]) -> tuple[ModelParams, Scene]:
    """The preset with the scene file's ``[params]``, and the scene (a name or a file beside
    the study file)."""
    try:
        params = preset(head.get("preset", DEFAULT))
    except ValueError as e:
        raise ValueError(f"{src.where('preset')}: {e}") from None
    name = head.get("scene", "paper")
    try:
        scene, overrides = resolve(name if name in BUILTIN else str(src.path.parent / name))
        return params.replace(**overrides), scene
    except ValueError as e:
        raise ValueError(f"{src.where('scene')}: {e}") from None


def _sweep(src: TomlSource) -> tuple[tuple[str, ...], list[tuple[Any, ...]], list[tuple[str, Any, int]]]:
    """The swept keys, the value combinations (one per point) and every (key, value,
    occurrence of the key in the file) on its own, from ``[grid]`` or ``[[points]]``."""
    doc = src.doc
    if ("grid" in doc) == ("points" in doc):
        raise ValueError(f"{src.path}: a study needs either a [grid] table or [[points]] tables")
    if "grid" in doc:
        grid = flat_settings(src.table("grid"))
        for key, values in grid.items():
            if not (isinstance(values, list) and values):
                src.fail(key, values, "a [grid] entry is a non-empty list of values")
        keys = tuple(grid)
        combos = list(itertools.product(*grid.values()))
        singles = [(k, v, 0) for k, vs in grid.items() for v in vs]
    else:
        tables = doc["points"]
        rows = [flat_settings(t) for t in tables] if isinstance(tables, list) and \
            all(isinstance(t, dict) for t in tables) else []
        if not rows or any(set(r) != set(rows[0]) for r in rows):
            src.fail("points", tables, "[[points]] tables must all set the same keys")
        keys = tuple(rows[0])
        combos = [tuple(r[k] for k in keys) for r in rows]
        singles = [(k, r[k], i) for i, r in enumerate(rows) for k in keys]
    if not keys:
        raise ValueError(f"{src.path}: the study sweeps no parameter")
    return keys, combos, singles


def _needed(key: str, keys: tuple[str, ...], combos: list[tuple[Any, ...]],
            occurrence: int) -> dict[str, Any]:
    """The swept setting that ``key`` is checked with: scene.k_drive (its point's, or the
    grid's first) for the other spring-drive keys, which mean nothing without it."""
    if key[len("scene."):] not in DRIVE_KEYS or "scene.k_drive" not in keys:
        return {}
    combo = combos[min(occurrence, len(combos) - 1)]
    return {"scene.k_drive": combo[keys.index("scene.k_drive")]}


def _failure(params: ModelParams, scene: Scene, settings: dict[str, Any]) -> str:
    """Why ``_apply`` refuses these settings ('' if it does not)."""
    try:
        _apply(params, scene, settings)
        return ""
    except ValueError as e:
        return str(e)


def _apply(params: ModelParams, scene: Scene, settings: dict[str, Any]) -> tuple[ModelParams, Scene]:
    """``params`` and ``scene`` with ``GROUP.FIELD`` / ``scene.KEY`` settings applied."""
    model: dict[str, Any] = {}
    changes: dict[str, Any] = {}
    for key, value in settings.items():
        group, name = split_setting(key, value, KEYS)
        if group == "scene" and name not in SCENE_KEYS:
            raise ValueError(f"{key} = {value!r} is invalid: scene keys are {', '.join(SCENE_KEYS)}")
        if group == "scene":
            changes[name] = value
        else:
            model[key] = value
    if "vx" in changes:
        scene = scene.with_vx(changes["vx"])
    drive = {k: changes[k] for k in DRIVE_KEYS if k in changes}
    if drive:
        if "k_drive" not in drive:
            raise ValueError(f"scene.{next(iter(drive))} is a setting of the spring drive: the "
                             f"point needs scene.k_drive too")
        scene = scene.with_drive(**drive)
    scene = dataclasses.replace(scene, **{k: v for k, v in changes.items()
                                          if k not in ("vx", "t_end", *DRIVE_KEYS)})
    if "t_end" in changes:
        scene = scene.truncated(changes["t_end"])
    return params.with_settings(model, KEYS), scene


# ------------------------------------------------------------------------------- execution

class RuntimeArgs(NamedTuple):
    """``runtime.init``'s arguments, as each process running points initialises Taichi."""
    arch: str
    precision: str
    threads: int | None


def _run_point(path: str, point: Point, rt: RuntimeArgs, slab: None = None) -> str:
    """Run one point in this process (Taichi initialised here on first use; a process keeps
    it): simulate.sweep.run_point, '' or the error text. A file left by a killed or
    interrupted run of the same point is resumed from its last checkpoint. ``slab``: the
    result of ``_relax``, only so that Dask runs the point after its slab is cached."""
    from ..simulate.sweep import run_point

    return run_point(path, point.params, point.scene, rt)


def _relax(params: ModelParams, rt: RuntimeArgs) -> None:
    """Minimise and cache the slab once for all the points that start from it (else each
    worker would minimise the same slab at the same time)."""
    from .. import runtime
    from ..simulate.equilibrium import relaxed_slab

    runtime.init(*rt)
    relaxed_slab(params, ftol=SLAB_FTOL)


def _sequential(study: Study, todo: list[Point], rt: RuntimeArgs) -> Iterator[tuple[Point, str]]:
    for p in todo:
        yield p, _run_point(str(study.path(p)), p, rt)


def _on_dask(study: Study, todo: list[Point], rt: RuntimeArgs, scheduler: str | None,
             workers: int) -> Iterator[tuple[Point, str]]:
    """Each point one task, after one task per distinct slab. A worker that dies is restarted
    by its nanny and its task rerun (up to ``distributed.scheduler.allowed-failures`` times,
    then the point fails)."""
    from distributed import Client, LocalCluster, as_completed

    cluster = None if scheduler else LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
        silence_logs=logging.ERROR)
    try:
        with Client(scheduler or cluster) as client:
            slabs: dict[str, Any] = {}
            futures = {}
            for p in todo:
                key = cache_key(p.params, SLAB_FTOL, rt.precision)
                if key not in slabs:
                    slabs[key] = client.submit(_relax, p.params, rt, pure=False)
                futures[client.submit(_run_point, str(study.path(p)), p, rt, slabs[key],
                                      pure=False)] = p
            for future in as_completed(futures):
                try:
                    error = future.result()
                except Exception as e:  # noqa: BLE001 - KilledWorker, a lost scheduler, ...
                    error = f"{type(e).__name__}: {e}"
                yield futures[future], error
    finally:
        if cluster is not None:
            cluster.close()


def run_study(study: Study, scheduler: str | None = None, workers: int | None = None,
              arch: str = "cpu", precision: str = "f64", threads: int | None = None,
              progress: bool = True) -> list[dict[str, Any]]:
    """Run the points whose files are not complete, then write and return the summary rows.

    scheduler: ``tcp://HOST:PORT`` of a running Dask scheduler; None starts a LocalCluster of
    ``workers`` processes (default: one per core) with ``threads`` Taichi threads each
    (default: cores / workers). Without Dask the points run one after another here.
    """
    def log(text: str) -> None:
        if progress:
            print(f"[study] {text}", file=sys.stderr, flush=True)

    study.out.mkdir(parents=True, exist_ok=True)
    todo = [p for p in study.points if not reusable(study.path(p), p.params, p.scene)]
    log(f"{study.source}: {len(study.points)} points, {len(study.points) - len(todo)} complete "
        f"(skipped), {len(todo)} to run into {study.out}")
    errors: dict[str, str] = {}
    if todo:
        try:
            import distributed  # noqa: F401
        except ImportError:
            if scheduler:
                raise ValueError("--scheduler needs Dask: pip install 'taichi_adhesion[dask]'") from None
            log("Dask is not installed: running the points sequentially in this process")
            results = _sequential(study, todo, RuntimeArgs(arch, precision, threads))
        else:
            n = workers or min(os.cpu_count() or 1, len(todo))
            per_worker = threads if threads or scheduler else max(1, (os.cpu_count() or 1) // n)
            log(f"on {scheduler or f'a LocalCluster of {n} workers'}")
            results = _on_dask(study, todo, RuntimeArgs(arch, precision, per_worker), scheduler, n)
        for k, (point, error) in enumerate(results, 1):
            errors[point.name] = error
            log(f"{k}/{len(todo)} {point.name}: {'failed: ' + error if error else 'done'}")
    rows = summary_rows(study, errors)
    write_summary(study, rows)
    return rows


# -------------------------------------------------------------------------------- summary

_NO_FRICTION = {c: "" if c in TEXT_COLUMNS else math.nan for c in FRICTION_COLUMNS}


def friction_columns(run: Run, slide_skip: float) -> dict[str, Any]:
    """The FRICTION_COLUMNS of a run: its last pull phase's friction from ``slide_skip`` slid
    into it (stickslip.friction_signal, analyse, sensitivity); NaN and '' without a pull phase
    or with fewer than stickslip.MIN_RECORDS records after the skip."""
    span = stickslip.last_pull(run)
    if span is None:
        return dict(_NO_FRICTION)
    t, f, v, a = stickslip.friction_signal(run, slide_skip / abs(span.vx))
    if len(t) < stickslip.MIN_RECORDS:
        return dict(_NO_FRICTION)
    r = stickslip.analyse(t, f, v, a)
    other = stickslip.sensitivity(t, f, v, a, factors=(0.5, 2.0))
    washboard = [line.power_fraction for line in r.washboard]  # none if V/a is above Nyquist
    return {"friction": float(np.mean(f)), "friction_std": float(np.std(f, ddof=1)),
            "friction_sem": stickslip.standard_error(f), "regime": r.classification,
            "regime_x0.5": other[0.5], "regime_x2": other[2.0],
            "ss_events": len(r.stick_slip_intervals), "lattice_events": int(r.lattice.sum()),
            "ss_period": r.period, "ss_cv": r.cv, "drop_median": r.drop_median,
            "peak_frequency": r.peak_frequency, "peak_fraction": r.peak_fraction,
            "washboard_fraction": float(sum(washboard)) if washboard else math.nan,
            "resolved": "yes" if r.resolved else "no"}


def summary_rows(study: Study, errors: dict[str, str] | None = None) -> list[dict[str, Any]]:
    """One row per point, from its run file (``summary.summarise`` over the final window,
    :func:`friction_columns`)."""
    from ..analysis.summary import summarise

    rows = []
    for p in study.points:
        path = study.path(p)
        error = (errors or {}).get(p.name, "")
        row = {**dict(p.values), "Fx": math.nan, "A": math.nan, "D_ind": math.nan,
               "tau": math.nan, "detached": "", **_NO_FRICTION,
               "status": "failed" if error else "missing", "error": error, "file": path.name}
        if path.exists():
            try:
                run = open_run(path)
                row.update(status=run.status, error=error or run.message)
                if run.complete:
                    s = summarise(run, study.window)
                    row.update(Fx=s.Fx_slide, A=s.A_slide, D_ind=s.D_slide,
                               tau=s.Fx_slide / s.A_slide if s.A_slide > 0 else math.nan,
                               detached="yes" if s.detached else "no")
                    row.update(friction_columns(run, study.slide_skip))
            except (OSError, ValueError, KeyError) as e:
                row["error"] = error or f"{type(e).__name__}: {e}"
        rows.append(row)
    return rows


def write_summary(study: Study, rows: list[dict[str, Any]]) -> tuple[Path, Path]:
    """``summary.csv`` and ``summary.h5`` (one dataset per column) in the study directory;
    left untouched when the table has not changed."""
    import h5py

    columns = (*study.keys, *COLUMNS)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    csv_path, h5_path = study.out / "summary.csv", study.out / "summary.h5"
    if csv_path.exists() and h5_path.exists() and csv_path.read_text() == buf.getvalue():
        return csv_path, h5_path
    with h5py.File(h5_path, "w") as f:
        f.attrs["study"] = str(study.source)
        f.attrs["columns"] = list(columns)
        for c in columns:
            values = [r[c] for r in rows]
            f[c] = np.asarray(values, dtype=float) if all(map(is_number, values)) else \
                np.asarray([_text(v) for v in values], dtype=h5py.string_dtype())
    csv_path.write_text(buf.getvalue())
    return csv_path, h5_path


# ------------------------------------------------------------------------------ phase diagrams

def plot_study(study: Study, rows: list[dict[str, Any]]) -> list[Path]:
    """Phase diagrams in the plane of the two plot axes: steady Fx (colour) and detached
    yes/no. One PNG per combination of the ``plot_by`` keys (default: every other swept key);
    points at one position of the plane are drawn over each other."""
    from matplotlib.figure import Figure

    x_key, y_key = (study.plot_axes + ("",))[:2]
    others = list(study.plot_by)
    paths = []
    for combo, group in itertools.groupby(sorted(rows, key=lambda r: [_text(r[k]) for k in others]),
                                          key=lambda r: tuple(r[k] for k in others)):
        group = list(group)
        xs, x_ticks = _axis([r[x_key] for r in group])
        ys, y_ticks = _axis([r[y_key] for r in group] if y_key else [0] * len(group))
        fig = Figure(figsize=(10, 4), layout="constrained")
        ax_f, ax_d = fig.subplots(1, 2, sharey=True)
        fx = np.array([r["Fx"] for r in group], dtype=float)
        ok = np.isfinite(fx)
        sc = ax_f.scatter(xs[ok], ys[ok], c=fx[ok], marker="s", s=400, cmap="viridis")
        fig.colorbar(sc, ax=ax_f, label="steady $F_x$")
        for state, colour in (("no", "tab:blue"), ("yes", "tab:red"), ("", "lightgrey")):
            on = np.array([r["detached"] == state for r in group])
            if on.any():
                label = {"no": "in contact", "yes": "detached", "": "failed / no summary"}[state]
                ax_d.scatter(xs[on], ys[on], c=colour, marker="s", s=400, label=label)
        ax_d.legend(loc="best", fontsize="small")
        for ax, title in ((ax_f, "steady friction force"), (ax_d, "detachment")):
            ax.set_title(title)
            ax.margins(0.15)
            ax.set_xlabel(x_key)
            if x_ticks:
                ax.set_xticks(range(len(x_ticks)), x_ticks)
        ax_f.set_ylabel(y_key)
        if y_ticks or not y_key:
            ax_f.set_yticks(range(len(y_ticks)), y_ticks)
        suffix = "".join(f"_{_label(k, v)}" for k, v in zip(others, combo))
        fig.suptitle(f"{study.source.name}{suffix.replace('_', '  ')}")
        paths.append(study.out / f"phase{suffix}.png")
        fig.savefig(paths[-1], dpi=120)
    return paths


def _axis(values: list[Any]) -> tuple[np.ndarray, list[str]]:
    """Numeric values as they are; others as positions 0, 1, ... with their tick labels."""
    if all(map(is_number, values)):
        return np.asarray(values, dtype=float), []
    labels = sorted({_text(v) for v in values})
    return np.array([labels.index(_text(v)) for v in values], dtype=float), labels

