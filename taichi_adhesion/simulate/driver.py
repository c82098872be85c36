"""Drive one scene on one Simulation and record it to an H5MD file; resume it; or drive the
loads of a sweep as members of one Simulation (``run_ensemble``), each recorded to its own file.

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
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from .. import presets, runtime
from ..io.h5md import RunWriter, is_run_file, open_run, read_checkpoint, sidecar_path, write_xdmf
from ..io.tree import stored_scene
from ..lattice import triangular
from ..params import ModelParams
from ..scene import Phase, Scene, paper
from .equilibrium import SLAB_FTOL, relaxed_slab
from .observables import Reference, declared, measure_members
from .progress import Progress
from .provenance import metadata as provenance
from .stability import Guard, Unstable, check_start, dt_limit
from .triggers import Periodic, PhaseEnds, RunEnd
from .writers import (LATTICE, Checkpoints, Checks, ContactMap, Moment, Records, Snapshots,
                      Writer, checkpoints)


class RunFailed(RuntimeError):
    """The simulation became unstable; the message says where and what to change."""


@dataclass(frozen=True)
class RunResult:
    path: Path
    status: str
    steps: int
    wall_s: float


def default_params() -> ModelParams:
    """The parameters of a run given none: the preset named by ``presets.DEFAULT`` (read now)."""
    return presets.preset(presets.DEFAULT)


def _apply_phase(sim, phase: Phase, scenes: list[Scene]) -> None:
    """Drive ``sim`` (one member per scene) as ``phase`` says; each member takes its scene's
    load unless the phase sets one."""
    load = [scene.load if phase.load is None else phase.load for scene in scenes]
    spring = phase.drive == "spring"
    sim.drive(k_drive=phase.k_drive if spring else math.inf, ball_mass=phase.ball_mass,
              mobility=phase.mobility or 0.0)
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
        progress: bool = True, label: str | None = None, slab_ftol: float = SLAB_FTOL,
        guard_every: int = DEFAULT_GUARD_EVERY,
        checkpoint_every: int = DEFAULT_CHECKPOINT_EVERY,
        initial: np.ndarray | None = None,
        observer: Callable[[Any], None] | None = None,
        writers: Sequence[Writer] = (),
        overwrite: bool = False) -> RunResult:
    """Run ``scene`` with ``params`` (default: :func:`default_params`, the preset
    ``presets.DEFAULT``) and write ``out`` (H5MD). Returns the final status.

    An existing ``out`` is a FileExistsError (nothing is run) unless ``overwrite``.

    initial: the starting slab, shape [n, 2] (default: ``relaxed_slab(params)``; e.g. to start
    every setting of a benchmark from the same configuration).

    Every ``guard_every`` steps the run checks its stability (``stability.Guard``) and then
    calls ``observer(sim)`` if given (to measure more than the records, e.g. scripts/soak.py;
    it must not change the simulation); every ``checkpoint_every`` steps it stores a checkpoint
    that :func:`resume` continues from. ``writers``: more writers (``simulate.writers``: a
    ``trigger`` and a ``write(moment)``), called after the run's own at the start and whenever
    their trigger fires; they must not change the simulation.
    Raises RunFailed (the file keeps the diagnosis and the last good checkpoint) if it blows up.
    """
    params = params if params is not None else default_params()
    scene = scene if scene is not None else paper()
    settings = {"guard_every": _every("guard_every", guard_every),
                "checkpoint_every": _every("checkpoint_every", checkpoint_every)}
    return _start([Path(out)], params, [scene], settings, progress=progress, label=label,
                  slab_ftol=slab_ftol, initial=initial, observer=observer, writers=writers,
                  overwrite=overwrite)[0]


def run_ensemble(outs: Iterable[str | Path], params: ModelParams | None = None,
                 scene: Scene | None = None, loads: Iterable[float] = (), *,
                 progress: bool = True, label: str | None = None, slab_ftol: float = SLAB_FTOL,
                 guard_every: int = DEFAULT_GUARD_EVERY,
                 checkpoint_every: int = DEFAULT_CHECKPOINT_EVERY,
                 initial: np.ndarray | None = None, writers: Sequence[Writer] = (),
                 overwrite: bool = False) -> list[RunResult]:
    """``run`` of ``scene`` at each of ``loads`` into the matching file of ``outs``, as one
    batched ensemble (``Simulation(members=len(loads))``): the members step together in one set
    of kernel launches, each written to its own file exactly as its run alone would be (on the
    CPU the same trajectory, bitwise). A member that blows up stops the ensemble: its file holds
    the diagnosis (status 'failed'); the others are 'interrupted' at their last checkpoint, and
    ``resume`` (or ``sweep``) continues each alone. Raises RunFailed naming the failed member.
    ``writers`` see every member at once (``moment.values`` has one entry per load).
    """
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
                  slab_ftol=slab_ftol, initial=initial, writers=writers, overwrite=overwrite)


def _start(outs: list[Path], params: ModelParams, scenes: list[Scene], settings: dict, *,
           progress: bool, label: str | None, slab_ftol: float, initial: np.ndarray | None,
           observer: Callable[[Any], None] | None = None, writers: Sequence[Writer] = (),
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
    t_wall = time.monotonic()
    x0 = _relaxed(params, slab_ftol, progress) if initial is None else _initial(initial, params)
    scene = scenes[0]
    with _simulation(params, x0, len(scenes)) as sim:  # closed after the run: arena.py
        top = sim.lattice.top
        surface_y = float(x0[top, 1].mean())
        ball_x = scene.ball_x if scene.ball_x is not None else \
            float(x0[:, 0].min() + 0.25 * np.ptp(x0[:, 0]))
        sim.set_ball((ball_x, surface_y + params.ball.R + scene.ball_gap))
        check_start(sim, params, scene)
        metadata = provenance([sc.load for sc in scenes])
        parameters = [{"model": params.to_dict(), "scene": sc.to_dict(),
                       "reference": {"surface_y": surface_y, "top": top.tolist()},
                       "run": settings} for sc in scenes]
        files = [_run_file(out, sim, scene, p, metadata, cp, overwrite=overwrite)
                 for out, p, cp in zip(outs, parameters, checkpoints(sim, x0))]
        default = f"{scene.name} P=" + ",".join(f"{sc.load:g}" for sc in scenes)
        statuses = _execute(files, sim, params, scenes, parameters[0], x0, label or default,
                            progress, observer=observer, writers=writers)
        wall = time.monotonic() - t_wall
        return [RunResult(out, st, sim.steps, wall) for out, st in zip(outs, statuses)]


def resume(path: str | Path, *, progress: bool = True, writers: Sequence[Writer] = ()) -> RunResult:
    """Continue the run in ``path`` (killed or interrupted) from its last checkpoint: the model,
    scene and run settings come from the file, the records after the checkpoint are dropped,
    and the run goes on as the uninterrupted run would have (bitwise on the CPU with the same
    thread count). A complete run is left as it is; a failed one or a file without a checkpoint
    is a ValueError saying what to do. The run must not be still running elsewhere: its
    writer would go on writing the file that this replaces. ``writers``: as for :func:`run`,
    from the checkpoint's step on."""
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
    scene = stored_scene(old.parameters["scene"])
    x0 = arrays.pop(LATTICE)
    with _simulation(params, x0) as sim:  # closed after the run: arena.py
        sim.restore(arrays)
        scratch = path.with_name(path.name + ".resuming")
        # The restored state in this version's layout (a checkpoint from before a row existed
        # gains it, at the value restore gave it).
        checkpoint = {**sim.checkpoint(), LATTICE: x0}
        file = _run_file(scratch, sim, scene, old.parameters, {**old.metadata, "resumed_from_step": step},
                         checkpoint, overwrite=True, target=path)  # a scratch left by a killed resume
        file.append_history(old, step)
        file.write_checkpoint(step, checkpoint)
        os.replace(scratch, path)  # the old file stays whole until the new one holds all it had
        if progress:
            print(f"{path}: resuming at step {step} (t = {_time(sim):.4g})", file=sys.stderr)
        status, = _execute([file], sim, params, [scene], old.parameters, x0,
                           f"{scene.name} P={scene.load:g} (resumed)", progress, [path],
                           writers=writers)
        return RunResult(path, status, sim.steps, time.monotonic() - t_wall)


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


