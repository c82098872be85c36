"""The parts of analysis/mechanics.py one at a time, against closed forms and brute force
(issue 39: the mutants tests/test_mechanics.py leaves alive). NumPy only, no engine run."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import ModelParams, Slab
from taichi_adhesion.presets import PRESETS, preset

ROOT = Path(__file__).resolve().parents[1]

EXACT = 1e-12
"""A closed form against a sum of a few terms in double precision."""


def springs(k: float = 1.0, a: float = 1.0, **pair) -> ModelParams:
    """First-neighbour harmonic bonds only (C = 0, no attraction); ``pair`` overrides Pair."""
    return ModelParams().replace(pair={"C": 0.0, "attraction": "off", **pair},
                                 bonds={"K0": k, "a": a})


def brute_shells(spacing: float, radius: float) -> np.ndarray:
    """All i·a1 + j·a2 with 0 < |R| ≤ radius over a box far wider than the disk, sorted."""
    n = int(3.0 * radius / spacing) + 3
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    i, j = i.ravel(), j.ravel()
    R = spacing * np.stack([i + 0.5 * j, 0.5 * math.sqrt(3.0) * j], 1)
    r = np.hypot(R[:, 0], R[:, 1])
    return np.round(R[(r > 0) & (r <= radius)] / spacing, 9)


def as_set(R: np.ndarray, spacing: float) -> set[tuple[float, float]]:
    return {tuple(v) for v in np.round(R / spacing, 9)}


# --- constants and the preset grouping -------------------------------------------------------

def test_the_uncut_attraction_is_summed_to_round_off():
    """"pm": the Gaussian is summed to UNCUT_REACH·d, where exp(−(r/d)²) has fallen to the
    double's round-off of its peak (exp(−36) ≈ 2.3e-16), no farther (exp(−49) ≈ 5e-22)."""
    p = ModelParams().replace(pair={"attraction": "pm"})
    assert m.reach(p) == max(p.pair.repulsion_cutoff, m.UNCUT_REACH * p.pair.d)
    assert 1e-16 < math.exp(-(m.reach(p) / p.pair.d) ** 2) < 1e-15


def test_reach_takes_the_farther_cutoff_and_nothing_for_an_absent_attraction():
    direct = ModelParams().replace(pair={"attraction": "direct", "attraction_cutoff": 30.0})
    assert m.reach(direct) == 30.0
    assert m.reach(springs(repulsion_cutoff=0.5)) == 0.5  # "off" reaches nowhere


