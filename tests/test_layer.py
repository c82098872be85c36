"""The continuum references of issue 22 item 2 (taichi_adhesion/analysis/layer.py).

The half-width estimator and Hertz's closed forms need NumPy only; the finite-element layer
needs scikit-fem, from the ``mechanics`` extra (``pip install -e '.[mechanics]'``), and runs with
``pytest -m mechanics``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from taichi_adhesion.analysis import layer

R = 30.0


def test_half_width_of_the_hertz_pressure_is_its_half_width():
    a = 4.0
    x = np.linspace(-a, a, 200_001)
    p = np.sqrt(np.clip(a**2 - x**2, 0.0, None))
    # the midpoint sum of ⟨x²⟩ on 2e5 cells: error ~ (dx/a)^(3/2) ~ 1e-7
    assert layer.half_width(x + 1.5, p, centre=1.5) == pytest.approx(a, rel=1e-6)
    # a flat punch's uniform pressure has ⟨x²⟩ = a²/3: not Hertz's, and the estimator says so
    # (the grid's two end points, of full weight, add ~1/200000 to ⟨x²⟩)
    assert layer.half_width(x, np.ones_like(x)) == pytest.approx(2 * a / math.sqrt(3), rel=1e-5)
    assert layer.half_width(x, np.zeros_like(x)) == 0.0


def test_hertz_half_width_inverts_hertz_load():
    a = np.array([1.0, 3.0, 8.0])
    P = layer.hertz_load(a, R, 34.6)
    assert P[1] == pytest.approx(math.pi * 34.6 * 9 / (4 * R), rel=1e-14)
    assert layer.hertz_half_width(P, R, 34.6) == pytest.approx(a, rel=1e-14)


@pytest.mark.parametrize("length,fine,zone,growth", [(100.0, 0.25, 5.0, 1.15),
                                                      (50.0, 0.5, 2.0, 1.3)])
def test_graded_coordinates(length, fine, zone, growth):
    """Spacing ``fine`` on [0, zone], then each cell ``growth`` times the one before, but the
    last, stretched or shrunk (by less than half a cell) to land on ``length``."""
    x = layer.graded(length, fine, zone, growth)
    assert x[0] == 0.0 and x[-1] == length
    steps = np.diff(x)
    n_fine = int(round(zone / fine))
    assert np.allclose(steps[:n_fine], fine, rtol=0, atol=1e-12)
    assert x[n_fine] == pytest.approx(zone, abs=1e-12)
    ratios = steps[n_fine:] / steps[n_fine - 1:-1]
    assert len(ratios) >= 4
    assert np.allclose(ratios[:-1], growth, rtol=1e-12)
    # the last: at least half the cell it replaces (growth·previous), or that one merged with
    # the remainder (under half a cell more) when the remainder was the smaller
    assert 0.5 * growth <= ratios[-1] < growth * (1 + 0.5 * growth)
    with pytest.raises(ValueError, match="fine"):
        layer.graded(10.0, 2.0, 1.0)


LAME = 1.0
"""λ = μ = 1: E* = 4μ(λ + μ)/(λ + 2μ) = 8/3."""
E_STAR = 8.0 / 3.0

HERTZ = 0.03
"""A layer 43 half-widths deep against the half-space: its finite thickness stiffens P(a) by
~1 % there (+1.4 % at a/h = 0.05 on the sliding slab's layer, docs/mechanics.md), and the mesh
(0.1 per node, ~23 nodes across the contact) adds ≲ 1 % (P(a) moves 1 % from 0.5 to 0.25 per
node); a modulus 10 % off misses by 7 % or more."""


@pytest.fixture(scope="module")
def deep():
    pytest.importorskip("skfem")
    return layer.Layer(LAME, LAME, h=100.0, width=400.0, R=R, window=4.0, fine=0.1)


@pytest.mark.mechanics
def test_a_deep_layer_is_hertz(deep):
    c = deep.contact(0.5)
    assert c.half_width == pytest.approx(math.sqrt(4 * R * c.load / (math.pi * E_STAR)), rel=HERTZ)
    assert c.load == pytest.approx(layer.hertz_load(c.half_width, R, E_STAR), rel=HERTZ)
    assert c.load != pytest.approx(layer.hertz_load(c.half_width, R, 1.1 * E_STAR), rel=HERTZ)
    # the contact's edge (the outermost loaded node) is where the estimator puts it
    assert c.extent == pytest.approx(c.half_width, abs=2 * 0.1)


@pytest.mark.mechanics
def test_the_contact_is_signorini(deep):
    c = deep.contact(0.5)
    assert np.all(c.forces >= 0)
    u = deep.G @ c.forces
    g = deep.penetration(0.5)
    on = c.forces > 1e-10 * c.forces.max()
    # in contact the surface follows the circle; elsewhere it stays below it (no overlap)
    assert np.allclose(u[on], g[on], atol=1e-8 * g.max())
    assert np.all(u[~on] >= g[~on] - 1e-8 * g.max())
    # symmetric about the middle but for the mesh's diagonals, all one way (0.16 % measured)
    assert np.abs(c.forces - c.forces[::-1]).max() < 1e-2 * c.forces.max()
    assert abs(np.sum(c.forces * c.x)) < 1e-3 * c.half_width * c.load
    assert deep.contact(-0.1).load == 0.0


@pytest.mark.mechanics
def test_a_thin_layer_is_stiffer_than_the_half_space():
    pytest.importorskip("skfem")
    ratios = []
    for h in (5.0, 20.0):  # a/h ≈ 0.9 and 0.17 at this depth
        c = layer.Layer(LAME, LAME, h=h, width=200.0, R=R, window=8.0, fine=0.2).contact(0.5)
        ratios.append(c.load / layer.hertz_load(c.half_width, R, E_STAR))
    # measured: 1.52 and 1.026; the base's constraint stiffens a thin layer's P(a)
    assert ratios[0] > 1.3 and 1.0 < ratios[1] < ratios[0]


@pytest.mark.mechanics
def test_a_contact_at_the_window_edge_raises():
    pytest.importorskip("skfem")
    small = layer.Layer(LAME, LAME, h=20.0, width=100.0, R=R, window=1.0, fine=0.25)
    with pytest.raises(ValueError, match="window"):
        small.contact(1.0)


def test_a_bad_layer_is_refused():
    with pytest.raises(ValueError, match="mu"):
        layer.Layer(1.0, -1.0, h=10.0, width=50.0, R=R, window=5.0)


def test_load_at_interpolates_a_power_law_exactly():
    contacts = [layer.Contact(depth=0.0, load=2.0 * a**2, half_width=a, extent=a, x=np.zeros(1),
                              forces=np.zeros(1)) for a in (1.0, 2.0, 4.0)]
    assert layer.load_at(contacts, [1.5, 3.0]) == pytest.approx([4.5, 18.0], rel=1e-12)
    assert np.isnan(layer.load_at(contacts, [0.5, 5.0])).all()


@pytest.mark.mechanics
def test_the_modulus_fit_recovers_a_scaled_layer_and_its_surface():
    """A model twice as stiff as the layer with its surface put 0.4 above the layer's is read
    as c = 2, δ0 = 0.4 with no residual; a model of another shape leaves one."""
    depths = np.linspace(0.05, 8.0, 800)
    fe = [layer.Contact(depth=d, load=d**1.5, half_width=0.0, extent=0.0, x=np.zeros(1),
                        forces=np.zeros(1)) for d in depths]
    d = np.array([0.5, 1.0, 2.0, 3.0, 4.0])
    c, shift, rms = layer.fit_modulus(fe, d, 2.0 * (d + 0.4) ** 1.5)
    # the layer's curve is interpolated linearly on a 0.01 grid: ~1e-5 relative
    assert (c, shift) == pytest.approx((2.0, 0.4), rel=1e-3) and rms < 1e-4
    assert layer.fit_modulus(fe, d, 2.0 * d**2.5)[2] > 0.05
