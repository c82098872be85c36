"""The spring drive's stiffness study (issue 38; examples/drive_stiffness*.toml, docs/drive.md):
each spring-driven run's ball motion, friction and friction regime after the spring's first
loading; each rigid pull's friction and memory time; the critical stiffness measured over the
stiffnesses against the Rice–Ruina estimate from the rigid pulls (analysis/drive.py).
"""
from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis import drive, stickslip
from ..io.h5md import Run
from .study import Study


@dataclass(frozen=True)
class SpringPoint:
    """One spring-driven run. The spring is first loaded until it pulls as hard as the contact
    holds (``drive.loaded``), and the contact then breaks away in a first slip from its static
    friction; from the end of that slip (or of the loading, if no slip follows it) to the end
    of the pull: the ball's :class:`~taichi_adhesion.analysis.drive.Motion`, the mean friction
    −sign(Vx)·Fx and mean extension, the friction's stick–slip class (``stickslip.analyse``),
    when the pull starts and where the window starts (time after the pull's start); and the
    breakaway's peak friction and slip length (NaN: no breakaway)."""

    vx: float
    mobility: float
    k_drive: float
    seed: int
    path: Path
    motion: drive.Motion
    friction: float
    extension: float
    friction_regime: str
    pull_start: float
    start: float
    static_friction: float
    breakaway: float


@dataclass(frozen=True)
class RigidPoint:
    """One rigid pull from ``slide_skip`` slid on: its mean friction and memory time θ."""

    vx: float
    seed: int
    friction: float
    memory: float


def spring_point(run: Run, k_drive: float, mobility: float, seed: int) -> SpringPoint:
    """The :class:`SpringPoint` of a complete spring-driven run (``k_drive``, ``mobility``:
    its last pull's)."""
    span = stickslip.last_pull(run)
    obs = run.observables
    t = obs["Fx"].time
    pull = np.flatnonzero(span.covers(t))
    spacing = float(run.parameters["model"]["slab"]["spacing"])
    x, v = obs["ball_position"].value[:, 0], obs["ball_velocity"].value[:, 0]
    friction = -math.copysign(1.0, span.vx) * obs["Fx"].value
    window = pull[drive.loaded(obs["drive_extension"].value[pull]):]
    first = drive.motion(t[window], x[window], v[window], span.vx, spacing)
    static, breakaway = math.nan, math.nan
    if first.slips:
        static = float(friction[window][t[window] <= first.slip_times[0]].max())
        breakaway = float(first.slip_lengths[0])
        window = window[t[window] > first.slip_ends[0]]
    regime = stickslip.analyse(t[window], friction[window], abs(span.vx),
                               spacing).classification
    return SpringPoint(span.vx, mobility, k_drive, seed, Path(run.path),
                       drive.motion(t[window], x[window], v[window], span.vx, spacing),
                       float(friction[window].mean()),
                       float(obs["drive_extension"].value[window].mean()), regime,
                       span.start, float(t[window[0]] - span.start), static, breakaway)


def rigid_point(run: Run, slide_skip: float, seed: int) -> RigidPoint:
    """The :class:`RigidPoint` of a complete rigid pull."""
    span = stickslip.last_pull(run)
    t, friction, _, _ = stickslip.friction_signal(run, slide_skip / abs(span.vx))
    return RigidPoint(span.vx, seed, float(friction.mean()), drive.memory_time(t, friction))


def points(study: Study) -> tuple[list[SpringPoint], list[RigidPoint], int]:
    """The study's spring-driven and rigid points with complete runs, and how many are not."""
    springs, rigids = [], []
    found, missing = study.complete_runs()
    for p, run in found:
        pull = [ph for ph in p.scene.phases if ph.ball == "pull"][-1]
        seed = p.params.adhesion.seed
        if pull.drive == "spring":
            springs.append(spring_point(run, pull.k_drive, pull.mobility or p.params.ball.gamma,
                                        seed))
        else:
            rigids.append(rigid_point(run, study.slide_skip, seed))
    return springs, rigids, missing


