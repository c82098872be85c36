"""Bell kinetics of adhesive bonds and the mean-field friction of independent bonds
(analysis/bond_kinetics.py): the closed forms against quadrature, the discrete (engine) laws
against a Monte Carlo of the engine's step and against their dt → 0 limits, each with a case
that must fail (a parameter 20 % off)."""
import math

import numpy as np
import pytest

from taichi_adhesion.analysis import bond_kinetics as bk

RATES = dict(kappa=3.0, k_on=2.0, k_off=0.05, f_beta=0.5)  # max near V = 0.5 (k_on·f_beta/kappa)
DT = 0.05  # k_on·dt = 0.1, k_off·dt = 0.0025: a bond at rest lives 400 steps
SLOW = dict(kappa=3.0, k_on=1.0, k_off=0.01, f_beta=0.5)  # the rates


def agree(mc: bk.MonteCarlo, mf: bk.MeanField, sigmas: float = 4.0) -> bool:
    """The Monte Carlo's friction and bound fraction within ``sigmas`` standard errors."""
    return (abs(mc.friction - mf.friction) < sigmas * mc.friction_error
            and abs(mc.bound_fraction - mf.bound_fraction) < sigmas * mc.bound_fraction_error)


def test_bound_fraction_at_rest_is_the_two_state_chain():
    # dt = 0.5 makes p_on/(p_on + p_off) = 0.741 far from k_on/(k_on + k_off) = 0.8; the chain
    # relaxes at rate ~ k_on + k_off (a few steps), 2000 × 1800 samples give an error of 3e-4.
    k_on, k_off, dt = 2.0, 0.5, 0.5
    mc = bk.monte_carlo(0.0, 3.0, k_on, k_off, 0.5, dt, sites=2000, steps=2000, seed=3, skip=200)
    exact = bk.bound_fraction(k_on, k_off, dt)
    assert abs(mc.bound_fraction - exact) < 4 * mc.bound_fraction_error
    assert abs(mc.bound_fraction - bk.bound_fraction(k_on, k_off)) > 4 * mc.bound_fraction_error
    assert mc.friction == 0.0
    rest = bk.mean_field(0.0, 3.0, k_on, k_off, 0.5, dt=dt)
    assert rest.bound_fraction == pytest.approx(exact, rel=1e-12) and rest.friction == 0.0
    assert bk.bound_fraction(k_on, k_off, 1e-6) == pytest.approx(0.8, rel=1e-6)


def test_survival_and_lifetime_at_constant_force():
    f, k_off, f_beta, dt = 0.7, 0.05, 0.5, 0.1
    k = k_off * math.exp(f / f_beta)
    n = np.arange(20000)
    s = bk.survival(n, f, k_off, f_beta, dt)
    assert s[0] == 1.0 and s[10] == pytest.approx(math.exp(-10 * k * dt), rel=1e-14)
    # dt·E[J] = dt·Σ_{n≥0} P(survive n checks); tail beyond 20000 checks is e^{-400}
    assert bk.mean_lifetime(f, k_off, f_beta, dt) == pytest.approx(dt * s.sum(), rel=1e-12)
    assert bk.mean_lifetime(f, k_off, f_beta) == pytest.approx(1 / k, rel=1e-14)
    # 1/k + dt/2 + O(dt²): the discrete lifetime's first-order excess
    excess = bk.mean_lifetime(f, k_off, f_beta, 1e-3) - 1 / k
    assert excess == pytest.approx(0.5e-3, rel=1e-3)


@pytest.mark.parametrize("rate", [0.01, 3.0, 300.0])
def test_rupture_density_is_normalised_and_peaks_at_the_mode(rate):
    k_off, f_beta = 0.05, 0.5
    mode = bk.rupture_mode(k_off, f_beta, rate)
    f = np.linspace(0.0, mode + 40 * f_beta, 400001)  # past the mode the density dies in ~f_beta
    p = bk.rupture_density(f, k_off, f_beta, rate)
    assert np.trapezoid(p, f) == pytest.approx(1.0, abs=1e-6)
    step = f[1] - f[0]
    assert abs(f[np.argmax(p)] - mode) <= step
    if rate < k_off * f_beta:  # slow loading: the density only falls, mode 0
        assert mode == 0.0 and np.all(np.diff(p) <= 0)  # (= once it underflows)
    else:
        assert mode == pytest.approx(f_beta * math.log(rate / (k_off * f_beta)), rel=1e-14)
        assert abs(f[np.argmax(p)] - bk.rupture_mode(k_off, 1.2 * f_beta, rate)) > 100 * step


