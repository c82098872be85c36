"""Each potential's curvature (U′, U″) beside it in potentials.py matches central differences
of its energy and of its U′ (f64), on both sides of the minimum and near the cutoff; and the
force factor each potential returns is −U′ in the module's convention."""
import math

import numpy as np
import pytest
import taichi as ti

from taichi_adhesion.engine import potentials as pot

# name: (energy of x, curvature of x, sample points); constants of the paper's magnitudes.
A, W, RC = 30.0, 0.9, 2.5
UC, FC = pot.gaussian_cut(A, W, RC)
SHIFT = UC + RC * FC
U0R, RREP, U0A, RADH, CUT = 40.0, 0.5, -6.0, 1.2, 4.0
BUC, BFC = pot.ball_repulsion_cut(U0R, RREP, CUT)
AUC, AFC = pot.ball_adhesion_cut(U0A, RADH, CUT)
K, AB, R0 = 12.0, 1.1, 1.5  # AB != 1: a width and its reciprocal differ
PC, PCC = 5.0, 0.7


@ti.func
def energy_and_curvature(which: ti.template(), x):
    u, d1, d2, f = 0.0, 0.0, 0.0, 0.0
    if ti.static(which == "gaussian"):
        u, f = pot.gaussian(x * x, A, 1.0 / W ** 2, SHIFT, FC)
        d1, d2 = pot.gaussian_curvature(x * x, A, 1.0 / W ** 2, FC)
    elif ti.static(which == "plate"):
        u, f = pot.plate(x, PC, 1.0 / PCC)
        d1, d2 = pot.plate_curvature(x, PC, 1.0 / PCC)
    elif ti.static(which == "bond_harmonic"):
        u, f = pot.bond_harmonic(x, K, AB, K * AB)
        d1, d2 = pot.bond_harmonic_curvature(x, K, AB)
    elif ti.static(which == "bond_eq5"):
        u, f = pot.bond_eq5(x, K, 1.0 / AB ** 2, 1.0 / R0 ** 2)
        d1, d2 = pot.bond_eq5_curvature(x, K, 1.0 / AB ** 2, 1.0 / R0 ** 2)
    elif ti.static(which == "ball_repulsion"):
        u, f = pot.ball_repulsion(x, U0R, 1.0 / RREP, CUT, BUC, BFC)
        d1, d2 = pot.ball_repulsion_curvature(x, U0R, 1.0 / RREP, BFC)
    else:
        u, f = pot.ball_adhesion(x, U0A, 1.0 / RADH ** 2, 2.0 * U0A / RADH ** 2, CUT, AUC, AFC)
        d1, d2 = pot.ball_adhesion_curvature(x, U0A, 1.0 / RADH ** 2, AFC)
    return ti.Vector([u, d1, d2, f])


@ti.kernel
def evaluate(which: ti.template(), xs: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(xs.shape[0]):
        v = energy_and_curvature(which, xs[k])
        for c in ti.static(range(4)):
            out[k, c] = v[c]


SAMPLES = {"gaussian": np.linspace(0.6, 2.45, 9), "plate": np.linspace(-0.5, 3.0, 9),
           "bond_harmonic": np.linspace(0.7, 1.4, 9), "bond_eq5": np.linspace(0.6, 2.5, 9),
           "ball_repulsion": np.linspace(-0.3, 3.9, 9), "ball_adhesion": np.linspace(-1.0, 3.9, 9)}


def table(which: str, x: np.ndarray) -> np.ndarray:
    out = np.zeros((x.size, 4))
    evaluate(which, np.ascontiguousarray(x, dtype=np.float64), out)
    return out


@pytest.mark.parametrize("which", sorted(SAMPLES))
def test_curvature_is_the_derivative_of_the_energy_and_of_its_slope(which):
    x, h = SAMPLES[which], 1e-5
    at, plus, minus = table(which, x), table(which, x + h), table(which, x - h)
    slope = (plus[:, 0] - minus[:, 0]) / (2 * h)
    curvature = (plus[:, 1] - minus[:, 1]) / (2 * h)
    # Central differences of f64 values of size ~50: error ~1e-10/h + h²·U‴ ~ 1e-5 at most.
    scale = max(np.abs(at[:, 1]).max(), np.abs(at[:, 2]).max(), 1.0)
    assert np.abs(slope - at[:, 1]).max() < 1e-6 * scale
    assert np.abs(curvature - at[:, 2]).max() < 1e-6 * scale
    assert np.abs(at[:, 2]).max() > 1e-3  # a real curvature was compared


PAIR_TERMS = ("gaussian", "bond_harmonic", "bond_eq5")
"""The force is factor · separation for these (so factor · r = −U′), factor · unit normal for
the ball and plate terms (factor = −U′: potentials.py's docstring)."""


@pytest.mark.parametrize("which", sorted(SAMPLES))
def test_force_factor_is_minus_the_slope(which):
    x = SAMPLES[which]
    at = table(which, x)
    force = at[:, 3] * (x if which in PAIR_TERMS else 1.0)
    # Both analytic in f64: they differ by round-off of values of size ~50.
    scale = max(np.abs(at[:, 1]).max(), 1.0)
    assert np.abs(force + at[:, 1]).max() < 1e-12 * scale
    assert np.abs(force).max() > 1e-3  # a real force was compared


@pytest.mark.parametrize("which, cutoff", [("gaussian", RC), ("ball_repulsion", CUT),
                                           ("ball_adhesion", CUT)])
def test_shifted_force_terms_vanish_with_their_slope_at_the_cutoff(which, cutoff):
    at = table(which, np.array([cutoff]))[0]
    inside = table(which, np.array([0.9 * cutoff]))[0]
    # Values of size ~50 cancel there: round-off ~1e-14 of them.
    assert abs(at[0]) < 1e-12 * 50 and abs(at[1]) < 1e-12 * 50
    assert abs(inside[0]) > 1e-6 and abs(inside[1]) > 1e-6  # not zero everywhere


@ti.kernel
def powers(x: float, out: ti.types.ndarray()):
    for k in ti.static(range(1, 9)):
        out[k - 1] = pot.int_power(x, k)


def test_int_power_is_the_power():
    out = np.zeros(8)
    for x in (0.7, 1.3, -1.1):
        powers(x, out)
        np.testing.assert_allclose(out, x ** np.arange(1, 9), rtol=1e-14, atol=0)


def test_exp_power_finds_an_integer_ratio_of_squared_widths_or_none():
    """exp(−r²/w_i²) = exp(−r²/w_o²)^k with k = (w_o/w_i)², an integer in [1, largest]."""
    assert pot.exp_power(2.0, 1.0) == 4 and pot.exp_power(1.0, 1.0) == 1
    assert pot.exp_power(math.sqrt(8.0), 1.0) == 8 and pot.exp_power(math.sqrt(8.0), 1.0, 7) == 0
    assert pot.exp_power(3.0, 1.0) == 0  # 9 > largest
    assert pot.exp_power(1.5, 1.0) == 0 and pot.exp_power(1.0, 2.0) == 0  # 2.25, 0.25
    assert pot.exp_power(math.sqrt(3.0) * (1 + 1e-14), 1.0) == 3  # round-off of a ratio of 3
    # The tolerance is relative to the ratio: 8·(1 + 1e-13) is 8 within 1e-12·8, not 1e-12/8.
    assert pot.exp_power(math.sqrt(8.0 * (1 + 1e-13)), 1.0) == 8
    assert pot.exp_power(math.sqrt(3.0) * (1 + 1e-9), 1.0) == 0  # not an integer ratio
