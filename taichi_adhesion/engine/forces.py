"""Force and energy kernels. Every kernel is a gather: automaton i sums the forces on itself,
so the hot path needs no float atomics. Terms are selected by a run-time bit mask
(see ``terms.py``); a term that is off costs one branch.
"""

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS
from ..params import ModelParams
from . import ledger
from . import potentials as pot
from .arena import Arena, Values
from .grid import CellGrid
from .pm import ParticleMesh
from .state import State
from .structure import Structure
from .tables import RadialTable
from ..terms import ATT, BALL_ADH, BALL_REP, BONDS, DISS, PLATE, REP, TERMS, TETHER

# Each term's row in the per-term forces of ``Forces.automaton`` (the ledger's columns).
(ROW_REP, ROW_ATT, ROW_PLATE, ROW_BONDS, ROW_BALL_REP, ROW_BALL_ADH, ROW_TETHER, ROW_DISS) = (
    TERMS.index(t) for t in ("repulsion", "attraction", "plate", "bonds", "ball_repulsion",
                             "ball_adhesion", "tether", "dissipation"))
N_TERMS = len(TERMS)


# The run-time values the force kernels read (``Forces.v``), from ``configure``.
# Widths enter as reciprocals (potentials.py); shift = U(rc) + rc·f_c of a shifted-force term.
VALUES = ("C", "inv_c2", "rc_rep2", "rep_shift", "rep_fc",              # Eq. 2 repulsion
          "D", "inv_d2", "rc_att2", "att_shift", "att_fc",              # Eq. 2 attraction
          "plate_C", "plate_inv_c",                                     # Eq. 4
          "K0", "a", "Ka", "inv_a2", "inv_R02",                         # Eq. 5 / Hooke
          "R", "U0rep", "inv_Rrep", "U0adh", "inv_Radh2", "adh_scale",  # Eqs. 6-7
          "ball_cut",
          "brep_uc", "brep_fc", "badh_uc", "badh_fc",
          "k",                                                          # the tether
          "eta", "inv_cv2", "rc_diss2")                                 # Eq. 9


