"""The adhesion rule, Eqs. 11–12, applied once per step after the positions are updated.

Each automaton decides for itself (no cross-automaton writes): an attached one checks its
detachment criterion; a free one attaches when |r − R| ≤ δR_crit and |v − V_ball| ≤ δv_crit.
An automaton that detaches in a step cannot re-attach in the same step, nor for
``Adhesion.refractory`` time units after it (a per-automaton countdown). With
``Adhesion.spread`` > 0 each attachment draws its own threshold factor from a counter-based hash
(reproducible, independent of thread scheduling).

Detachment criteria (``Adhesion.detach``; Eq. 11's second factor θ(f_crit − …) read in four
ways): ``stretch`` (tether: k·|r − anchor|), ``displacement`` (glue: k·|r − r_attach|),
``force`` (glue: |f|, f the slab's force on the automaton, the ball's Eqs. 6–7 excluded) and
``shear`` (glue: f split along the outward normal n = (r − X)/|r − X| of the ball: released when
the tangential part exceeds f_shear or the tensile normal part f·n exceeds f_crit; compression
holds it).
"""

import math

import taichi as ti

from ..params import ModelParams
from .arena import Arena
from .state import State


@ti.data_oriented
class AdhesionRule:
    def __init__(self, params: ModelParams, state: State, arena: Arena) -> None:
        a = params.adhesion
        self.s = state
        self.enabled = a.rule != "off"
        self.glue = a.rule == "glue"
        self.criterion = a.detach
        self.R = params.ball.R
        self.dR = a.dR_crit
        self.dv2 = a.dv_crit ** 2 if math.isfinite(a.dv_crit) else -1.0
        self.limit = a.f_crit / a.k  # stretch or displacement at which k·|Δr| = f_crit
        self.f_crit = a.f_crit
        self.f_shear = a.f_shear
        self.spread = a.spread
        self.salt = (a.seed * 0x27D4EB2F + 0x165667B1) % 2**32
        # This attachment's threshold factor, and the attachments so far (the hash counter).
        self.factor = arena.field(state.real, state.n, init=1.0)
        self.count = arena.field(ti.i32, state.n)
        self.refractory = a.refractory
        self.wait = arena.field(state.real, state.n)    # time left before it may attach again

    @ti.func
    def uniform(self, i, k):
        """A reproducible number in [0, 1) from (seed, i, k): a 32-bit integer hash."""
        h = ti.cast(i, ti.u32) * ti.u32(0x9E3779B1) ^ (ti.cast(k, ti.u32) * ti.u32(0x85EBCA77)) \
            ^ ti.u32(self.salt)
        h ^= h >> 15
        h *= ti.u32(0x2C1B3C6D)
        h ^= h >> 12
        h *= ti.u32(0x297A2D39)
        h ^= h >> 15
        return ti.cast(h >> 8, ti.f64) / 16777216.0

    @ti.func
    def slab_force(self, i):
        """The slab's force on automaton i: its total less the ball's Eqs. 6–7 (0 if glued)."""
        return self.s.f[i] - self.s.f_ball[i]

    @ti.func
    def should_detach(self, i, m):
        s = self.s
        res = False
        q = self.factor[i]
        if ti.static(self.criterion == "stretch"):
            res = (s.x[i] - s.ball_x[m] - s.anchor[i]).norm_sqr() > (q * self.limit) ** 2
        elif ti.static(self.criterion == "displacement"):
            res = (s.x[i] - s.x_attach[i]).norm_sqr() > (q * self.limit) ** 2
        elif ti.static(self.criterion == "shear"):
            # f = slab force, d = r − X = |d|·n: tangential |f − (f·n)n| = |f × d|/|d| and
            # normal f·n = f·d/|d|, compared as |f × d| > q·f_shear·|d| and f·d > q·f_crit·|d|
            # (no division; an automaton at the centre, d = 0, is never released).
            f = self.slab_force(i)
            d = s.x[i] - s.ball_x[m]
            r = d.norm()
            tangential = ti.abs(f[0] * d[1] - f[1] * d[0])
            res = tangential > q * self.f_shear * r or f.dot(d) > q * self.f_crit * r
        else:  # "force": the slab's force on the automaton (ball terms excluded)
            res = self.slab_force(i).norm_sqr() > (q * self.f_crit) ** 2
        return res

    @ti.func
    def update(self, i, m, dt):
        """Attach or detach automaton i (not fixed) of member m for the current positions and
        that member's ball, at the end of a step of length dt."""
        s = self.s
        if s.attached[i] == 1:
            if self.should_detach(i, m):
                s.attached[i] = 0
                if ti.static(self.refractory > 0):
                    self.wait[i] = self.refractory
        elif ti.static(self.refractory > 0) and self.wait[i] > 0:
            self.wait[i] = self.wait[i] - dt  # plain stores (integrate.py)
        else:
            dx = s.x[i] - s.ball_x[m]
            close = ti.abs(dx.norm() - self.R) <= self.dR
            slow = True
            if ti.static(self.dv2 >= 0.0):
                slow = (s.v[i] - s.ball_v[m]).norm_sqr() <= self.dv2
            if close and slow:
                s.attached[i] = 1
                s.anchor[i] = dx
                s.x_attach[i] = s.x[i]
                if ti.static(self.spread > 0):
                    # Hashed on the index within the member: an ensemble's member draws as its
                    # run alone.
                    u = self.uniform(i - m * s.per, self.count[i])
                    self.factor[i] = 1.0 + self.spread * (2.0 * u - 1.0)
                self.count[i] = self.count[i] + 1
                if ti.static(self.glue):
                    s.v[i] = s.ball_v[m]
