"""One ``ti.func`` per paper equation. Each returns (energy, force factor) where the force on
the automaton is ``factor * separation`` for pair terms and ``factor * unit normal`` for the
ball and plate terms; beside each, its ``*_curvature``: (U′, U″) in its own variable (r, the
ball separation s or the height y), for the ball's contact stiffness (forces.py). Terms with a
cutoff are *shifted-force*: U_sf = U(r) − U(rc) − (r − rc)·U′(rc), so energy and force both go
continuously to zero at the cutoff; ``shifted_force`` gives the
(U(rc), −U′(rc)) pair the callers pass in.

The widths enter as the reciprocals the engine stores with its run-time values (``inv_w2`` =
1/w², ``inv_c`` = 1/c, …): a multiplication costs less than a division, and it is the
arithmetic that Taichi's fast math made of a division by a compile-time constant (it folds the
reciprocal), so a run with the values at run time is bitwise one with them compiled in
(docs/performance.md, "Parameters as run-time values").
"""
import math

import taichi as ti


def shifted_force(U, dU, rc: float) -> tuple[float, float]:
    """(U(rc), −U′(rc)) of a potential U with derivative dU, for the shifted-force form."""
    return float(U(rc)), float(-dU(rc))


def gaussian_cut(A: float, w: float, rc: float) -> tuple[float, float]:
    """shifted_force of Eq. 2's A·exp(−r²/w²) at rc."""
    return shifted_force(lambda r: A * math.exp(-(r / w) ** 2),
                         lambda r: -2.0 * A * r / w ** 2 * math.exp(-(r / w) ** 2), rc)


@ti.func
def gaussian(r2, A, inv_w2, shift, f_c):
    """Eq. 2 term A·exp(−r²/w²), shifted-force at rc (f_c = −U′(rc), shift = U(rc) + rc·f_c);
    r² < rc². Force on i from j: factor·(x_i − x_j)."""
    return gaussian_from(A * ti.exp(-r2 * inv_w2), r2, inv_w2, shift, f_c)


@ti.func
def gaussian_curvature(r2, A, inv_w2, f_c):
    """(U′, U″) of ``gaussian`` at r², g = A·e^(−r²/w²): U′ = −2r/w²·g − U′(rc),
    U″ = (4r²/w⁴ − 2/w²)·g."""
    g = A * ti.exp(-r2 * inv_w2)
    r = ti.sqrt(r2)
    return -2.0 * r * inv_w2 * g + f_c, (4.0 * r2 * inv_w2 * inv_w2 - 2.0 * inv_w2) * g


@ti.func
def gaussian_from(e, r2, inv_w2, shift, f_c):
    """``gaussian`` given its value e = A·exp(−r²/w²) at r²: U − U(rc) + (r − rc)·f_c as
    (r·f_c − shift) + e."""
    r = ti.sqrt(r2)
    return (r * f_c - shift) + e, 2.0 * e * inv_w2 - f_c / r


def exp_power(w_outer: float, w_inner: float, largest: int = 8) -> int:
    """k if exp(−r²/w_inner²) = exp(−r²/w_outer²)^k for an integer 1 <= k <= largest, else 0."""
    ratio = (w_outer / w_inner) ** 2
    k = round(ratio)
    return k if 1 <= k <= largest and abs(ratio - k) < 1e-12 * ratio else 0