def _every(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} = {value!r} is invalid: must be an integer >= 1 (steps)")
    return value


def _simulation(params: ModelParams, x0: np.ndarray, members: int = 1):
    """A Simulation of ``members`` runs of the slab starting at ``x0``; the cell grid is laid
    around ``x0``. A start the engine cannot take (a neighbour list too small for it) is a
    RunFailed (no file yet)."""
    from ..engine import GridEscape, NeighbourOverflow, Simulation

    try:
        return Simulation(params, lattice=dataclasses.replace(triangular(params.slab), positions=x0),
                          members=members)
    except (GridEscape, NeighbourOverflow) as e:
        raise RunFailed(f"the starting slab cannot be set up (no run file written): {e}") from None


def _reference(params: ModelParams, stored: dict) -> Reference:
    return Reference(surface_y=float(stored["surface_y"]), spacing=params.slab.spacing,
                     R=params.ball.R, dR_crit=params.adhesion.dR_crit)


def _run_file(path: Path, sim, scene: Scene, parameters: dict, metadata: dict,
              checkpoint: dict[str, np.ndarray], *, overwrite: bool,
              target: Path | None = None) -> RunWriter:
    """The file of one member (``checkpoint``: one of its checkpoints, for the layout), with
    its ParaView sidecar from the first snapshot on, and a contact map of the top row if the
    scene records one; ``target``: where the file will be once done (a resume writes a
    scratch file first)."""
    target = Path(target or path)
    xdmf = Path(sidecar_path(target))
    if is_run_file(xdmf):  # never overwrite a run, not even with a sidecar
        print(f"warning: no XDMF sidecar for {target}: {xdmf} is a run file", file=sys.stderr)
        xdmf = None
    return RunWriter(path, n_particles=sim.per, box=np.stack([sim.grid.lo, sim.grid.hi]),
                     parameters=parameters, metadata=metadata, observables=declared(scene),
                     snapshot_fields=SNAPSHOT_FIELDS, checkpoint=checkpoint, overwrite=overwrite,
                     xdmf=xdmf, xdmf_target=target,
                     contact=sim.lattice.top if scene.contact_every else None)


