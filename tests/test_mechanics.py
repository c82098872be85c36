"""The slab's elastic constants (taichi_adhesion/analysis/mechanics.py, issue 22 item 1)."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from taichi_adhesion import reference
from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import ModelParams
from taichi_adhesion.presets import preset
from taichi_adhesion.studies import pulse

ROOT = Path(__file__).resolve().parents[1]

EXACT = 1e-12
"""The Born sum of first-shell springs: a few terms in double precision."""

DIFFERENCE = 1e-6
"""Second differences at STRAIN = 1e-4: truncation ~ STRAIN² ~ 1e-8 relative, round-off of the
energy sums ~ 1e-16·|e|/(STRAIN²·C·A0) ≲ 1e-7 (measured: 3e-7 on paper, 5e-9 on sliding)."""


def springs(k: float, a: float = 1.0) -> ModelParams:
    """Only first-neighbour harmonic bonds: no Eq. 2 repulsion (C = 0), no attraction."""
    return ModelParams().replace(pair={"C": 0.0, "attraction": "off"}, bonds={"K0": k, "a": a})


@pytest.mark.parametrize("method", [m.born, m.strained])
def test_central_springs_match_the_analytic_lattice(method):
    k, a = 3.0, 1.3
    got = method(springs(k, a), a)
    want = m.central_springs(k, a, 0.1)
    tol = EXACT if method is m.born else DIFFERENCE
    assert got.lam == pytest.approx(math.sqrt(3) * k / 4, rel=tol)
    assert got.mu == pytest.approx(math.sqrt(3) * k / 4, rel=tol)
    assert got.contact_modulus == pytest.approx(2 * k / math.sqrt(3), rel=tol)
    assert got.poisson_2d == pytest.approx(1 / 3, rel=tol)
    assert got.poisson == pytest.approx(1 / 4, rel=tol)
    assert got.density == pytest.approx(0.1 / (math.sqrt(3) / 2 * a**2), rel=EXACT)
    assert got.shear_speed == pytest.approx(want.shear_speed, rel=tol)
    assert got.longitudinal_speed == pytest.approx(math.sqrt(3) * got.shear_speed, rel=tol)


def test_a_wrong_spring_constant_is_caught():
    """The analytic check fails, by the expected factor, when the lattice has twice the spring."""
    got = m.born(springs(2.0), 1.0)
    want = m.central_springs(1.0, 1.0, 0.1)
    assert got.contact_modulus / want.contact_modulus == pytest.approx(2.0, rel=EXACT)
    assert got.shear_speed / want.shear_speed == pytest.approx(math.sqrt(2.0), rel=EXACT)
    assert not math.isclose(got.mu, want.mu, rel_tol=0.1)


def test_springs_alone_are_at_rest_at_their_length():
    assert m.equilibrium_spacing(springs(1.0, 1.3)) == pytest.approx(1.3, rel=1e-12)


@pytest.mark.parametrize("name", ["paper", "sliding"])
def test_the_two_methods_agree_on_a_preset(name):
    p = preset(name)
    s = m.equilibrium_spacing(p)
    assert abs(m.pressure(p, s)) < 1e-10 * p.pair.C
    a, b = m.born(p, s), m.strained(p, s)
    assert b.lam == pytest.approx(a.lam, rel=DIFFERENCE)
    assert b.mu == pytest.approx(a.mu, rel=DIFFERENCE)
    assert a.poisson_2d == pytest.approx(1 / 3, rel=EXACT)  # the Cauchy relation λ = μ


def test_a_prestressed_spacing_is_seen_by_the_strained_patch_only():
    """Off the zero-pressure spacing the energy's second difference carries the prestress:
    W'' = σ0:(ε·ε) + C:εε, so the simple shear reads μ − P/2 where the Born sum reads μ."""
    p = preset("sliding")
    s = 1.02 * m.equilibrium_spacing(p)
    pressure = m.pressure(p, s)
    assert pressure < -0.1  # stretched: in tension
    a, b = m.born(p, s), m.strained(p, s)
    assert b.mu - a.mu == pytest.approx(-pressure / 2, rel=1e-4)
    assert b.lam == pytest.approx(a.lam, rel=DIFFERENCE)


def test_the_pair_potential_is_the_reference_oracle_s():
    """φ and φ' against reference.py's shifted-force Gaussians; φ'' against a difference of φ'."""
    p = ModelParams().replace(pair={"attraction": "direct"})
    r = np.linspace(0.5, 35.0, 2000)
    rep = reference._gaussian_sf(r, p.pair.C, p.pair.c, p.pair.repulsion_cutoff)
    att = reference._gaussian_sf(r, -p.pair.D, p.pair.d, p.pair.attraction_cutoff)
    u, du, d2u = m.radial(p, r, np.zeros(len(r), bool))
    np.testing.assert_allclose(u, rep[0] + att[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(-du, rep[1] + att[1], rtol=1e-12, atol=1e-15)
    h = 1e-5
    inside = np.abs(r - p.pair.repulsion_cutoff) > h  # φ'' jumps at the cutoff
    fd = (m.radial(p, r + h, r < 0)[1] - m.radial(p, r - h, r < 0)[1]) / (2 * h)
    np.testing.assert_allclose(d2u[inside], fd[inside], rtol=1e-6, atol=1e-9)


def test_eq5_bonds_are_refused():
    with pytest.raises(ValueError, match="harmonic"):
        m.born(ModelParams().replace(bonds={"model": "eq5"}), 1.0)


def test_the_bulk_spacing_of_a_uniformly_stretched_slab_is_its_spacing():
    lat = triangular(ModelParams().slab)
    x = 1.25 * lat.positions
    x[lat.row == lat.row.max()] *= 1.5  # a distorted top row lies outside the bulk
    assert m.bulk_spacing(x, lat.bond_pairs()) == pytest.approx(1.25, rel=1e-12)


def test_a_synthetic_pulse_s_speed_is_read_back():
    """Gaussian pulses arriving at r/c + a common lag: the slope cancels the lag exactly up to
    the parabola's interpolation (~1e-4 at 20 samples per pulse width)."""
    t = np.arange(0.0, 20.0, 0.02)
    radii = np.array([10.0, 20.0, 30.0])
    signals = np.exp(-((t[:, None] - radii / 2.5 - 0.7) / 0.4) ** 2)
    assert m.front_speed(t, radii, signals) == pytest.approx(2.5, rel=1e-4)
    with pytest.raises(ValueError, match="end"):
        m.arrival_time(t[:400], signals[:400, 2])  # still rising


def test_the_viscosity_is_the_reference_dissipation_s_long_wave_rate():
    """reference.py's Eq. 9–10 force on an automaton of a plane wave v = cos(q·x)·ŷ, at small
    q, is −m·D_v·q² (the q⁴ term: ~(q·cv)²/12 ≈ 3e-5 relative at q = 0.01, cv = 2)."""
    p = preset("sliding")
    R, _ = m.shells(1.0, p.dissipation.cutoff + 1.0)
    x = np.vstack([[0.0, 0.0], R])
    q = 0.01 * np.array([np.cos(0.3), np.sin(0.3)])
    v = np.zeros_like(x)
    v[:, 1] = np.cos(x @ q)
    no_ball = np.zeros(len(x), bool)
    f = reference.term_forces(p, np.full((len(x), 6), -1), x, v, np.array([0.0, 1e6]), no_ball,
                              np.zeros_like(x), "dissipation")
    want = -p.slab.mass * m.viscosity(p, 1.0) * (q @ q)
    assert f[0, 1] == pytest.approx(want, rel=1e-4)
    assert abs(f[0, 0]) < 1e-12 * abs(want)


@pytest.mark.parametrize("name", ["paper", "sliding"])
def test_long_waves_travel_at_the_born_speeds_short_ones_miss_the_attraction(name):
    """q → 0 at zero pressure: the dynamical matrix gives √((λ + 2μ)/ρ), √(μ/ρ) (q = 1e-5:
    (q·d)² ~ 1e-8); off it the shear speed carries the prestress, ρc_s² = μ − P; at q·d ≫ 1
    the attraction (d = 10) stiffens the longitudinal wave by far more than 3 %."""
    p = preset(name)
    s = m.equilibrium_spacing(p)
    e = m.born(p, s)
    cl, cs = m.phase_speeds(p, s, 1e-5)
    assert cl == pytest.approx(e.longitudinal_speed, rel=DIFFERENCE)
    assert cs == pytest.approx(e.shear_speed, rel=DIFFERENCE)
    assert m.phase_speeds(p, s, 1.0 / 3.0)[0] > 1.3 * cl
    stretched = m.born(p, 1.02 * s)
    cs = m.phase_speeds(p, 1.02 * s, 1e-5)[1]
    want = (stretched.mu - m.pressure(p, 1.02 * s)) / stretched.density
    assert cs**2 == pytest.approx(want, rel=DIFFERENCE)


def test_the_spring_lattice_s_dispersion():
    """First-neighbour springs along x: ω² = (k/m)·[2(1 − cos qs) + (1 − cos(qs/2))] for the
    longitudinal branch (two neighbours at n_x = ±1, four at n_x² = 1/4) and 3(k/m)(1 − cos(qs/2))
    for the shear branch (the four at n_y² = 3/4)."""
    k, s, q = 2.0, 1.0, 0.7
    cl, cs = m.phase_speeds(springs(k), s, q)
    mass = ModelParams().slab.mass
    assert (cl * q) ** 2 == pytest.approx(k / mass * (2 * (1 - math.cos(q)) + 1 - math.cos(q / 2)),
                                          rel=EXACT)
    assert (cs * q) ** 2 == pytest.approx(3 * k / mass * (1 - math.cos(q / 2)), rel=EXACT)


@pytest.mark.slow
def test_a_pulse_in_the_engine_travels_at_the_born_speeds():
    """The engine's central-spring lattice (Taichi, ~10 s): c_l and c_s from a pulse's arrival
    (studies/pulse.py). 3 %: the 2D pulse's peak changes shape between the probes (measured
    −1.1 % and +0.4 %); a wrong modulus (K0 × 2: speeds × √2 = +41 %) is far outside it."""
    want = m.central_springs(1.0, 1.0, ModelParams().slab.mass)
    cl, cs = pulse.pulse_speeds(pulse.springs(1.0), ("bonds",))
    assert cl == pytest.approx(want.longitudinal_speed, rel=0.03)
    assert cs == pytest.approx(want.shear_speed, rel=0.03)


@pytest.mark.slow
def test_the_script_writes_the_constants_page(tmp_path):
    """scripts/mechanics.py --no-slab (NumPy only, ~2 s) writes the page: one row of constants
    per distinct slab, with λ = μ (the Cauchy relation) and the Born E* of analysis/mechanics.py."""
    out = tmp_path / "mechanics.md"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "mechanics.py"), "--no-slab",
                           "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    text = out.read_text()
    assert "Generated by `python scripts/mechanics.py --no-slab`" in text
    for names, p in m.slabs().items():
        head = f"| {names} | {p.bonds.K0:g} |"  # the constants table, the page's first
        row = next(line for line in text.splitlines() if line.startswith(head))
        cells = [c.strip() for c in row.strip("|").split("|")]
        a = m.born(p, m.equilibrium_spacing(p))
        assert float(cells[3]) == pytest.approx(float(cells[4]), rel=1e-5)  # λ = μ
        assert float(cells[6]) == pytest.approx(a.contact_modulus, rel=1e-5)  # E*, 6 digits
    assert text.count("(not measured: --no-slab)") == 2 * len(m.slabs()) + 1
