"""Drive one scene on one Simulation and record it to an H5MD file; sweeps over loads.

A run writes its file from the first step on and flushes every record, so a killed run leaves
a readable file up to its last record; it is marked complete only at the end. A run that blows
up (NaN, an automaton leaving the grid) stops, keeps what it wrote, and records the diagnosis.
"""
from __future__ import annotations

import dataclasses
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from . import __version__, runtime
from .equilibrium import relaxed_slab
from .lattice import triangular
from .h5md import RunWriter, open_run, write_xdmf
from .observables import OBSERVABLES, Reference, measure
from .params import ModelParams
from .scene import Phase, Scene


class RunFailed(RuntimeError):
    """The simulation became unstable; the message says where and what to change."""


@dataclass(frozen=True)
class RunResult:
    path: Path
    status: str
    steps: int
    wall_s: float


def git_commit() -> str:
    """The repository commit of this package, or 'unknown'."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class Progress:
    """One status line on stderr: simulated time, phase, steps/s and ETA."""

    def __init__(self, label: str, t_end: float, enabled: bool) -> None:
        self.label, self.t_end, self.enabled = label, t_end, enabled
        self.tty = sys.stderr.isatty()
        self.start = self.last = time.monotonic()
        self.steps0 = 0
        self.next_fraction = 0.1

    def update(self, t: float, steps: int, phase: str, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        frac = min(t / self.t_end, 1.0) if self.t_end > 0 else 1.0
        if not force and (now - self.last < 1.0 if self.tty else frac < self.next_fraction):
            return
        self.last = now
        while self.next_fraction <= frac:
            self.next_fraction += 0.1
        rate = steps / max(now - self.start, 1e-9)
        eta = (now - self.start) * (1.0 - frac) / frac if frac > 0 else float("nan")
        eta_s = f"{int(eta // 60)}m{int(eta % 60):02d}s" if math.isfinite(eta) else "?"
        line = (f"[{self.label}] t = {t:7.2f}/{self.t_end:g} ({phase}) "
                f"{rate:6.0f} steps/s  ETA {eta_s}")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n",
              file=sys.stderr, flush=True)

    def done(self) -> None:
        if self.enabled and self.tty:
            print(file=sys.stderr, flush=True)


def _apply_phase(sim, phase: Phase, scene: Scene) -> None:
    load = scene.load if phase.load is None else phase.load
    if phase.ball == "rest":
        sim.drive(load=load, vx=0.0, vy=0.0, vertical=False)
    elif phase.ball == "load":
        sim.drive(load=load, vx=0.0, vy=0.0, vertical=True)
    elif phase.ball == "pull":
        sim.drive(load=load, vx=phase.vx, vy=0.0, vertical=True)
    else:  # lift: kinematic vertical motion
        sim.drive(load=load, vx=0.0, vy=phase.vy, vertical=False)
    base = [t for t in sim.available_terms if t not in phase.drop]
    if tuple(base) != sim.terms:
        sim.set_terms(base)


def _check(values: dict, t: float, step: int) -> None:
    bad = [k for k, v in values.items() if k != "potential_energy" and not np.all(np.isfinite(v))]
    if bad:
        raise RunFailed(f"non-finite {', '.join(bad)} at t = {t:.4g} (step {step}): the run is "
                        f"unstable; reduce dt (Numerics.dt) or check the parameters")


def run(out: str | Path, params: ModelParams | None = None, scene: Scene | None = None, *,
        progress: bool = True, label: str | None = None, slab_ftol: float = 1e-3) -> RunResult:
    """Run ``scene`` with ``params`` and write ``out`` (H5MD). Returns the final status."""
    from .engine import GridEscape, NeighbourOverflow, Simulation
    from .scene import paper

    params = params if params is not None else ModelParams()
    scene = scene if scene is not None else paper()
    out = Path(out)
    if out.parent and not out.parent.exists():
        raise FileNotFoundError(f"output directory {out.parent} does not exist")
    rt = runtime.current()
    t_wall = time.monotonic()
    x0 = relaxed_slab(params, ftol=slab_ftol, verbose=progress)
    # The cell grid is laid around the starting (minimised) slab, not the lattice as built.
    sim = Simulation(params, lattice=dataclasses.replace(triangular(params.slab), positions=x0))
    top = sim.lattice.top
    surface_y = float(x0[top, 1].mean())
    ball_x = scene.ball_x if scene.ball_x is not None else \
        float(x0[:, 0].min() + 0.25 * np.ptp(x0[:, 0]))
    sim.set_ball((ball_x, surface_y + params.ball.R + scene.ball_gap))
    ref = Reference(surface_y=surface_y, spacing=params.slab.spacing, R=params.ball.R,
                    dR_crit=params.adhesion.dR_crit)
    writer = RunWriter(
        out, n_particles=sim.n, box=np.stack([sim.grid.lo, sim.grid.hi]),
        parameters={"model": params.to_dict(), "scene": _plain(scene.to_dict()),
                    "reference": {"surface_y": surface_y, "top": top.tolist()}},
        metadata={"creator_version": __version__, "git_commit": git_commit(), "arch": rt.arch,
                  "backend": rt.backend, "precision": rt.precision,
                  "threads": rt.threads if rt.threads is not None else "default",
                  "author": os.environ.get("USER", "unknown")},
        observables=OBSERVABLES, snapshot_fields=("position", "velocity", "attached"))
    bar = Progress(label or f"{scene.name} P={scene.load:g}", scene.duration, progress)

    def on_term(signum, frame):  # SIGTERM: stop like Ctrl-C
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, on_term) if _main_thread() else None
    status = "failed"
    try:
        _record(writer, sim, ref, 0, scene, snapshot=True)
        for k, phase in enumerate(scene.phases):
            _apply_phase(sim, phase, scene)
            n = int(round(phase.duration / sim.dt))
            done = 0
            while done < n:
                chunk = min(_to_next(sim.steps, scene.record_every),
                            _to_next(sim.steps, scene.snapshot_every), n - done)
                sim.step(chunk)
                done += chunk
                record = sim.steps % scene.record_every == 0 or done == n
                snap = bool(scene.snapshot_every) and sim.steps % scene.snapshot_every == 0
                if record or snap:
                    _record(writer, sim, ref, k, scene, observe=record, snapshot=snap)
                bar.update(sim.time, sim.steps, phase.name)
        status = "complete"
        writer.set_status("complete")
    except KeyboardInterrupt:
        status = "interrupted"
        writer.set_status("interrupted", f"interrupted at t = {sim.time:.4g} (step {sim.steps})")
        raise
    except (RunFailed, GridEscape, NeighbourOverflow) as e:
        writer.set_status("failed", str(e))
        raise RunFailed(str(e)) from None
    finally:
        bar.done()
        writer.close()
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        _sidecar(out)
    return RunResult(out, status, sim.steps, time.monotonic() - t_wall)


def _sidecar(path: Path) -> None:
    """ParaView XDMF next to the run file; a run never fails because of it."""
    try:
        write_xdmf(path)
    except (OSError, ValueError, KeyError) as e:
        print(f"warning: no XDMF sidecar for {path}: {e}", file=sys.stderr)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def _to_next(step: int, every: int) -> int:
    """Steps until the next multiple of ``every`` (a trigger); a large number if it is off."""
    return every - step % every if every else 1 << 62


def _record(writer: RunWriter, sim, ref: Reference, phase: int, scene: Scene,
            snapshot: bool, observe: bool = True) -> None:
    """Observables (on the record trigger) and a snapshot (on the snapshot trigger)."""
    if observe:
        values = measure(sim, ref, phase)
        _check(values, sim.time, sim.steps)
        writer.write_observables(sim.steps, sim.time, values)
    if snapshot:
        writer.write_snapshot(sim.steps, sim.time, position=sim.positions,
                              velocity=sim.velocities, attached=sim.attached.astype(np.int8))


def _plain(d):
    """Scene dict with tuples as lists and None as 'none' (for HDF5 attributes)."""
    if isinstance(d, dict):
        return {k: _plain(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        items = [_plain(v) for v in d]
        return {f"{i:02d}": v for i, v in enumerate(items)} if items and isinstance(items[0], dict) else items
    return d


def is_complete(path: str | Path) -> bool:
    """True if ``path`` is a finished run file."""
    try:
        return open_run(path).complete
    except (OSError, ValueError, KeyError):
        return False


def run_path(out_dir: Path, scene: Scene, load: float) -> Path:
    return out_dir / f"{scene.name}_P{load:+g}.h5"


def sweep(loads: Iterable[float], out_dir: str | Path, params: ModelParams | None = None,
          scene: Scene | None = None, jobs: int = 1, progress: bool = True) -> list[Path]:
    """Run ``scene`` at each load into ``out_dir``; complete runs are skipped (resume).
    jobs > 1 runs that many in parallel processes. A run that fails does not stop the others;
    ``RunFailed`` listing the failures is raised at the end."""
    from .scene import paper

    params = params if params is not None else ModelParams()
    scene = scene if scene is not None else paper()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    todo, paths = [], []
    for load in loads:
        path = run_path(out_dir, scene, load)
        paths.append(path)
        if is_complete(path):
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

    if jobs <= 1:
        for path, load in todo:
            try:
                run(path, params, scene.with_load(load), progress=progress)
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


def _sweep_worker(rt: tuple, path: str, params: ModelParams, scene: Scene, progress: bool) -> str:
    runtime.init(*rt)
    return run(path, params, scene, progress=progress).status
