"""The adhesion rule, Eqs. 11–12, applied once per step after the positions are updated.

Each automaton decides for itself (no cross-automaton writes): an attached one checks its
detachment criterion; a free one attaches when |r − R| ≤ δR_crit and |v − V_ball| ≤ δv_crit.
An automaton that detaches in a step cannot re-attach in the same step, nor for
``Adhesion.refractory`` time units after it (a per-automaton countdown). With
``Adhesion.spread`` > 0 each attachment draws its own threshold factor from a counter-based hash
(reproducible, independent of thread scheduling).

Detachment criteria (``Adhesion.detach``; Eq. 11's second factor θ(f_crit − …) read in six
ways): ``stretch`` (tether: k·|r − anchor|), ``displacement`` (k·|r − r_attach|, r_attach
the place at capture), ``origin`` (k·|r − r0|, r0 the automaton's starting place),
``force`` (|f|, f the slab's force on the automaton, the ball's Eqs. 6–7 excluded),
``shear`` (glue: f split along the outward normal n = (r − X)/|r − X| of the ball: released when
the tangential part exceeds f_shear or the tensile normal part f·n exceeds f_crit; compression
holds it) and ``tension`` (tether: the spring's outward normal force k·(r − X − anchor)·n).
With ``origin`` Eq. 11's product is read as one condition: a free automaton is captured only
where k·|r − r0| ≤ f_crit too, so that none is captured and released in alternate steps.

A tether's anchor may slide (``Adhesion.slip = "tangential"``): each step, before the detachment
test, the anchor moves along the ball so that the spring's tangential force is at most
q·f_shear, at a fixed distance from the ball's centre. With ``Adhesion.rearm = "leave"`` a
released automaton is disarmed until it has been farther than δR_crit from the ball surface.
A capture onto a surface anchor starts with a stretched spring; the energy so put in is summed per
member (``made``) for the energy balance of the run's guard (stability.py).

With ``Adhesion.kinetics = "bell"`` (docs/kinetics.md) a capture that passes every test above
binds only if an Exp(1) draw E is below k_on·dt, and a bond that no criterion releases unbinds
if E < k_off·exp(|f|/f_β)·dt, f the bond's force (``bond_force``): it survives a step with
probability exp(−k_off·e^(|f|/f_β)·dt) exactly. E = −ln(1 − u), u from Philox4x32-10 (philox.py)
with counter (automaton within its member, step) and key (seed, KINETICS_STREAM); an automaton
draws at most once per step (it is either bound or free).

Every event books the change of the automaton's own ball terms' energy in the energy ledger
(``ledger.py``, column ``events``): a capture, a release and a slip.
"""

import math

import taichi as ti

from ..params import ModelParams
from . import ledger, philox
from .arena import Arena, Values
from .state import State
from .structure import Structure


# The run-time values the rule reads (``AdhesionRule.v``), from ``configure``.
VALUES = ("R", "dR", "dv2", "limit", "slip_limit", "f_crit", "f_shear", "spread", "refractory",
          "k", "rest", "k_on", "k_off", "f_beta")
KINETICS_STREAM = 0x4B696E65
"""The second key word of the kinetics' draws ("Kine"): a stream apart from any other."""


