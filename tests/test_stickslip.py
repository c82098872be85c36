"""The stick–slip detector and classifier and the mean's standard error from block averages
(analysis/stickslip.py), and the front speed (analysis/fronts.py), on synthetic signals whose
answer is known, each with a case that must fail."""
import numpy as np
import pytest

from taichi_adhesion.analysis import fronts, stickslip as ss

V, A = 1.0, 1.0  # sliding speed and lattice spacing
T = np.arange(0.0, 200.0, 0.05)  # 20 records per a/V, as the issue asks (at least 10)
PERIOD = 2.5  # a slip of 2.5 a: no lattice multiple


def sawtooth(slip_times: np.ndarray, amplitude: float = 1.0, t: np.ndarray = T) -> np.ndarray:
    """A force rising linearly between slips and falling by ``amplitude`` at each slip."""
    edges = np.concatenate([[t[0] - 1e-9], slip_times, [t[-1] + 1.0]])
    k = np.searchsorted(slip_times, t, side="right")
    return amplitude * (t - edges[k]) / (edges[k + 1] - edges[k])


def noise(sigma: float, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, sigma, len(T))


def random_slip_times(seed: int = 1) -> np.ndarray:
    """Intervals lognormal about PERIOD (σ of the log 0.8: CV ≈ 0.9)."""
    times = np.cumsum(np.random.default_rng(seed).lognormal(np.log(PERIOD), 0.8, 400))
    return times[times < T[-1]]


CLEAN = sawtooth(np.arange(PERIOD, T[-1], PERIOD))
IRREGULAR = sawtooth(random_slip_times()) + noise(0.005, 2)


def test_a_clean_sawtooth_is_periodic_with_its_period():
    r = ss.analyse(T, CLEAN + noise(0.01), V, A)
    assert r.classification == "periodic"
    assert r.period == pytest.approx(PERIOD, rel=1e-3) and r.cv < 0.05
    assert len(r.stick_slip_intervals) == len(r.intervals) >= 70  # no slip is a lattice one
    assert r.drop_median == pytest.approx(1.0, abs=0.05) and r.drop_cv < 0.05
    assert r.peak_frequency == pytest.approx(1 / PERIOD, rel=0.02)
    assert r.peak_fraction > 0.5  # a sawtooth's fundamental holds 6/π² of its power
    assert r.resolved and r.samples_per_spacing == pytest.approx(20.0)


def test_the_random_interval_sawtooth_is_not_periodic():
    """The periodic classifier's must-fail case: the same drops at random intervals."""
    r = ss.analyse(T, IRREGULAR, V, A)
    assert r.classification == "irregular" and r.cv > 0.5
    assert r.peak_fraction < ss.analyse(T, CLEAN, V, A).peak_fraction / 3  # a broad spectrum
    assert set(ss.sensitivity(T, IRREGULAR, V, A).values()) == {"irregular"}


def test_noise_is_steady_and_a_sawtooth_in_it_is_not():
    """Steady: no fall above 8σ; the must-fail case: a sawtooth of 10σ in the same noise."""
    steady = ss.analyse(T, 5.0 + noise(0.1), V, A)
    assert steady.classification == "steady" and len(steady.times) < ss.MIN_EVENTS
    assert steady.noise == pytest.approx(0.1, rel=0.05)
    assert steady.peak_fraction < 0.02
    assert ss.analyse(T, 5.0 + noise(0.1) + CLEAN, V, A).classification == "periodic"


def test_sensitivity_reports_each_factor():
    """At ×0.5 (4σ) noise of 4000 samples gives tens of swings: the report shows it."""
    report = ss.sensitivity(T, noise(0.1), V, A)
    assert list(report) == [0.5, 1.0, 2.0]
    assert report[1.0] == report[2.0] == "steady" and report[0.5] != "steady"
    th = ss.Thresholds().scaled(2.0)
    assert th.drop_sigmas == 2 * ss.DROP_SIGMAS and th.cv_periodic == 2 * ss.CV_PERIODIC
    assert th.min_events == ss.MIN_EVENTS


def test_the_washboard_is_reported_apart_and_is_not_stick_slip():
    """A ripple at f = V/a: every slip is one spacing, so the run is steady, with the line's
    amplitude in the washboard report; the must-fail case: the same ripple at a slip of 1.5 a
    is stick–slip."""
    ripple = 0.3 * np.sin(2 * np.pi * V * T / A) + noise(0.002)
    r = ss.analyse(T, ripple, V, A)
    assert r.classification == "steady"
    assert len(r.intervals) > 150 and r.lattice.all()
    line = r.washboard[0]
    assert line.k == 1 and line.frequency == pytest.approx(V / A)
    assert line.amplitude == pytest.approx(0.3, rel=0.01) and line.power_fraction > 0.99
    other = ss.analyse(T, 0.3 * np.sin(2 * np.pi * V * T / (1.5 * A)), V, A)
    assert other.classification == "periodic" and not other.lattice.any()
    assert other.period == pytest.approx(1.5 * A / V, rel=1e-3)
    assert other.washboard[0].amplitude < 1e-3


