"""Runtime guards of a run: the state stays finite, and the slab gains no energy that the ball
did not put in (the first law). A failed check becomes a diagnosis that names the step, dt and
the measured stability limit of dt.

The energy checks read the run's energy ledger (engine/ledger.py, the ``energy_ledger``
observable), changes since the guard's start:
- the books: ΔKE = Σ_t W_t + W_glue holds to round-off in every run, whatever its dt; a force
  that acted but no term booked (a corrupted or lost contribution) breaks it, and the guard
  fails at the first check after, when |ΔKE − Σ W| exceeds IDENTITY_TOLERANCE of the books'
  scale;
- the first law: the slab's energy E = kinetic + potential grows only by the drive's work
  through the ball (W_drive, booked every step) and the adhesion rule's events (W_events: a
  capture onto a stretched spring puts energy in, a release takes it out); dissipation only
  takes energy away. So B = ΔE − W_drive − W_events (the dissipation, the glue's kinetic energy
  and velocity Verlet's error ε) never rises in a stable run, save for ε, bounded. An unstable
  step makes energy: B rises. The guard tracks the rise of B above its lowest value since the
  last change of the active terms (which changes what E counts) and fails when it exceeds a
  tenth of the kinetic energy of the whole slab moving at the drive's speed.
ε alone is no guard: where adhesion events switch a force inside a step it drifts up, by O(dt)
per event (docs/energy_ledger.md: under `sliding` by half the dissipated energy), which the
dissipation pays for. Before the ledger B was E − W − bond_energy with W sampled at the
records; the books' check is new.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..params import ModelParams
from ..scene import Scene, SceneError
from ..terms import KINETIC, LEDGER

DT_LIMITS = {1.0: 0.0425, 30.0: 0.0275}
"""The largest stable dt measured per bond stiffness K0, the other settings the presets':
K0 = 1 (`paper`, `calibrated`; the paper scene, N = 8000: 0.0425 stable, 0.045 heats slowly,
0.0475 and above make energy within 10 time units) and K0 = 30 (`sliding`, the default; pulled
at Vx = 5.62 under P = 25 and −5: 0.0275 stable, 0.03 and above fail). docs/model.md, section
"Stability limit of dt"."""


def dt_limit(params: ModelParams) -> float | None:
    """The stability limit measured for these parameters' K0 (DT_LIMITS), None if none is."""
    return DT_LIMITS.get(float(params.bonds.K0))


def _measured() -> str:
    return ", ".join(f"K0 = {k:g}: {v:g}" for k, v in DT_LIMITS.items())

ENERGY_TOLERANCE = 0.1
"""Allowed energy gain beyond the drive's work and the events', in units of N·m·v_drive²/2."""
IDENTITY_TOLERANCE = 1e-9
"""Allowed |ΔKE − Σ W| in f64, relative to Σ|W| + KE: its round-off is ~1e-15 (measured,
docs/energy_ledger.md). In f32 the books are kept in f64 but the kicks and the kinetic energy
round at ~1e-7 (measured 8e-8 over 1000 steps of the small slab): 1e-5 there."""
_KINETIC = [LEDGER.index(c) for c in KINETIC]
_DRIVE, _EVENTS = LEDGER.index("drive"), LEDGER.index("events")


@dataclass(frozen=True)
class Diagnosis:
    """Why a run stopped: ``kind`` (non-finite, energy, grid, neighbours), where, and dt."""

    kind: str
    step: int
    time: float
    dt: float
    dt_limit: float | None  # the limit measured for the slab's K0 (None: none is)
    last_good_step: int
    detail: str

    @property
    def message(self) -> str:
        where = f"step {self.step} (t = {self.time:.4g}; last good check at step {self.last_good_step})"
        if self.dt_limit is None:
            advice = (f"no stability limit of dt is measured for this slab's K0 ({_measured()}; "
                      f"docs/model.md, 'Stability limit of dt'): try --dt {_suggest(self.dt):g}")
        elif self.dt > self.dt_limit:
            advice = (f"dt = {self.dt:g} is above the stability limit dt = {self.dt_limit:g} "
                      f"measured for this slab's K0 (docs/model.md, 'Stability limit of dt'): "
                      f"rerun with a smaller dt, e.g. --dt {_suggest(self.dt_limit):g}")
        else:
            advice = (f"dt = {self.dt:g} is within the stability limit dt = {self.dt_limit:g} "
                      f"measured for this slab's K0, so these parameters or this scene are "
                      f"stiffer or faster than it: try --dt {_suggest(self.dt):g}, or check the inputs")
        return f"{where}: {self.detail}. {advice}"

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "message": self.message}


class Unstable(RuntimeError):
    """A guard failed; ``diagnosis`` says where and what to change."""

    def __init__(self, diagnosis: Diagnosis) -> None:
        super().__init__(diagnosis.message)
        self.diagnosis = diagnosis


def _suggest(dt: float) -> float:
    """A round dt about half of ``dt``."""
    half = 0.5 * dt
    scale = 10.0 ** math.floor(math.log10(half))
    return math.floor(half / scale) * scale


