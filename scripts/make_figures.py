"""Figures 2–6 of the paper from one command: runs (or reuses) every run they need, then draws.

    python scripts/make_figures.py               # the paper's protocol: runs/ -> figures/
    python scripts/make_figures.py --quick       # small slab, short phases: runs/quick -> figures/quick
    python scripts/make_figures.py --jobs 2 --only 2,6

Runs needed (Section 4): Figure 2 the paper scene at P = -50, -45, -10, -5, 0, 25, 50, 75, 100
(the files of ``taichi-adhesion sweep``); Figure 3 the P = 25 one of them, while pulling;
Figure 4 the indent scene at P = 100; Figure 5 the lift scene at P = -40; Figure 6 the paper
scene at P = 75 with dense snapshots (its own file). A complete run file is never simulated
again (``simulate.sweep.is_complete``); a failed one is drawn as far as it got. Each figure is
written as PNG and PDF. ``--quick`` runs go to ``<runs>/quick`` so that they never mix with full
runs.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from taichi_adhesion.analysis.validation import HOLD_LOADS, LEVITATION_LOADS
from taichi_adhesion.params import ModelParams
from taichi_adhesion.presets import DEFAULT, PRESETS, preset
from taichi_adhesion.scene import Scene, hold, indent, lift, paper, still

FIG2_LOADS = (-50.0, -45.0, -10.0, -5.0, 0.0, 25.0, 50.0, 75.0, 100.0)
FIG3_LOAD, FIG4_LOAD, FIG5_LOAD, FIG6_LOAD = 25.0, 100.0, -40.0, 75.0
DENSE_FRAMES = 150
"""Snapshots per dense run (Figure 6, the videos): at least 100 frames after rounding."""
FIELD_SNAPSHOTS = 40
"""Snapshots of the indent and lift runs (Figure 4 picks the fastest one while loading, Figure 5
the fastest one while the ball still holds bonded automata)."""

QUICK_SLAB = {"columns": 80, "rows": 16}
QUICK_BALL = {"R": 15.0}
QUICK_DURATIONS = {"relax": 1.0, "load": 3.0, "pull": 5.0}
QUICK_SNAPSHOT_EVERY = 50
"""--quick: a 1280-automaton slab, a ball of radius 15, phases of these durations, a snapshot
every 50 steps (t = 1) instead of 250."""


@dataclass(frozen=True)
class Job:
    """One run file to have: where, with which parameters and scene."""

    path: Path
    params: ModelParams
    scene: Scene
    label: str


# ---------------------------------------------------------------------------- protocol


def protocol(quick: bool, preset_name: str = DEFAULT) -> tuple[ModelParams, dict[str, Scene]]:
    """The model parameters (a named preset) and the base scenes (paper, indent, lift, hold,
    still) of a full or quick run."""
    params = preset(preset_name)
    scenes = {"paper": paper(), "indent": indent(), "lift": lift(), "hold": hold(), "still": still()}
    if quick:
        params = params.replace(slab=QUICK_SLAB, ball=QUICK_BALL)
        scenes = {name: _shortened(s) for name, s in scenes.items()}
    return params, scenes


def _shortened(scene: Scene) -> Scene:
    """The --quick version of a scene: QUICK_DURATIONS phases, QUICK_SNAPSHOT_EVERY snapshots."""
    phases = tuple(dataclasses.replace(p, duration=QUICK_DURATIONS.get(p.name, p.duration))
                   for p in scene.phases)
    return dataclasses.replace(scene, phases=phases, snapshot_every=QUICK_SNAPSHOT_EVERY)


def dense(scene: Scene, params: ModelParams, frames: int) -> Scene:
    """``scene`` with about ``frames`` snapshots. Snapshots are taken only at observable records,
    so ``snapshot_every`` is kept a multiple of ``record_every`` (which drops below 10 only
    for a very short scene)."""
    steps = int(round(scene.duration / params.numerics.dt))
    every = max(1, steps // frames)
    record = scene.record_every
    if every < record:
        record = every
    else:
        every -= every % record
    return dataclasses.replace(scene, snapshot_every=every, record_every=record)


def run_file(runs: Path, scene: Scene, load: float, dense_run: bool = False) -> Path:
    """``simulate.sweep.run_path`` (the sweep's name); dense runs get ``_snap<every>`` appended."""
    from taichi_adhesion.simulate.sweep import run_path

    path = run_path(runs, scene, load)
    return path.with_name(f"{path.stem}_snap{scene.snapshot_every}.h5") if dense_run else path


def runs_dir(runs: str | os.PathLike, quick: bool, preset_name: str = DEFAULT) -> Path:
    """Each preset's runs live in their own sub-directory, quick runs in a further one, so
    that runs of different settings never mix."""
    base = Path(runs) / preset_name
    return base / "quick" if quick else base


def figure_jobs(runs: Path, quick: bool, preset_name: str = DEFAULT) -> dict[str, list[Job]]:
    """The runs each figure reads, by figure name."""
    params, scenes = protocol(quick, preset_name)
    sweep = [Job(run_file(runs, scenes["paper"], p), params, scenes["paper"].with_load(p),
                 f"fig2 P={p:g}") for p in FIG2_LOADS]
    fig3 = [j for j in sweep if j.scene.load == FIG3_LOAD]
    jobs = {"fig2": sweep, "fig3": fig3}
    for name, key, load in (("fig4", "indent", FIG4_LOAD), ("fig5", "lift", FIG5_LOAD)):
        scene = dense(scenes[key], params, FIELD_SNAPSHOTS).with_load(load)
        jobs[name] = [Job(run_file(runs, scene, load, True), params, scene, f"{name} {key} P={load:g}")]
    scene = dense(scenes["paper"], params, DENSE_FRAMES).with_load(FIG6_LOAD)
    jobs["fig6"] = [Job(run_file(runs, scene, FIG6_LOAD, True), params, scene, f"fig6 P={FIG6_LOAD:g}")]
    return jobs


def validation_jobs(runs: Path, quick: bool, preset_name: str = DEFAULT) -> list[Job]:
    """The runs docs/validation.md reads besides the figures': the paper scene at
    LEVITATION_LOADS (between the saddle and the detachment threshold, issue 21; not drawn), the
    hold scene at HOLD_LOADS (`settled`'s equilibrium indentation; P = 25 and the still scene:
    the field claims' null set)."""
    params, scenes = protocol(quick, preset_name)
    return [Job(run_file(runs, scenes["paper"], p), params, scenes["paper"].with_load(p),
                f"validation P={p:g}") for p in LEVITATION_LOADS] + \
        [Job(run_file(runs, scenes["hold"], p), params, scenes["hold"].with_load(p),
             f"validation hold P={p:g}") for p in HOLD_LOADS] + \
        [Job(run_file(runs, scenes["still"], 0.0), params, scenes["still"], "validation still")]


# ------------------------------------------------------------------------------- running


def _worker(rt: tuple[str, str, int | None], job: Job) -> tuple[str, str, float]:
    """Run one job in a pool process; returns (path, status, wall seconds)."""
    from taichi_adhesion import runtime
    from taichi_adhesion.simulate.driver import RunFailed, run

    runtime.init(*rt)
    t0 = time.monotonic()
    try:
        status = run(job.path, job.params, job.scene, label=job.label,
                     overwrite=True).status  # only jobs whose file is not complete
    except RunFailed as e:
        status = f"failed: {e}"
    return str(job.path), status, time.monotonic() - t0


def ensure_runs(jobs: Sequence[Job], *, n_jobs: int = 1, arch: str = "cpu", precision: str = "f64",
                threads: int | None = None, tag: str = "figures") -> None:
    """Simulate the jobs whose file is not complete (in ``n_jobs`` processes); never one that is.
    A run that fails is reported and left for the figures to draw as far as it got."""
    from taichi_adhesion.io.h5md import open_run
    from taichi_adhesion.io.tree import differences
    from taichi_adhesion.simulate.sweep import is_complete

    unique: dict[Path, Job] = {}
    for j in jobs:
        unique.setdefault(j.path, j)
    todo = []
    for path, job in unique.items():
        if is_complete(path):
            diff = differences(open_run(path).parameters, job.params, job.scene)
            note = f"; WARNING: made with other settings: {', '.join(diff[:4])}" if diff else ""
            print(f"[{tag}] {path}: complete, reused{note}", flush=True)
        else:
            todo.append(job)
    if not todo:
        return
    todo.sort(key=lambda j: -j.scene.duration)  # longest first: better packing in the pool
    for j in todo:
        j.path.parent.mkdir(parents=True, exist_ok=True)
    print(f"[{tag}] {len(todo)} of {len(unique)} runs to simulate ({n_jobs} in parallel)", flush=True)
    from taichi_adhesion import runtime
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    t0 = time.monotonic()
    runtime.init(arch, precision, threads)
    for params in {id(j.params): j.params for j in todo}.values():
        relaxed_slab(params, verbose=True)  # minimise (and cache) once, before any worker
    results: list[tuple[str, str, float]] = []
    if n_jobs <= 1:
        rt = runtime.current()
        results = [_worker((rt.arch, rt.precision, rt.threads), j) for j in todo]
    else:
        import multiprocessing as mp

        per = threads or max(1, (os.cpu_count() or 1) // n_jobs)
        with mp.get_context("spawn").Pool(min(n_jobs, len(todo))) as pool:
            pending = [pool.apply_async(_worker, ((arch, precision, per), j)) for j in todo]
            results = [p.get() for p in pending]
    for path, status, wall in results:
        print(f"[{tag}] {path}: {status} ({wall:.0f} s)", flush=True)
    print(f"[{tag}] simulations done in {time.monotonic() - t0:.0f} s", flush=True)


# ------------------------------------------------------------------------------- drawing


def draw(name: str, jobs: list[Job], out: Path, cmap: str) -> list[Path]:
    """Draw one figure from its run files and save it as PNG and PDF."""
    from taichi_adhesion.analysis.runs import fastest_snapshot_in, last_snapshot_in
    from taichi_adhesion.io.h5md import open_run
    from taichi_adhesion.plot import figures

    if name == "fig2":
        fig = figures.figure2([j.path for j in jobs])
    elif name == "fig3":
        run = open_run(jobs[0].path)
        fig = figures.figure_fields(run, last_snapshot_in(run, "pull"), cmap=cmap,
                                    title="Figure 3, sliding (paper scene)")
    elif name in ("fig4", "fig5"):
        run = open_run(jobs[0].path)
        lifting = name == "fig5"  # while the ball still holds bonded automata (lifting)
        what = ("Figure 5, negative load, lifting (lift scene)" if lifting
                else "Figure 4, indentation")
        fig = figures.figure_fields(run, fastest_snapshot_in(run, "load", in_contact=lifting),
                                    cmap=cmap, title=what)
    elif name == "fig6":
        fig = figures.figure6(jobs[0].path, cmap=cmap)
    else:
        raise ValueError(f"unknown figure {name!r}")
    return figures.save(fig, out, name)


def make_parser(what: str = "figures", doc: str | None = None) -> argparse.ArgumentParser:
    """The options shared by make_figures and make_videos."""
    ap = argparse.ArgumentParser(description=(doc or __doc__).splitlines()[0])
    ap.add_argument("--preset", default=DEFAULT, choices=PRESETS,
                    help=f"parameter set (default {DEFAULT}; paper = the published values, "
                         "docs/model.md)")
    ap.add_argument("--runs", default="runs", help="directory of the run files (default runs/; "
                                                   "runs go to <runs>/<preset>[/quick])")
    ap.add_argument("--out", default=None, help=f"output directory (default {what}/, "
                                                f"--quick: {what}/quick)")
    ap.add_argument("--quick", action="store_true",
                    help="small slab (80 x 16), R = 15, short phases: about 1.5 min on 2 cores")
    ap.add_argument("--cmap", default="jet", help="colour map (default jet, as in the paper)")
    ap.add_argument("--jobs", type=int, default=None,
                    help="runs simulated in parallel, one thread each (default: the number of "
                         "CPU cores on the CPU, 1 on a GPU)")
    ap.add_argument("--arch", default="cpu", help="cpu (default), gpu, cuda, vulkan or metal")
    ap.add_argument("--precision", default="f64", help="f64 (default) or f32")
    ap.add_argument("--threads", type=int, default=None,
                    help="CPU threads per simulation (default: all cores / --jobs)")
    return ap


def check_common(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Validate the options of make_parser (exits with a one-line usage error)."""
    import matplotlib

    try:
        matplotlib.colormaps[args.cmap]
    except KeyError:
        ap.error(f"--cmap {args.cmap!r} is not a matplotlib colour map")
    if args.jobs is None:  # processes of one thread keep both cores busy through serial parts
        args.jobs = (os.cpu_count() or 1) if args.arch == "cpu" else 1
    if args.jobs < 1:
        ap.error(f"--jobs = {args.jobs} is invalid: must be >= 1")


def main(argv: Sequence[str] | None = None) -> int:
    ap = make_parser("figures")
    ap.add_argument("--only", default=None, help="comma-separated figure numbers, e.g. 2,6")
    args = ap.parse_args(argv)
    check_common(ap, args)
    runs = runs_dir(args.runs, args.quick, args.preset)
    out = Path(args.out) if args.out else Path("figures") / ("quick" if args.quick else "")
    jobs = figure_jobs(runs, args.quick, args.preset)
    names = list(jobs)
    if args.only:
        wanted = {f"fig{n.strip()}" for n in args.only.split(",") if n.strip()}
        unknown = wanted - set(jobs)
        if unknown:
            ap.error(f"--only: no figure(s) {', '.join(sorted(unknown))}; figures are 2-6")
        names = [n for n in names if n in wanted]
    t0 = time.monotonic()
    print(f"[figures] {'quick' if args.quick else 'full'} protocol, preset {args.preset}: runs in {runs}, "
          f"figures into {out}",
          flush=True)
    extra = validation_jobs(runs, args.quick, args.preset) if "fig2" in names else []
    ensure_runs([j for n in names for j in jobs[n]] + extra, n_jobs=args.jobs, arch=args.arch,
                precision=args.precision, threads=args.threads)
    failed = []
    for name in names:
        t = time.monotonic()
        try:
            paths = draw(name, jobs[name], out, args.cmap)
        except (ValueError, KeyError, OSError) as e:  # e.g. a failed run with no usable snapshot
            failed.append(name)
            print(f"[figures] {name}: NOT drawn: {e}", file=sys.stderr, flush=True)
            continue
        print(f"[figures] {', '.join(map(str, paths))} ({time.monotonic() - t:.1f} s)", flush=True)
    print(f"[figures] done in {time.monotonic() - t0:.0f} s"
          + (f"; not drawn: {', '.join(failed)}" if failed else ""), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
