"""Velocity Verlet for the automata (Eqs. 8, 10) and the overdamped ball (Eq. 13).

Order of one step (forces f(t) known):
1. ball: X += Vx·dt, Vx prescribed (the rigid drive) or set by the spring drive (below); if
   vertical motion is on, Eq. 13 dY/dt = γ·(F_y − P) by a linearised implicit Euler step,
   V_y = γ·(F_y + W·V_y,old − P)/(1 + γ·W + γ·dt·K), with K the contact stiffness −∂F_y/∂Y and
   W the damping −∂F_y/∂V_y of the glued automata (an explicit step is unstable once
   γ·dt·K > 2 or γ·W > 1; the fixed point F_y = P is unchanged); else Y moves at a prescribed Vy;
   the spring drive (docs/model.md, "The spring drive"): a stage at S moves at vx and pulls the
   ball through a spring, M·dVx/dt = F_x + k_drive·(S − X) − Vx/γ_d, by the same linearised
   implicit step (``spring_velocity``; M = 0: overdamped, Eq. 13 along x with mobility γ_d);
2. per automaton: free ones v += f/m·dt/2, x += v·dt; glued ones follow the ball; then the
   adhesion rule (``adhesion.py``) and the displacement since the neighbour list was built;
3. forces f(t + dt), with the dissipation evaluated at the half-step velocities;
4. free automata: v += f/m·dt/2.
An ensemble's members (state.py) step together, each with its own ball and load.
Steps 1–2 are one kernel (``advance``); inside a chunk of steps the closing half kick of step
k is carried out at the start of ``advance`` for step k + 1 (the same arithmetic), so a step
costs two kernel launches plus the force evaluation. Every kick, every velocity the glue sets
and every step of the ball are booked in the energy ledger (``ledger.py``).
"""

import taichi as ti

from . import ledger
from ..params import ModelParams
from .adhesion import AdhesionRule
from .arena import Arena, Values
from .grid import CellGrid
from .state import State
from .structure import Structure


@ti.func
def spring_velocity(force, v, lag, stiffness, damping, k_drive, mobility, mass, dt):
    """The ball's new Vx under the spring drive: one linearised implicit Euler step of
    M·(V′ − V)/dt = F + W·V − (W + dt·K)·V′ + k_drive·(lag − dt·V′) − V′/γ_d, with F the slab's
    force F_x, K = −∂F_x/∂X (``stiffness``), W = −∂F_x/∂V_x (``damping``), lag = S_new − X the
    spring's extension before the ball moves, γ_d the ``mobility`` and M the ``mass``."""
    inertia = mass / dt
    return mobility * (force + (damping + inertia) * v + k_drive * lag) / (
        1.0 + mobility * (dt * (stiffness + k_drive) + damping + inertia))