@ti.data_oriented
class Forces:
    """Evaluates Eqs. 2, 4, 5 (or Hooke), 6, 7, 9 and the tether spring on a ``State``; the
    readings and shapes of ``structure`` are compiled in, every parameter value is a run-time
    value written by ``configure``."""

    def __init__(self, structure: Structure, state: State, grid: CellGrid, arena: Arena,
                 deterministic: bool = True) -> None:
        st = structure
        self.state, self.grid = state, grid
        self.v = Values(arena, state.real, VALUES)
        self.direct_attraction = st.attraction == "direct"
        self.member_energy = arena.field(ti.f64, state.members, scratch=True)
        self.mask = arena.field(ti.i32, scratch=True)  # the last evaluation's terms (own_energy)
        # Each member's ledger, column by column (ledger.COLUMNS), by ``ledger_totals``.
        self.ledger_sum = arena.field(ti.f64, (state.members, len(ledger.COLUMNS)),
                                      scratch=True)
        self.pm = None
        self.pm_attraction = st.attraction == "pm"
        if self.pm_attraction:
            self.pm = ParticleMesh(state, grid.lo, grid.hi, st.pm_spacing, st.pm_taps,
                                   state.real, deterministic, arena)
        self.att_reach = st.att_reach
        self.harmonic = st.bonds == "harmonic"
        self.glue = st.rule == "glue"
        self.tether = st.rule == "tether"
        # Adhesion.contact = "replaced": a tethered automaton's bond stands in for Eqs. 6–7.
        self.bond_replaces = self.tether and st.contact == "replaced"
        # Numerics.gaussian_table > 0: the Eq. 9 weight w = exp(−r²/cv²) and the Eq. 2
        # repulsion's shifted-force factor (the force is factor·(x_i − x_j)) from tables in r²,
        # each 0 from its cutoff on (tables.py). The factor's shift term −U′(rc)/r is read at
        # r ≥ rc/√M (0.023 at the defaults; closer pairs do not occur in a lattice of spacing 1).
        m = st.table
        self.weight_table = self.rep_table = None
        if m and st.dissipative:
            self.weight_table = RadialTable(m, state.real, state.np_dtype, arena)
        if m:
            self.rep_table = RadialTable(m, state.real, state.np_dtype, arena)
        self.weight_tabulated = self.weight_table is not None
        self.rep_tabulated = self.rep_table is not None
        # Without the tables: the repulsion exp(−r²/c²) is w^k when k = (cv/c)² is a small
        # integer and the repulsion lies inside the dissipation cutoff (one exponential per pair).
        self.rep_power = st.rep_power

    def configure(self, params: ModelParams) -> list[tuple[object, float]]:
        """Write the tables and the mesh kernel of ``params``; returns the run-time values'
        (field, number) pairs for ``Arena.write_values``."""
        p, b = params, params.ball
        rc_rep, rc_att = p.pair.repulsion_cutoff, p.pair.attraction_cutoff
        rep_uc, rep_fc = pot.gaussian_cut(p.pair.C, p.pair.c, rc_rep)
        att_uc, att_fc = pot.gaussian_cut(-p.pair.D, p.pair.d, rc_att)
        brep_uc, brep_fc = pot.ball_repulsion_cut(b.U0rep, b.Rrep, b.cutoff)
        badh_uc, badh_fc = pot.ball_adhesion_cut(b.U0adh, b.Radh, b.cutoff)
        rc_diss2 = p.dissipation.cutoff ** 2
        K0, a = p.bonds.K0, p.bonds.a
        inv_Radh2 = 1.0 / (b.Radh * b.Radh)
        pairs = self.v.pairs(
            C=p.pair.C, inv_c2=1.0 / (p.pair.c * p.pair.c), rc_rep2=rc_rep ** 2,
            rep_shift=rep_uc + rc_rep * rep_fc, rep_fc=rep_fc,
            D=p.pair.D, inv_d2=1.0 / (p.pair.d * p.pair.d), rc_att2=rc_att ** 2,
            att_shift=att_uc + rc_att * att_fc, att_fc=att_fc,
            plate_C=p.plate.C, plate_inv_c=1.0 / p.plate.c,
            K0=K0, a=a, Ka=K0 * a, inv_a2=1.0 / (a * a), inv_R02=1.0 / (p.bonds.R0 * p.bonds.R0),
            R=b.R, U0rep=b.U0rep, inv_Rrep=1.0 / b.Rrep, U0adh=b.U0adh,
            inv_Radh2=inv_Radh2, adh_scale=2.0 * b.U0adh * inv_Radh2,
            ball_cut=b.cutoff, brep_uc=brep_uc,
            brep_fc=brep_fc, badh_uc=badh_uc, badh_fc=badh_fc, k=p.adhesion.k,
            eta=p.dissipation.eta, inv_cv2=1.0 / (p.dissipation.cv * p.dissipation.cv),
            rc_diss2=rc_diss2)
        m = p.numerics.gaussian_table
        if self.weight_table is not None:
            cv2 = p.dissipation.cv ** 2
            pairs.append(self.weight_table.write(lambda u: np.exp(-u / cv2), rc_diss2))
        if self.rep_table is not None:
            C, c2, u1 = p.pair.C, p.pair.c ** 2, rc_rep ** 2 / m
            pairs.append(self.rep_table.write(
                lambda u: 2.0 * C / c2 * np.exp(-u / c2) - rep_fc / np.sqrt(np.maximum(u, u1)),
                rc_rep ** 2))
        if self.pm is not None:
            self.pm.configure(p.pair.d)
        return pairs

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
            w = ti.exp(-r2 * self.v.inv_cv2[None])
        return w

    @ti.func
    def drag_reaches(self, r2):
        """True if the pair at r² may feel the dissipation (always with the table: its weight
        is 0 beyond the cutoff, so no branch is needed)."""
        res = True
        if ti.static(not self.weight_tabulated):
            res = r2 < self.v.rc_diss2[None]
        return res

    @ti.func
    def drag(self, vi, j, r2):
        """Eq. 9 force on an automaton moving at vi from automaton j at r² < rc², and the
        weight w = exp(−r²/cv²) it used."""
        w = self.weight(r2)
        return -self.v.eta[None] * w * (vi - self.state.v[j]), w

    @ti.func
    def short_range(self, i, mask: ti.i32, energy: ti.template()):
        """Eq. 2 repulsion and Eq. 9 dissipation over the neighbour list: (force, energy; 0
        unless ``energy``, a compile-time flag: the force kernels skip it; and the force's
        dissipative part, for the ledger). Only the list's near part can hold pairs within
        the repulsion cutoff, so the repulsion is summed apart there (fewer pairs than the
        drag's) and the dissipative part is the rest; the force is summed as without the
        ledger (docs/performance.md, "The energy ledger's cost")."""
        s, v = self.state, self.v
        xi, vi = s.x[i], s.v[i]
        fi = ti.Vector([0.0, 0.0])
        fr = ti.Vector([0.0, 0.0])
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
                    fr_j = self.rep_table.at(r2) * dx  # 0 beyond the cutoff: no branch
                    fi += fr_j
                    fr += fr_j
                    if ti.static(energy):
                        if r2 < v.rc_rep2[None]:
                            e, _ = pot.gaussian(r2, v.C[None], v.inv_c2[None],
                                                v.rep_shift[None], v.rep_fc[None])
                            ei += 0.5 * e
                elif r2 < v.rc_rep2[None]:
                    g = 0.0
                    if ti.static(self.rep_power > 0):
                        if not (mask & DISS):  # else the drag has computed w
                            w = self.weight(r2)
                        g = v.C[None] * pot.int_power(w, self.rep_power)
                    else:
                        g = v.C[None] * ti.exp(-r2 * v.inv_c2[None])
                    e, gfac = pot.gaussian_from(g, r2, v.inv_c2[None], v.rep_shift[None],
                                                v.rep_fc[None])
                    fi += gfac * dx
                    fr += gfac * dx
                    ei += 0.5 * e
        return fi, ei, fi - fr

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
                    if j != i and r2 < self.v.rc_att2[None]:
                        v = self.v
                        e, gfac = pot.gaussian(r2, -v.D[None], v.inv_d2[None],
                                               v.att_shift[None], v.att_fc[None])
                        fi += gfac * dx
                        ei += 0.5 * e
        return fi, ei

    @ti.func
    def bonds(self, i):
        s, v = self.state, self.v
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
                    e, gfac = pot.bond_harmonic(r, v.K0[None], v.a[None], v.Ka[None])
                else:
                    e, gfac = pot.bond_eq5(r, v.K0[None], v.inv_a2[None], v.inv_R02[None])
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
        """Eqs. 6, 7 and the tether spring on a non-glued automaton: (force, energy, and the
        force's parts: Eq. 6's and Eq. 7's, for the ledger; the tether's is the rest)."""
        s, v = self.state, self.v
        dx = s.x[i] - s.ball_x[s.member(i)]
        fi = ti.Vector([0.0, 0.0])
        f_rep = ti.Vector([0.0, 0.0])
        f_adh = ti.Vector([0.0, 0.0])
        ei = 0.0
        if (mask & (BALL_REP | BALL_ADH)) and not self.bond_holds(i):
            r = dx.norm()
            sep = r - v.R[None]
            cut = v.ball_cut[None]
            if sep < cut:
                n = dx / r
                if mask & BALL_REP:
                    e, fr = pot.ball_repulsion(sep, v.U0rep[None], v.inv_Rrep[None], cut,
                                               v.brep_uc[None], v.brep_fc[None])
                    fi += fr * n
                    f_rep = fr * n
                    ei += e
                if mask & BALL_ADH:
                    e, fa = pot.ball_adhesion(sep, v.U0adh[None], v.inv_Radh2[None],
                                              v.adh_scale[None], cut, v.badh_uc[None],
                                              v.badh_fc[None])
                    fi += fa * n
                    f_adh = fa * n
                    ei += e
        if ti.static(self.tether):
            if (mask & TETHER) and s.attached[i] == 1:
                stretch = dx - s.anchor[i]
                fi -= v.k[None] * stretch
                ei += 0.5 * v.k[None] * stretch.norm_sqr()
        return fi, ei, f_rep, f_adh

    @ti.func
    def own_energy(self, i):
        """The energy of automaton i's own ball terms (Eqs. 6, 7, the tether) in the last
        evaluation's terms: what the adhesion rule's events switch (the ledger's ``events``)."""
        e = 0.0
        if self.glued(i) == 0:
            _, e, _, _ = self.ball_terms(i, self.mask[None])
        return e

    @ti.func
    def automaton(self, i, mask: ti.i32, energy: ti.template()):
        """Total (slab force, ball force, energy) on automaton i for the terms in mask, and the
        force term by term (rows ``ROW_*``, for the ledger); the short-range energy only if
        ``energy`` (compile time)."""
        s = self.state
        f_slab = ti.Vector([0.0, 0.0])
        f_ball = ti.Vector([0.0, 0.0])
        part = ti.Matrix.zero(ti.f64, N_TERMS, 2)
        e = 0.0
        if mask & (REP | DISS):
            df, de, fd = self.short_range(i, mask, energy)
            f_slab += df
            e += de
            part = _row(part, ROW_DISS, fd)
            part = _row(part, ROW_REP, df - fd)
        if ti.static(self.direct_attraction):
            if mask & ATT:
                df, de = self.attraction(i)
                f_slab += df
                e += de
                part = _row(part, ROW_ATT, df)
        if ti.static(self.pm_attraction):
            if mask & ATT:
                df = self.v.D[None] * self.pm.gradient(s.x[i], s.member(i))
                f_slab += df
                part = _row(part, ROW_ATT, df)
                if ti.static(energy):
                    e -= 0.5 * self.v.D[None] * (self.pm.potential(s.x[i], s.member(i)) - 1.0)
        if mask & PLATE:
            ep, fy = pot.plate(s.x[i][1], self.v.plate_C[None], self.v.plate_inv_c[None])
            f_slab[1] += fy
            e += ep
            part[ROW_PLATE, 1] = ti.cast(fy, ti.f64)
        if mask & BONDS:
            df, de = self.bonds(i)
            f_slab += df
            e += de
            part = _row(part, ROW_BONDS, df)
        if self.glued(i) == 0:
            f_ball, de, f_rep, f_adh = self.ball_terms(i, mask)
            e += de
            part = _row(part, ROW_BALL_REP, f_rep)
            part = _row(part, ROW_BALL_ADH, f_adh)
            part = _row(part, ROW_TETHER, f_ball - f_rep - f_adh)
        return f_slab, f_ball, e, part

    @ti.func
    def pair_hessian(self, dx, dudr, d2udr2, axis: ti.template()):
        """The diagonal component (axis, axis) of the Hessian of a radial pair potential with
        U′ = dudr, U″ = d2udr2."""
        r = dx.norm()
        n2 = dx[axis] * dx[axis] / (r * r)
        return d2udr2 * n2 + dudr / r * (1.0 - n2)

    @ti.kernel
    def ball_jacobian(self, mask: ti.i32, horizontal: ti.i32):
        """K = −∂F_y/∂Y (automata held, glued ones carried) and W = −∂F_y/∂V_y (the dissipation
        the glued automata feel) of the slab's force on the ball, for the implicit ball step;
        horizontal: also K_x = −∂F_x/∂X, for the spring drive (integrate.py)."""
        for m in range(self.state.members):
            self.jacobian(mask, m, horizontal)

    @ti.func
    def jacobian(self, mask: ti.i32, m, horizontal: ti.i32):
        """``ball_jacobian``'s body for member m, serial (a fixed summation order). The
        dissipation's W is isotropic: it is −∂F_x/∂V_x as well."""
        K, W = self.curvature(mask, m, 1)
        self.state.ball_k[m] = K
        self.state.ball_w[m] = W
        if horizontal:
            Kx, _ = self.curvature(mask, m, 0)
            self.state.ball_kx[m] = Kx

    @ti.func
    def curvature(self, mask: ti.i32, m, axis: ti.template()):
        """(−∂F/∂X along ``axis``, and for axis 1 W) of the slab's force on member m's ball."""
        s, v = self.state, self.v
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
                            if (mask & REP) and r2 < v.rc_rep2[None]:
                                d1, d2 = pot.gaussian_curvature(r2, v.C[None], v.inv_c2[None],
                                                                v.rep_fc[None])
                                K += self.pair_hessian(dx, d1, d2, axis)
                            if ti.static(axis == 1):
                                if (mask & DISS) and r2 < v.rc_diss2[None]:
                                    W += v.eta[None] * self.weight(r2)
                if ti.static(self.harmonic):
                    if mask & BONDS:
                        for b in ti.static(range(MAX_BONDS)):
                            j = s.bonds[i, b]
                            if j >= 0:
                                if self.glued(j) == 0:
                                    dx = xi - s.x[j]
                                    d1, d2 = pot.bond_harmonic_curvature(dx.norm(), v.K0[None],
                                                                         v.a[None])
                                    K += self.pair_hessian(dx, d1, d2, axis)
                if ti.static(axis == 1):  # the plate (Eq. 4) acts along y only
                    if mask & PLATE:
                        _, d2 = pot.plate_curvature(xi[1], v.plate_C[None],
                                                    v.plate_inv_c[None])
                        K += d2
            else:
                dx = s.x[i] - s.ball_x[m]
                r = dx.norm()
                sep = r - v.R[None]
                if sep < v.ball_cut[None] and not self.bond_holds(i):
                    n2 = dx[axis] * dx[axis] / (r * r)
                    d1, d2 = 0.0, 0.0
                    if mask & BALL_REP:
                        u1, u2 = pot.ball_repulsion_curvature(sep, v.U0rep[None],
                                                              v.inv_Rrep[None], v.brep_fc[None])
                        d1 += u1
                        d2 += u2
                    if mask & BALL_ADH:
                        u1, u2 = pot.ball_adhesion_curvature(sep, v.U0adh[None],
                                                             v.inv_Radh2[None], v.badh_fc[None])
                        d1 += u1
                        d2 += u2
                    K += d2 * n2 + d1 / r * (1.0 - n2)
                if ti.static(self.tether):
                    if (mask & TETHER) and s.attached[i] == 1:
                        K += v.k[None]
        return K, W

    def evaluate(self, mask: int, jacobian: int = 1) -> None:
        """Forces on every automaton and the force of the slab on the ball (Eqs. 13, 14);
        jacobian: 1, also the ball's K and W (``ball_jacobian``) at the new positions; 2, and
        K_x (the spring drive)."""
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
        self.mask[None] = mask
        for i in range(s.n):
            f_slab, f_ball, _, part = self.automaton(i, mask, False)
            s.f[i] = f_slab + f_ball
            s.f_ball[i] = f_ball
            f, v = ti.cast(s.f[i], ti.f64), ti.cast(s.v[i], ti.f64)
            for t in ti.static(range(len(TERMS))):
                s.f_dot_v[i, t] = part[t, 0] * v[0] + part[t, 1] * v[1]
                s.f_dot_f[i, t] = part[t, 0] * f[0] + part[t, 1] * f[1]
            if ti.static(self.glue):  # the drag on a glued automaton, for the drive's work
                s.drag[i] = ti.Vector([part[ROW_DISS, 0], part[ROW_DISS, 1]])
        # Serial reduction per member (members in parallel): the same summation order on
        # every run, and in a member as in its run alone.
        for m in range(s.members):
            total = ti.Vector([0.0, 0.0])
            drag = ti.Vector([0.0, 0.0], ti.f64)
            for i in range(m * s.per, (m + 1) * s.per):
                if self.glued(i) == 1:
                    total += s.f[i]
                    if ti.static(self.glue):
                        drag += s.drag[i]
                else:
                    total -= s.f_ball[i]
            s.ball_f[m] = total
            # The ledger: the trapezoid's second half of the drive's last step, and no kick
            # yet from these forces.
            s.ball_fc[m] = ti.cast(total, ti.f64) - drag
            s.drive_work[m] -= 0.5 * s.ball_fc[m].dot(s.ball_step[m])
            s.ball_step[m] = ti.Vector([0.0, 0.0], ti.f64)
            s.kicked[m] = 0.0
            if jacobian:
                self.jacobian(mask, m, jacobian > 1)

    def ledger_totals(self) -> np.ndarray:
        """Each member's ledger: ndarray(shape=[members, len(ledger.COLUMNS) + 1]), the columns
        summed over its automata, then the drive's work."""
        self._ledger_totals()
        drive = self.state.drive_work.to_numpy()[:, None]
        return np.hstack([self.ledger_sum.to_numpy(), drive])

    @ti.kernel
    def _ledger_totals(self):
        s = self.state
        for m in range(s.members):  # serial per member: a fixed summation order
            for c in ti.static(range(len(ledger.COLUMNS))):
                total = ti.cast(0.0, ti.f64)
                for i in range(m * s.per, (m + 1) * s.per):
                    total += s.work[i, c]
                self.ledger_sum[m, c] = total

    @ti.kernel
    def _potential_energy(self, mask: ti.i32):
        s = self.state
        for i in range(s.n):
            _, _, e, _part = self.automaton(i, mask, True)
            s.energy[i] = e
        for m in range(s.members):  # serial per member
            total = 0.0
            for i in range(m * s.per, (m + 1) * s.per):
                total += s.energy[i]
            self.member_energy[m] = total


@ti.func
def _row(part, t: ti.template(), f):
    """``part`` with row t set to the force f (in f64)."""
    part[t, 0] = ti.cast(f[0], ti.f64)
    part[t, 1] = ti.cast(f[1], ti.f64)
    return part
