"""The run-data layer: what a run file says about its scene (phases, pull speed, load, ball) and
its snapshots (which fall in a phase, the fields of one: :class:`FieldFrame`). Figures,
videos and the validation of the paper's claims read runs through it. NumPy only (no
matplotlib, no Taichi).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..io.h5md import Run, open_run
from . import fields

GRADIENT_RADIUS_FACTOR = fields.DEFAULT_RADIUS
"""Neighbour radius of the gradient fit in units of the lattice spacing (docs/model.md:
1.6 × the median bond length)."""


@dataclass(frozen=True)
class PhaseSpan:
    """One phase of a run's scene: name, ball mode, [start, end) in simulated time, pull speed."""

    name: str
    ball: str
    start: float
    end: float
    vx: float

    def covers(self, t: np.ndarray, skip: float = 0.0) -> np.ndarray:
        """Which of the times ``t`` lie in [start + skip, end] (to 1e-9: the phase's own end
        record included)."""
        t = np.asarray(t)
        return (t >= self.start + skip - 1e-9) & (t <= self.end + 1e-9)


def as_run(run: Run | str | os.PathLike) -> Run:
    """A Run as is, or the run file at a path read with ``open_run``."""
    return run if isinstance(run, Run) else open_run(run)


def phases(run: Run) -> list[PhaseSpan]:
    """The scene's phases with their time spans (``parameters["scene"]["phases"]``, keyed
    "00", "01", ... as a run file stores them)."""
    raw = run.parameters.get("scene", {}).get("phases", {})
    items = [raw[k] for k in sorted(raw, key=int)] if isinstance(raw, dict) else list(raw)
    out, t = [], 0.0
    for p in items:
        d = float(p["duration"])
        out.append(PhaseSpan(str(p["name"]), str(p.get("ball", "?")), t, t + d, float(p.get("vx", 0.0))))
        t += d
    return out


def phase_at(run: Run, t: float) -> PhaseSpan | None:
    """The phase running at time t (the last one at and after its end)."""
    spans = phases(run)
    for p in spans:
        if t < p.end - 1e-9:
            return p
    return spans[-1] if spans else None


def pull_speed(run: Run) -> float:
    """|Vx| of the first pulling phase; 1 if the scene never pulls (the paper normalises every
    velocity to the pulling one, V = 1)."""
    for p in phases(run):
        if p.ball == "pull" and p.vx != 0.0:
            return abs(p.vx)
    return 1.0


def ball_radius(run: Run) -> float:
    """R of the run's ball (``parameters["model"]["ball"]["R"]``)."""
    return float(run.parameters["model"]["ball"]["R"])


def load_of(run: Run) -> float:
    """The scene's load P."""
    return float(run.parameters["scene"]["load"])


def _record_index(run: Run, step: int) -> int:
    """Index of the observable record taken at ``step`` (every snapshot is taken with one)."""
    steps = run.observables["ball_position"].step
    i = int(np.searchsorted(steps, step))
    if i >= len(steps) or steps[i] != step:
        i = int(np.argmin(np.abs(steps - step)))
    return i


def ball_centre(run: Run, k: int) -> np.ndarray:
    """Ball centre (X, Y) at snapshot k, shape [2]."""
    return np.asarray(run["ball_position"][_record_index(run, int(run.snapshots["position"].step[k]))],
                      dtype=np.float64)


def lattice_spacing(run: Run, positions: np.ndarray | None = None) -> float:
    """Median bond length of the slab in ``positions`` (default: the first snapshot).

    The bond table is not in the file; it is rebuilt from the stored slab parameters with
    ``lattice.triangular`` (plain NumPy) when the automaton count matches, otherwise the median
    nearest-neighbour distance is used.
    """
    x = np.asarray(run.snapshots["position"].value[0] if positions is None else positions, float)
    try:
        from ..lattice import triangular
        from ..params import Slab

        lattice = triangular(Slab(**run.parameters["model"]["slab"]))
        if lattice.n == len(x):
            pairs = lattice.bond_pairs()
            d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
            return float(np.median(d))
    except (KeyError, TypeError, ValueError):
        pass
    return _nearest_neighbour_spacing(x)


