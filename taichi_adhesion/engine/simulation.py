"""``Simulation``: the public face of the engine (state, forces, stepping, minimisation)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from .. import runtime
from ..lattice import Lattice, triangular
from ..params import ModelParams
from .. import terms as T
from .adhesion import AdhesionRule
from .arena import Arena
from .forces import Forces
from .grid import CellGrid
from .integrate import Integrator
from .minimise import Fire, MinimiseResult
from .state import State


@dataclass(frozen=True)
class BallState:
    position: np.ndarray
    velocity: np.ndarray


def default_terms(params: ModelParams) -> tuple[str, ...]:
    """The terms the parameters switch on: all, less the attraction when it is 'off', the tether
    unless rule='tether', and the dissipation when η = 0."""
    out = []
    for t in T.TERMS:
        if t == "attraction" and params.pair.attraction == "off":
            continue
        if t == "tether" and params.adhesion.rule != "tether":
            continue
        if t == "dissipation" and params.dissipation.eta == 0:
            continue
        out.append(t)
    return tuple(out)


class Simulation:
    """The movable-automata model on one slab with one ball.

    params: ``ModelParams``; lattice: initial slab (default: ``triangular(params.slab)``);
    ball_position: initial centre (default: above the slab's middle, out of reach).
    Taichi is initialised with the defaults (cpu, f64) unless ``runtime.init`` was called first.
    """

    def __init__(self, params: ModelParams | None = None, lattice: Lattice | None = None,
                 ball_position: Iterable[float] | None = None) -> None:
        self.params = params if params is not None else ModelParams()
        self.runtime = runtime.current()
        self.lattice = lattice if lattice is not None else triangular(self.params.slab)
        p, lat = self.params, self.lattice
        self.n = lat.n
        # Every field of this Simulation in one SNode tree, given back by close() (arena.py).
        self.arena = Arena()
        self.state = State(lat, self.runtime.real, self.arena)
        lo = lat.positions.min(axis=0) - p.numerics.margin
        hi = lat.positions.max(axis=0) + p.numerics.margin
        list_cut = p.short_cutoff + p.numerics.skin
        capacity = p.numerics.neighbour_capacity or _estimate_capacity(list_cut, p.slab.spacing)
        # Pairs that can come within the repulsion cutoff before the next rebuild come first.
        self.grid = CellGrid(self.state.x, lo, hi, list_cut, capacity, self.runtime.real,
                             self.arena, near=p.pair.repulsion_cutoff + p.numerics.skin)
        cpu = self.runtime.backend in ("x64", "arm64")
        self.forces = Forces(p, self.state, self.grid, p.numerics.skin, self.arena,
                             deterministic=cpu)
        self.rule = AdhesionRule(p, self.state, self.arena)
        self.integrator = Integrator(p, self.state, self.rule, self.grid,
                                     serial=cpu and self.n <= SERIAL_LIMIT, arena=self.arena)
        self._fire = Fire(self.state, p.slab.mass, self.arena)
        self.arena.finalize()
        self._mask = T.mask(default_terms(p))
        self.dt = p.numerics.dt
        self.time = 0.0
        self.steps = 0
        self.load = 0.0
        self.vx = 0.0
        self.vy = 0.0
        self.vertical = False
        self._ready = False
        if ball_position is None:
            top = lat.positions[:, 1].max()
            ball_position = (lat.positions[:, 0].mean(), top + p.ball.R + p.ball.cutoff + 1.0)
        self.set_ball(ball_position)
        self.grid.build()
        self._ready = True
        self._refresh()

    def close(self) -> None:
        """Give this Simulation's Taichi memory back (a process holds at most 512 SNode trees,
        one per Simulation; arena.py). The Simulation cannot be used afterwards. Freeing makes
        Taichi recompile the kernels of Simulations still alive at their next call."""
        self.arena.free()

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
        return BallState(self.state.ball_x.to_numpy().astype(np.float64),
                         self.state.ball_v.to_numpy().astype(np.float64))

    def set_ball(self, position: Iterable[float], velocity: Iterable[float] = (0.0, 0.0)) -> None:
        pos = _checked_array("ball position", position, (2,))
        vel = _checked_array("ball velocity", velocity, (2,))
        self.state.ball_x.from_numpy(pos.astype(self.state.np_dtype))
        self.state.ball_v.from_numpy(vel.astype(self.state.np_dtype))
        if self._ready:
            self._refresh()

    @property
    def attached(self) -> np.ndarray:
        """Which automata the adhesion rule holds, ndarray(shape=[n], bool)."""
        return self.state.attached.to_numpy().astype(bool)

    @property
    def n_attached(self) -> int:
        """How many automata the adhesion rule holds."""
        return int(self.integrator.n_attached[None])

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
            anchors = self.positions - self.ball.position
        anc = _checked_array("anchors", anchors, (self.n, 2))
        self.state.attached.from_numpy(att.astype(np.int32))
        self.state.anchor.from_numpy(anc.astype(self.state.np_dtype))
        self.state.x_attach.from_numpy(self.positions.astype(self.state.np_dtype))
        self.integrator.n_attached[None] = int(att.sum())
        self._refresh()

    # --- checkpoints ---------------------------------------------------------------------------
    def checkpoint(self) -> dict[str, np.ndarray]:
        """Everything the dynamics depends on, as numpy arrays (for ``restore``).

        The neighbour list is rebuilt first, so a run that checkpoints and a run restored from
        that checkpoint continue from the same list and give bitwise the same trajectory."""
        self.grid.build()
        s = self.state
        out = {name: getattr(s, name).to_numpy() for name in _STATE_FIELDS}
        out["rule_factor"] = self.rule.factor.to_numpy()
        out["rule_count"] = self.rule.count.to_numpy()
        out["rule_wait"] = self.rule.wait.to_numpy()
        out["clock"] = np.array([self.time, self.dt], dtype=np.float64)
        out["counters"] = np.array([self.steps, self.n_attached, self._mask], dtype=np.int64)
        out["drive"] = np.array([self.load, self.vx, self.vy, float(self.vertical)])
        return out

    def restore(self, checkpoint: dict[str, np.ndarray]) -> None:
        """Continue exactly from a ``checkpoint()`` of a Simulation with the same parameters."""
        missing = [k for k in (*_STATE_FIELDS, "rule_factor", "rule_count", "clock", "counters",
                               "drive") if k not in checkpoint]
        if missing:
            raise ValueError(f"checkpoint lacks {', '.join(missing)}")
        s = self.state
        for name in _STATE_FIELDS:
            field = getattr(s, name)
            value, like = np.asarray(checkpoint[name]), field.to_numpy()
            if value.shape != like.shape:
                raise ValueError(f"checkpoint field {name} has shape {value.shape}; this "
                                 f"simulation needs {like.shape}")
            field.from_numpy(value.astype(like.dtype))
        self.rule.factor.from_numpy(np.asarray(checkpoint["rule_factor"]).astype(s.np_dtype))
        self.rule.count.from_numpy(np.asarray(checkpoint["rule_count"]).astype(np.int32))
        # Checkpoints written before Adhesion.refractory existed have no countdown: none runs.
        wait = checkpoint.get("rule_wait", np.zeros(self.n))
        self.rule.wait.from_numpy(np.asarray(wait).astype(s.np_dtype))
        self.time, self.dt = (float(v) for v in checkpoint["clock"])
        steps, n_attached, mask = (int(v) for v in checkpoint["counters"])
        self.steps, self._mask = steps, mask
        self.integrator.n_attached[None] = n_attached
        load, vx, vy, vertical = (float(v) for v in checkpoint["drive"])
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
        return T.names(self._mask)

    def set_terms(self, terms: Iterable[str]) -> None:
        """Choose the physics terms of the dynamics (e.g. drop the ball terms while it is far)."""
        terms = tuple(terms)
        m = T.mask(terms)
        if m & T.ATT and self.params.pair.attraction == "off":
            raise ValueError("term 'attraction' is unavailable: Pair.attraction = 'off'")
        if m & T.TETHER and self.params.adhesion.rule != "tether":
            raise ValueError("term 'tether' needs Adhesion.rule = 'tether'")
        self._mask = m
        self._refresh()

    # --- forces and energies -----------------------------------------------------------------
    def _refresh(self) -> None:
        self.forces.evaluate(self._mask)

    def _mask_of(self, terms: Iterable[str] | None) -> int:
        return self._mask if terms is None else T.mask(terms)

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
        """Potential energy of the given terms (default: the active ones)."""
        return float(self.forces.potential_energy(self._mask_of(terms)))

    def kinetic_energy(self) -> float:
        return float(self.integrator.kinetic_energy())

    def momentum(self) -> np.ndarray:
        return np.asarray(self.integrator.momentum(), dtype=np.float64)

    def ball_stiffness(self) -> tuple[float, float]:
        """(K, W): −∂F_y/∂Y and −∂F_y/∂V_y of the slab's force on the ball at the current state
        (automata held; glued ones carried with the ball), as used by the implicit ball step."""
        self.forces.ball_jacobian(self._mask)
        return float(self.state.ball_k[None]), float(self.state.ball_w[None])

    def ball_force(self) -> tuple[float, float]:
        """(Fx, Fy): the force the slab exerts on the ball (Eqs. 13–14), active terms."""
        f = self.state.ball_f.to_numpy()
        return float(f[0]), float(f[1])

    # --- dynamics ------------------------------------------------------------------------------
    def drive(self, load: float | None = None, vx: float | None = None,
              vertical: bool | None = None, vy: float | None = None) -> None:
        """Set the ball's protocol: load P (Eq. 13, positive presses down), prescribed horizontal
        speed vx, whether the vertical overdamped motion (Eq. 13) is on, and otherwise the
        prescribed vertical speed vy (0: the ball's height is held)."""
        if load is not None:
            self.load = _finite("load", load)
        if vx is not None:
            self.vx = _finite("vx", vx)
        if vy is not None:
            self.vy = _finite("vy", vy)
        if vertical is not None:
            if vertical and not self.vertical:  # K and W are kept current only while vertical
                self.forces.ball_jacobian(self._mask)
            self.vertical = bool(vertical)

    def step(self, n: int = 1) -> None:
        """Advance n velocity-Verlet steps of size ``self.dt``."""
        if not (isinstance(n, int) and n >= 0):
            raise ValueError(f"n = {n!r} is invalid: must be an integer >= 0")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt = {self.dt!r} is invalid: must be a finite number > 0")
        dt, skin = self.dt, self.params.numerics.skin
        for k in range(n):
            d2 = self.integrator.advance(dt, 0.5 * dt if k else 0.0, self.load, self.vx,
                                         self.vy, int(self.vertical))
            self.grid.update(skin, d2)
            self.forces.evaluate(self._mask, jacobian=self.vertical)
            self.steps += 1
            self.time += dt
        if n:
            self.integrator.kick(dt)

    def minimise(self, ftol: float = 1e-6, max_steps: int = 100_000,
                 progress: Callable[[int, float], None] | None = None) -> MinimiseResult:
        """FIRE minimisation of the active conservative terms (dissipation is ignored); the ball
        stays where it is. Leaves the automata at rest."""
        mask = self._mask & ~T.DISS
        skin = self.params.numerics.skin

        def evaluate() -> None:
            self.grid.update(skin)
            self.forces.evaluate(mask)

        fire = self._fire
        result = fire.run(evaluate, lambda: float(self.forces.potential_energy(mask)),
                          self.dt, ftol, max_steps, progress)
        fire.stop()
        self._refresh()
        return result


# Slabs up to this many automata run the per-automaton integrator loop on one CPU thread.
SERIAL_LIMIT = 1 << 16

# State fields a checkpoint holds (forces included: the last evaluation used half-step velocities).
_STATE_FIELDS = ("x", "v", "f", "f_ball", "attached", "anchor", "x_attach", "ball_x", "ball_v",
                 "ball_f", "ball_k", "ball_w")


def _estimate_capacity(cutoff: float, spacing: float) -> int:
    density = 2.0 / (math.sqrt(3.0) * spacing * spacing)
    return int(2.0 * math.pi * cutoff * cutoff * density) + 16


def _finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is invalid: must be a finite number") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r} is invalid: must be a finite number")
    return v


def _checked_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{name} has shape {a.shape}; expected {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a
