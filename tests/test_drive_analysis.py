"""analysis/drive.py on synthetic records: a ball that sticks and slips, one that slides with
noise, one that jitters in steps shorter than a spacing; the memory time of an AR(1) friction;
the Rice–Ruina critical stiffness against the roots of the linearised motion; the slope of a
logarithmic friction; studies/drive.py's measured critical stiffness over seeds' votes and the
runs Figure 11 and the video pick. Each with a twin that the same assertion rejects."""
import math
from pathlib import Path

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
    assert m.interval_cv == pytest.approx(0.0, abs=1e-9)
    assert math.isnan(drive.motion(t[:500], x[:500], v[:500], vx).interval_cv)  # 2 slips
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


def spring_point(k: float, seed: int, motion: drive.Motion):
    from taichi_adhesion.studies.drive import SpringPoint
    return SpringPoint(5.0, 1.0, k, seed, Path("run.h5"), motion, 80.0, 1.0, "steady", 12.0,
                       1.0, 150.0, 3.0)


def test_the_measured_critical_stiffness_and_the_runs_the_figure_shows():
    from taichi_adhesion.studies import drive as sd
    t, x, v = stick_slip(5, 3.0, 2.0)
    sticky = drive.motion(t, x, v, 2.0)
    steady = drive.motion(t, 2.0 * t, np.full(t.size, 2.0), 2.0)
    irregular = drive.motion(t[:150], x[:150], v[:150], 2.0)   # one slip only
    # Two seeds of three stick and slip at k = 1 and 4, one at 16: k_c between 4 and 16.
    votes = {1.0: [sticky, sticky, steady], 4.0: [sticky, irregular, sticky],
             16.0: [sticky, steady, steady], 64.0: [steady] * 3}
    points = [spring_point(k, i, m) for k, ms in votes.items() for i, m in enumerate(ms)]
    c = sd.measured_critical(points)
    assert (c.stick_slip, c.below, c.above, c.monotone) == ((1.0, 4.0), 4.0, 16.0, True)
    assert c.k_c == pytest.approx(8.0)
    assert sd.figure_stiffnesses(points) == [1.0, 4.0, 64.0]   # ln 4 nearer ln 8 than ln 16
    # The twin: stick–slip at the stiffest too (not monotone), and everywhere (k_c = inf).
    c = sd.measured_critical(points + [spring_point(64.0, i, sticky) for i in range(3, 7)])
    assert not c.monotone and c.below == 64.0 and math.isinf(c.k_c)
    none = sd.measured_critical([p for p in points if p.motion is steady])
    assert math.isnan(none.k_c) and none.stick_slip == ()
    assert sd.figure_stiffnesses([p for p in points if p.motion is steady]) == [1.0, 16.0, 64.0]
    # The most regular of the runs with 3 slips or more; none: a clear error.
    jittered = drive.motion(*stick_slip_jittered(), 2.0)
    best = sd.most_regular([spring_point(2.0, 0, jittered), spring_point(3.0, 0, sticky)])
    assert best.k_drive == 3.0 and jittered.interval_cv == pytest.approx(0.25, abs=0.05)
    with pytest.raises(ValueError, match="3 slips or more"):
        sd.most_regular([spring_point(2.0, 0, irregular)])


def stick_slip_jittered():
    """Five cycles of stick_slip whose periods vary by ±30 %."""
    ts, xs, vs, start = [], [], [], 0.0
    for period in (3.0, 2.1, 3.9, 2.4, 3.6):
        t, x, v = stick_slip(1, period, 2.0)
        ts.append(t + start)
        xs.append(x + (xs[-1][-1] + vs[-1][-1] * 0.01 if xs else 0.0))
        vs.append(v)
        start += period
    return np.concatenate(ts), np.concatenate(xs), np.concatenate(vs)
