"""Force and energy kernels. Every kernel is a gather: automaton i sums the forces on itself,
so the hot path needs no float atomics. Terms are selected by a run-time bit mask
(see ``terms.py``); a term that is off costs one branch.
"""

import math

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS
from ..params import ModelParams
from . import potentials as pot
from .arena import Arena
from .grid import CellGrid
from .pm import ParticleMesh
from .state import State
from .tables import RadialTable
from ..terms import ATT, BALL_ADH, BALL_REP, BONDS, DISS, PLATE, REP, TETHER


@ti.data_oriented
class Forces:
    """Evaluates Eqs. 2, 4, 5 (or Hooke), 6, 7, 9 and the tether spring on a ``State``."""

    def __init__(self, params: ModelParams, state: State, grid: CellGrid, skin: float,
                 arena: Arena, deterministic: bool = True) -> None:
        p = params
        self.state, self.grid = state, grid
        self.C, self.c = p.pair.C, p.pair.c
        self.D, self.d = p.pair.D, p.pair.d
        self.rc_rep2 = p.pair.repulsion_cutoff ** 2
        self.rc_att2 = p.pair.attraction_cutoff ** 2
        self.direct_attraction = p.pair.attraction == "direct"
        self.member_energy = arena.field(ti.f64, state.members, scratch=True)
        self.pm = None
        self.pm_attraction = p.pair.attraction == "pm"
        if self.pm_attraction:
            self.pm = ParticleMesh(state, grid.lo, grid.hi, p.pair.d, p.pair.pm_spacing,
                                   state.real, deterministic, arena)
        # Cells to search for the direct attraction: automata move < skin/2 since binning.
        self.att_reach = int(math.ceil((p.pair.attraction_cutoff + skin) / grid.cell))
        self.rc_rep, self.rc_att = p.pair.repulsion_cutoff, p.pair.attraction_cutoff
        self.rep_uc, self.rep_fc = pot.gaussian_cut(p.pair.C, p.pair.c, self.rc_rep)
        self.att_uc, self.att_fc = pot.gaussian_cut(-p.pair.D, p.pair.d, self.rc_att)
        self.plate_C, self.plate_c = p.plate.C, p.plate.c
        self.harmonic = p.bonds.model == "harmonic"
        self.K0, self.a, self.R0 = p.bonds.K0, p.bonds.a, p.bonds.R0
        b = p.ball
        self.R, self.U0rep, self.Rrep, self.U0adh, self.Radh = b.R, b.U0rep, b.Rrep, b.U0adh, b.Radh
        self.ball_cut = b.cutoff
        self.brep_uc, self.brep_fc = pot.ball_repulsion_cut(b.U0rep, b.Rrep, b.cutoff)
        self.badh_uc, self.badh_fc = pot.ball_adhesion_cut(b.U0adh, b.Radh, b.cutoff)
        self.glue = p.adhesion.rule == "glue"
        self.tether = p.adhesion.rule == "tether"
        self.k = p.adhesion.k
        # Adhesion.contact = "replaced": a tethered automaton's bond stands in for Eqs. 6–7.
        self.bond_replaces = self.tether and p.adhesion.contact == "replaced"
        self.eta, self.cv = p.dissipation.eta, p.dissipation.cv
        self.rc_diss2 = p.dissipation.cutoff ** 2
        dissipative = p.dissipation.eta > 0
        # Numerics.gaussian_table > 0: the Eq. 9 weight w = exp(−r²/cv²) and the Eq. 2
        # repulsion's shifted-force factor (the force is factor·(x_i − x_j)) from tables in r²,
        # each 0 from its cutoff on (tables.py). The factor's shift term −U′(rc)/r is read at
        # r ≥ rc/√M (0.023 at the defaults; closer pairs do not occur in a lattice of spacing 1).
        m = p.numerics.gaussian_table
        self.weight_table = self.rep_table = None
        if m and dissipative:
            cv2 = p.dissipation.cv ** 2
            self.weight_table = RadialTable(lambda u: np.exp(-u / cv2), self.rc_diss2, m,
                                            state.real, state.np_dtype, arena)
        if m and self.rc_rep2 > 0:
            C, c2, fc, u1 = p.pair.C, p.pair.c ** 2, self.rep_fc, self.rc_rep2 / m
            self.rep_table = RadialTable(
                lambda u: 2.0 * C / c2 * np.exp(-u / c2) - fc / np.sqrt(np.maximum(u, u1)),
                self.rc_rep2, m, state.real, state.np_dtype, arena)
        self.weight_tabulated = self.weight_table is not None
        self.rep_tabulated = self.rep_table is not None
        # Without the tables: the repulsion exp(−r²/c²) is w^k when k = (cv/c)² is a small
        # integer and the repulsion lies inside the dissipation cutoff (one exponential per pair).
        inside = dissipative and p.pair.repulsion_cutoff <= p.dissipation.cutoff
        self.rep_power = pot.exp_power(p.dissipation.cv, p.pair.c) if inside else 0

    @ti.func
    def glued(self, i):
        """1 if automaton i moves rigidly with the ball (rule "glue"), else 0."""
        res = 0
        if ti.static(self.glue):
            res = self.state.attached[i]
        return res

    @ti.func
    def weight(self, r2):
        """The Eq. 9 weight exp(−r²/cv²) at r² inside the dissipation cutoff; from the table when
        there is one (then 0 at r² ≥ rc²)."""
        w = 0.0
        if ti.static(self.weight_tabulated):
            w = self.weight_table.at(r2)
        else:
            w = ti.exp(-r2 / (self.cv * self.cv))
        return w

    @ti.func
    def drag_reaches(self, r2):
        """True if the pair at r² may feel the dissipation (always with the table: its weight
        is 0 beyond the cutoff, so no branch is needed)."""
        res = True
        if ti.static(not self.weight_tabulated):
            res = r2 < self.rc_diss2
        return res

    @ti.func
    def drag(self, vi, j, r2):
        """Eq. 9 force on an automaton moving at vi from automaton j at r² < rc², and the
        weight w = exp(−r²/cv²) it used."""
        w = self.weight(r2)
        return -self.eta * w * (vi - self.state.v[j]), w

    @ti.func
    def short_range(self, i, mask: ti.i32, energy: ti.template()):
        """Eq. 2 repulsion and Eq. 9 dissipation over the neighbour list: (force, energy; 0
        unless ``energy``, a compile-time flag: the force kernels skip it).
        Only the list's near part can hold pairs within the repulsion cutoff."""
        s = self.state
        xi, vi = s.x[i], s.v[i]
        fi = ti.Vector([0.0, 0.0])
        ei = 0.0
        if mask & DISS:
            for k in range(self.grid.nbr_near[i], self.grid.nbr_count[i]):
                j = self.grid.nbr[i, k]
                r2 = (xi - s.x[j]).norm_sqr()
                if self.drag_reaches(r2):
                    df, _ = self.drag(vi, j, r2)
                    fi += df
        for k in range(self.grid.nbr_near[i]):
            j = self.grid.nbr[i, k]
            dx = xi - s.x[j]
            r2 = dx.norm_sqr()
            w = 0.0
            if (mask & DISS) and self.drag_reaches(r2):
                df, w = self.drag(vi, j, r2)
                fi += df
            if mask & REP:
                if ti.static(self.rep_tabulated):
                    fi += self.rep_table.at(r2) * dx  # 0 beyond the cutoff: no branch
                    if ti.static(energy):
                        if r2 < self.rc_rep2:
                            e, _ = pot.gaussian(r2, self.C, self.c, self.rc_rep, self.rep_uc,
                                                self.rep_fc)
                            ei += 0.5 * e
                elif r2 < self.rc_rep2:
                    g = 0.0
                    if ti.static(self.rep_power > 0):
                        if not (mask & DISS):  # else the drag has computed w
                            w = self.weight(r2)
                        g = self.C * pot.int_power(w, self.rep_power)
                    else:
                        g = self.C * ti.exp(-r2 / (self.c * self.c))
                    e, gfac = pot.gaussian_from(g, r2, self.c, self.rc_rep, self.rep_uc,
                                                self.rep_fc)
                    fi += gfac * dx
                    ei += 0.5 * e
        return fi, ei

    @ti.func
    def attraction(self, i):
        """Eq. 2 attraction −D·exp(−(r/d)²) by direct summation over cells within reach."""
        s, g = self.state, self.grid
        xi = s.x[i]
        fi = ti.Vector([0.0, 0.0])
        ei = 0.0
        cx, cy = g.cell_coords(xi)
        for oy in range(-self.att_reach, self.att_reach + 1):
            ccy = cy + oy
            if 0 <= ccy < g.ncy:  # a row of cells is contiguous in the sorted order
                c0 = g.base(i) + ccy * g.ncx + ti.max(cx - self.att_reach, 0)
                c1 = g.base(i) + ccy * g.ncx + ti.min(cx + self.att_reach, g.ncx - 1)
                for q in range(g.cell_start[c0], g.cell_start[c1] + g.cell_count[c1]):
                    j = g.sorted[q]
                    dx = xi - s.x[j]
                    r2 = dx.norm_sqr()
                    if j != i and r2 < self.rc_att2:
                        e, gfac = pot.gaussian(r2, -self.D, self.d, self.rc_att,
                                               self.att_uc, self.att_fc)
                        fi += gfac * dx
                        ei += 0.5 * e
        return fi, ei

    @ti.func
    def bonds(self, i):
        s = self.state
        xi = s.x[i]
        fi = ti.Vector([0.0, 0.0])
        ei = 0.0
        for b in ti.static(range(MAX_BONDS)):
            j = s.bonds[i, b]
            if j >= 0:
                dx = xi - s.x[j]
                r = dx.norm()
                e, gfac = 0.0, 0.0
                if ti.static(self.harmonic):
                    e, gfac = pot.bond_harmonic(r, self.K0, self.a)
                else:
                    e, gfac = pot.bond_eq5(r, self.K0, self.a, self.R0)
                fi += gfac * dx
                ei += 0.5 * e
        return fi, ei

    @ti.func
    def bond_holds(self, i):
        """True if automaton i's tether replaces Eqs. 6–7 on it (Adhesion.contact)."""
        res = False
        if ti.static(self.bond_replaces):
            res = self.state.attached[i] == 1
        return res

    @ti.func
    def ball_terms(self, i, mask: ti.i32):
        """Eqs. 6, 7 and the tether spring on a non-glued automaton: (force, energy)."""
        s = self.state
        dx = s.x[i] - s.ball_x[s.member(i)]
        fi = ti.Vector([0.0, 0.0])
        ei = 0.0
        if (mask & (BALL_REP | BALL_ADH)) and not self.bond_holds(i):
            r = dx.norm()
            sep = r - self.R
            if sep < self.ball_cut:
                n = dx / r
                if mask & BALL_REP:
                    e, fr = pot.ball_repulsion(sep, self.U0rep, self.Rrep, self.ball_cut,
                                               self.brep_uc, self.brep_fc)
                    fi += fr * n
                    ei += e
                if mask & BALL_ADH:
                    e, fa = pot.ball_adhesion(sep, self.U0adh, self.Radh, self.ball_cut,
                                              self.badh_uc, self.badh_fc)
                    fi += fa * n
                    ei += e
        if ti.static(self.tether):
            if (mask & TETHER) and s.attached[i] == 1:
                stretch = dx - s.anchor[i]
                fi -= self.k * stretch
                ei += 0.5 * self.k * stretch.norm_sqr()
        return fi, ei

    @ti.func
    def automaton(self, i, mask: ti.i32, energy: ti.template()):
        """Total (slab force, ball force, energy) on automaton i for the terms in mask; the
        short-range energy only if ``energy`` (compile time)."""
        s = self.state
        f_slab = ti.Vector([0.0, 0.0])
        f_ball = ti.Vector([0.0, 0.0])
        e = 0.0
        if mask & (REP | DISS):
            df, de = self.short_range(i, mask, energy)
            f_slab += df
            e += de
        if ti.static(self.direct_attraction):
            if mask & ATT:
                df, de = self.attraction(i)
                f_slab += df
                e += de
        if ti.static(self.pm_attraction):
            if mask & ATT:
                f_slab += self.D * self.pm.gradient(s.x[i], s.member(i))
                if ti.static(energy):
                    e -= 0.5 * self.D * (self.pm.potential(s.x[i], s.member(i)) - 1.0)
        if mask & PLATE:
            ep, fy = pot.plate(s.x[i][1], self.plate_C, self.plate_c)
            f_slab[1] += fy
            e += ep
        if mask & BONDS:
            df, de = self.bonds(i)
            f_slab += df
            e += de
        if self.glued(i) == 0:
            f_ball, de = self.ball_terms(i, mask)
            e += de
        return f_slab, f_ball, e

    @ti.func
    def pair_hessian_yy(self, dx, dudr, d2udr2):
        """yy component of the Hessian of a radial pair potential with U′ = dudr, U″ = d2udr2."""
        r = dx.norm()
        ny2 = dx[1] * dx[1] / (r * r)
        return d2udr2 * ny2 + dudr / r * (1.0 - ny2)

    @ti.kernel
    def ball_jacobian(self, mask: ti.i32):
        """K = −∂F_y/∂Y (automata held, glued ones carried) and W = −∂F_y/∂V_y (the dissipation
        the glued automata feel) of the slab's force on the ball, for the implicit ball step."""
        for m in range(self.state.members):
            self.jacobian(mask, m)

    @ti.func
    def jacobian(self, mask: ti.i32, m):
        """``ball_jacobian``'s body for member m, serial (a fixed summation order)."""
        s = self.state
        K = 0.0
        W = 0.0
        for i in range(m * s.per, (m + 1) * s.per):
            if self.glued(i) == 1:
                xi = s.x[i]
                if mask & (REP | DISS):
                    for q in range(self.grid.nbr_count[i]):
                        j = self.grid.nbr[i, q]
                        if self.glued(j) == 0:
                            dx = xi - s.x[j]
                            r2 = dx.norm_sqr()
                            if (mask & REP) and r2 < self.rc_rep2:
                                d1, d2 = pot.gaussian_curvature(r2, self.C, self.c, self.rep_fc)
                                K += self.pair_hessian_yy(dx, d1, d2)
                            if (mask & DISS) and r2 < self.rc_diss2:
                                W += self.eta * self.weight(r2)
                if ti.static(self.harmonic):
                    if mask & BONDS:
                        for b in ti.static(range(MAX_BONDS)):
                            j = s.bonds[i, b]
                            if j >= 0:
                                if self.glued(j) == 0:
                                    dx = xi - s.x[j]
                                    d1, d2 = pot.bond_harmonic_curvature(dx.norm(), self.K0, self.a)
                                    K += self.pair_hessian_yy(dx, d1, d2)
                if mask & PLATE:
                    _, d2 = pot.plate_curvature(xi[1], self.plate_C, self.plate_c)
                    K += d2
            else:
                dx = s.x[i] - s.ball_x[m]
                r = dx.norm()
                sep = r - self.R
                if sep < self.ball_cut and not self.bond_holds(i):
                    ny2 = dx[1] * dx[1] / (r * r)
                    d1, d2 = 0.0, 0.0
                    if mask & BALL_REP:
                        u1, u2 = pot.ball_repulsion_curvature(sep, self.U0rep, self.Rrep,
                                                              self.brep_fc)
                        d1 += u1
                        d2 += u2
                    if mask & BALL_ADH:
                        u1, u2 = pot.ball_adhesion_curvature(sep, self.U0adh, self.Radh,
                                                             self.badh_fc)
                        d1 += u1
                        d2 += u2
                    K += d2 * ny2 + d1 / r * (1.0 - ny2)
                if ti.static(self.tether):
                    if (mask & TETHER) and s.attached[i] == 1:
                        K += self.k
        s.ball_k[m] = K
        s.ball_w[m] = W

    def evaluate(self, mask: int, jacobian: bool = True) -> None:
        """Forces on every automaton and the force of the slab on the ball (Eqs. 13, 14);
        jacobian: also the ball's K and W (``ball_jacobian``) at the new positions."""
        if self.pm is not None and mask & ATT:
            self.pm.prepare(energy=False)
        self._evaluate(mask, int(jacobian))

    def potential_energy(self, mask: int) -> np.ndarray:
        """Potential energy of the terms in mask (each pair counted once), per member."""
        if self.pm is not None and mask & ATT:
            self.pm.prepare(energy=True)
        self._potential_energy(mask)
        return self.member_energy.to_numpy().astype(np.float64)

    @ti.kernel
    def _evaluate(self, mask: ti.i32, jacobian: ti.i32):
        """Forces on every automaton and the force of the slab on the ball (Eqs. 13, 14)."""
        s = self.state
        for i in range(s.n):
            f_slab, f_ball, _ = self.automaton(i, mask, False)
            s.f[i] = f_slab + f_ball
            s.f_ball[i] = f_ball
        # Serial reduction per member (members in parallel): the same summation order on
        # every run, and in a member as in its run alone.
        for m in range(s.members):
            total = ti.Vector([0.0, 0.0])
            for i in range(m * s.per, (m + 1) * s.per):
                if self.glued(i) == 1:
                    total += s.f[i]
                else:
                    total -= s.f_ball[i]
            s.ball_f[m] = total
            if jacobian:
                self.jacobian(mask, m)

    @ti.kernel
    def _potential_energy(self, mask: ti.i32):
        s = self.state
        for i in range(s.n):
            _, _, e = self.automaton(i, mask, True)
            s.energy[i] = e
        for m in range(s.members):  # serial per member
            total = 0.0
            for i in range(m * s.per, (m + 1) * s.per):
                total += s.energy[i]
            self.member_energy[m] = total
