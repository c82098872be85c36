"""Drive one scene on one Simulation and record it to an H5MD file; resume it; sweep loads,
one run after another, in parallel processes, or as one batched ensemble (``run_ensemble``:
the loads as members of one Simulation, each recorded to its own file).

A run writes its file from the first step on and flushes every record, so a killed run leaves
a readable file up to its last record; it is marked complete only at the end. It stores a
checkpoint every few hundred steps, from which :func:`resume` continues a killed or
interrupted run exactly. A run that blows up (non-finite state, energy made by an unstable
step, an automaton leaving the grid) stops, keeps what it wrote and its last good checkpoint,
and records the diagnosis (``stability``).
"""
from __future__ import annotations

import dataclasses
import errno
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from . import __version__, runtime
from .equilibrium import relaxed_slab
from .lattice import triangular
from .h5md import RunWriter, is_run_file, open_run, read_checkpoint, sidecar_path, write_xdmf
from .observables import OBSERVABLES, Reference, measure_members
from . import presets
from .params import ModelParams
from .scene import Phase, Scene, SceneError
from .stability import DT_LIMIT, Guard, Unstable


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

    def __init__(self, label: str, t_end: float, enabled: bool, t_start: float = 0.0) -> None:
        self.label, self.t_end, self.enabled, self.t_start = label, t_end, enabled, t_start
        self.tty = sys.stderr.isatty()
        self.start = self.last = time.monotonic()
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
        span = self.t_end - self.t_start
        done = (t - self.t_start) / span if span > 0 else 1.0
        eta = (now - self.start) * (1.0 - done) / done if done > 0 else float("nan")
        eta_s = _duration(eta) if math.isfinite(eta) else "?"
        line = (f"[{self.label}] t = {t:7.2f}/{self.t_end:g} ({phase}) "
                f"{rate:6.0f} steps/s  ETA {eta_s}")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n",
              file=sys.stderr, flush=True)

    def done(self) -> None:
        if self.enabled and self.tty:
            print(file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    """``3m07s``: whole seconds, rounded, never negative (a run a hair past its end is done)."""
    whole = max(0, int(round(seconds)))
    return f"{whole // 60}m{whole % 60:02d}s"


def default_params() -> ModelParams:
    """The parameters of a run given none: the preset named by ``presets.DEFAULT`` (read now)."""
    return presets.preset(presets.DEFAULT)


def _apply_phase(sim, phase: Phase, scenes: list[Scene]) -> None:
    """Drive ``sim`` (one member per scene) as ``phase`` says; each member takes its scene's
    load unless the phase sets one."""
    load = [scene.load if phase.load is None else phase.load for scene in scenes]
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


DEFAULT_GUARD_EVERY = 10
"""Steps between stability checks (stability.Guard): the default record trigger, so that a
check costs nothing beyond the record it shares."""
DEFAULT_CHECKPOINT_EVERY = 500
"""Steps between checkpoints (about 7 s of stepping at N = 8000 on 2 CPU threads)."""


def run(out: str | Path, params: ModelParams | None = None, scene: Scene | None = None, *,
        progress: bool = True, label: str | None = None, slab_ftol: float = 1e-3,
        guard_every: int = DEFAULT_GUARD_EVERY,
        checkpoint_every: int = DEFAULT_CHECKPOINT_EVERY,
        initial: np.ndarray | None = None,
        observer: Callable[[Any], None] | None = None,
        overwrite: bool = False) -> RunResult:
    """Run ``scene`` with ``params`` (default: :func:`default_params`, the preset
    ``presets.DEFAULT``) and write ``out`` (H5MD). Returns the final status.

    An existing ``out`` is a FileExistsError (nothing is run) unless ``overwrite``.

    initial: the starting slab, shape [n, 2] (default: ``relaxed_slab(params)``; e.g. to start
    every setting of a benchmark from the same configuration).

    Every ``guard_every`` steps the run checks its stability (``stability.Guard``) and then
    calls ``observer(sim)`` if given (to measure more than the records, e.g. scripts/soak.py;
    it must not change the simulation); every ``checkpoint_every`` steps it stores a checkpoint
    that :func:`resume` continues from.
    Raises RunFailed (the file keeps the diagnosis and the last good checkpoint) if it blows up.
    """
    from .scene import paper

    params = params if params is not None else default_params()
    scene = scene if scene is not None else paper()
    settings = {"guard_every": _every("guard_every", guard_every),
                "checkpoint_every": _every("checkpoint_every", checkpoint_every)}
    return _start([Path(out)], params, [scene], settings, progress=progress, label=label,
                  slab_ftol=slab_ftol, initial=initial, observer=observer, overwrite=overwrite)[0]


def run_ensemble(outs: Iterable[str | Path], params: ModelParams | None = None,
                 scene: Scene | None = None, loads: Iterable[float] = (), *,
                 progress: bool = True, label: str | None = None, slab_ftol: float = 1e-3,
                 guard_every: int = DEFAULT_GUARD_EVERY,
                 checkpoint_every: int = DEFAULT_CHECKPOINT_EVERY,
                 initial: np.ndarray | None = None, overwrite: bool = False) -> list[RunResult]:
    """``run`` of ``scene`` at each of ``loads`` into the matching file of ``outs``, as one
    batched ensemble (``Simulation(members=len(loads))``): the members step together in one set
    of kernel launches, each written to its own file exactly as its run alone would be (on the
    CPU the same trajectory, bitwise). A member that blows up stops the ensemble: its file holds
    the diagnosis (status 'failed'); the others are 'interrupted' at their last checkpoint, and
    ``resume`` (or ``sweep``) continues each alone. Raises RunFailed naming the failed member.
    """
    from .scene import paper

    outs, loads = [Path(o) for o in outs], [float(v) for v in loads]
    if not loads or len(outs) != len(loads):
        raise ValueError(f"run_ensemble needs one output per load: {len(outs)} outputs, "
                         f"{len(loads)} loads")
    if len(set(outs)) != len(outs):
        raise ValueError("run_ensemble: two members write the same file")
    scene = scene if scene is not None else paper()
    settings = {"guard_every": _every("guard_every", guard_every),
                "checkpoint_every": _every("checkpoint_every", checkpoint_every)}
    return _start(outs, params if params is not None else default_params(),
                  [scene.with_load(v) for v in loads], settings, progress=progress, label=label,
                  slab_ftol=slab_ftol, initial=initial, overwrite=overwrite)


def _start(outs: list[Path], params: ModelParams, scenes: list[Scene], settings: dict, *,
           progress: bool, label: str | None, slab_ftol: float, initial: np.ndarray | None,
           observer: Callable[[Any], None] | None = None,
           overwrite: bool = False) -> list[RunResult]:
    """A fresh run of each scene (scenes differing only in their load) into its file, all
    members of one Simulation."""
    for out in outs:
        if out.parent and not out.parent.exists():
            raise FileNotFoundError(f"output directory {out.parent} does not exist")
        if not overwrite and os.path.lexists(out):
            raise FileExistsError(errno.EEXIST, "run file exists (a run is never overwritten "
                                  "silently): choose another path, or pass overwrite=True "
                                  "(taichi-adhesion run --overwrite) to replace it", str(out))
    rt = runtime.current()
    t_wall = time.monotonic()
    x0 = _relaxed(params, slab_ftol, progress) if initial is None else _initial(initial, params)
    scene = scenes[0]
    with _simulation(params, x0, len(scenes)) as sim:  # closed after the run: arena.py
        top = sim.lattice.top
        surface_y = float(x0[top, 1].mean())
        ball_x = scene.ball_x if scene.ball_x is not None else \
            float(x0[:, 0].min() + 0.25 * np.ptp(x0[:, 0]))
        sim.set_ball((ball_x, surface_y + params.ball.R + scene.ball_gap))
        _check_start(sim, params, scene)
        metadata = {"creator_version": __version__, "git_commit": git_commit(), "arch": rt.arch,
                    "backend": rt.backend, "precision": rt.precision,
                    "threads": rt.threads if rt.threads is not None else "default",
                    "author": os.environ.get("USER", "unknown")}
        if len(scenes) > 1:
            metadata["ensemble"] = f"{len(scenes)} members, loads " + \
                ", ".join(f"{sc.load:g}" for sc in scenes)
        parameters = [{"model": params.to_dict(), "scene": _plain(sc.to_dict()),
                       "reference": {"surface_y": surface_y, "top": top.tolist()},
                       "run": settings} for sc in scenes]
        checkpoints = _checkpoints(sim, x0)
        writers = [_writer(out, sim, p, metadata, cp, overwrite=overwrite)
                   for out, p, cp in zip(outs, parameters, checkpoints)]
        default = f"{scene.name} P=" + ",".join(f"{sc.load:g}" for sc in scenes)
        statuses = _execute(writers, sim, params, scenes, parameters[0], x0, label or default,
                            progress, observer=observer)
        wall = time.monotonic() - t_wall
        return [RunResult(out, st, sim.steps, wall) for out, st in zip(outs, statuses)]


def resume(path: str | Path, *, progress: bool = True) -> RunResult:
    """Continue the run in ``path`` (killed or interrupted) from its last checkpoint: the model,
    scene and run settings come from the file, the records after the checkpoint are dropped,
    and the run goes on as the uninterrupted run would have (bitwise on the CPU with the same
    thread count). A complete run is left as it is; a failed one or a file without a checkpoint
    is a ValueError saying what to do. The run must not be still running elsewhere: its
    writer would go on writing the file that this replaces."""
    path = Path(path)
    t_wall = time.monotonic()
    old = open_run(path)
    if old.complete:
        if progress:
            print(f"{path}: the run is complete; nothing to resume", file=sys.stderr)
        return RunResult(path, "complete", int(old.observables["Fx"].step[-1]), 0.0)
    if old.status == "failed":
        raise ValueError(f"{path} is a failed run ({old.message}); resuming it would fail again: "
                         f"fix the cause and start the run anew")
    checkpoint = read_checkpoint(path)
    if checkpoint is None:
        raise ValueError(f"{path} holds no checkpoint (it was killed before the first one, or "
                         f"written without checkpoints): start the run anew")
    step, arrays = checkpoint
    precision = runtime.current().precision
    if old.metadata.get("precision") != precision:
        raise ValueError(f"{path} was run in {old.metadata.get('precision')}; this process runs "
                         f"{precision}: resume it with --precision {old.metadata.get('precision')}")
    params = ModelParams.from_dict(old.parameters["model"])
    scene = _stored_scene(old.parameters["scene"])
    x0 = arrays.pop(_LATTICE)
    with _simulation(params, x0) as sim:  # closed after the run: arena.py
        sim.restore(arrays)
        scratch = path.with_name(path.name + ".resuming")
        checkpoint = {**arrays, _LATTICE: x0}
        writer = _writer(scratch, sim, old.parameters, {**old.metadata, "resumed_from_step": step},
                         checkpoint, overwrite=True, target=path)  # a scratch left by a killed resume
        writer.append_history(old, step)
        writer.write_checkpoint(step, checkpoint)
        os.replace(scratch, path)  # the old file stays whole until the new one holds all it had
        if progress:
            print(f"{path}: resuming at step {step} (t = {_time(sim):.4g})", file=sys.stderr)
        status, = _execute([writer], sim, params, [scene], old.parameters, x0,
                           f"{scene.name} P={scene.load:g} (resumed)", progress, [path])
        return RunResult(path, status, sim.steps, time.monotonic() - t_wall)


def _check_start(sim, params: ModelParams, scene: Scene) -> None:
    """Refuse a start whose forces are not finite (the engine cannot step it), and a ball that
    starts so deep in the slab that Eq. 6 moves an automaton by more than its range Ball.Rrep
    in the first step (F·dt²/m > Rrep, F = U0rep/Rrep·exp(depth/Rrep)): such a start flings
    automata out and blows the run up at once (at dt = 0.02: deeper than 5.5; the default
    start has its deepest automaton 2.1 inside). Shallower overlaps relax in the first phase.
    dt counts up to the stability limit only: a larger dt is the guard's to diagnose."""
    bad = np.flatnonzero(~np.isfinite(sim.compute_forces()[:sim.per]).all(axis=1))
    if bad.size:
        x = sim.positions[bad[0]]
        raise ValueError(f"the starting slab has non-finite forces on {bad.size} automata (first "
                         f"{bad[0]}, at ({x[0]:.6g}, {x[1]:.6g})): two automata on top of each "
                         f"other, where Eq. 2 and the bonds have no direction? Separate them")
    b, m, dt = params.ball, params.slab.mass, min(params.numerics.dt, DT_LIMIT)
    # Every member starts from the same slab and ball: the first one speaks for all.
    ball = np.reshape(sim.ball.position, (-1, 2))[0]
    s = np.linalg.norm(sim.positions[:sim.per] - ball, axis=1) - b.R
    i = int(np.argmin(s))
    allowed = b.Rrep * math.log(max(b.Rrep * b.Rrep * m / (max(b.U0rep, 1e-300) * dt * dt), 1.0))
    if -s[i] > allowed:
        force = b.U0rep / b.Rrep * math.exp(min(-s[i] / b.Rrep, 700.0))
        raise SceneError(
            f"scene {scene.name!r}: ball_gap = {scene.ball_gap!r} is invalid: it starts the ball "
            f"{-s[i]:.3g} deep inside the slab (automaton {i}; {int((s < 0).sum())} inside it), where "
            f"Eq. 6 pushes with {force:.3g} and moves it by {force * dt * dt / m:.3g} in the first "
            f"step, more than Ball.Rrep = {b.Rrep:g}: raise ball_gap by at least {-s[i] - allowed:.3g}")


def _relaxed(params: ModelParams, ftol: float, progress: bool) -> np.ndarray:
    """The minimised starting slab; a minimisation that fails is a RunFailed (no file yet)."""
    try:
        return relaxed_slab(params, ftol=ftol, verbose=progress)
    except RuntimeError as e:  # the engine's GridEscape, NeighbourOverflow; no convergence
        raise RunFailed(f"relaxing the starting slab failed (no run file written): {e}") from None


def _initial(x: np.ndarray, params: ModelParams) -> np.ndarray:
    n = params.slab.columns * params.slab.rows
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (n, 2) or not np.all(np.isfinite(x)):
        raise ValueError(f"initial has shape {x.shape} (finite: {bool(np.all(np.isfinite(x)))}); "
                         f"expected finite positions of shape ({n}, 2) for this slab")
    return x


_LATTICE = "lattice_positions"
"""The checkpoint array holding the starting slab (the cell grid is laid around it)."""


def _every(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} = {value!r} is invalid: must be an integer >= 1 (steps)")
    return value


def _simulation(params: ModelParams, x0: np.ndarray, members: int = 1):
    """A Simulation of ``members`` runs of the slab starting at ``x0``; the cell grid is laid
    around ``x0``. A start the engine cannot take (a neighbour list too small for it) is a
    RunFailed (no file yet)."""
    from .engine import GridEscape, NeighbourOverflow, Simulation

    try:
        return Simulation(params, lattice=dataclasses.replace(triangular(params.slab), positions=x0),
                          members=members)
    except (GridEscape, NeighbourOverflow) as e:
        raise RunFailed(f"the starting slab cannot be set up (no run file written): {e}") from None


def _reference(params: ModelParams, stored: dict) -> Reference:
    return Reference(surface_y=float(stored["surface_y"]), spacing=params.slab.spacing,
                     R=params.ball.R, dR_crit=params.adhesion.dR_crit)


def _checkpoints(sim, x0: np.ndarray) -> list[dict[str, np.ndarray]]:
    """Each member's checkpoint, with the starting slab."""
    return [{**cp, _LATTICE: x0} for cp in sim.checkpoints()]


def _writer(path: Path, sim, parameters: dict, metadata: dict,
            checkpoint: dict[str, np.ndarray], *, overwrite: bool,
            target: Path | None = None) -> RunWriter:
    """The file of one member (``checkpoint``: one of its checkpoints, for the layout), with
    its ParaView sidecar from the first snapshot on; ``target``: where the file will be once
    done (a resume writes a scratch file first)."""
    target = Path(target or path)
    xdmf = Path(sidecar_path(target))
    if is_run_file(xdmf):  # never overwrite a run, not even with a sidecar
        print(f"warning: no XDMF sidecar for {target}: {xdmf} is a run file", file=sys.stderr)
        xdmf = None
    return RunWriter(path, n_particles=sim.per, box=np.stack([sim.grid.lo, sim.grid.hi]),
                     parameters=parameters, metadata=metadata, observables=OBSERVABLES,
                     snapshot_fields=SNAPSHOT_FIELDS, checkpoint=checkpoint, overwrite=overwrite,
                     xdmf=xdmf, xdmf_target=target)


SNAPSHOT_FIELDS = ("position", "velocity", "attached")


def _execute(writers: list[RunWriter], sim, params: ModelParams, scenes: list[Scene],
             parameters: dict, x0: np.ndarray, label: str, progress: bool,
             paths: list[Path] | None = None,
             observer: Callable[[Any], None] | None = None) -> list[str]:
    """Step the scenes (one per member of ``sim``) to their end, recording, guarding and
    checkpointing; end each file with its status. ``paths``: where the files are (default:
    where the writers made them)."""
    from .engine import GridEscape, NeighbourOverflow

    fresh = paths is None
    paths = [Path(p) for p in (paths or [w.path for w in writers])]
    guards = [Guard(sim.per, params.slab.mass, sim.dt) for _ in writers]
    bar = Progress(label, scenes[0].duration, progress, t_start=_time(sim))

    def on_term(signum, frame):  # SIGTERM: stop like Ctrl-C
        raise KeyboardInterrupt

    def resumable(path: Path, why: str) -> str:
        return f"{why} at t = {_time(sim):.4g} (step {sim.steps}); continue it with: " \
               f"taichi-adhesion run --resume {path}"

    old_term = signal.signal(signal.SIGTERM, on_term) if _main_thread() else None
    try:
        _drive(writers, sim, scenes, _reference(params, parameters["reference"]), x0, guards,
               parameters["run"], bar, fresh, observer or (lambda sim: None))
        for w in writers:
            w.set_status("complete")
        return ["complete"] * len(writers)
    except KeyboardInterrupt:
        for w, path in zip(writers, paths):
            w.set_status("interrupted", resumable(path, "interrupted"))
        raise
    except (Unstable, GridEscape, NeighbourOverflow) as e:
        failed = _failed_member(e, sim)
        statuses = []
        for m, (w, guard, path) in enumerate(zip(writers, guards, paths)):
            if failed is None or m == failed:
                diagnosis = e.diagnosis if isinstance(e, Unstable) else guard.failure(
                    "grid" if isinstance(e, GridEscape) else "neighbours", sim.steps + 1,
                    (sim.steps + 1) * sim.dt, str(e))
                w.set_status("failed", diagnosis.message, diagnosis.as_dict())
                message = diagnosis.message
                statuses.append("failed")
            else:
                w.set_status("interrupted", resumable(
                    path, f"stopped with the ensemble (member P = {scenes[failed].load:g} failed)"))
                statuses.append("interrupted")
        if len(writers) > 1:
            who = "every member" if failed is None else f"member P = {scenes[failed].load:g}"
            message = f"{who} of the ensemble failed: {message}"
        raise RunFailed(message) from None
    finally:
        bar.done()
        for w in writers:
            w.close()
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        for path in paths:
            _sidecar(path)


def _failed_member(e: Exception, sim) -> int | None:
    """Which member an engine or guard failure belongs to (None: every member, or unknown)."""
    if sim.members == 1:
        return 0
    if isinstance(e, Unstable):
        return getattr(e, "member", None)
    automaton = getattr(e, "automaton", None)
    return None if automaton is None else automaton // sim.per


def _drive(writers: list[RunWriter], sim, scenes: list[Scene], ref: Reference, x0: np.ndarray,
           guards: list[Guard], settings: dict, bar: Progress, fresh: bool,
           observer: Callable[[Any], None]) -> None:
    """The phases from ``sim.steps`` on (0, or a checkpoint's step) to the end of the scenes
    (one per member, the same but for the load).

    Records, snapshots, guard checks and checkpoints fall on multiples of their intervals and
    at the end of each phase (records, checks) and of the run (a snapshot: the final state);
    every time stored is ``step * dt`` (:func:`_time`); a run resumed at step S repeats exactly what
    the uninterrupted run did after S, phase applications included. ``fresh``: a new run, whose
    step 0 is recorded, snapshot and checkpointed (a resumed run has its step S already)."""
    guard_every, checkpoint_every = int(settings["guard_every"]), int(settings["checkpoint_every"])
    scene = scenes[0]
    start, begin = sim.steps, 0

    def check(step: int, values: list[dict]) -> None:
        for m, (guard, v) in enumerate(zip(guards, values)):
            try:
                guard.check(step, _time(sim), v, sim.terms, _drive_speed(sim, m))
            except Unstable as e:
                e.member = m
                raise
        observer(sim)

    def record(step: int, values: list[dict]) -> None:
        for w, v in zip(writers, values):
            w.write_observables(step, _time(sim), v)

    def checkpoint(step: int) -> None:
        for w, cp in zip(writers, _checkpoints(sim, x0)):
            w.write_checkpoint(step, cp)

    values = measure_members(sim, ref, 0)
    if fresh:
        record(0, values)
        _snapshot(writers, sim)
    check(start, values)  # the balance starts here
    if fresh:
        checkpoint(0)
    final = len(scene.phases) - 1
    for k, phase in enumerate(scene.phases):
        end = begin + int(round(phase.duration / sim.dt))
        if end < start or (end == start and start > begin):  # done before the checkpoint
            begin = end
            continue
        _apply_phase(sim, phase, scenes)
        while sim.steps < end:
            s = sim.steps
            sim.step(min(_to_next(s, scene.record_every), _to_next(s, scene.snapshot_every),
                         _to_next(s, guard_every), _to_next(s, checkpoint_every), end - s))
            s, last = sim.steps, sim.steps == end
            recorded = s % scene.record_every == 0 or last
            checkpointed = s % checkpoint_every == 0
            values = measure_members(sim, ref, k) if recorded or checkpointed or last or \
                s % guard_every == 0 else None
            if recorded:
                record(s, values)
            if (scene.snapshot_every and s % scene.snapshot_every == 0) or (last and k == final):
                _snapshot(writers, sim)  # on the trigger, and the final state of every run
            if values is not None:
                check(s, values)
            if checkpointed:
                checkpoint(s)
            bar.update(_time(sim), s - start, phase.name)
        begin = end


def _time(sim) -> float:
    """The simulated time of the state: ``step * dt`` in float64, never the engine's running
    sum (0.19999999999999998 after ten steps of 0.02)."""
    return float(np.float64(sim.steps) * np.float64(sim.dt))


def _drive_speed(sim, member: int = 0) -> float:
    """The fastest speed the protocol imposes now on a member: the pull, a lift, or the ball's
    free speed under the load (γ·|P|)."""
    free = sim.params.ball.gamma * abs(sim.loads[member]) if sim.vertical else 0.0
    return max(abs(sim.vx), abs(sim.vy), free)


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


def _snapshot(writers: list[RunWriter], sim) -> None:
    x, v, attached, per = sim.positions, sim.velocities, sim.attached.astype(np.int8), sim.per
    for m, w in enumerate(writers):
        rows = slice(m * per, (m + 1) * per)
        w.write_snapshot(sim.steps, _time(sim), position=x[rows], velocity=v[rows],
                         attached=attached[rows])


def _stored_scene(tree: dict) -> Scene:
    """The inverse of ``_plain`` for a scene read back from a run file."""
    phases = tree["phases"]
    phases = [phases[k] for k in sorted(phases)] if isinstance(phases, dict) else list(phases)
    return Scene.from_dict(_none({**tree, "phases": [_none(p, "load") for p in phases]}, "ball_x"))


def _none(d: dict, key: str) -> dict:
    """``d`` with the 'none' stored for an optional ``key`` back as None."""
    return {**d, key: None} if d.get(key) == "none" else d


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


def run_or_resume(path: str | Path, params: ModelParams, scene: Scene, progress: bool = True,
                  label: str | None = None) -> str:
    """Run ``scene`` into ``path``; if ``path`` holds an unfinished run of the same model, scene
    and precision with a checkpoint, resume it instead of starting again, and if it holds any
    other unfinished run (failed, or of other inputs), start anew over it. A complete run is
    not this function's to replace: see :func:`reusable`. Returns the status."""
    path = Path(path)
    if _resumable(path, params, scene):
        return resume(path, progress=progress).status
    if is_complete(path):
        raise FileExistsError(errno.EEXIST, "a complete run is never overwritten", str(path))
    return run(path, params, scene, progress=progress, label=label, overwrite=True).status


def first_difference(parameters: dict, params: ModelParams, scene: Scene) -> str | None:
    """The first model or scene setting in which a run file's recorded ``parameters`` differ
    from ``params`` and ``scene``, as ``"model.bonds.K0 = 10.0 (requested 3.0)"``; None when
    they are equal."""
    return _difference(parameters, recorded(params, scene), "")


def recorded(params: ModelParams, scene: Scene) -> dict:
    """The model and scene trees as a run file of these inputs records them."""
    return _recorded({"model": params.to_dict(), "scene": _plain(scene.to_dict())})


def _recorded(tree: Any) -> Any:
    """A parameter tree as a run file gives it back (None is stored as 'none', tuples as lists)."""
    if isinstance(tree, dict):
        return {k: _recorded(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_recorded(v) for v in tree]
    return "none" if tree is None else tree


def _difference(have: Any, want: Any, where: str) -> str | None:
    if isinstance(want, dict):
        if not isinstance(have, dict):
            return f"{where or 'parameters'} = {have!r} (requested a group)"
        for key, value in want.items():
            name = f"{where}.{key}" if where else key
            if key not in have:
                return f"{name} missing (requested {value!r})"
            found = _difference(have[key], value, name)
            if found:
                return found
        return None
    same = have == want or (isinstance(want, float) and isinstance(have, float)
                            and math.isnan(want) and math.isnan(have))
    return None if same else f"{where} = {have!r} (requested {want!r})"


def reusable(path: str | Path, params: ModelParams, scene: Scene) -> bool:
    """True if ``path`` is a complete run of ``params`` and ``scene`` (to reuse as it is); False
    if it is no complete run (to run or resume). A complete run of other inputs is a
    ValueError naming the first difference: reusing it would be silently wrong, and running
    over it would lose it."""
    path = Path(path)
    try:
        old = open_run(path)
    except (OSError, ValueError, KeyError):
        return False
    if not old.complete:
        return False
    diff = first_difference(old.parameters, params, scene)
    if diff is not None:
        raise ValueError(f"{path} is a complete run of other parameters ({diff}): delete it or "
                         f"choose another output directory")
    return True


def _resumable(path: Path, params: ModelParams, scene: Scene) -> bool:
    try:
        old = open_run(path)
        return (old.status in ("running", "interrupted") and old.checkpoint_step is not None
                and old.metadata.get("precision") == runtime.current().precision
                and ModelParams.from_dict(old.parameters["model"]) == params
                and _stored_scene(old.parameters["scene"]) == scene)
    except (OSError, ValueError, KeyError, TypeError):
        return False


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
    from .scene import paper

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
    fresh = [(path, load) for path, load in todo if not _resumable(path, params, scene.with_load(load))]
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