class Guard:
    """Checks one run: call :meth:`check` every few steps with the observables of that step.

    n, mass: automata and their mass (the energy scale); dt: the time step and dt_limit the
    limit measured for the slab (:func:`dt_limit`; None: none is), for diagnoses; precision:
    the run's ('f32' books at its round-off).
    """

    def __init__(self, n: int, mass: float, dt: float, dt_limit: float | None = None,
                 precision: str = "f64") -> None:
        self.n, self.mass, self.dt, self.dt_limit = n, mass, dt, dt_limit
        self.identity_tolerance = IDENTITY_TOLERANCE if precision == "f64" else 1e-5
        self.last_good_step = 0
        self._terms: tuple[str, ...] | None = None
        self._start: tuple[float, float, np.ndarray] | None = None  # KE, U, books
        self._start_step = 0
        self._lowest = math.inf
        self._lowest_step = 0

    def check(self, step: int, time: float, values: dict[str, Any], terms: tuple[str, ...],
              drive_speed: float) -> None:
        """Raise :class:`Unstable` if ``values`` (one member's record of
        ``observables.measure_members``) is not finite or the energy balance rose beyond
        tolerance. ``terms``: the active terms; ``drive_speed``: the fastest speed the protocol
        imposes now (sets the tolerance)."""
        bad = [k for k, v in values.items() if not np.all(np.isfinite(v))]
        if bad:
            self._fail("non-finite", step, time, f"non-finite {', '.join(bad)}")
        ke, u = float(values["kinetic_energy"]), float(values["potential_energy"])
        books = np.asarray(values["energy_ledger"], dtype=np.float64)
        if terms != self._terms or self._start is None:
            self._terms, self._start, self._start_step = terms, (ke, u, books), step
            self._lowest = math.inf
        ke0, u0, books0 = self._start
        d = books - books0
        unbooked = (ke - ke0) - float(d[_KINETIC].sum())
        scale = float(np.abs(d).sum()) + abs(ke) + abs(ke0)
        if abs(unbooked) > self.identity_tolerance * scale:
            self._fail("energy", step, time,
                       f"the energy books do not close: ΔKE − Σ W = {unbooked:.4g} since step "
                       f"{self._start_step} (tolerance {self.identity_tolerance * scale:.3g}): "
                       f"a force acted that no term booked (engine/ledger.py)")
        balance = (ke - ke0) + (u - u0) - float(d[_DRIVE]) - float(d[_EVENTS])
        if balance < self._lowest:
            self._lowest, self._lowest_step = balance, step
        gain = balance - self._lowest
        speed = max(1.0, drive_speed)  # a product, not ** 2: inf, not OverflowError, for 1e300
        tolerance = ENERGY_TOLERANCE * 0.5 * self.n * self.mass * speed * speed
        if gain > tolerance:
            self._fail("energy", step, time,
                       f"energy exploded: the slab gained {gain:.4g} more energy than the drive's "
                       f"work and the adhesion events' since step {self._lowest_step} (tolerance "
                       f"{tolerance:.3g}; kinetic energy now {ke:.4g})")
        self.last_good_step = step

    def failure(self, kind: str, step: int, time: float, detail: str) -> Diagnosis:
        """A diagnosis of a failure found elsewhere (e.g. the engine's grid), in this run."""
        return Diagnosis(kind=kind, step=step, time=time, dt=self.dt, dt_limit=self.dt_limit,
                         last_good_step=self.last_good_step, detail=detail)

    def _fail(self, kind: str, step: int, time: float, detail: str) -> None:
        raise Unstable(self.failure(kind, step, time, detail))


class SlabEdgeWarning(UserWarning):
    """A scene whose pull carries the ball (or the spring drive's stage) past the slab's edge."""


def pull_reach(x0: float, scene: Scene) -> float:
    """The x that the scene's pull phases carry the ball (with the spring drive: its stage) to
    farthest from ``x0``, where it starts (x0 where it has no pull)."""
    x, far = x0, x0
    for p in scene.phases:
        if p.ball == "pull":
            x += p.vx * p.duration
            far = max(far, x, key=lambda r: abs(r - x0))
    return far


def check_start(sim, params: ModelParams, scene: Scene) -> None:
    """Refuse a start whose forces are not finite (the engine cannot step it), and a ball that
    starts so deep in the slab that Eq. 6 moves an automaton by more than its range Ball.Rrep
    in the first step (F·dt²/m > Rrep, F = U0rep/Rrep·exp(depth/Rrep)): such a start flings
    automata out and blows the run up at once (at dt = 0.02: deeper than 5.5; the default
    start has its deepest automaton 2.1 inside). Shallower overlaps relax in the first phase.
    dt counts up to the stability limit only: a larger dt is the guard's to diagnose. A pull
    that carries the ball or its stage past the slab's edge (:func:`pull_reach`) is warned of
    (SlabEdgeWarning): the contact would leave the slab, and the run measures the edge."""
    bad = np.flatnonzero(~np.isfinite(sim.compute_forces()[:sim.per]).all(axis=1))
    if bad.size:
        x = sim.positions[bad[0]]
        raise ValueError(f"the starting slab has non-finite forces on {bad.size} automata (first "
                         f"{bad[0]}, at ({x[0]:.6g}, {x[1]:.6g})): two automata on top of each "
                         f"other, where Eq. 2 and the bonds have no direction? Separate them")
    ball = np.reshape(sim.ball.position, (-1, 2))[0]  # every member starts alike
    xs = sim.positions[:sim.per, 0]
    lo, hi, reach = float(xs.min()), float(xs.max()), pull_reach(float(ball[0]), scene)
    if not lo <= reach <= hi:
        side, edge = ("right", hi) if reach > hi else ("left", lo)
        warnings.warn(SlabEdgeWarning(
            f"scene {scene.name!r}: its pull carries the {'stage' if scene.spring else 'ball'} "
            f"to x = {reach:.4g}, past the slab's {side} edge at x = {edge:.4g}: the contact "
            f"leaves the slab (shorten the pull, scene t_end, or widen the slab, "
            f"slab.columns)"), stacklevel=2)
    b, m = params.ball, params.slab.mass
    dt = min(params.numerics.dt, dt_limit(params) or params.numerics.dt)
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