def test_a_washboard_of_two_falls_per_spacing_is_not_stick_slip():
    """Two falls per spacing (0.46 a and 0.54 a, adding up to a): the lattice's; the must-fail
    case: the same shape stretched to 1.5 a is stick–slip."""
    def shape(length):
        x = T / length
        return np.sin(2 * np.pi * x) + 2.0 * np.sin(4 * np.pi * x + 0.5) + noise(0.002)

    r = ss.analyse(T, shape(A), V, A)
    assert r.classification == "steady" and len(r.intervals) > 350 and r.lattice.all()
    assert np.allclose(np.sort(np.unique(np.round(r.slips, 2))), [0.46, 0.54], atol=0.02)
    stretched = ss.analyse(T, shape(1.5 * A), V, A)
    assert stretched.classification == "periodic" and not stretched.lattice.any()
    assert stretched.period == pytest.approx(0.75 * A / V, rel=1e-3)


B = 4.7  # a stick–slip of 4.7 spacings on the washboard


def washboard(shape: str, length: float = A, seed: int = 0) -> np.ndarray:
    """The lattice's ripple at f = V/length (a random phase): a sine or a sawtooth, each falling
    by 0.4 per period (on the slips' ramp 0.3–0.4, 4–9× the threshold)."""
    x = V * T / length + np.random.default_rng(seed).uniform()
    return 0.2 * np.sin(2 * np.pi * x) if shape == "sine" else 0.4 * (x % 1.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("shape", ["sine", "sawtooth"])
def test_a_stick_slip_on_the_washboard_is_periodic_at_its_own_period(shape, seed):
    """Slips of b = 4.7 a (drops of 1) on the ripple at f = V/a: every fall of the ripple is an
    event, the lattice's, and those between two slips do not cut their interval of 4.7 a/V
    (consecutive events' intervals, 0.1–1 a/V, read periodic at ≈ a/V or steady). The must-fail
    case: the sawtooth ripple at 1.37 a is no lattice's; its falls are slips, irregular."""
    slips = sawtooth(np.arange(B, T[-1], B))
    r = ss.analyse(T, slips + washboard(shape, seed=seed) + noise(0.005, seed), V, A)
    assert r.classification == "periodic" and r.period == pytest.approx(B, rel=0.03)
    assert abs(len(r.stick_slip_intervals) - T[-1] / B) <= 2 and r.cv < 0.1
    assert r.lattice.sum() > 150 and np.median(r.drops[1:][r.lattice]) > 4 * r.threshold
    assert r.stick_slip_drops.min() > 0.8  # no fall of the ripple counted as a slip
    off = ss.analyse(T, slips + washboard("sawtooth", 1.37 * A, seed) + noise(0.005, seed), V, A)
    assert off.classification == "irregular" and len(off.stick_slip_intervals) > 150


def marginal_ar1(phi: float, n: int, seed: int) -> np.ndarray:
    """AR(1) of unit marginal standard deviation."""
    return ar1(phi, n, seed) * np.sqrt(1.0 - phi ** 2)


@pytest.mark.parametrize("phi", [0.9, 0.95])
def test_red_noise_is_steady_and_slips_in_it_are_not(phi):
    """AR(1) about a constant, 5 records of 10⁴ samples and one of 10⁵: its σ from second
    differences is 0.27 (φ = 0.9), 0.18 (0.95) of the marginal σ, so it swings by 8 of it all the
    time (irregular before), but no faster than its spread at each lag: steady, at ×2 too. The
    must-fail cases, in the same noise: slips of 10 marginal σ at b = 2.5 a are periodic, at
    lognormal intervals (CV ≈ 0.9) irregular."""
    for seed, n in [(0, 10 ** 4), (1, 10 ** 4), (2, 10 ** 4), (3, 10 ** 4), (4, 10 ** 4),
                    (5, 10 ** 5)]:
        x = marginal_ar1(phi, n, seed)
        r = ss.analyse(np.arange(n) * 0.05, 5.0 + x, V, A)
        assert r.classification == "steady" and r.noise < 0.3, seed
    t = np.arange(10 ** 4) * 0.05
    x = marginal_ar1(phi, len(t), 0)
    assert ss.sensitivity(t, x, V, A)[2.0] == "steady"
    periodic = ss.analyse(t, x + sawtooth(np.arange(PERIOD, t[-1], PERIOD), 10.0, t), V, A)
    assert periodic.classification == "periodic"
    assert periodic.period == pytest.approx(PERIOD, rel=0.02)
    times = np.cumsum(np.random.default_rng(1).lognormal(np.log(PERIOD), 0.8, 1000))
    irregular = ss.analyse(t, x + sawtooth(times[times < t[-1]], 10.0, t), V, A)
    assert irregular.classification == "irregular" and irregular.cv > 0.5
    assert len(irregular.stick_slip_intervals) > 100


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="uniformly sampled"):
        ss.analyse(np.r_[T[:10], T[11:]], np.r_[CLEAN[:10], CLEAN[11:]], V, A)
    with pytest.raises(ValueError, match="non-zero"):
        ss.analyse(T, CLEAN, 0.0, A)


