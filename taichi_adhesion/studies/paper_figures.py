"""The runs of the paper's figures and videos (Section 4; scripts/make_figures.py and
scripts/make_videos.py draw them): the protocol of a full or ``--quick`` run, the run files each
figure and video reads, and the simulation of those not yet complete.

Runs needed: Figure 2 the paper scene at P = -50, -45, -10, -5, 0, 25, 50, 75, 100 (the files of
``taichi-adhesion sweep``); Figure 3 the P = 25 one of them, while pulling; Figure 4 the indent
scene at P = 100; Figure 5 the lift scene at P = -40; Figure 6 the paper scene at P = 75 with
dense snapshots (its own file); docs/validation.md's runs besides (``validation_jobs``); Videos
S1–S3 and V1–V2 their dense paper-scene runs (``video_jobs``). A complete run file is never
simulated again (``simulate.sweep.is_complete``). ``--quick`` runs go to ``<runs>/quick`` so
that they never mix with full runs.
"""
from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from taichi_adhesion.analysis.validation import HOLD_LOADS, LEVITATION_LOADS
from taichi_adhesion.params import ModelParams
from taichi_adhesion.presets import DEFAULT, preset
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
    scenes = {"paper": paper(), "indent": indent(), "lift": lift(), "hold": hold(),
              "still": still()}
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
        jobs[name] = [Job(run_file(runs, scene, load, True), params, scene,
                          f"{name} {key} P={load:g}")]
    scene = dense(scenes["paper"], params, DENSE_FRAMES).with_load(FIG6_LOAD)
    jobs["fig6"] = [Job(run_file(runs, scene, FIG6_LOAD, True), params, scene,
                        f"fig6 P={FIG6_LOAD:g}")]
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
    print(f"[{tag}] {len(todo)} of {len(unique)} runs to simulate ({n_jobs} in parallel)",
          flush=True)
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


# -------------------------------------------------------------------------------- videos


VIDEOS = (("S1", 25.0), ("S2", -40.0), ("S3", -5.0))
"""Supplementary Videos S1–S3: name and load P."""
SPEED_VIDEOS = (("V1", 0.1, 10.0, DENSE_FRAMES), ("V2", 5.623, 40.0, 3 * DENSE_FRAMES))
"""The speed study's videos (issue 23, docs/friction.md) at P = 25: name, Vx, the sliding
distance (the slowest speed of examples/speed_sweep.toml over 10 spacings; the fastest over its
40, with three times the snapshots, the pull being a third of that run) and the snapshots."""


def video_jobs(runs: Path, quick: bool, frames: int = DENSE_FRAMES,
               preset_name: str = DEFAULT) -> dict[str, Job]:
    """The dense paper-scene run of each video, by video name: S1–S3 at Vx = 1, V1–V2 at the
    speed study's slowest and fastest speeds (--quick: its short pull at that speed)."""
    params, scenes = protocol(quick, preset_name)
    scene = dense(scenes["paper"], params, frames)
    jobs = {name: Job(run_file(runs, scene, load, True), params, scene.with_load(load),
                      f"{name} P={load:g}") for name, load in VIDEOS}
    for name, vx, distance, snapshots in SPEED_VIDEOS:
        base = scenes["paper"].with_vx(vx)
        if not quick:
            base = base.truncated(sum(p.duration for p in base.phases if p.ball != "pull")
                                  + distance / vx)
        fast = dense(dataclasses.replace(base, name=f"paper_vx{vx:g}"), params,
                     snapshots * frames // DENSE_FRAMES)
        jobs[name] = Job(run_file(runs, fast, 25.0, True), params, fast.with_load(25.0),
                         f"{name} P=25 Vx={vx:g}")
    return jobs


def video_name(name: str, load: float) -> str:
    """S1_P25.mp4, S2_P-40.mp4, S3_P-5.mp4, V1_P25.mp4, V2_P25.mp4."""
    return f"{name}_P{load:g}.mp4"