def test_discrete_ramp_law_converges_to_the_continuum_as_dt():
    # The discrete hazard is a right Riemann sum of the continuum one: CDF error ∝ dt.
    k_off, f_beta, rate = 0.05, 0.5, 3.0
    a = k_off * f_beta / rate
    distances = []
    for dt in (0.02, 0.01, 0.005, 0.0025):
        forces = rate * dt * np.arange(1, int(5.0 / (rate * dt)) + 1)
        pmf, tail = bk.discrete_rupture(forces, k_off, f_beta, dt)
        assert pmf.sum() + tail == pytest.approx(1.0, abs=1e-14) and np.all(pmf >= 0)
        cdf = bk.rupture_cdf(forces, k_off, f_beta, dt)
        np.testing.assert_allclose(cdf, np.cumsum(pmf), atol=1e-13)
        continuum = bk.rupture_probability(forces, k_off, f_beta, rate)
        np.testing.assert_allclose(continuum, -np.expm1(-a * np.expm1(forces / f_beta)))
        distances.append(np.max(np.abs(cdf - continuum)))
    ratios = np.array(distances[:-1]) / np.array(distances[1:])
    assert distances[0] < 0.05 and np.all(np.abs(ratios - 2) < 0.1)


def engine_ruptures(forces, k_off, f_beta, dt, bonds, seed):
    """The engine's rule on loaded bonds (no rebinding): the force of the breaking check,
    inf for bonds surviving all checks."""
    rng = np.random.default_rng(seed)
    out = np.full(bonds, np.inf)
    alive = np.ones(bonds, bool)
    for f in forces:
        breaks = alive & (-np.log1p(-rng.random(bonds)) < k_off * math.exp(f / f_beta) * dt)
        out[breaks] = f
        alive &= ~breaks
    return out


def test_ks_accepts_engine_samples_and_rejects_a_wrong_f_beta():
    k_off, f_beta, rate, dt = 0.05, 0.5, 3.0, 0.01
    forces = rate * dt * np.arange(1, 151)  # past the cumulative hazard ~60
    samples = engine_ruptures(forces, k_off, f_beta, dt, 5000, seed=4)
    pmf, tail = bk.discrete_rupture(forces, k_off, f_beta, dt)
    d = bk.ks_distance(samples, forces, pmf)
    assert bk.ks_pvalue(d, len(samples)) > 1e-3  # a 1-in-1000 false alarm at most (conservative)
    wrong, _ = bk.discrete_rupture(forces, k_off, 1.2 * f_beta, dt)
    assert bk.ks_pvalue(bk.ks_distance(samples, forces, wrong), len(samples)) < 1e-6
    assert bk.ks_pvalue(0.0, 100) == 1.0
    # the asymptotic Kolmogorov law: P(√n·D > 1.358) = 0.05 (the textbook 5 % point)
    assert bk.ks_pvalue(1.358 / (math.sqrt(1e8) + 0.12), 10**8) == pytest.approx(0.05, abs=1e-3)


@pytest.mark.parametrize("V, regime", [(0.001, "viscous"), (0.1, "rising"), (2.0, "falling")])
def test_discrete_mean_field_is_the_monte_carlo_expectation(V, regime):
    # 2000 sites × 2000 averaged steps (≥ 5 lifetimes, after a transient of ≥ 5): errors of
    # ~1 % of the friction, 4σ a false alarm of 6e-5 per quantity.
    mc = bk.monte_carlo(V, **RATES, dt=DT, sites=2000, steps=4400, seed=5, skip=2400)
    assert agree(mc, bk.mean_field(V, **RATES, dt=DT))
    # twin: the friction is sensitive to k_off when viscous, to f_beta when activated
    wrong = dict(RATES, k_off=1.2 * RATES["k_off"]) if regime == "viscous" else \
        dict(RATES, f_beta=1.2 * RATES["f_beta"])
    assert not agree(mc, bk.mean_field(V, **wrong, dt=DT))
    # the continuum differs by O(dt) (not the MC's expectation at 2σ or more at the fast speeds)
    if regime == "falling":
        assert not agree(mc, bk.mean_field(V, **RATES))


@pytest.mark.parametrize("caps", [dict(f_crit=0.8), dict(f_shear=0.8), dict(f_shear=0.3),
                                  dict(f_crit=0.6, f_shear=0.9), dict(f_crit=0.9, f_shear=0.6),
                                  dict(f_crit=0.8, k_off=0.0)],
                         ids=["crit", "slip", "low-slip", "crit<slip", "slip<crit", "crit-only"])
