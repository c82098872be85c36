"""Velocity Verlet for the automata (Eqs. 8, 10) and the overdamped ball (Eq. 13).

Order of one step (forces f(t) known):
1. free automata: v += f/m·dt/2, x += v·dt;
2. ball: X += Vx·dt (prescribed); if vertical motion is on, Eq. 13 dY/dt = γ·(F_y − P) by a
   linearised implicit Euler step, V_y = γ·(F_y + W·V_y,old − P)/(1 + γ·W + γ·dt·K), with K the
   contact stiffness −∂F_y/∂Y and W the damping −∂F_y/∂V_y of the glued automata (an explicit
   step is unstable once γ·dt·K > 2 or γ·W > 1; the fixed point F_y = P is unchanged); else Y
   moves at a prescribed Vy; glued automata follow the ball;
3. adhesion rule (``adhesion.py``); 4. forces f(t + dt), with the dissipation evaluated at the
   half-step velocities; 5. free automata: v += f/m·dt/2.
"""

import taichi as ti

from ..params import ModelParams
from .state import State


@ti.data_oriented
class Integrator:
    def __init__(self, params: ModelParams, state: State) -> None:
        self.s = state
        self.inv_m = 1.0 / params.slab.mass
        self.m = params.slab.mass
        self.gamma = params.ball.gamma
        self.glue = params.adhesion.rule == "glue"

    @ti.func
    def moves_freely(self, i):
        res = self.s.fixed[i] == 0
        if ti.static(self.glue):
            res = res and self.s.attached[i] == 0
        return res

    @ti.kernel
    def kick_drift(self, dt: float):
        s = self.s
        for i in range(s.n):
            if self.moves_freely(i):
                s.v[i] += 0.5 * dt * self.inv_m * s.f[i]
                s.x[i] += dt * s.v[i]

    @ti.kernel
    def kick(self, dt: float):
        s = self.s
        for i in range(s.n):
            if self.moves_freely(i):
                s.v[i] += 0.5 * dt * self.inv_m * s.f[i]

    @ti.kernel
    def move_ball(self, dt: float, load: float, vx: float, vy_set: float, vertical: ti.i32):
        """Eq. 13: (1/γ)·dY/dt = −(P − F_y) when vertical, else Y moves at the prescribed vy_set;
        X moves at the prescribed vx."""
        s = self.s
        vy = vy_set
        if vertical:
            k = ti.max(s.ball_k[None], 0.0)
            w = s.ball_w[None]
            f0 = s.ball_f[None][1] + w * s.ball_v[None][1]
            vy = self.gamma * (f0 - load) / (1.0 + self.gamma * w + self.gamma * dt * k)
        s.ball_v[None] = ti.Vector([vx, vy])
        s.ball_x[None] += dt * s.ball_v[None]
        if ti.static(self.glue):
            for i in range(s.n):
                if s.attached[i] == 1:
                    s.x[i] = s.ball_x[None] + s.anchor[i]
                    s.v[i] = s.ball_v[None]

    @ti.kernel
    def kinetic_energy(self) -> float:
        s = self.s
        total = 0.0
        ti.loop_config(serialize=True)
        for i in range(s.n):
            total += 0.5 * self.m * s.v[i].norm_sqr()
        return total

    @ti.kernel
    def momentum(self) -> ti.types.vector(2, float):
        s = self.s
        total = ti.Vector([0.0, 0.0])
        ti.loop_config(serialize=True)
        for i in range(s.n):
            total += self.m * s.v[i]
        return total
