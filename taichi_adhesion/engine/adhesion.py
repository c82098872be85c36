"""The adhesion rule, Eqs. 11–12, applied once per step after the positions are updated.

Each automaton decides for itself (no cross-automaton writes): an attached one checks its
detachment criterion; a free one attaches when |r − R| ≤ δR_crit and |v − V_ball| ≤ δv_crit.
An automaton that detaches in a step cannot re-attach in the same step.
"""

import math

import taichi as ti

from ..params import ModelParams
from .state import State


@ti.data_oriented
class AdhesionRule:
    def __init__(self, params: ModelParams, state: State) -> None:
        a = params.adhesion
        self.s = state
        self.enabled = a.rule != "off"
        self.glue = a.rule == "glue"
        self.criterion = a.detach
        self.R = params.ball.R
        self.dR = a.dR_crit
        self.dv2 = a.dv_crit ** 2 if math.isfinite(a.dv_crit) else -1.0
        self.limit = a.f_crit / a.k  # stretch or displacement at which k·|Δr| = f_crit
        self.f_crit2 = a.f_crit ** 2

    @ti.func
    def should_detach(self, i):
        s = self.s
        res = False
        if ti.static(self.criterion == "stretch"):
            res = (s.x[i] - s.ball_x[None] - s.anchor[i]).norm_sqr() > self.limit ** 2
        elif ti.static(self.criterion == "displacement"):
            res = (s.x[i] - s.x_attach[i]).norm_sqr() > self.limit ** 2
        else:  # "force": the slab's force on the automaton (ball terms excluded)
            res = (s.f[i] - s.f_ball[i]).norm_sqr() > self.f_crit2
        return res

    @ti.kernel
    def apply(self) -> ti.i32:
        """Update attachments; return the number of attached automata."""
        s = self.s
        for i in range(s.n):
            if s.fixed[i] == 0:
                if s.attached[i] == 1:
                    if self.should_detach(i):
                        s.attached[i] = 0
                else:
                    dx = s.x[i] - s.ball_x[None]
                    close = ti.abs(dx.norm() - self.R) <= self.dR
                    slow = True
                    if ti.static(self.dv2 >= 0.0):
                        slow = (s.v[i] - s.ball_v[None]).norm_sqr() <= self.dv2
                    if close and slow:
                        s.attached[i] = 1
                        s.anchor[i] = dx
                        s.x_attach[i] = s.x[i]
                        if ti.static(self.glue):
                            s.v[i] = s.ball_v[None]
        count = 0
        for i in range(s.n):
            count += s.attached[i]
        return count