def test_capped_mean_field_is_the_monte_carlo_expectation(caps):
    # the speed where an uncapped bond breaks at ~2.5 > the caps: each cap acts on most bonds
    rates = dict(RATES, **{k: v for k, v in caps.items() if k == "k_off"})
    caps = {k: v for k, v in caps.items() if k != "k_off"}
    mc = bk.monte_carlo(2.0, **rates, dt=DT, sites=2000, steps=2500, seed=6, skip=500, **caps)
    assert agree(mc, bk.mean_field(2.0, **rates, dt=DT, **caps))
    assert not agree(mc, bk.mean_field(2.0, **RATES, dt=DT))  # the plain law is far off


def test_rupture_cap_is_strict():
    # f_j = 0.375·j exactly in binary: with f_crit = 0.75 = f_2 a bond without thermal breaking
    # survives checks 1, 2 and breaks at check 3 (f > f_crit), so it is bound 3 steps
    V, dt, f_crit = 2.0, 0.0625, 0.75
    rates = dict(RATES, k_off=0.0)
    mf = bk.mean_field(V, **rates, dt=dt, f_crit=f_crit)
    free = dt / -math.expm1(-rates["k_on"] * dt)
    assert mf.lifetime == 3 * dt and mf.rupture_force == 1.125
    assert mf.friction == pytest.approx((0.375 + 0.75) * dt / (3 * dt + free), rel=1e-14)
    mc = bk.monte_carlo(V, **rates, dt=dt, sites=1000, steps=600, seed=7, skip=100, f_crit=f_crit)
    assert agree(mc, mf)
    assert not agree(mc, bk.mean_field(V, **rates, dt=dt, f_crit=f_crit - 1e-9))  # f ≥ f_crit


@pytest.mark.parametrize("V", [0.003, 0.1, 1.0])
def test_continuum_mean_field_is_the_dt_limit(V):
    # the discrete sums are right Riemann sums and the free period is dt/p_on = 1/k_on + dt/2:
    # their difference from the continuum halves with dt
    continuum = bk.mean_field(V, **RATES)
    errors = [bk.mean_field(V, **RATES, dt=dt).friction - continuum.friction
              for dt in (0.02, 0.01, 0.005)]
    assert abs(errors[-1]) < 0.01 * continuum.friction
    assert np.all(np.abs(np.array(errors[:-1]) / errors[1:] - 2) < 0.05)
    fine = bk.mean_field(V, **RATES, dt=1e-4)
    for name in ("bound_fraction", "lifetime", "rupture_force"):
        assert getattr(fine, name) == pytest.approx(getattr(continuum, name), rel=2e-3)


def test_continuum_lifetime_matches_the_exponential_integral():
    # T_b = ∫S dt = f_beta·e^a·E1(a)/r for the plain ramp: an independent check of the quadrature
    special = pytest.importorskip("scipy.special")
    for V in (1e-4, 1e-2, 1.0, 100.0):
        r = RATES["kappa"] * V
        a = RATES["k_off"] * RATES["f_beta"] / r
        exact = RATES["f_beta"] * math.exp(a) * special.exp1(a) / r
        assert bk.mean_field(V, **RATES).lifetime == pytest.approx(exact, rel=1e-10)
        assert bk.mean_field(V, **RATES).rupture_force == pytest.approx(r * exact, rel=1e-10)


def test_viscous_limit_maximum_and_logarithmic_regime():
    k = SLOW
    phi0 = bk.bound_fraction(k["k_on"], k["k_off"])
    for V in (1e-6, 1e-5):
        ratio = bk.mean_field(V, **k).friction / bk.viscous_friction(V, k["kappa"], k["k_on"],
                                                                     k["k_off"])
        a = k["k_off"] * k["f_beta"] / (k["kappa"] * V)  # 1667 and 167
        assert abs(ratio - (1 - (3 - phi0) / a)) < 10 / a**2  # the second order is ~7/a²
        assert abs(ratio - (1 - 3 / a)) > 0.5 / a  # twin: the correction without φ₀
    v_star, f_star = bk.friction_maximum(**k)
    speeds = v_star * np.geomspace(1e-4, 1e4, 17)
    friction = np.array([bk.mean_field(V, **k).friction for V in speeds])
    assert np.all(np.diff(friction[:9]) > 0) and np.all(np.diff(friction[8:]) < 0)
    assert f_star >= friction.max() - 1e-12
    # the maximum of the activated asymptote (L = ln(1/a) − γ at V*) places it within 5 %
    big_l = math.log(k["kappa"] * v_star / (k["k_off"] * k["f_beta"])) - np.euler_gamma
    c = math.pi**2 / 6
    estimate = k["k_on"] * k["f_beta"] / k["kappa"] * (big_l**2 - c) / (big_l**2 - 2 * big_l + c)
    assert v_star == pytest.approx(estimate, rel=0.05)
    assert v_star != pytest.approx(1.2 * estimate, rel=0.05)
    for V in (1.0, 10.0, 100.0):  # a ≤ 2e-3: the Gumbel asymptote to 0.1 %
        exact = bk.mean_field(V, **k).friction
        assert bk.logarithmic_friction(V, **k) == pytest.approx(exact, rel=1e-3)
        assert bk.logarithmic_friction(V, **dict(k, f_beta=0.6)) != pytest.approx(exact, rel=0.1)
    assert bk.friction_maximum(**k, dt=0.02)[0] == pytest.approx(v_star, rel=0.1)