@ti.data_oriented
class Integrator:
    """by_member: run the per-automaton loop serially per member, members in parallel (on the
    CPU: for a small slab cheaper than a parallel launch, bitwise reproducible, and it spreads
    an ensemble's members over the threads); else one parallel loop over all automata."""

    def __init__(self, structure: Structure, state: State, rule: AdhesionRule, grid: CellGrid,
                 by_member: bool, arena: Arena) -> None:
        self.state = state
        self.rule, self.grid = rule, grid
        self.use_rule = rule.enabled
        self.by_member = by_member
        self.glue = structure.rule == "glue"
        # The automata's mass (Eq. 8) and the ball's mobility (Eq. 13): run-time values.
        self.v = Values(arena, state.real, ("mass", "inv_m", "gamma"))
        self.load = arena.field(state.real, state.members)  # P of each member (Eq. 13)
        # Each member's kinetic energy, by kinetic_energy.
        self.kinetic = arena.field(ti.f64, state.members, scratch=True)
        # One run's parallel loop: a 0-D accumulator, which Taichi reduces per thread (the
        # displacement's is grid.farthest).
        self.attached_sum = arena.field(ti.i32, scratch=True)

    def configure(self, params: ModelParams) -> list[tuple[object, float]]:
        """The run-time values' (field, number) pairs for ``Arena.write_values``."""
        m = params.slab.mass
        return self.v.pairs(mass=m, inv_m=1.0 / m, gamma=params.ball.gamma)

    @ti.func
    def moves_freely(self, i):
        res = self.state.fixed[i] == 0
        if ti.static(self.glue):
            res = res and self.state.attached[i] == 0
        return res

    # Plain stores, no `+=` on fields: in an inner loop of a parallel one (``by_member``) Taichi
    # would make them atomic adds.
    @ti.func
    def half_kick(self, i, h):
        self.state.v[i] = self.state.v[i] + h * (self.v.inv_m[None] * self.state.f[i])

    @ti.func
    def move(self, i, m, dt, kick0, lo, hi):
        """Step 2 for automaton i of member m, in the step of index words (lo, hi): (attached?,
        squared displacement since the list was built)."""
        s = self.state
        if self.moves_freely(i):
            self.booked_kicks(i, kick0, 0.5 * dt, s.kicked[m])
            s.x[i] = s.x[i] + dt * s.v[i]
        if ti.static(self.glue):
            if s.attached[i] == 1:
                s.x[i] = s.ball_x[m] + s.anchor[i]
                ledger.carry(s, i, s.v[i], s.ball_v[m], self.v.mass[None])
                s.v[i] = s.ball_v[m]
        if ti.static(self.use_rule):
            if s.fixed[i] == 0:
                v0 = s.v[i]
                self.rule.update(i, m, dt, lo, hi)
                if ti.static(self.glue):  # a capture sets the velocity to the ball's
                    ledger.carry(s, i, v0, s.v[i], self.v.mass[None])
        return s.attached[i], self.grid.displacement2(i)

    @ti.kernel
    def advance(self, dt: float, kick0: float, vx: float, vy_set: float,
                vertical: ti.i32, step: ti.i64, spring: ti.i32, k_drive: float,
                mobility: float, mass: float) -> float:
        """Steps 1–2, after the deferred half kick kick0 (dt/2, or 0 at the start of a chunk),
        of the run's step ``step`` (0 first; the adhesion kinetics' counter); vx is the ball's
        speed, or with ``spring`` the stage's (pulling through k_drive, with the ball's
        mobility and mass). Returns the largest squared displacement since the neighbour list
        was built (each member's in ``grid.moved``)."""
        s = self.state
        lo = ti.cast(step & ti.i64(0xFFFFFFFF), ti.u32)
        hi = ti.cast(step >> ti.i64(32), ti.u32)
        ti.loop_config(serialize=True)
        for m in range(s.members):  # Eq. 13: (1/γ)·dY/dt = −(P − F_y), or Y moves at vy_set
            vy = vy_set
            if vertical:
                k = ti.max(s.ball_k[m], 0.0)
                w = s.ball_w[m]
                f0 = s.ball_f[m][1] + w * s.ball_v[m][1]
                g = self.v.gamma[None]
                vy = g * (f0 - self.load[m]) / (1.0 + g * (dt * k + w))
            v_ball = vx
            if spring:
                s.stage[m] += dt * vx
                v_ball = spring_velocity(s.ball_f[m][0], s.ball_v[m][0],
                                         s.stage[m] - s.ball_x[m][0], ti.max(s.ball_kx[m], 0.0),
                                         s.ball_w[m], k_drive, mobility, mass, dt)
            s.ball_v[m] = ti.Vector([v_ball, vy])
            s.ball_x[m] += dt * s.ball_v[m]
            # The ledger: the drive's work over this step, its trapezoid's first half (the
            # second comes with the next forces, forces.py).
            s.ball_step[m] = dt * ti.cast(s.ball_v[m], ti.f64)
            s.drive_work[m] -= 0.5 * s.ball_fc[m].dot(s.ball_step[m])
        if ti.static(self.by_member):
            for m in range(s.members):
                count = 0
                d2 = 0.0
                for i in range(m * s.per, (m + 1) * s.per):
                    a, di = self.move(i, m, dt, kick0, lo, hi)
                    count += a
                    d2 = ti.max(d2, di)
                s.n_attached[m] = count
                self.grid.moved[m] = d2
        elif ti.static(s.members == 1):
            self.attached_sum[None] = 0
            self.grid.farthest[None] = 0.0
            for i in range(s.n):
                a, di = self.move(i, 0, dt, kick0, lo, hi)
                self.attached_sum[None] += a
                ti.atomic_max(self.grid.farthest[None], di)
            s.n_attached[0] = self.attached_sum[None]
            self.grid.moved[0] = self.grid.farthest[None]
        else:
            for m in range(s.members):
                s.n_attached[m] = 0
                self.grid.moved[m] = 0.0
            for i in range(s.n):
                m = s.member(i)
                a, di = self.move(i, m, dt, kick0, lo, hi)
                s.n_attached[m] += a
                ti.atomic_max(self.grid.moved[m], di)
        return self.grid.largest_move()

    @ti.kernel
    def kick(self, dt: float):
        """Step 4 for every free automaton."""
        s = self.state
        h = 0.5 * dt
        if ti.static(self.by_member):
            for m in range(s.members):
                for i in range(m * s.per, (m + 1) * s.per):
                    self.closing_kick(i, m, h)
        else:
            for i in range(s.n):
                self.closing_kick(i, s.member(i), h)
        for m in range(s.members):
            s.kicked[m] += h

    @ti.func
    def closing_kick(self, i, m, h):
        """Step 4's half kick h of automaton i of member m."""
        if self.moves_freely(i):
            self.booked_kicks(i, 0.0, h, self.state.kicked[m])

    @ti.func
    def booked_kicks(self, i, h0, h1, c):
        """Two successive half kicks of automaton i, h0 (none if 0) and h1, booked in the
        ledger from the offset c (the half kicks' time since the forces were evaluated)."""
        ledger.kicks(self.state, i, h0, h1, c, self.v.inv_m[None])
        if h0 > 0.0:
            self.half_kick(i, h0)
        self.half_kick(i, h1)

    @ti.kernel
    def kinetic_energy(self):
        """Each member's kinetic energy into ``kinetic`` (serial per member)."""
        s = self.state
        for m in range(s.members):
            total = 0.0
            for i in range(m * s.per, (m + 1) * s.per):
                total += 0.5 * self.v.mass[None] * s.v[i].norm_sqr()
            self.kinetic[m] = total

    @ti.kernel
    def momentum(self) -> ti.types.vector(2, float):
        s = self.state
        total = ti.Vector([0.0, 0.0])
        ti.loop_config(serialize=True)
        for i in range(s.n):
            total += self.v.mass[None] * s.v[i]
        return total