SNAPSHOT_FIELDS = ("position", "velocity", "attached")


def _execute(files: list[RunWriter], sim, params: ModelParams, scenes: list[Scene],
             parameters: dict, x0: np.ndarray, label: str, progress: bool,
             paths: list[Path] | None = None,
             observer: Callable[[Any], None] | None = None,
             writers: Sequence[Writer] = ()) -> list[str]:
    """Step the scenes (one per member of ``sim``) to their end, recording, guarding and
    checkpointing into ``files`` and calling the user's ``writers``; end each file with its
    status. ``paths``: where the files are (default: where they were made)."""
    from ..engine import GridEscape, NeighbourOverflow

    fresh = paths is None
    paths = [Path(p) for p in (paths or [f.path for f in files])]
    guards = [Guard(sim.per, params.slab.mass, sim.dt, dt_limit(params), sim.runtime.precision)
              for _ in files]
    bar = Progress(label, scenes[0].duration, progress, t_start=_time(sim))

    def on_term(signum, frame):  # SIGTERM: stop like Ctrl-C
        raise KeyboardInterrupt

    def resumable(path: Path, why: str) -> str:
        return f"{why} at t = {_time(sim):.4g} (step {sim.steps}); continue it with: " \
               f"taichi-adhesion run --resume {path}"

    old_term = signal.signal(signal.SIGTERM, on_term) if _main_thread() else None
    try:
        run_writers, checks = _writers(files, scenes[0], parameters["run"], x0, sim.lattice.top,
                                       guards, observer, writers)
        _drive(sim, scenes, _reference(params, parameters["reference"]), run_writers, checks, bar,
               fresh)
        for f in files:
            f.set_status("complete")
        return ["complete"] * len(files)
    except KeyboardInterrupt:
        for f, path in zip(files, paths):
            f.set_status("interrupted", resumable(path, "interrupted"))
        raise
    except (Unstable, GridEscape, NeighbourOverflow) as e:
        failed = _failed_member(e, sim)
        statuses = []
        for m, (f, guard, path) in enumerate(zip(files, guards, paths)):
            if failed is None or m == failed:
                diagnosis = e.diagnosis if isinstance(e, Unstable) else guard.failure(
                    "grid" if isinstance(e, GridEscape) else "neighbours", sim.steps + 1,
                    (sim.steps + 1) * sim.dt, str(e))
                f.set_status("failed", diagnosis.message, diagnosis.as_dict())
                message = diagnosis.message
                statuses.append("failed")
            else:
                f.set_status("interrupted", resumable(
                    path, f"stopped with the ensemble (member P = {scenes[failed].load:g} failed)"))
                statuses.append("interrupted")
        if len(files) > 1:
            who = "every member" if failed is None else f"member P = {scenes[failed].load:g}"
            message = f"{who} of the ensemble failed: {message}"
        raise RunFailed(message) from None
    finally:
        bar.done()
        for f in files:
            f.close()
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


