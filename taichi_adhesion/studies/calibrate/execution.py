"""Running the points of a calibration search: a ``Point`` (one setting on one protocol, its
run directory named by a hash of its inputs), the runs it needs (``point_runs``), and the
``Runner`` that makes the missing ones in worker processes (each through
``simulate.sweep.run_point``) and scores the point (``validation.evaluate_directory``).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from ...analysis import validation
from ...analysis.claims import sanity_report
from ...params import ModelParams
from ...scene import Scene, indent, lift
from ...scene import hold as scene_hold
from ...scene import still as scene_still
from ...simulate.equilibrium import SLAB_FTOL  # the starting slab's force tolerance
from .space import Protocol, Space

PENALTY = -validation.CLIP * sum(spec.sanity == "" for spec in validation.SPECS)
"""The value of a trial whose point is invalid or whose runs failed: every scored claim a full
failure (the sanity checks count in no total)."""
FIELD_SCENES: dict[str, tuple[Callable[..., Scene], float]] = {"4": (indent, 100.0), "5": (lift, -40.0)}
FIELD_EVERY = 20
"""The field runs of Figures 4–5: scene and load, a snapshot every FIELD_EVERY steps, as
scripts/make_figures.py makes them (validation.FIELD_RUNS names their files)."""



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
    notes: str = ""  # a confirmed point's thresholds and held-out score (table.point_notes)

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
        evaluated = [c for c in self.claims if c.evaluated and c.scored]
        sanity = sanity_report(self.claims)
        return (f"complete: {sum(c.passed for c in evaluated)}/{len(evaluated)} pass"
                + (f"; {sanity}" if sanity else ""))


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
    from ...simulate.sweep import run_path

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


def run_reusable(path: Path, point: Point, scene: Scene) -> bool:
    """The run file is complete and of this point's inputs (simulate.sweep.reusable: a complete run of
    other inputs is a ValueError)."""
    from ...simulate.sweep import reusable

    return reusable(path, point.params, scene)


def point_runs(point: Point) -> list[tuple[Path, Scene]]:
    """The runs a point needs: (file, scene)."""
    from ...simulate.sweep import run_path

    scene = point.protocol.scene()
    runs = [(run_path(point.directory, scene, p), scene.with_load(p)) for p in point.protocol.loads]
    if point.protocol.fields:
        runs += field_runs(point.directory)
        runs += [(run_path(point.directory, scene_hold(), p), scene_hold(p))
                 for p in validation.HOLD_LOADS]
        runs.append((run_path(point.directory, scene_still(), 0.0), scene_still()))
    return runs


def _init_worker(arch: str, precision: str, threads: int) -> None:
    from ... import runtime

    runtime.init(arch, precision, threads)


def _relax_task(params: ModelParams) -> str:
    """Minimise and cache the starting slab ('' or the error)."""
    from ...simulate.equilibrium import relaxed_slab

    try:
        relaxed_slab(params, ftol=SLAB_FTOL)
        return ""
    except Exception as e:  # noqa: BLE001 - the point's failure, the search goes on
        return f"{type(e).__name__}: {e}"


def _run_task(path: str, params: ModelParams, scene: Scene) -> tuple[str, float, float]:
    """One run (simulate.sweep.run_point: resumed if it was interrupted): ('' or the error,
    wall seconds, CPU seconds of this process: on a shared machine the wall time says little
    of what a run costs)."""
    from ...simulate.sweep import run_point

    t0, c0 = time.monotonic(), time.process_time()
    error = run_point(path, params, scene)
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
        from ...simulate.equilibrium import cache_dir, cache_key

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
                todo = [(path, scene) for path, scene in point_runs(p)
                        if not run_reusable(path, p, scene)]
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