@ti.func
def int_power(x, k: ti.template()):
    """x**k for a compile-time integer k >= 1, by repeated squaring."""
    result = x
    if ti.static(k > 1):
        half = int_power(x, k // 2)
        result = half * half
        if ti.static(k % 2 == 1):
            result *= x
    return result


@ti.func
def plate(y, C, inv_c):
    """Eq. 4: U = C·exp(−y/c); returns (U, F_y)."""
    e = C * ti.exp(-y * inv_c)
    return e, e * inv_c


@ti.func
def plate_curvature(y, C, inv_c):
    """(U′, U″) of Eq. 4 in y: (−C/c·e^(−y/c), C/c²·e^(−y/c))."""
    x = ti.exp(-y * inv_c)
    return -C * x * inv_c, C * (inv_c * inv_c) * x


@ti.func
def bond_harmonic(r, K, a, Ka):
    """Hooke bond K/2·(r − a)²; force factor −K(r − a)/r = (Ka − K·r)/r along x_i − x_j
    (Ka = K·a)."""
    return 0.5 * K * (r - a) * (r - a), (Ka - K * r) / r


@ti.func
def bond_harmonic_curvature(r, K, a):
    """(U′, U″) of the Hooke bond in r: (K(r − a), K)."""
    return K * (r - a), K


@ti.func
def bond_eq5(r, K, inv_a2, inv_R02):
    """Eq. 5: U = K·[1 − (r/a)²]·exp(−(r/R0)²); force factor −(dU/dr)/r along x_i − x_j."""
    g = ti.exp(-(r * r) * inv_R02)
    p = 1.0 - (r * r) * inv_a2
    # dU/dr / r = K·g·[−2/a² − 2(1 − r²/a²)/R0²]
    return K * p * g, -K * g * (-2.0 * inv_a2 - 2.0 * p * inv_R02)


@ti.func
def bond_eq5_curvature(r, K, inv_a2, inv_R02):
    """(U′, U″) of Eq. 5 in r, with g = e^(−r²/R0²), p = 1 − r²/a²:
    U′ = K·g·r·(−2/a² − 2p/R0²), U″ = K·g·[−2/a² − 2p/R0² + r²·(8/(a²R0²) + 4p/R0⁴)]."""
    g = ti.exp(-(r * r) * inv_R02)
    p = 1.0 - (r * r) * inv_a2
    q = -2.0 * inv_a2 - 2.0 * p * inv_R02
    return K * g * r * q, K * g * (q + r * r * (8.0 * inv_a2 * inv_R02
                                                 + 4.0 * p * inv_R02 * inv_R02))


def ball_repulsion_cut(U0: float, Rrep: float, cut: float) -> tuple[float, float]:
    return shifted_force(lambda s: U0 * math.exp(-s / Rrep),
                         lambda s: -U0 / Rrep * math.exp(-s / Rrep), cut)


def ball_adhesion_cut(U0: float, Radh: float, cut: float) -> tuple[float, float]:
    return shifted_force(lambda s: U0 * math.exp(-(s / Radh) ** 2),
                         lambda s: -2.0 * U0 * s / Radh ** 2 * math.exp(-(s / Radh) ** 2), cut)


@ti.func
def ball_repulsion(s, U0, inv_Rrep, cut, u_c, f_c):
    """Eq. 6: U = U0·exp(−s/Rrep), s = r − R, shifted-force at cut; returns (U, −dU/ds)."""
    e = U0 * ti.exp(-s * inv_Rrep)
    return e - u_c + (s - cut) * f_c, e * inv_Rrep - f_c


@ti.func
def ball_repulsion_curvature(s, U0, inv_Rrep, f_c):
    """(U′, U″) of Eq. 6 (shifted-force) in s, e = U0·e^(−s/Rrep):
    (−e/Rrep − U′(cut), e/Rrep²)."""
    e = U0 * ti.exp(-s * inv_Rrep)
    return -e * inv_Rrep + f_c, e * (inv_Rrep * inv_Rrep)


@ti.func
def ball_adhesion(s, U0, inv_a2, scale, cut, u_c, f_c):
    """Eq. 7: U = U0·exp(−(s/Radh)²), s = r − R, shifted-force at cut (inv_a2 = 1/Radh², scale
    = 2·U0/Radh²); returns (U, −dU/ds)."""
    x = ti.exp(-(s * s) * inv_a2)
    return U0 * x - u_c + (s - cut) * f_c, (s * scale) * x - f_c


@ti.func
def ball_adhesion_curvature(s, U0, inv_a2, f_c):
    """(U′, U″) of Eq. 7 (shifted-force) in s: (−2s/Radh²·e − U′(cut), (4s²/Radh⁴ − 2/Radh²)·e),
    e = U0·e^(−s²/Radh²)."""
    e = ti.exp(-(s * s) * inv_a2) * U0
    return (s * (-2.0 * inv_a2)) * e + f_c, ((s * s) * (4.0 * inv_a2 * inv_a2)
                                             - 2.0 * inv_a2) * e