@dataclass(frozen=True)
class Estimate:
    """The Rice–Ruina estimate at a speed and mobility: the steady friction's slope dF/dV (the
    parabola in ln V through the three rigid speeds nearest, and their chord), the memory time
    θ (mean over seeds, and its standard deviation), the critical stiffness k_c."""

    vx: float
    mobility: float
    slope: float
    chord: float
    memory: float
    memory_sd: float
    k_c: float


def estimate(rigids: list[RigidPoint], vx: float, mobility: float,
             mass: float = 0.0) -> Estimate:
    """The :class:`Estimate` at ``vx`` from the rigid pulls (each speed's friction averaged
    over its seeds; θ from the pulls at ``vx``)."""
    by_speed: dict[float, list[RigidPoint]] = defaultdict(list)
    for r in rigids:
        by_speed[r.vx].append(r)
    if vx not in by_speed:
        raise ValueError(f"no rigid pull at vx = {vx:g}: the estimate needs one (speeds "
                         f"{sorted(by_speed)})")
    speeds = np.array(sorted(by_speed))
    forces = np.array([np.mean([r.friction for r in by_speed[s]]) for s in speeds])
    slope, chord = drive.slope(speeds, forces, vx)
    memories = np.array([r.memory for r in by_speed[vx]])
    memory = float(memories.mean())
    sd = float(memories.std(ddof=1)) if len(memories) > 1 else math.nan
    return Estimate(vx, mobility, slope, chord, memory, sd,
                    drive.critical_stiffness(slope, mobility, memory, mass))


@dataclass(frozen=True)
class Critical:
    """The measured critical stiffness at a (speed, mobility): the stiffnesses at which most
    seeds read stick–slip, the largest of them and the next stiffer one that does not (NaN
    where there is none), and k_c their geometric mean (NaN where no stiffness sticks and
    slips; inf where every one does)."""

    stick_slip: tuple[float, ...]
    below: float
    above: float
    k_c: float
    monotone: bool


def measured_critical(springs: list[SpringPoint]) -> Critical:
    """The :class:`Critical` of spring points at one speed and mobility."""
    votes: dict[float, list[bool]] = defaultdict(list)
    for s in springs:
        votes[s.k_drive].append(s.motion.regime == "stick-slip")
    ks = sorted(votes)
    sticky = [k for k in ks if np.mean(votes[k]) > 0.5]
    if not sticky:
        return Critical((), math.nan, math.nan, math.nan, True)
    below = max(sticky)
    stiffer = [k for k in ks if k > below]
    above = stiffer[0] if stiffer else math.nan
    monotone = sticky == ks[:len(sticky)]
    return Critical(tuple(sticky), below, above,
                    math.sqrt(below * above) if stiffer else math.inf, monotone)


def figure_stiffnesses(springs: list[SpringPoint]) -> list[float]:
    """The stiffnesses Figure 11 shows of spring points at one speed and mobility: the softest,
    the one nearest the measured k_c (in ln k; the stiffest that sticks and slips where every
    one does, the middle one where none does) and the stiffest."""
    c = measured_critical(springs)
    ks = sorted({s.k_drive for s in springs})
    if math.isnan(c.k_c):
        return [ks[0], ks[len(ks) // 2], ks[-1]]
    near = min(ks, key=lambda k: abs(math.log(k / c.k_c))) if math.isfinite(c.k_c) else c.below
    return [ks[0], near, ks[-1]]


def most_regular(springs: list[SpringPoint], least: int = 3) -> SpringPoint:
    """The spring point of ``least`` slips or more whose slips come the most regularly (the
    least coefficient of variation of the times between them)."""
    candidates = [s for s in springs if s.motion.slips >= least]
    if not candidates:
        raise ValueError(f"no spring point has {least} slips or more")
    return min(candidates, key=lambda s: s.motion.interval_cv)