def _nearest_neighbour_spacing(x: np.ndarray) -> float:
    radius = 2.0
    for _ in range(8):
        i, j = fields.neighbours(x, radius)
        if len(i):
            d = np.linalg.norm(x[i] - x[j], axis=1)
            nearest = np.full(len(x), np.inf)
            np.minimum.at(nearest, i, d)
            nearest = nearest[np.isfinite(nearest)]
            if len(nearest) > len(x) // 2:
                return float(np.median(nearest))
        radius *= 2.0
    raise ValueError("cannot estimate the lattice spacing: the automata are too sparse")


def snapshots_in(run: Run, phase: str) -> np.ndarray:
    """Indices of the snapshots taken during the named phase (after its start, up to its end)."""
    span = _span(run, phase)
    t = run.snapshots["position"].time
    inside = np.flatnonzero((t > span.start + 1e-9) & (t <= span.end + 1e-9))
    if not len(inside):
        raise ValueError(f"{run.path}: no snapshot in phase {phase!r} "
                         f"(t = {span.start:g}…{span.end:g})")
    return inside


def last_snapshot_in(run: Run, phase: str) -> int:
    """Index of the last snapshot taken during the named phase (Figure 3: while pulling)."""
    return int(snapshots_in(run, phase)[-1])


def contact_snapshots_in(run: Run, phase: str) -> np.ndarray:
    """Indices of the snapshots of the named phase in which the ball holds at least one bonded
    automaton (the snapshots' ``attached`` flags): Figure 5's lifting stage, "calculated in a
    stage of vertical lifting of the ball". Raises ``ValueError`` if there is none."""
    inside = snapshots_in(run, phase)
    if "attached" not in run.snapshots:
        raise ValueError(f"{run.path}: the snapshots record no attached flags")
    attached = run.snapshots["attached"].value
    bonded = np.array([k for k in inside if np.count_nonzero(attached[k]) > 0], dtype=int)
    if bonded.size == 0:
        raise ValueError(f"{run.path}: no snapshot of the {phase!r} phase has a bonded automaton "
                         f"(the ball left the slab before the first one): record denser")
    return bonded


def fastest_snapshot_in(run: Run, phase: str, in_contact: bool = False) -> int:
    """Index of the snapshot of the named phase where the automata move fastest (RMS speed):
    Figure 4 mid-indentation; with ``in_contact``, among the phase's snapshots in which the ball
    still holds bonded automata (``contact_snapshots_in``: Figure 5 while the ball lifts the
    slab, not its spring-back after release)."""
    inside = contact_snapshots_in(run, phase) if in_contact else snapshots_in(run, phase)
    v = run.snapshots["velocity"].value
    rms = [float(np.sqrt(np.mean(np.sum(v[k] ** 2, axis=1)))) for k in inside]
    return int(inside[int(np.argmax(rms))])


def _span(run: Run, name: str) -> PhaseSpan:
    for p in phases(run):
        if p.name == name:
            return p
    raise ValueError(f"{run.path}: the scene has no phase {name!r} "
                     f"(phases: {', '.join(p.name for p in phases(run))})")


# ------------------------------------------------------------------ fields of one snapshot


@dataclass(frozen=True)
class FieldFrame:
    """What Figures 3–5 show at one snapshot: positions [N, 2], velocities / Vx [N, 2],
    |v|/Vx, vorticity and divergence [N] (in units of Vx per length), the ball."""

    time: float
    phase: str
    positions: np.ndarray
    velocity: np.ndarray
    speed: np.ndarray
    vorticity: np.ndarray
    divergence: np.ndarray
    ball: np.ndarray
    R: float
    vx: float
    load: float


def field_frame(run: Run, k: int, radius: float | None = None) -> FieldFrame:
    """The fields of snapshot k. ``radius`` of the gradient fit: default 1.6 × the lattice
    spacing (:func:`lattice_spacing`)."""
    snaps = run.snapshots
    x = np.asarray(snaps["position"].value[k], dtype=np.float64)
    v = np.asarray(snaps["velocity"].value[k], dtype=np.float64)
    vx = pull_speed(run)
    if radius is None:
        radius = GRADIENT_RADIUS_FACTOR * lattice_spacing(run)
    t = float(snaps["position"].time[k])
    span = phase_at(run, t)
    return FieldFrame(time=t, phase=span.name if span else "?", positions=x, velocity=v / vx,
                      speed=fields.speed_ratio(v, vx), vorticity=fields.vorticity(x, v, radius) / vx,
                      divergence=fields.divergence(x, v, radius) / vx, ball=ball_centre(run, k),
                      R=ball_radius(run), vx=vx, load=load_of(run))