def test_the_elastic_constants_are_frozen():
    e = m.central_springs(1.0, 1.0, 0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.mu = 2.0


def test_slabs_groups_every_preset_once_by_its_slab():
    groups = m.slabs()
    names = [n for key in groups for n in key.split(", ")]
    assert sorted(names) == sorted(PRESETS)
    keys = set()
    for key, p in groups.items():
        for n in key.split(", "):
            q = preset(n)
            assert (q.slab, q.pair, q.bonds) == (p.slab, p.pair, p.bonds)
        keys.add((p.slab, p.pair, p.bonds))
    assert len(keys) == len(groups)


def test_an_anisotropic_tensor_is_refused_with_its_numbers():
    """ISOTROPY = 1e-4: a 2 % miss is refused, the message printing C11 and C12 + 2·C66;
    the finite differences' ≲ 1e-6 passes."""
    with pytest.raises(ValueError, match=r"C11 = 1, C12 \+ 2 C66 = 1\.02$"):
        m._from_tensor(1.0, 0.3, 0.36, 1.0, 0.1)
    e = m._from_tensor(1.0, 0.3, 0.35 + 5e-7, 1.0, 0.1)
    assert (e.lam, e.mu) == (0.3, 0.35 + 5e-7)


def test_central_springs_scale_with_the_spring():
    """λ = μ = √3·k/4, linear in k (k = 3, not 1, so that k and 1/k differ)."""
    k = 3.0
    e = m.central_springs(k, 1.0, 0.1)
    assert e.lam == pytest.approx(math.sqrt(3.0) * k / 4.0, rel=EXACT)
    assert e.mu == pytest.approx(math.sqrt(3.0) * k / 4.0, rel=EXACT)
    born = m.born(springs(k), 1.0)
    assert (born.lam, born.mu) == pytest.approx((e.lam, e.mu), rel=EXACT)


# --- the lattice vectors -----------------------------------------------------------------------

@pytest.mark.parametrize("spacing, radius", [(1.0, 30.2), (0.5, 30.2), (2.0, 7.3), (1.0, 1.5)])
def test_shells_are_every_lattice_vector_within_the_radius(spacing, radius):
    """Against a brute-force enumeration over a box three radii wide (the disk needs
    |i|, |j| ≤ 2r/(√3·s)); radii chosen off every shell (no |R| = radius to round)."""
    R, _ = m.shells(spacing, radius)
    want = brute_shells(spacing, radius)
    assert len(R) == len(want)
    assert as_set(R, spacing) == {tuple(v) for v in want}


@pytest.mark.parametrize("spacing", [1e-3, 1.0, 1e3])
def test_the_first_shell_is_the_six_nearest(spacing):
    """FIRST_SHELL is relative: at any spacing exactly the six vectors of length s are bonded
    (the second shell, √3·s, is 0.73·s away)."""
    R, first = m.shells(spacing, 2.5 * spacing)
    assert first.sum() == 6
    np.testing.assert_allclose(np.hypot(*R[first].T), spacing, rtol=EXACT)
    assert np.all(np.hypot(*R[~first].T) > 1.7 * spacing)


def test_the_patch_reaches_past_reach_round_its_centre():
    """Every lattice vector within ``reach`` of the central automaton is in the patch (reach/s
    = 32: a patch cut short by a wrong row count misses the outer shells), and the bond table
    gives the centre its six first neighbours."""
    p, s = springs(), 0.11
    x, centre, bonded = m.patch(p, s)
    d = np.hypot(*(np.delete(x, centre, axis=0) - x[centre]).T)
    R, _ = m.shells(s, m.reach(p))
    assert np.sum(d <= m.reach(p)) == len(R)
    assert len(bonded) == 6
    np.testing.assert_allclose(np.hypot(*(x[bonded] - x[centre]).T), s, rtol=EXACT)


# --- the zero-pressure spacing -----------------------------------------------------------------

def test_the_default_bracket_reaches_three_spacings():
    """Springs at rest at 2.5: inside the default [0.5, 3], compressed below, stretched above."""
    assert m.equilibrium_spacing(springs(1.0, 2.5)) == pytest.approx(2.5, rel=EXACT)


def test_a_weak_compression_still_brackets():
    """k = 0.05, a = 1.3: P(0.5) = 6·k·0.8·0.5/(4·A0(0.5)) ≈ 0.14, small but positive."""
    p = springs(0.05, 1.3)
    assert 0 < m.pressure(p, 0.5) < 1
    assert m.equilibrium_spacing(p) == pytest.approx(1.3, rel=EXACT)


def test_the_bisection_s_tolerance_is_relative():
    """A lattice at rest at 0.01: tol = 1e-13 of the spacing, not 1e-13/spacing (1e-9 here)."""
    p = springs(1.0, 0.01, repulsion_cutoff=0.04)
    s0 = m.equilibrium_spacing(p, lo=0.005, hi=0.03)
    assert s0 == pytest.approx(0.01, rel=1e-12)


def test_a_bracket_without_a_sign_change_is_refused():
    with pytest.raises(ValueError, match=r"spacing \[1.5, 3\]"):
        m.equilibrium_spacing(springs(1.0, 1.3), lo=1.5)


# --- a slab's bulk spacing ---------------------------------------------------------------------

def test_the_bulk_spacing_reads_the_middle_half_only():
    """A 6 × 6 slab stretched to 1.25, off the origin, its automata outside the middle half of
    width and height pushed 10 % farther from the middle: the 9 bonds with both ends inside
    keep 1.25 exactly; the 76 others (18 with one end inside) are all longer, so any other
    selection's median moves."""
    lat = triangular(Slab(columns=6, rows=6))
    x = 1.25 * lat.positions + np.array([3.0, 4.0])
    lo, hi = x.min(axis=0), x.max(axis=0)
    middle, half = 0.5 * (lo + hi), 0.25 * (hi - lo)
    inner = np.all(np.abs(x - middle) < half, axis=1)
    x[~inner] = middle + 1.1 * (x[~inner] - middle)
    pairs = lat.bond_pairs()
    d = np.hypot(*(x[pairs[:, 0]] - x[pairs[:, 1]]).T)
    both = inner[pairs[:, 0]] & inner[pairs[:, 1]]
    assert both.sum() == 9 and np.all(d[~both] > 1.25 + 1e-3)
    assert m.bulk_spacing(x, pairs) == pytest.approx(1.25, rel=EXACT)


# --- plane waves -------------------------------------------------------------------------------

@pytest.mark.parametrize("q", [0.3, 1.0, 2.5])
def test_a_stretched_spring_lattice_s_dispersion(q):
    """Springs (k, rest length a) stretched to s: φ'' = k, φ'/r = k(1 − a/s). Along x, two
    neighbours at n = (±1, 0) and four at n_x² = 1/4, n_y² = 3/4 give
    ω_l² = (k/m)·[2(1 − cos qs) + (1 − cos(qs/2))·(1 + 3t)],
    ω_s² = (k/m)·[2(1 − cos qs)·t + (1 − cos(qs/2))·(3 + t)], t = 1 − a/s."""
    k, a, s = 2.0, 1.0, 1.1
    t, mass = 1.0 - a / s, ModelParams().slab.mass
    cl, cs = m.phase_speeds(springs(k, a), s, q)
    far, near = 1.0 - math.cos(q * s), 1.0 - math.cos(0.5 * q * s)
    assert (cl * q) ** 2 == pytest.approx(k / mass * (2 * far + near * (1 + 3 * t)), rel=EXACT)
    assert (cs * q) ** 2 == pytest.approx(k / mass * (2 * far * t + near * (3 + t)), rel=EXACT)


def test_wave_speeds_at_the_page_s_wavelengths():
    """ℓ = ∞ is the long-wave limit (the central-spring speeds, (qs)² ~ 1e-10 off); finite ℓ
    is q = 2π/ℓ on the spring lattice's closed form (docstring of the dispersion test above,
    t = 0)."""
    k, mass = 2.0, ModelParams().slab.mass
    p = springs(k)
    want = m.central_springs(k, 1.0, mass)
    cl, cs = m.wave_speeds(p, 1.0, math.inf)
    assert (cl, cs) == pytest.approx((want.longitudinal_speed, want.shear_speed), rel=1e-9)
    for wavelength in (10.0, 4.0):
        q = 2.0 * math.pi / wavelength
        cl, cs = m.wave_speeds(p, 1.0, wavelength)
        far, near = 1.0 - math.cos(q), 1.0 - math.cos(0.5 * q)
        assert (cl * q) ** 2 == pytest.approx(k / mass * (2 * far + near), rel=EXACT)
        assert (cs * q) ** 2 == pytest.approx(3 * k / mass * near, rel=EXACT)


def test_the_page_s_dispersion_table_has_the_module_s_wavelengths():
    text = (ROOT / "docs" / "mechanics.md").read_text()
    head = next(line for line in text.splitlines() if line.startswith("| presets | ℓ = "))
    cells = [c.strip().removeprefix("ℓ = ") for c in head.strip("|").split("|")[1:]]
    assert tuple(math.inf if c == "∞" else float(c) for c in cells) == m.WAVELENGTHS


# --- a pulse's arrival -------------------------------------------------------------------------

def parabola(times: np.ndarray, peak: float) -> np.ndarray:
    """3 − 5·(t − peak)²: the three-point parabola through its largest sample is itself (its
    second difference over TIMES, −2·5·0.5² = −2.5, is not ±1, so dividing by it shows)."""
    return 3.0 - 5.0 * (times - peak) ** 2


TIMES = 2.0 + 0.5 * np.arange(20)
"""Uniform records off t = 0 and of step 0.5, so that t and t + dt, dt and 1 differ."""


@pytest.mark.parametrize("peak", [6.1, 5.9, TIMES[1] + 0.1, TIMES[-2] - 0.1, TIMES[-2] + 0.2])
def test_the_arrival_is_the_parabola_s_vertex(peak):
    """Between samples, either side of the largest, and next to either end: exact."""
    assert m.arrival_time(TIMES, parabola(TIMES, peak)) == pytest.approx(peak, rel=EXACT)


@pytest.mark.parametrize("peak, end", [(TIMES[0] + 0.1, "start"), (TIMES[-1] - 0.1, "end")])
def test_a_peak_at_either_end_is_refused_by_name(peak, end):
    with pytest.raises(ValueError, match=f"peaks at the record's {end}:"):
        m.arrival_time(TIMES, parabola(TIMES, peak))
