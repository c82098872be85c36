"""Runs chosen by their files: reuse a complete run, resume an unfinished one, or start anew;
and sweeps of loads, one run after another, in parallel processes, or as one batched ensemble.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable, Iterable

from .. import runtime
from ..io.h5md import open_run
from ..io.tree import resumable, reusable
from ..params import ModelParams
from ..scene import Scene, paper
from .driver import RunFailed, default_params, resume, run, run_ensemble


def is_complete(path: str | Path) -> bool:
    """True if ``path`` is a finished run file."""
    try:
        return open_run(path).complete
    except (OSError, ValueError, KeyError):
        return False


def run_or_resume(path: str | Path, params: ModelParams, scene: Scene, progress: bool = True,
                  label: str | None = None) -> str:
    """Run ``scene`` into ``path``, the one way every sweep, study and search runs a point: a
    complete run of the same inputs is reused as it is (a complete run of other inputs is a
    ValueError naming the difference, :func:`reusable`: it is never overwritten); an
    unfinished run of the same model, scene and precision with a checkpoint is resumed; over
    any other unfinished run (failed, or of other inputs) the run starts anew. Returns the
    status."""
    path = Path(path)
    if reusable(path, params, scene):
        return "complete"
    if resumable(path, params, scene, runtime.current().precision):
        return resume(path, progress=progress).status
    return run(path, params, scene, progress=progress, label=label, overwrite=True).status


def run_point(path: str | Path, params: ModelParams, scene: Scene,
              rt: tuple[str, str, int | None] | None = None) -> str:
    """:func:`run_or_resume` in a worker of a study or search, Taichi initialised first with
    ``rt`` (arch, precision, threads; None: as this process has it): '' when the run is
    complete, else why not as one line (``RunFailed: ...``, ``run interrupted``), so that the
    caller records the point's failure and goes on with the others."""
    try:
        if rt is not None:
            runtime.init(*rt)
        status = run_or_resume(path, params, scene, progress=False)
        return "" if status == "complete" else f"run {status}"
    except Exception as e:  # noqa: BLE001 - any failure is the point's, the others go on
        return f"{type(e).__name__}: {e}"


def run_path(out_dir: Path, scene: Scene, load: float) -> Path:
    return out_dir / f"{scene.name}_P{load:+g}.h5"


def sweep(loads: Iterable[float], out_dir: str | Path, params: ModelParams | None = None,
          scene: Scene | None = None, jobs: int = 1, progress: bool = True,
          ensemble: bool = False) -> list[Path]:
    """Run ``scene`` at each load into ``out_dir``; complete runs are skipped, unfinished ones
    of the same inputs resumed from their checkpoints (``run_or_resume``).
    jobs > 1 runs that many in parallel processes; ensemble=True runs the loads to start as
    one batched ensemble (``run_ensemble``) instead. A run that fails does not stop the others
    (an ensemble's other members are resumed alone); ``RunFailed`` listing the failures is
    raised at the end."""
    if ensemble and jobs > 1:
        raise ValueError(f"jobs = {jobs} with ensemble = True: an ensemble is one process "
                         f"(its threads set by runtime.init); choose one of the two")
    params = params if params is not None else default_params()
    scene = scene if scene is not None else paper()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    todo, paths = [], []
    for load in loads:
        path = run_path(out_dir, scene, load)
        paths.append(path)
        if reusable(path, params, scene.with_load(load)):
            if progress:
                print(f"[sweep] {path.name}: complete, skipped", file=sys.stderr)
            continue
        todo.append((path, load))
    if not todo:
        return paths
    failures: list[str] = []

    def failed(path: Path, err: Exception) -> None:
        failures.append(f"{path.name}: {err}")
        if progress:
            print(f"[sweep] {path.name}: failed ({err}); going on with the others", file=sys.stderr)

    if ensemble:
        todo = _sweep_ensemble(todo, params, scene, progress, failed)
    if jobs <= 1:
        for path, load in todo:
            try:
                run_or_resume(path, params, scene.with_load(load), progress)
            except RunFailed as e:
                failed(path, e)
    else:
        import multiprocessing as mp
        rt = runtime.current()
        ctx = mp.get_context("spawn")
        threads = rt.threads or max(1, (os.cpu_count() or 1) // jobs)
        with ctx.Pool(jobs) as pool:
            results = [(path, pool.apply_async(_sweep_worker, ((rt.arch, rt.precision, threads),
                                                               str(path), params,
                                                               scene.with_load(load), progress)))
                       for path, load in todo]
            for path, r in results:
                try:
                    r.get()
                except RunFailed as e:
                    failed(path, e)
    if failures:
        raise RunFailed(f"{len(failures)} of {len(todo)} runs failed (their files hold the "
                        f"diagnosis): " + "; ".join(failures))
    return paths


def _sweep_ensemble(todo: list[tuple[Path, float]], params: ModelParams, scene: Scene,
                    progress: bool, failed: Callable[[Path, Exception], None]
                    ) -> list[tuple[Path, float]]:
    """The loads of ``todo`` that cannot be resumed, run as one ensemble; returns what is left
    to run alone (the resumable ones, and members the ensemble left interrupted)."""
    precision = runtime.current().precision
    fresh = [(path, load) for path, load in todo
             if not resumable(path, params, scene.with_load(load), precision)]
    if len(fresh) < 2:
        return todo
    try:
        run_ensemble([path for path, _ in fresh], params, scene, [load for _, load in fresh],
                     progress=progress, overwrite=True)  # unfinished files only (sweep)
    except RunFailed:
        pass  # the failed member is reported below; the others are resumed alone
    left = []
    for path, load in todo:
        if not path.exists():  # the ensemble could not start (no file written)
            left.append((path, load))
            continue
        run = open_run(path)
        if run.status == "failed":
            failed(path, RunFailed(run.message))
        elif not run.complete:
            left.append((path, load))
    return left


def _sweep_worker(rt: tuple, path: str, params: ModelParams, scene: Scene, progress: bool) -> str:
    runtime.init(*rt)
    return run_or_resume(path, params, scene, progress)