def _writers(files: list[RunWriter], scene: Scene, settings: dict, x0: np.ndarray,
             top: np.ndarray, guards: list[Guard], observer: Callable[[Any], None] | None,
             writers: Sequence[Writer]) -> tuple[list[Writer], Checks]:
    """The run's writers, called on their triggers in order: records (every ``record_every``
    steps and at each phase's end), snapshots (every ``snapshot_every`` steps and the final
    state), the contact map of the ``top`` row (every ``contact_every`` steps, if not 0), the
    guards' checks (at each of those records, every ``guard_every`` steps and before
    every checkpoint), checkpoints (every ``checkpoint_every`` steps), then the user's
    ``writers``.
    Returns them and the checks, which also see the state a resumed run starts from."""
    records = Periodic(scene.record_every) | PhaseEnds()
    stored = Periodic(int(settings["checkpoint_every"]))
    checks = Checks(guards, observer or (lambda sim: None),
                    Periodic(int(settings["guard_every"])) | records | stored)
    contact = [ContactMap(files, top, Periodic(scene.contact_every))] if scene.contact_every else []
    return [Records(files, records), Snapshots(files, Periodic(scene.snapshot_every) | RunEnd()),
            *contact, checks, Checkpoints(files, x0, stored), *writers], checks


def _drive(sim, scenes: list[Scene], ref: Reference, writers: list[Writer], checks: Checks,
           bar: Progress, fresh: bool) -> None:
    """The phases from ``sim.steps`` on (0, or a checkpoint's step) to the end of the scenes
    (one per member, the same but for the load), calling each of ``writers`` at every moment
    its trigger fires.

    The steps are taken in chunks that end where a trigger may fire and at each phase's end;
    every time stored is ``step * dt`` (:func:`_time`); a run resumed at step S repeats
    exactly what the uninterrupted run did after S, phase applications included. ``fresh``: a
    new run, whose step 0 every writer writes (a resumed run has its step S already; only
    the ``checks`` start there)."""
    scene = scenes[0]
    start, begin = sim.steps, 0

    def moment(k: int, end: int | None) -> Moment:
        s = sim.steps
        return Moment(sim, s, _time(sim), scene.phases[k].name, k, s == end,
                      s == end and k == len(scene.phases) - 1, lambda: measure_members(sim, ref, k, drive=scene.spring))

    first = moment(0, None)
    for writer in writers if fresh else [checks]:  # the guards' balance starts here
        writer.write(first)
    for k, phase in enumerate(scene.phases):
        end = begin + int(round(phase.duration / sim.dt))
        if end < start or (end == start and start > begin):  # done before the checkpoint
            begin = end
            continue
        _apply_phase(sim, phase, scenes)
        while sim.steps < end:
            s = sim.steps
            sim.step(min([w.trigger.steps_to_next(s) for w in writers] + [end - s]))
            now = moment(k, end)
            for writer in writers:
                if writer.trigger.fires(now):
                    writer.write(now)
            bar.update(now.time, now.step - start, phase.name)
        begin = end


def _time(sim) -> float:
    """The simulated time of the state: ``step * dt`` in float64, never the engine's running
    sum (0.19999999999999998 after ten steps of 0.02)."""
    return float(np.float64(sim.steps) * np.float64(sim.dt))


def _sidecar(path: Path) -> None:
    """ParaView XDMF next to the run file; a run never fails because of it."""
    try:
        write_xdmf(path)
    except (OSError, ValueError, KeyError) as e:
        print(f"warning: no XDMF sidecar for {path}: {e}", file=sys.stderr)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()