@ti.data_oriented
class AdhesionRule:
    """The readings of ``structure`` are compiled in; thresholds and the rest of Adhesion's
    values are run-time values written by ``configure``. ``forces``: the ``Forces`` whose
    ``own_energy`` prices the events for the ledger."""

    def __init__(self, structure: Structure, state: State, arena: Arena, forces) -> None:
        st = structure
        self.state = state
        self.forces = forces
        self.enabled = st.rule != "off"
        self.glue = st.rule == "glue"
        self.criterion = st.detach
        self.on_surface = st.anchor == "surface"
        self.slip = st.slip == "tangential"
        self.rearm_on_leaving = st.rearm == "leave"
        self.bell = st.kinetics == "bell"
        self.v = Values(arena, state.real, VALUES)
        self.salt = arena.value(ti.u32)  # the hash's seed
        self.seed = arena.value(ti.u32)  # the kinetics' first key word

    def configure(self, params: ModelParams) -> list[tuple[object, float]]:
        """The run-time values' (field, number) pairs for ``Arena.write_values``."""
        a = params.adhesion
        # dv2 < 0: no velocity test (δv_crit = ∞).
        pairs = self.v.pairs(R=params.ball.R, dR=a.dR_crit,
                             dv2=a.dv_crit ** 2 if math.isfinite(a.dv_crit) else -1.0,
                             limit=a.f_crit / a.k,  # stretch at which k·|Δr| = f_crit
                             slip_limit=a.f_shear / a.k,  # tangential stretch at f_shear
                             f_crit=a.f_crit, f_shear=a.f_shear, spread=a.spread,
                             refractory=a.refractory, k=a.k, rest=a.rest, k_on=a.k_on,
                             k_off=a.k_off, f_beta=a.f_beta)
        return pairs + [(self.salt, (a.seed * 0x27D4EB2F + 0x165667B1) % 2**32),
                        (self.seed, a.seed)]

    @ti.func
    def uniform(self, i, k):
        """A reproducible number in [0, 1) from (seed, i, k): a 32-bit integer hash."""
        h = ti.cast(i, ti.u32) * ti.u32(0x9E3779B1) ^ (ti.cast(k, ti.u32) * ti.u32(0x85EBCA77)) \
            ^ self.salt[None]
        h ^= h >> 15
        h *= ti.u32(0x2C1B3C6D)
        h ^= h >> 12
        h *= ti.u32(0x297A2D39)
        h ^= h >> 15
        return ti.cast(h >> 8, ti.f64) / 16777216.0

    @ti.func
    def exponential(self, i, m, lo, hi) -> ti.f64:
        """The Exp(1) draw of automaton i of member m at the step of words (lo, hi): keyed on
        the index within the member, so that an ensemble's member draws as its run alone."""
        u = philox.uniform(ti.cast(i - m * self.state.per, ti.u32), lo, hi, ti.u32(0),
                           self.seed[None], ti.u32(KINETICS_STREAM))
        return -ti.log(1.0 - u)

    @ti.func
    def bond_force(self, i, m) -> ti.f64:
        """|f| of automaton i's bond: the tether's spring force k·|r − X − anchor|, or for glue
        the slab's force on it."""
        s = self.state
        f = 0.0
        if ti.static(self.glue):
            f = ti.cast(self.slab_force(i).norm(), ti.f64)
        else:
            f = ti.cast(self.v.k[None] * (s.x[i] - s.ball_x[m] - s.anchor[i]).norm(), ti.f64)
        return f

    @ti.func
    def unbinds(self, i, m, dt, lo, hi):
        """Bell's rupture: E < k_off·exp(|f|/f_β)·dt."""
        v = self.v
        rate = ti.cast(v.k_off[None], ti.f64) * ti.exp(self.bond_force(i, m)
                                                      / ti.cast(v.f_beta[None], ti.f64))
        return self.exponential(i, m, lo, hi) < rate * ti.cast(dt, ti.f64)

    @ti.func
    def binds(self, i, m, dt, lo, hi):
        """Binding at rate k_on: E < k_on·dt."""
        return self.exponential(i, m, lo, hi) < ti.cast(self.v.k_on[None] * dt, ti.f64)

    @ti.func
    def slab_force(self, i):
        """The slab's force on automaton i: its total less the ball's Eqs. 6–7 (0 if glued)."""
        return self.state.f[i] - self.state.f_ball[i]

    @ti.func
    def should_detach(self, i, m):
        s, v = self.state, self.v
        res = False
        q = s.factor[i]
        if ti.static(self.criterion == "stretch"):
            res = (s.x[i] - s.ball_x[m] - s.anchor[i]).norm_sqr() > (q * v.limit[None]) ** 2
        elif ti.static(self.criterion == "displacement"):
            res = (s.x[i] - s.x_attach[i]).norm_sqr() > (q * v.limit[None]) ** 2
        elif ti.static(self.criterion == "origin"):
            res = (s.x[i] - s.x_origin[i]).norm_sqr() > (q * v.limit[None]) ** 2
        elif ti.static(self.criterion == "tension"):
            # The spring's force on the automaton is −k·e, e = d − anchor: its inward pull is
            # k·(e·n), n = d/|d|; k·(e·d) > q·f_crit·|d| compares it without a division.
            d = s.x[i] - s.ball_x[m]
            e = d - s.anchor[i]
            res = v.k[None] * e.dot(d) > q * v.f_crit[None] * d.norm()
        elif ti.static(self.criterion == "shear"):
            # f = slab force, d = r − X = |d|·n: tangential |f − (f·n)n| = |f × d|/|d| and
            # normal f·n = f·d/|d|, compared as |f × d| > q·f_shear·|d| and f·d > q·f_crit·|d|
            # (no division; an automaton at the centre, d = 0, is never released).
            f = self.slab_force(i)
            d = s.x[i] - s.ball_x[m]
            r = d.norm()
            tangential = ti.abs(f[0] * d[1] - f[1] * d[0])
            res = tangential > q * v.f_shear[None] * r or f.dot(d) > q * v.f_crit[None] * r
        else:  # "force": the slab's force on the automaton (ball terms excluded)
            res = self.slab_force(i).norm_sqr() > (q * v.f_crit[None]) ** 2
        return res

    @ti.func
    def slide(self, i, m):
        """Turn automaton i's anchor about the ball's centre (its distance ρ kept) until the
        spring's tangential force k·|e_t| is at most q·f_shear, e = r − X − anchor: with n, t
        the normal and tangent at the automaton, e_t = −(anchor·t)·t, so the anchor is set to
        ρ·(cos φ·n + sin φ·t) with ρ·|sin φ| = q·f_shear/k on the side it was."""
        s = self.state
        d = s.x[i] - s.ball_x[m]
        r = d.norm()
        if r > 0.0:
            n = d / r
            t = ti.Vector([-n[1], n[0]])
            along = s.anchor[i].dot(t)
            limit = s.factor[i] * self.v.slip_limit[None]
            if ti.abs(along) > limit:
                rho = s.anchor[i].norm()
                sin = ti.min(limit / rho, 1.0) * (1.0 if along > 0 else -1.0)
                s.anchor[i] = rho * (ti.sqrt(1.0 - sin * sin) * n + sin * t)

    @ti.func
    def update(self, i, m, dt, lo, hi):
        """Attach or detach automaton i (not fixed) of member m for the current positions and
        that member's ball, at the end of a step of length dt, the step's index in the words
        (lo, hi)."""
        s, v = self.state, self.v
        if s.attached[i] == 1:
            before = self.forces.own_energy(i)
            if ti.static(self.slip):
                self.slide(i, m)
            release = self.should_detach(i, m)
            if ti.static(self.bell):
                if not release:
                    release = self.unbinds(i, m, dt, lo, hi)
            if release:
                s.attached[i] = 0
                s.wait[i] = v.refractory[None]  # 0 (the default): free from the next step
                if ti.static(self.rearm_on_leaving):
                    s.armed[i] = 0
            ledger.book(s, i, ledger.EVENTS, self.forces.own_energy(i) - before)
        elif s.wait[i] > 0:
            s.wait[i] = s.wait[i] - dt  # plain stores (integrate.py)
        else:
            dx = s.x[i] - s.ball_x[m]
            r = dx.norm()
            close = ti.abs(r - v.R[None]) <= v.dR[None]
            armed = True
            if ti.static(self.rearm_on_leaving):
                if not close:
                    s.armed[i] = 1
                armed = s.armed[i] == 1
            slow = True
            dv2 = v.dv2[None]
            if dv2 >= 0.0:
                slow = (s.v[i] - s.ball_v[m]).norm_sqr() <= dv2
            near_origin = True
            if ti.static(self.criterion == "origin"):
                # Eq. 11 as one condition: both of its factors hold for a captured automaton.
                near_origin = (s.x[i] - s.x_origin[i]).norm_sqr() <= v.limit[None] ** 2
            capture = close and slow and armed and near_origin
            if ti.static(self.bell):
                if capture:
                    capture = self.binds(i, m, dt, lo, hi)
            if capture:
                before = self.forces.own_energy(i)
                s.attached[i] = 1
                s.anchor[i] = dx
                if ti.static(self.on_surface):
                    s.anchor[i] = dx * ((v.R[None] + v.rest[None]) / r)
                    s.made[m] += 0.5 * v.k[None] * (dx - s.anchor[i]).norm_sqr()
                s.x_attach[i] = s.x[i]
                spread = v.spread[None]
                if spread > 0:
                    # Hashed on the index within the member: an ensemble's member draws as its
                    # run alone.
                    u = self.uniform(i - m * s.per, s.captures[i])
                    s.factor[i] = (2.0 * spread) * u + (1.0 - spread)  # 1 + spread·(2u − 1)
                s.captures[i] = s.captures[i] + 1
                if ti.static(self.glue):
                    s.v[i] = s.ball_v[m]
                ledger.book(s, i, ledger.EVENTS, self.forces.own_energy(i) - before)
