"""The stick–slip detector and classifier (analysis/stickslip.py) and the front speed
(analysis/fronts.py) on synthetic signals whose answer is known, each with a case that must
fail."""
import numpy as np
import pytest

from taichi_adhesion.analysis import fronts, stickslip as ss

V, A = 1.0, 1.0  # sliding speed and lattice spacing
T = np.arange(0.0, 200.0, 0.05)  # 20 records per a/V, as the issue asks (at least 10)
PERIOD = 2.5  # a slip of 2.5 a: no lattice multiple


def sawtooth(slip_times: np.ndarray, amplitude: float = 1.0) -> np.ndarray:
    """A force rising linearly between slips and falling by ``amplitude`` at each slip."""
    edges = np.concatenate([[T[0] - 1e-9], slip_times, [T[-1] + 1.0]])
    k = np.searchsorted(slip_times, T, side="right")
    return amplitude * (T - edges[k]) / (edges[k + 1] - edges[k])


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


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="uniformly sampled"):
        ss.analyse(np.r_[T[:10], T[11:]], np.r_[CLEAN[:10], CLEAN[11:]], V, A)
    with pytest.raises(ValueError, match="non-zero"):
        ss.analyse(T, CLEAN, 0.0, A)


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
