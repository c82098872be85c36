"""``Simulation``: the public face of the engine (state, forces, stepping, minimisation)."""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from .. import runtime
from ..lattice import Lattice, triangular
from ..params import MAX_AUTOMATA, ModelParams
from .. import terms as physics_terms
from .minimise import MinimiseResult
from .pool import POOL, EngineKey


@dataclass(frozen=True)
class BallState:
    position: np.ndarray
    velocity: np.ndarray


def default_terms(params: ModelParams) -> tuple[str, ...]:
    """The terms the parameters switch on: all, less the attraction when it is 'off', the tether
    unless rule='tether', and the dissipation when η = 0."""
    out = []
    for t in physics_terms.TERMS:
        if t == "attraction" and params.pair.attraction == "off":
            continue
        if t == "tether" and params.adhesion.rule != "tether":
            continue
        if t == "dissipation" and params.dissipation.eta == 0:
            continue
        out.append(t)
    return tuple(out)


class Simulation:
    """The movable-automata model on one slab with one ball — or a batched ensemble of
    ``members`` independent runs of it (e.g. the nine loads), stepped by the same kernel
    launches.

    params: ``ModelParams``; lattice: initial slab (default: ``triangular(params.slab)``);
    ball_position: initial centre (default: above the slab's middle, out of reach).
    members: runs in the ensemble (1: a single run). Every member starts from ``lattice`` with
    its own ball; automaton i belongs to member i // per (``per`` automata each, ``n`` in all),
    and arrays over automata (positions, forces, …) hold the members one after the other.
    Members differ only in what is set per member: the ball (``set_ball``) and the load
    (``drive``). On the CPU a member's trajectory is bitwise that of its run alone.
    Taichi is initialised with the defaults (cpu, f64) unless ``runtime.init`` was called first.
    """

    def __init__(self, params: ModelParams | None = None, lattice: Lattice | None = None,
                 ball_position: Iterable[float] | None = None, members: int = 1) -> None:
        if isinstance(members, bool) or not isinstance(members, int) or members < 1:
            raise ValueError(f"members = {members!r} is invalid: must be an integer >= 1")
        self.params = params if params is not None else ModelParams()
        self.runtime = runtime.current()
        self.lattice = lattice if lattice is not None else triangular(self.params.slab)
        p, lat = self.params, self.lattice
        self.members, self.per = members, lat.n
        self.n = members * lat.n
        if self.n > MAX_AUTOMATA:
            raise ValueError(f"members = {members} is invalid: {members} × {lat.n} automata "
                             f"exceed {MAX_AUTOMATA}")
        # The fields and compiled kernels of this structure: a free engine of its key if one is
        # left by a closed (or collected) Simulation, else a new one (pool.py).
        engine = POOL.acquire(EngineKey.of(self.runtime, p, lat, members))
        self._release = weakref.finalize(self, POOL.release, engine)
        self._release.atexit = False
        engine.load(p, lat)
        self.state, self.grid = engine.state, engine.grid
        self.forces, self.rule, self.integrator = engine.forces, engine.rule, engine.integrator
        self._fire = engine.fire
        self._mask = physics_terms.mask(default_terms(p))
        self.dt = p.numerics.dt
        self.time = 0.0
        self.steps = 0
        self.loads = np.zeros(members)
        self.vx = 0.0
        self.vy = 0.0
        self.vertical = False
        self.k_drive = math.inf  # the rigid drive
        self.ball_mass = 0.0
        self.mobility: float | None = None  # the spring drive's γ_d (None: Eq. 13's γ)
        self._ready = False
        if ball_position is None:
            top = lat.positions[:, 1].max()
            ball_position = (lat.positions[:, 0].mean(), top + p.ball.R + p.ball.cutoff + 1.0)
        self.set_ball(ball_position)
        self.grid.build()
        self._ready = True
        self._refresh()

    def close(self) -> None:
        """Give this Simulation's engine (its Taichi fields and compiled kernels) back to the
        pool, for the next Simulation of the same structure (pool.py; a garbage-collected
        Simulation gives it back too). The Simulation cannot be used afterwards.
        ``engine.pool.POOL.clear()`` gives the pool's memory back to Taichi."""
        self._release()
        for name in _ENGINE_PARTS:
            self.__dict__.pop(name, None)

    def __getattr__(self, name: str):
        # Only reached for a missing attribute: an engine part of a closed Simulation.
        if name in _ENGINE_PARTS:
            raise RuntimeError("this Simulation is closed (Simulation.close()): its engine "
                               "went back to the pool; build a new Simulation")
        raise AttributeError(f"'Simulation' object has no attribute {name!r}")

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- state -----------------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        """Automaton positions, ndarray(shape=[n, 2]), a float64 copy."""
        return self.state.x.to_numpy().astype(np.float64)

    @property
    def velocities(self) -> np.ndarray:
        """Automaton velocities, ndarray(shape=[n, 2]), a float64 copy."""
        return self.state.v.to_numpy().astype(np.float64)

    def set_state(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Replace positions (and velocities; default zero), then rebuild lists and forces."""
        x = _checked_array("positions", positions, (self.n, 2))
        v = np.zeros_like(x) if velocities is None else _checked_array("velocities", velocities, (self.n, 2))
        dt = self.state.np_dtype
        self.state.x.from_numpy(x.astype(dt))
        self.state.v.from_numpy(v.astype(dt))
        self.grid.build()
        self._refresh()

    @property
    def ball(self) -> BallState:
        """The ball's centre and velocity: shape [2], or [members, 2] for an ensemble."""
        return BallState(self._one(self.state.ball_x.to_numpy().astype(np.float64)),
                         self._one(self.state.ball_v.to_numpy().astype(np.float64)))

    def set_ball(self, position: Iterable[float], velocity: Iterable[float] = (0.0, 0.0)) -> None:
        """Place the ball: shape [2] (every member's), or [members, 2] (one per member)."""
        pos = self._per_member("ball position", position)
        vel = self._per_member("ball velocity", velocity)
        self.state.ball_x.from_numpy(pos.astype(self.state.np_dtype))
        self.state.ball_v.from_numpy(vel.astype(self.state.np_dtype))
        if self._ready:
            self._refresh()

    def _per_member(self, name: str, value) -> np.ndarray:
        """A 2-vector for every member, ndarray(shape=[members, 2]), from [2] or [members, 2]."""
        a = np.asarray(value, dtype=np.float64)
        if a.shape == (2,):
            a = np.tile(a, (self.members, 1))
        return _checked_array(name, a, (self.members, 2))

    def _one(self, a: np.ndarray):
        """A per-member array as a single run's value (its only entry) when there is one member."""
        return a[0] if self.members == 1 else a

    @property
    def attached(self) -> np.ndarray:
        """Which automata the adhesion rule holds, ndarray(shape=[n], bool)."""
        return self.state.attached.to_numpy().astype(bool)

    @property
    def n_attached(self) -> int:
        """How many automata the adhesion rule holds (all members together)."""
        return int(self.state.n_attached.to_numpy().sum())

    @property
    def anchors(self) -> np.ndarray:
        """Ball-frame offsets of the attached automata, ndarray(shape=[n, 2])."""
        return self.state.anchor.to_numpy().astype(np.float64)

    def set_attachment(self, attached: np.ndarray, anchors: np.ndarray | None = None) -> None:
        """Set the adhesion state by hand (anchors default to the current offsets to the ball)."""
        att = np.asarray(attached, dtype=bool)
        if att.shape != (self.n,):
            raise ValueError(f"attached has shape {att.shape}; expected ({self.n},)")
        if anchors is None:
            balls = self.state.ball_x.to_numpy().astype(np.float64)
            anchors = self.positions - np.repeat(balls, self.per, axis=0)
        anc = _checked_array("anchors", anchors, (self.n, 2))
        self.state.attached.from_numpy(att.astype(np.int32))
        self.state.anchor.from_numpy(anc.astype(self.state.np_dtype))
        self.state.x_attach.from_numpy(self.positions.astype(self.state.np_dtype))
        self.state.n_attached.from_numpy(att.reshape(self.members, self.per).sum(axis=1)
                                         .astype(np.int32))
        self._refresh()

    # --- checkpoints ---------------------------------------------------------------------------
    def checkpoint(self) -> dict[str, np.ndarray]:
        """Everything the dynamics depends on, as numpy arrays (for ``restore``).

        The neighbour list is rebuilt first, so a run that checkpoints and a run restored from
        that checkpoint continue from the same list and give bitwise the same trajectory.
        An ensemble has one per member: ``checkpoints``."""
        if self.members > 1:
            raise ValueError(f"this ensemble has {self.members} members: use checkpoints(), "
                             f"one single-run checkpoint per member")
        return self.checkpoints()[0]

    def checkpoints(self) -> list[dict[str, np.ndarray]]:
        """One checkpoint per member, each that of a single run (``restore`` of a one-member
        Simulation continues that member alone, bitwise on the CPU)."""
        self.grid.build()
        counts = self.state.n_attached.to_numpy()
        out = self.state.rows()
        for m, cp in enumerate(out):
            cp["clock"] = np.array([self.time, self.dt], dtype=np.float64)
            cp["counters"] = np.array([self.steps, counts[m], self._mask], dtype=np.int64)
            cp["drive"] = np.array([self.loads[m], self.vx, self.vy, float(self.vertical),
                                    self.k_drive, self.ball_mass, self.mobility or 0.0])
        return out

    def restore(self, checkpoint: dict[str, np.ndarray]) -> None:
        """Continue exactly from a ``checkpoint()`` of a Simulation with the same parameters
        (one member: a checkpoint of an ensemble's member continues that member alone)."""
        if self.members > 1:
            raise ValueError(f"restore needs a one-member Simulation; this one has "
                             f"{self.members} members")
        missing = [k for k in ("clock", "counters", "drive") if k not in checkpoint]
        if missing:
            raise ValueError(f"checkpoint lacks {', '.join(missing)}")
        self.state.restore(checkpoint)
        self.time, self.dt = (float(v) for v in checkpoint["clock"])
        steps, n_attached, mask = (int(v) for v in checkpoint["counters"])
        self.steps, self._mask = steps, mask
        self.state.n_attached.from_numpy(np.array([n_attached], dtype=np.int32))
        # Checkpoints written before the spring drive hold the first four: a rigid drive. A
        # mobility of 0 (NaN in the first files with the drive) is Eq. 13's γ.
        load, vx, vy, vertical, k_drive, mass, mobility = (
            float(v) for v in (*checkpoint["drive"], math.inf, 0.0, 0.0)[:7])
        # The stage comes from the checkpoint: set the drive as it was, without the fresh
        # spring's relaxed start.
        self.k_drive, self.ball_mass = k_drive, mass
        self.mobility = None if math.isnan(mobility) or mobility == 0.0 else mobility
        self.drive(load=load, vx=vx, vy=vy, vertical=bool(vertical))
        self.grid.build()  # forces stay as saved: they hold the half-step dissipation

    # --- terms -----------------------------------------------------------------------------
    @property
    def available_terms(self) -> tuple[str, ...]:
        """The terms these parameters switch on (what ``set_terms`` may choose from)."""
        return default_terms(self.params)

    @property
    def terms(self) -> tuple[str, ...]:
        """The physics terms the dynamics uses now."""
        return physics_terms.names(self._mask)

    def set_terms(self, terms: Iterable[str]) -> None:
        """Choose the physics terms of the dynamics (e.g. drop the ball terms while it is far)."""
        terms = tuple(terms)
        m = physics_terms.mask(terms)
        if m & physics_terms.ATT and self.params.pair.attraction == "off":
            raise ValueError("term 'attraction' is unavailable: Pair.attraction = 'off'")
        if m & physics_terms.TETHER and self.params.adhesion.rule != "tether":
            raise ValueError("term 'tether' needs Adhesion.rule = 'tether'")
        self._mask = m
        self._refresh()

    # --- forces and energies -----------------------------------------------------------------
    def _refresh(self) -> None:
        self.forces.evaluate(self._mask)

    def _mask_of(self, terms: Iterable[str] | None) -> int:
        return self._mask if terms is None else physics_terms.mask(terms)

    def compute_forces(self, terms: Iterable[str] | None = None) -> np.ndarray:
        """Total force on every automaton, ndarray(shape=[n, 2]), for the given terms (default:
        the active ones) at the current positions and velocities."""
        m = self._mask_of(terms)
        self.forces.evaluate(m)
        out = self.state.f.to_numpy().astype(np.float64)
        if m != self._mask:
            self._refresh()
        return out

    def potential_energy(self, terms: Iterable[str] | None = None) -> float:
        """Potential energy of the given terms (default: the active ones); an ensemble's total."""
        return float(self.potential_energies(terms).sum())

    def potential_energies(self, terms: Iterable[str] | None = None) -> np.ndarray:
        """Each member's potential energy, ndarray(shape=[members])."""
        return self.forces.potential_energy(self._mask_of(terms))

    def kinetic_energy(self) -> float:
        """Kinetic energy of the automata; an ensemble's total."""
        return float(self.kinetic_energies().sum())

    def kinetic_energies(self) -> np.ndarray:
        """Each member's kinetic energy, ndarray(shape=[members])."""
        self.integrator.kinetic_energy()
        return self.integrator.kinetic.to_numpy()

    def bond_energies(self) -> np.ndarray:
        """Each member's energy put in by captures onto stretched bonds (Adhesion.anchor =
        'surface'), summed since the start, ndarray(shape=[members])."""
        return self.state.made.to_numpy().astype(np.float64)

    def ledgers(self) -> np.ndarray:
        """Each member's energy ledger since the start (engine/ledger.py), ndarray(shape=[members,
        len(terms.LEDGER)]): the work of each term's kicks, the glue's and the events' jumps,
        and the drive's work. ΔKE equals the sum of the first columns but the drive's, to
        round-off."""
        return self.forces.ledger_totals()

    def momentum(self) -> np.ndarray:
        return np.asarray(self.integrator.momentum(), dtype=np.float64)

    def ball_stiffness(self) -> tuple[float, float]:
        """(K, W): −∂F_y/∂Y and −∂F_y/∂V_y of the slab's force on the ball at the current state
        (automata held; glued ones carried with the ball), as used by the implicit ball step."""
        self._single("ball_stiffness")
        self.forces.ball_jacobian(self._mask, int(self.spring))
        return float(self.state.ball_k[0]), float(self.state.ball_w[0])

    def ball_force(self) -> tuple[float, float]:
        """(Fx, Fy): the force the slab exerts on the ball (Eqs. 13–14), active terms."""
        self._single("ball_force", "ball_forces()")
        fx, fy = self.ball_forces()[0]
        return float(fx), float(fy)

    def ball_forces(self) -> np.ndarray:
        """Each member's (Fx, Fy), ndarray(shape=[members, 2])."""
        return self.state.ball_f.to_numpy().astype(np.float64)

    def _single(self, what: str, instead: str = "") -> None:
        if self.members > 1:
            hint = f": use {instead}" if instead else ""
            raise ValueError(f"{what} needs a one-member Simulation; this one has "
                             f"{self.members} members{hint}")

    # --- dynamics ------------------------------------------------------------------------------
    @property
    def load(self):
        """The load P: a number, or ndarray(shape=[members]) for an ensemble."""
        return float(self.loads[0]) if self.members == 1 else self.loads.copy()

    @property
    def spring(self) -> bool:
        """Whether the ball is pulled through the drive's spring (a finite ``k_drive``)."""
        return math.isfinite(self.k_drive)

    def stages(self) -> np.ndarray:
        """The x of each member's drive stage, ndarray(shape=[members]) (the spring drive)."""
        return self.state.stage.to_numpy().astype(np.float64)

    def drive(self, load: float | Iterable[float] | None = None, vx: float | None = None,
              vertical: bool | None = None, vy: float | None = None,
              k_drive: float | None = None, ball_mass: float | None = None,
              mobility: float | None = None) -> None:
        """Set the ball's protocol: load P (Eq. 13, positive presses down; an ensemble takes
        one per member, or one for all), horizontal speed vx, whether the vertical
        overdamped motion (Eq. 13) is on, and otherwise the prescribed vertical speed vy
        (0: the ball's height is held).

        The horizontal drive: k_drive = inf (the default) prescribes the ball's speed vx (a
        rigid drive); a finite k_drive > 0 pulls the ball through a spring from a stage moving
        at vx (integrate.py; docs/model.md, "The spring drive"), with the ball's mass
        ``ball_mass`` (0: overdamped) and mobility ``mobility`` (0 or None: Eq. 13's γ). A
        spring that starts (from a rigid drive) starts relaxed: each stage at its ball."""
        if load is not None:
            values = np.ravel(np.asarray(load, dtype=object))
            if values.size == 1:
                values = np.repeat(values, self.members)
            if values.size != self.members:
                raise ValueError(f"load has {values.size} values; this Simulation has "
                                 f"{self.members} members (give one, or one per member)")
            self.loads = np.array([_finite("load", v) for v in values])
            self.integrator.load.from_numpy(self.loads.astype(self.state.np_dtype))
        if vx is not None:
            self.vx = _finite("vx", vx)
        if vy is not None:
            self.vy = _finite("vy", vy)
        if ball_mass is not None:
            self.ball_mass = _at_least("ball_mass", ball_mass, 0.0)
        if mobility is not None:
            self.mobility = _at_least("mobility", mobility, 0.0) or None
        if k_drive is not None:
            k = _at_least("k_drive", k_drive, 0.0, finite=False)
            if k == 0.0:
                raise ValueError(f"k_drive = {k_drive!r} is invalid: must be > 0 (inf: rigid)")
            starts = math.isfinite(k) and not self.spring
            self.k_drive = k
            if starts:  # relaxed; K_x is kept current only while a spring pulls
                self.state.stage.from_numpy(self.state.ball_x.to_numpy()[:, 0].copy())
                self.forces.ball_jacobian(self._mask, 1)
        if vertical is not None:
            if vertical and not self.vertical:  # K and W are kept current only while vertical
                self.forces.ball_jacobian(self._mask, int(self.spring))
            self.vertical = bool(vertical)

    def step(self, n: int = 1) -> None:
        """Advance n velocity-Verlet steps of size ``self.dt``."""
        if not (isinstance(n, int) and n >= 0):
            raise ValueError(f"n = {n!r} is invalid: must be an integer >= 0")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt = {self.dt!r} is invalid: must be a finite number > 0")
        dt, skin = self.dt, self.params.numerics.skin
        spring = int(self.spring)
        k_drive = self.k_drive if spring else 0.0
        mobility = self.mobility or self.params.ball.gamma
        jacobian = 2 if spring else int(self.vertical)
        for k in range(n):
            d2 = self.integrator.advance(dt, 0.5 * dt if k else 0.0, self.vx, self.vy,
                                         int(self.vertical), self.steps, spring, k_drive,
                                         mobility, self.ball_mass)
            self.grid.update(skin, d2)
            self.forces.evaluate(self._mask, jacobian=jacobian)
            self.steps += 1
            self.time += dt
        if n:
            self.integrator.kick(dt)

    def minimise(self, ftol: float = 1e-6, max_steps: int = 100_000,
                 progress: Callable[[int, float], None] | None = None) -> MinimiseResult:
        """FIRE minimisation of the active conservative terms (dissipation is ignored); the ball
        stays where it is. Leaves the automata at rest. One member only: FIRE's velocity
        mixing would couple an ensemble's members (relax the slab first, then build the
        ensemble from it)."""
        self._single("minimise")
        mask = self._mask & ~physics_terms.DISS
        skin = self.params.numerics.skin

        def evaluate() -> None:
            self.grid.update(skin)
            self.forces.evaluate(mask)

        fire = self._fire
        result = fire.run(evaluate, lambda: float(self.forces.potential_energy(mask).sum()),
                          self.dt, ftol, max_steps, progress)
        fire.stop()
        self._refresh()
        return result


# The engine's objects a Simulation holds until it is closed.
_ENGINE_PARTS = ("state", "grid", "forces", "rule", "integrator", "_fire")


def _finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is invalid: must be a finite number") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r} is invalid: must be a finite number")
    return v


def _at_least(name: str, value: float, low: float, finite: bool = True) -> float:
    """``value`` as a float >= low (finite unless ``finite`` is False: inf allowed)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if math.isnan(v) or v < low or (finite and not math.isfinite(v)):
        what = "a finite number" if finite else "a number"
        raise ValueError(f"{name} = {value!r} is invalid: must be {what} >= {low:g}")
    return v


def _checked_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{name} has shape {a.shape}; expected {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a