@pytest.mark.parametrize("dt", [0.0, DT])
def test_caps_change_the_friction_the_expected_way(dt):
    plain = bk.mean_field(2.0, **RATES, dt=dt)
    # caps far beyond any bond's force (S(50) = 0) are no caps
    assert bk.mean_field(2.0, **RATES, dt=dt, f_crit=50.0, f_shear=60.0) == plain
    # a rupture cap cuts the high-force tail: less friction, bound time and rupture force
    crit = bk.mean_field(2.0, **RATES, dt=dt, f_crit=1.0)
    assert crit.friction < plain.friction and crit.lifetime < plain.lifetime
    assert crit.rupture_force < plain.rupture_force
    assert crit.rupture_force <= 1.0 + RATES["kappa"] * 2.0 * dt  # at most one check past it
    # a slip cap caps the force but makes bonds live longer (rate at most k(f_shear)); past the
    # maximum, where bonds are few, that raises the friction; a low cap lowers it
    for f_shear, direction in ((0.8, 1), (0.1, -1)):
        slip = bk.mean_field(2.0, **RATES, dt=dt, f_shear=f_shear)
        assert slip.bound_fraction > plain.bound_fraction
        assert slip.rupture_force <= f_shear and slip.friction <= slip.bound_fraction * f_shear
        assert direction * (slip.friction - plain.friction) > 0


@pytest.mark.parametrize("call, name", [
    (lambda: bk.mean_field(-1.0, 3, 1, 0.1, 0.5), "V"),
    (lambda: bk.mean_field(1.0, 0.0, 1, 0.1, 0.5), "kappa"),
    (lambda: bk.mean_field(1.0, 3, -1, 0.1, 0.5), "k_on"),
    (lambda: bk.mean_field(1.0, 3, 1, -0.1, 0.5), "k_off"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.1, 0.0), "f_beta"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.1, 0.5, f_crit=-1.0), "f_crit"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.1, 0.5, f_shear=0.0), "f_shear"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.1, 0.5, dt=-0.1), "dt"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.1, math.nan), "f_beta"),
    (lambda: bk.mean_field(1.0, 3, 1, 0.0, 0.5), "k_off = 0"),
    (lambda: bk.bound_fraction(0.0, 0.0), "k_on \\+ k_off"),
    (lambda: bk.rupture_density(1.0, 0.1, 0.5, -2.0), "rate"),
    (lambda: bk.survival(3, 1.0, 0.1, -0.5, 0.1), "f_beta"),
    (lambda: bk.monte_carlo(1.0, 3, 1, 0.1, 0.5, 0.1, sites=10, steps=10, seed=0, skip=10),
     "skip"),
    (lambda: bk.friction_maximum(3, 1, 0.1, 0.5, speeds=(1.0, 2.0)), "no maximum"),
])
def test_bad_input_names_the_bad_value(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_kernel_mode_finds_a_symmetric_peak_and_weights_count_as_repeats():
    x = np.random.default_rng(3).normal(2.0, 0.3, 4000)
    assert abs(bk.kernel_mode(x, 0.1) - 2.0) < 0.08   # sd of the estimate ~0.02
    support = np.array([1.0, 2.0, 3.0, 4.0])
    repeats = np.repeat(support, [1, 5, 2, 1])
    assert bk.kernel_mode(repeats, 0.3) == bk.kernel_mode(support, 0.3, np.array([1, 5, 2, 1.0]))
    with pytest.raises(ValueError, match="width"):
        bk.kernel_mode(x, 0.0)


def test_lifetime_ks_is_zero_for_the_law_itself_and_counts_survivors():
    forces = np.full(50, 1.0)
    pmf, tail = bk.discrete_rupture(forces, 0.05, 0.5, 0.2)
    counts = np.round(pmf * 1e5).astype(int)
    life = np.concatenate([np.repeat(np.arange(1, 51), counts),
                           np.full(int(round(tail * 1e5)), 51)])
    assert bk.lifetime_ks(life, forces, 0.05, 0.5, 0.2) < 1e-4
    assert bk.lifetime_ks(np.full(len(life), 51), forces, 0.05, 0.5, 0.2) > 0.9  # all held
