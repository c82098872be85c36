"""FIRE energy minimisation (Bitzek et al., PRL 97, 170201, 2006) of the free automata.

Used to build the initial slab at mechanical equilibrium before the paper's protocol starts
(the published relaxation window t ∈ [0, 2] is far too short for the slab; docs/model.md).
"""

from dataclasses import dataclass

import taichi as ti

from .arena import Arena
from .state import State


@dataclass(frozen=True)
class MinimiseResult:
    converged: bool
    steps: int
    max_force: float
    energy: float


@ti.data_oriented
class Fire:
    N_MIN, F_INC, F_DEC, ALPHA0, F_ALPHA = 5, 1.1, 0.5, 0.1, 0.99

    def __init__(self, state: State, inv_mass, arena: Arena) -> None:
        """inv_mass: the 0-D field of 1/m (the integrator's run-time value)."""
        self.state = state
        self.inv_mass = inv_mass
        self.sums = arena.field(ti.f64, 4, scratch=True)  # [F·v, |v|², |F|², max |F|²]

    @ti.kernel
    def measure(self):
        s = self.state
        for k in range(4):
            self.sums[k] = 0.0
        ti.loop_config(serialize=True)
        for i in range(s.n):
            if s.fixed[i] == 0:
                f, v = s.f[i], s.v[i]
                self.sums[0] += f.dot(v)
                self.sums[1] += v.norm_sqr()
                self.sums[2] += f.norm_sqr()
                self.sums[3] = ti.max(self.sums[3], f.norm_sqr())

    @ti.kernel
    def mix(self, alpha: float, ratio: float):
        """v ← (1 − α)·v + α·|v|/|F|·F."""
        s = self.state
        for i in range(s.n):
            if s.fixed[i] == 0:
                s.v[i] = (1.0 - alpha) * s.v[i] + alpha * ratio * s.f[i]

    @ti.kernel
    def stop(self):
        for i in range(self.state.n):
            self.state.v[i] = ti.Vector([0.0, 0.0])

    @ti.kernel
    def md_step(self, dt: float):
        """Semi-implicit Euler: v += F/m·dt, x += v·dt."""
        s = self.state
        for i in range(s.n):
            if s.fixed[i] == 0:
                s.v[i] += dt * self.inv_mass[None] * s.f[i]
                s.x[i] += dt * s.v[i]

    def run(self, evaluate, energy, dt0: float, ftol: float, max_steps: int,
            progress=None) -> MinimiseResult:
        """Minimise until max |F| < ftol. ``evaluate()`` refreshes forces (rebuilding neighbour
        lists as needed); ``energy()`` returns the potential energy."""
        dt, dt_max, alpha, n_pos = dt0, 10.0 * dt0, self.ALPHA0, 0
        self.stop()
        evaluate()
        for step in range(max_steps):
            self.measure()
            power, v2, f2, fmax2 = (float(self.sums[k]) for k in range(4))
            if fmax2 < ftol * ftol:
                return MinimiseResult(True, step, fmax2 ** 0.5, energy())
            if power > 0.0:
                self.mix(alpha, (v2 / f2) ** 0.5 if f2 > 0 else 0.0)
                n_pos += 1
                if n_pos > self.N_MIN:
                    dt = min(dt * self.F_INC, dt_max)
                    alpha *= self.F_ALPHA
            else:
                n_pos = 0
                dt *= self.F_DEC
                alpha = self.ALPHA0
                self.stop()
            self.md_step(dt)
            evaluate()
            if progress is not None and step % 500 == 0:
                progress(step, fmax2 ** 0.5)
        self.measure()
        fmax = float(self.sums[3]) ** 0.5
        return MinimiseResult(fmax < ftol, max_steps, fmax, energy())
