"""analysis/drive.py on synthetic records: a ball that sticks and slips, one that slides with
noise, one that jitters in steps shorter than a spacing; the memory time of an AR(1) friction;
the Rice–Ruina critical stiffness against the roots of the linearised motion; the slope of a
logarithmic friction. Each with a twin that the same assertion rejects."""
import math

import numpy as np
import pytest

from taichi_adhesion.analysis import drive


def stick_slip(cycles: int, period: float, vx: float, dt: float = 0.01, slip: float = 0.1):
    """A ball stuck for (1 − slip)·period, then slipping the cycle's whole advance vx·period."""
    t = np.arange(0.0, cycles * period, dt)
    phase = (t % period) / period
    v = np.where(phase < 1.0 - slip, 0.0, vx / slip)
    x = np.concatenate(([0.0], np.cumsum(v[:-1]) * dt))
    return t, x, v


def test_a_ball_that_sticks_and_slips_reads_stick_slip_with_its_slip_lengths():
    vx, period = 2.0, 3.0
    t, x, v = stick_slip(5, period, vx)
    m = drive.motion(t, x, v, vx)
    assert m.regime == "stick-slip" and m.slips == 5
    np.testing.assert_allclose(m.slip_lengths[:-1], vx * period, rtol=0.01)  # the last one is cut
    np.testing.assert_allclose(np.diff(m.slip_times), period, rtol=1e-6)
    assert m.stick_fraction == pytest.approx(0.9, abs=0.01)
    assert drive.motion(t, -x, -v, -vx).regime == "stick-slip"  # pulled the other way
    # The twin: the same slips without the sticks between them (the ball never below vx/2).
    creep = np.where(v == 0.0, 0.6 * vx, v)
    assert drive.motion(t, np.concatenate(([0.0], np.cumsum(creep[:-1]) * 0.01)), creep,
                        vx).regime == "irregular"
    # And a ball that slips as often but sticks for one record a cycle (1 % of the time): its
    # slips are counted, yet it hardly sticks, so it is not stick–slip.
    n = np.arange(t.size) % 100
    brief = np.where(n < 20, 5.0 * vx, np.where(n == 99, 0.0, vx))
    m = drive.motion(t, np.concatenate(([0.0], np.cumsum(brief[:-1]) * 0.01)), brief, vx)
    assert m.slips >= 2 and m.stick_fraction < drive.STUCK and m.regime == "irregular"


def test_noisy_sliding_is_steady_and_short_jitter_is_no_slip():
    rng = np.random.default_rng(0)
    vx, dt = 1.0, 0.02
    t = np.arange(0.0, 50.0, dt)
    v = vx * (1.0 + 0.3 * rng.standard_normal(t.size))
    x = np.cumsum(v) * dt
    m = drive.motion(t, x, v, vx)
    assert m.regime == "steady" and m.slips == 0
    # Bursts of 5 vx lasting one record advance the ball 0.1 < MIN_SLIP_LENGTH: jitter.
    jitter = np.where(np.arange(t.size) % 50 == 0, 5.0 * vx, 0.9 * vx)
    m = drive.motion(t, np.cumsum(jitter) * dt, jitter, vx)
    assert m.slips == 0 and m.regime == "steady"
    # The twin: bursts ten records long advance it 1: they are slips.
    long = np.where(np.arange(t.size) % 50 < 10, 5.0 * vx, 0.0)
    assert drive.motion(t, np.cumsum(long) * dt, long, vx).slips == 50
    with pytest.raises(ValueError, match="vx = 0"):
        drive.motion(t, x, v, 0)


def test_memory_time_of_an_ar1_friction():
    rng = np.random.default_rng(1)
    dt, n = 0.01, 400_000
    for phi in (0.9, 0.8):
        noise = rng.standard_normal(n)
        f = np.empty(n)
        f[0] = 0.0
        for i in range(1, n):  # AR(1): autocorrelation phi^k
            f[i] = phi * f[i - 1] + noise[i]
        theta = dt * (1 + phi) / (2 * (1 - phi))  # dt·(Σ_k φ^k − 1/2)
        measured = drive.memory_time(np.arange(n) * dt, 50.0 + f)
        assert measured == pytest.approx(theta, rel=0.1)
        other = dt * (1 + (phi - 0.1)) / (2 * (1 - (phi - 0.1)))  # the twin: φ 0.1 lower
        assert measured != pytest.approx(other, rel=0.1)


def unstable(k: float, slope: float, mobility: float, memory: float, mass: float) -> bool:
    """Whether the linearised motion of the module docstring has a root with Re s > 0."""
    coefficients = [mass * memory, mass + memory / mobility, 1 / mobility + k * memory + slope, k]
    if mass == 0:
        coefficients = coefficients[1:]
    return bool(np.roots(coefficients).real.max() > 0)


@pytest.mark.parametrize("mass", [0.0, 0.3])
def test_the_critical_stiffness_separates_stable_from_unstable_sliding(mass):
    slope, mobility, memory = -4.4, 1.0, 0.2
    k_c = drive.critical_stiffness(slope, mobility, memory, mass)
    assert k_c > 0
    assert unstable(0.98 * k_c, slope, mobility, memory, mass)
    assert not unstable(1.02 * k_c, slope, mobility, memory, mass)
    # The twin: a k_c 20 % low (the mass term left out, at mass 0.3) mislabels 0.9 k_c.
    assert unstable(0.9 * k_c, slope, mobility, memory, mass)
    # A drag steeper than the fall: stable at every stiffness.
    assert drive.critical_stiffness(slope, 0.1, memory, mass) == 0.0
    assert not any(unstable(k, slope, 0.1, memory, mass) for k in (0.01, 1.0, 100.0))


def test_the_slope_of_a_logarithmic_friction():
    speeds = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    forces = 100.0 - 15.0 * np.log(speeds)
    slope, chord = drive.slope(speeds, forces, 4.0)
    assert slope == pytest.approx(-15.0 / 4.0, rel=1e-9)
    assert chord == pytest.approx(-15.0 * math.log(4.0) / 6.0, rel=1e-9)
    assert slope != pytest.approx(chord, rel=0.05)  # the twin: the chord is not the slope


def test_loaded_finds_the_end_of_the_first_loading():
    e = np.concatenate((np.linspace(0, 10, 101), 10 + np.sin(np.arange(400))))
    assert drive.loaded(e) == 100