# --- the mean's standard error from block averages ----------------------------------------------
PHI = 0.9  # AR(1): τ_int = (1 + φ)/(2(1 − φ)) = 9.5; the naive σ/√N is √(2τ_int) ≈ 4.4× too small


def ar1(phi: float, n: int, seed: int) -> np.ndarray:
    """x[i] = φ·x[i−1] + ε[i], ε unit Gaussian, stationary from the first sample."""
    e = np.random.default_rng(seed).normal(size=n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1.0 - phi ** 2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def ar1_error(phi: float, n: int) -> float:
    """The exact standard deviation of the mean of n stationary AR(1) samples."""
    correlations = (1 + phi) / (1 - phi) - 2 * phi * (1 - phi ** n) / (n * (1 - phi) ** 2)
    return float(np.sqrt(correlations / ((1 - phi ** 2) * n)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_blocked_error_of_correlated_noise_is_right_and_the_naive_one_is_not(seed):
    """2^16 samples: the optimal block is 512 (128 blocks), so the estimate scatters by
    1/√254 ≈ 6 % (300 draws: mean 0.99, σ 0.06 of the true error): 20 % is over 3σ. The
    must-fail case: the naive σ/√N, 0.23 of it."""
    n = 2 ** 16
    x = ar1(PHI, n, seed)
    truth = ar1_error(PHI, n)
    assert ss.standard_error(x) == pytest.approx(truth, rel=0.2)
    naive = np.std(x, ddof=1) / np.sqrt(n)
    assert naive != pytest.approx(truth, rel=0.2) and naive < 0.3 * truth


def test_the_blocked_error_of_white_noise_and_of_a_constant():
    """4000 samples: the block of 32 (125 blocks) scatters by 6 %, as the AR(1)'s."""
    assert ss.standard_error(noise(1.0, 3)) == pytest.approx(1 / np.sqrt(len(T)), rel=0.2)
    assert ss.standard_error(np.full(100, 2.0)) == 0.0


def test_a_series_too_short_for_its_correlation_has_no_error():
    """Must fail: 256 samples of τ_int ≈ 100 (φ = 0.99) hold no plateau: the largest block's
    s_B is far below the truth, and no block meets the criterion: NaN."""
    x = ar1(0.99, 256, 0)
    assert ss.blocked_errors(x)[-1] < 0.5 * ar1_error(0.99, 256)
    assert np.isnan(ss.standard_error(x))
    assert np.isnan(ss.standard_error(np.ones(ss.MIN_BLOCKS - 1)))


# --- fronts -----------------------------------------------------------------------------------
X = np.linspace(-20.0, 20.0, 161)
TIMES = np.linspace(0.0, 4.0, 41)


def attached(speed: float, x0: float = -6.0, width: float = 0.5) -> np.ndarray:
    """A smooth attached region (1 behind the front, 0 ahead) whose edge runs at ``speed``."""
    edge = x0 + speed * TIMES[:, None]
    return 0.5 * (1.0 - np.tanh((X[None, :] - edge) / width))


@pytest.mark.parametrize("speed", [3.0, -1.5])
def test_the_front_speed_of_a_travelling_front(speed):
    front = fronts.front_speed(attached(speed), TIMES, X)
    assert front.speed == pytest.approx(speed, rel=1e-3)
    assert front.intercept == pytest.approx(-6.0, abs=0.01)
    assert front.residual < 0.01 and front.speed_error < 1e-3
    assert np.isfinite(front.positions).all()


def test_a_front_is_found_only_in_its_direction():
    """Must fail: the attached region's edge is falling; no rising front is there, and a map
    without any edge has no front."""
    with pytest.raises(ValueError, match="rising front crossing 0.5 is in 0 rows"):
        fronts.front_speed(attached(3.0), TIMES, X, edge="rising")
    with pytest.raises(ValueError, match="in 0 rows"):
        fronts.front_speed(np.ones((len(TIMES), len(X))), TIMES, X)
    positions = fronts.front_positions(1.0 - attached(3.0), X, edge="rising")
    assert np.allclose(positions, -6.0 + 3.0 * TIMES, atol=0.01)
