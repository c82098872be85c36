"""One ``ti.func`` per paper equation. Each returns (energy, force factor) where the force on
the automaton is ``factor * separation`` for pair terms and ``factor * unit normal`` for the
ball and plate terms. Energies are not shifted here; callers subtract the value at the cutoff.
"""
from __future__ import annotations

import taichi as ti


@ti.func
def gaussian(r2, A, w):
    """Eq. 2 term A·exp(−r²/w²). Force on i from j: −dU/dr·(x_i − x_j)/r = factor·(x_i − x_j)."""
    e = A * ti.exp(-r2 / (w * w))
    return e, 2.0 * e / (w * w)


@ti.func
def plate(y, C, c):
    """Eq. 4: U = C·exp(−y/c); returns (U, F_y)."""
    e = C * ti.exp(-y / c)
    return e, e / c


@ti.func
def bond_harmonic(r, K, a):
    """Hooke bond K/2·(r − a)²; force factor −K(r − a)/r along x_i − x_j."""
    return 0.5 * K * (r - a) * (r - a), -K * (r - a) / r


@ti.func
def bond_eq5(r, K, a, R0):
    """Eq. 5: U = K·[1 − (r/a)²]·exp(−(r/R0)²); force factor −(dU/dr)/r along x_i − x_j."""
    g = ti.exp(-(r * r) / (R0 * R0))
    u = K * (1.0 - (r * r) / (a * a)) * g
    # dU/dr / r = K·g·[−2/a² − 2(1 − r²/a²)/R0²]
    dudr_over_r = K * g * (-2.0 / (a * a) - 2.0 * (1.0 - (r * r) / (a * a)) / (R0 * R0))
    return u, -dudr_over_r


@ti.func
def ball_repulsion(s, U0, Rrep):
    """Eq. 6: U = U0·exp(−s/Rrep), s = r − R; returns (U, −dU/ds) (outward force magnitude)."""
    e = U0 * ti.exp(-s / Rrep)
    return e, e / Rrep


@ti.func
def ball_adhesion(s, U0, Radh):
    """Eq. 7: U = U0·exp(−(s/Radh)²), s = r − R; returns (U, −dU/ds)."""
    e = U0 * ti.exp(-(s * s) / (Radh * Radh))
    return e, 2.0 * s * e / (Radh * Radh)


@ti.func
def dissipation_weight(r2, cv):
    """Eq. 9 weight exp(−(r/cv)²)."""
    return ti.exp(-r2 / (cv * cv))
