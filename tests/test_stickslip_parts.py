"""The parts of the stick–slip classifier (analysis/stickslip.py) one by one, beyond the end-to-end
cases of tests/test_stickslip.py: the module's constants at their boundaries, the frozen results,
the event detector's pieces (the zigzag, the parabolic peak time, the washboard's twins, the
lattice multiples, the intervals, the noise test's lags), the spectrum and the washboard's lines,
the input checks, the blocked standard error's criterion and the friction signal of a run. Each
expected value is exact or computed independently, with literal numbers where a constant sets
it (a test reading the constant would move with a wrong one)."""
from __future__ import annotations

import dataclasses
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from taichi_adhesion.analysis import stickslip as ss

PERIOD = 2.5  # slips 2.5 spacings apart: no lattice multiple


def sawtooth(slips: int) -> tuple[np.ndarray, np.ndarray]:
    """``slips`` falls by 1 every PERIOD (V = a = 1, 20 records per a/V), a rise of 1 after
    the last: ``slips`` − 1 stick–slip intervals."""
    t = np.arange(0.0, (slips + 1) * PERIOD, 0.05)
    return t, (t % PERIOD) / PERIOD


# --- constants at their boundaries, thresholds, frozen results ------------------------------------
def test_five_stick_slip_intervals_are_periodic_and_four_are_steady():
    """MIN_EVENTS = 5 (docs/friction.md): a clean sawtooth of 6 slips is periodic at its
    period, of 5 slips (4 intervals) steady; the classification alone says so too."""
    r = ss.analyse(*sawtooth(6), 1.0, 1.0)
    assert r.classification == "periodic" and len(r.stick_slip_intervals) == 5
    np.testing.assert_allclose(r.stick_slip_intervals, PERIOD, rtol=1e-9)
    r = ss.analyse(*sawtooth(5), 1.0, 1.0)
    assert r.classification == "steady" and len(r.stick_slip_intervals) == 4
    assert ss._classification(np.full(5, PERIOD), ss.Thresholds()) == "periodic"
    assert ss._classification(np.full(4, PERIOD), ss.Thresholds()) == "steady"


def test_the_threshold_is_the_larger_of_the_noise_and_the_range_floor():
    """h = max(8σ, 0.02 × (99th − 1st percentile of the detrended signal)); with σ = 0 given,
    the floor, computed here from the percentiles."""
    t, f = sawtooth(8)
    detrended = f - np.polyval(np.polyfit(np.arange(len(f)), f, 1), np.arange(len(f)))
    spread = np.percentile(detrended, 99) - np.percentile(detrended, 1)
    assert ss.analyse(t, f, 1.0, 1.0, noise=0.0).threshold == pytest.approx(0.02 * spread,
                                                                           rel=1e-12)
    assert ss.analyse(t, f, 1.0, 1.0, noise=1.0).threshold == 8.0


def test_scaled_thresholds_scale_every_level_and_cap_the_tolerance_at_half_a_spacing():
    th = ss.Thresholds().scaled(2.0)
    assert th.drop_floor == pytest.approx(0.04) and th.lattice_tolerance == pytest.approx(0.2)
    assert ss.Thresholds().scaled(10.0).lattice_tolerance == 0.5


def test_results_are_frozen():
    r = ss.analyse(*sawtooth(6), 1.0, 1.0)
    events = ss._Events(np.zeros(1), np.zeros(1), np.zeros(0), np.zeros(0, dtype=bool))
    for obj, name in [(ss.Thresholds(), "drop_sigmas"), (r, "classification"),
                      (r.washboard[0], "amplitude"), (events, "times")]:
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, 0)


def test_resolved_means_at_least_ten_records_per_spacing():
    """MIN_SAMPLES_PER_SPACING = 10: a/(V·dt) of 10 is resolved, 9.5 is not; a record starting
    at t = 7.3 (not 0) has its 20 per spacing and its spectrum's peak at 1/PERIOD."""
    t, f = sawtooth(12)
    r = ss.analyse(t + 7.3, f, 1.0, 1.0)
    assert r.samples_per_spacing == pytest.approx(20.0)
    assert r.peak_frequency == pytest.approx(1 / PERIOD, rel=0.02)
    assert dataclasses.replace(r, samples_per_spacing=10.0).resolved is True
    assert dataclasses.replace(r, samples_per_spacing=9.5).resolved is False


# --- input checks ---------------------------------------------------------------------------------
def test_eight_uniform_records_are_taken_and_anything_else_is_refused():
    """MIN_RECORDS = 8; one length, 1-D, times increasing by one interval (to 1e-6 of it)."""
    t = np.arange(8) * 0.01
    ss._uniform(t, np.zeros(8))
    ss._uniform(np.arange(100) * 0.01, np.zeros(100))  # arange's rounding is uniform enough
    with pytest.raises(ValueError, match=r"length >= 8, got \(7,\), \(7,\)"):
        ss._uniform(t[:7], np.zeros(7))
    with pytest.raises(ValueError, match=r"got \(10,\), \(9,\)"):
        ss._uniform(np.arange(10.0), np.zeros(9))
    with pytest.raises(ValueError, match=r"1-D"):
        ss._uniform(np.zeros((10, 2)), np.zeros((10, 2)))
    for bad in (np.full(10, 3.0), np.arange(10.0)[::-1], np.r_[t, 0.08 + 1e-6]):
        with pytest.raises(ValueError, match="uniformly sampled"):
            ss._uniform(bad, np.zeros(len(bad)))


@pytest.mark.parametrize("spacing", [0.0, -0.5, float("nan")])
def test_a_spacing_that_is_not_positive_is_refused(spacing):
    t, f = sawtooth(6)
    with pytest.raises(ValueError, match=r"spacing = .* > 0"):
        ss.analyse(t, f, 1.0, spacing)


@pytest.mark.parametrize("levels, name", [
    ({"drop_sigmas": -8.0}, "drop_sigmas"), ({"drop_floor": -0.02}, "drop_floor"),
    ({"drop_sigmas": float("nan")}, "drop_sigmas"), ({"cv_periodic": 0.0}, "cv_periodic"),
    ({"lattice_tolerance": 0.6}, "lattice_tolerance"), ({"lattice_tolerance": 0.0},
                                                        "lattice_tolerance"),
    ({"min_events": 0}, "min_events"), ({"min_events": 2.5}, "min_events")])
def test_thresholds_refuse_a_level_that_means_nothing(levels, name):
    """A negative level gave h < 0 (every step down an event: a periodic sawtooth read
    irregular), silently."""
    with pytest.raises(ValueError, match=f"Thresholds.{name} = "):
        ss.Thresholds(**levels)
    assert ss.Thresholds(drop_sigmas=0.0, drop_floor=0.0).drop_floor == 0.0  # 0 is allowed


@pytest.mark.parametrize("noise", [float("nan"), -0.01, float("inf")])
def test_analyse_refuses_a_noise_that_is_no_sigma(noise):
    """A NaN noise gave h = NaN (no event: a periodic sawtooth read steady), silently."""
    t, f = sawtooth(6)
    with pytest.raises(ValueError, match="noise = "):
        ss.analyse(t, f + np.random.default_rng(0).normal(0.0, 0.01, len(t)), 1.0, 1.0,
                   noise=noise)


# --- statistics and the detrending -----------------------------------------------------------------
def test_the_coefficient_of_variation_is_the_sample_one():
    """std with ddof = 1 over the mean: [1, 3] → √2/2; fewer than two values NaN, silently."""
    assert ss._cv(np.array([1.0, 3.0])) == pytest.approx(np.sqrt(2.0) / 2.0, rel=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(ss._cv(np.array([3.0]))) and np.isnan(ss._cv(np.array([])))


def test_detrending_removes_a_line_and_keeps_a_parabola_s_curvature():
    n = np.arange(20.0)
    np.testing.assert_allclose(ss._detrended(3.0 + 2.0 * n), 0.0, atol=1e-9)
    basis = np.stack([np.ones_like(n), n], axis=1)
    residual = n ** 2 - basis @ np.linalg.lstsq(basis, n ** 2, rcond=None)[0]
    np.testing.assert_allclose(ss._detrended(n ** 2), residual, atol=1e-9)
    assert np.ptp(residual) > 50


# --- the zigzag and the peak time ------------------------------------------------------------------
def test_falls_are_the_zigzag_s_swings_of_more_than_h():
    """(max, min) of each fall by more than h = 1, ended by a rise of more than h; a fall from
    the first sample (its maximum unseen) is left out, as is one the record ends in."""
    assert ss._falls(np.array([0.0, 3, 0, 3, 0, 3, 0, 4]), 1.0) == [(1, 2), (3, 4), (5, 6)]
    assert ss._falls(np.array([3.0, 0, 3, 0, 3]), 1.0) == [(2, 3)]
    assert ss._falls(np.array([5.0, 3, 0, 3, 0, 3]), 1.0) == [(3, 4)]
    assert ss._falls(np.array([0.0, 0.8, -0.5, 2.0]), 1.0) == [(1, 2)]  # rises by < h first
    assert ss._falls(np.array([0.0, 3, 0, 3, 0]), 1.0) == [(1, 2)]  # the record ends falling
    assert ss._falls(np.array([0.0, 3, 2.5, 3, 0]), 1.0) == []  # a swing of h/2 is none


DT = 0.5
TP = 2.0 + DT * np.arange(8)  # a record starting at t = 2, not 0


def parabola(vertex: float, curvature: float = 0.1) -> np.ndarray:
    return -curvature * (TP - vertex) ** 2


@pytest.mark.parametrize("i, offset", [(1, 0.2), (3, -0.35), (6, 0.45)])
def test_the_peak_time_is_the_vertex_of_a_sampled_parabola(i, offset):
    """Three samples of a parabola (a shallow one: second difference −0.05) fix its vertex,
    wherever it lies within half a step of the sample."""
    vertex = TP[i] + offset * DT
    assert ss._peak_time(TP, parabola(vertex), i) == pytest.approx(vertex, rel=1e-12)


def test_the_peak_time_moves_at_most_half_a_step_and_only_to_a_top():
    """On a parabola's flank the time moves half a step toward its vertex; at the record's ends,
    on a line (no curvature) and in a valley it is the sample's."""
    assert ss._peak_time(TP, parabola(TP[3] + 2 * DT), 3) == pytest.approx(TP[3] + 0.5 * DT)
    assert ss._peak_time(TP, parabola(TP[3] - 2 * DT), 3) == pytest.approx(TP[3] - 0.5 * DT)
    top = parabola(TP[0] - 0.3 * DT)
    assert ss._peak_time(TP, top, 0) == TP[0] and ss._peak_time(TP, -top, 7) == TP[7]
    assert ss._peak_time(TP, 3.0 * TP, 4) == TP[4]
    assert ss._peak_time(TP, -parabola(TP[4] + 0.3 * DT), 4) == TP[4]


# --- the washboard's events, the lattice multiples and the intervals -------------------------------
def test_a_fall_one_spacing_from_its_twin_up_to_four_events_away_is_the_washboard_s():
    """LATTICE_EVENTS = 4: twins (drop 1) a spacing apart with three larger falls between them
    are the washboard's (not the ones between, falling by more); with four between, none."""
    drops = np.array([1.0, 5.0, 5.0, 5.0, 1.0])
    np.testing.assert_array_equal(
        ss._recurring(np.array([0.0, 0.2, 0.4, 0.6, 1.0]), drops, 0.1, 0.1),
        [True, False, False, False, True])
    assert not ss._recurring(np.array([0.0, 0.15, 0.3, 0.45, 0.6, 1.0]), np.r_[drops, 1.0],
                             0.1, 0.1).any()


def test_a_fall_between_two_twins_is_the_washboard_s_when_it_falls_no_more_than_they_do():
    """Twins a spacing apart (drops within ``same`` = 0.2): a fall between them of at most their
    larger drop + 0.2 is the washboard's too (0.9 ≤ 1.2), one of more is not (1.4 > 1.1 + 0.2)."""
    np.testing.assert_array_equal(
        ss._recurring(np.array([0.0, 0.5, 1.0]), np.array([1.0, 0.9, 1.0]), 0.1, 0.2),
        [True, True, True])
    np.testing.assert_array_equal(
        ss._recurring(np.array([0.0, 0.5, 1.0, 1.35, 1.7]), np.array([1.0, 1.4, 1.1, 5.0, 5.0]),
                      0.1, 0.2),
        [True, False, True, False, False])


def test_lattice_multiples_are_one_to_three_spacings():
    """LATTICE_MULTIPLES = 3, within the tolerance 0.1: 1, 2.05 and 3 are; 4, 0.05 (no
    spacing at all), 1.2 and 2.5 are not."""
    np.testing.assert_array_equal(
        ss._multiple(np.array([1.0, 2.05, 3.0, 4.0, 0.05, 1.2, 2.5]), 0.1),
        [True, True, True, False, False, False, False])


def test_a_stick_slip_interval_runs_from_slip_to_slip_over_the_washboard_s_falls():
    """Events at t = 0, 1, 3, 6, 10, the second, fourth and fifth slips: the first slip's
    interval (from an event, no slip) is none; the fourth's runs from the second (5), not
    from the washboard's third."""
    intervals, closes = ss._intervals(np.array([0.0, 1.0, 3.0, 6.0, 10.0]),
                                      np.array([False, True, False, True, True]))
    np.testing.assert_array_equal(intervals, [1.0, 2.0, 5.0, 4.0])
    np.testing.assert_array_equal(closes, [False, False, True, True])
    intervals, closes = ss._intervals(np.array([0.0, 1.0, 3.0]), np.array([False, True, True]))
    np.testing.assert_array_equal(intervals, [1.0, 2.0])
    np.testing.assert_array_equal(closes, [False, True])


def ramp(n: int, falls: dict[int, float]) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """A force rising 0.25 per sample but for a fall of ``falls[i]`` from sample i to i + 2,
    symmetric about i (f[i ± 1] = f[i] − 0.25: the peak time is t[i] exactly)."""
    steps = np.full(n - 1, 0.25)
    for i, drop in falls.items():
        steps[i], steps[i + 1] = -0.25, -(drop - 0.25)
    return np.r_[0.0, np.cumsum(steps)], [(i, i + 2) for i in sorted(falls)]


T40 = np.arange(60.0)  # one record per unit time; V = 1, a = 10 samples


def test_events_are_timed_and_sized_and_lattice_multiples_are_marked():
    """Slips at t = 10, 30, 45 (drops 1, 5, 9), no two a spacing apart: intervals of 2 a (a
    lattice multiple) and 1.5 a (a stick–slip interval)."""
    f, falls = ramp(60, {10: 1.0, 30: 5.0, 45: 9.0})
    events = ss._events(T40, f, falls, 1.0, 10.0, 0.1, 0.1)
    np.testing.assert_allclose(events.times, [10.0, 30.0, 45.0], rtol=1e-12)
    np.testing.assert_allclose(events.drops, [1.0, 5.0, 9.0], rtol=1e-12)
    np.testing.assert_allclose(events.intervals, [20.0, 15.0], rtol=1e-12)
    np.testing.assert_array_equal(events.lattice, [True, False])


@pytest.mark.parametrize("extra, twin", [(0.5, True), (0.75, False)])
def test_a_twin_falls_by_no_more_than_h_and_twice_the_median_change_less(extra, twin):
    """Falls at t = 10 and 20 (one spacing) of 3 and 3 + ``extra``, then a slip at 35: with
    h = 0.1 and the median change 0.25 per sample, ``same`` = 0.6, so at 0.5 more the later is
    the earlier's twin and the slip's interval has no slip to open it (the lattice's), at 0.75
    more it is a slip and the slip's interval of 1.5 a is stick–slip."""
    f, falls = ramp(60, {10: 3.0, 20: 3.0 + extra, 35: 10.0})
    events = ss._events(T40, f, falls, 1.0, 10.0, 0.1, 0.1)
    np.testing.assert_allclose(events.intervals, [10.0, 15.0], rtol=1e-12)
    assert events.lattice[-1] == twin


# --- the noise test's lags -------------------------------------------------------------------------
def linear_fall(n: int, i: int, j: int, drop: float) -> np.ndarray:
    """0 before sample i, a linear fall by ``drop`` from i to j, ``drop`` after."""
    f = np.zeros(n)
    f[i:j + 1] = drop - drop / (j - i) * np.arange(j - i + 1)
    f[j + 1:] = drop
    return f


@pytest.mark.parametrize("lag", [1, 7, 64])
def test_the_spread_at_a_lag_is_white_noise_s_sigma(lag):
    """f[i] − f[i+L] of white noise has √2 σ at every lag: 10⁴ samples of σ = 0.3 give σ to the
    robust estimate's scatter, 1.2 % (5 % is over 4 of it)."""
    x = np.random.default_rng(lag).normal(0.0, 0.3, 10 ** 4)
    assert ss._spread(x, lag) == pytest.approx(0.3, rel=0.05)


def test_a_sudden_fall_beats_the_noise_at_some_power_of_two_lag():
    """A fall by 3 over 8 samples against a noise of period 4 (no spread at lags 4 and 8, 4.2 or
    more at lags 1, 2, 3, 9, 10): it beats it at lag 4 (a power of 2), at no lag of 1, 3, 9, …;
    against a noise of period 16 (no spread at 16) at no lag up to 8, its own length."""
    fall = linear_fall(21, 5, 13, 3.0)
    assert ss._sudden(fall, np.resize([0.0, 8, -8, 4], 21), [(5, 13)], 1.0) == [(5, 13)]
    period16 = np.resize([0.0, 8, -8, 4, 5, -3, 7, 2, -6, 1, 9, -2, 3, -7, 6, -1], 40)
    assert ss._sudden(linear_fall(40, 10, 18, 3.0), period16, [(10, 18)], 1.0) == []


def test_the_noise_test_s_lag_is_at_most_half_the_record():
    """11 samples, a fall by 5 over 8: its whole-fall lag 8 is read at 5 = ⌊11/2⌋, where the
    noise of period 5 has no spread (at 3 and 8 it has 10.5, more than the fall)."""
    noise = np.resize([0.0, 10, -10, 20, -20], 11)
    assert ss._sudden(linear_fall(11, 1, 9, 5.0), noise, [(1, 9)], 1.0) == [(1, 9)]


# --- the spectrum and the washboard's lines --------------------------------------------------------
def test_the_spectrum_drops_the_dc_bin_and_is_the_windowed_power():
    """200 samples of dt = 0.1 (bins of 0.05): lines of amplitude 1 at 0.25 and 2 at 0.6, four
    times the power (to the Hann window's leakage, 1e-3)."""
    t = np.arange(200) * 0.1
    freqs, power, window = ss._spectrum(np.cos(0.5 * np.pi * t) + 2 * np.cos(1.2 * np.pi * t),
                                        0.1)
    assert freqs[0] == pytest.approx(0.05) and len(freqs) == len(power) == 100
    assert freqs[np.argmax(power)] == pytest.approx(0.6)
    assert power[11] / power[4] == pytest.approx(4.0, rel=1e-3)
    np.testing.assert_array_equal(window, np.hanning(200))


def test_the_line_fraction_is_the_power_within_two_bins():
    """PEAK_BINS = 2: five bins of ten equal ones about the middle, three at the first; no
    power, no fraction."""
    freqs, power = np.arange(10.0), np.ones(10)
    assert ss._line_fraction(freqs, power, 5.0) == pytest.approx(0.5)
    assert ss._line_fraction(freqs, power, 0.0) == pytest.approx(0.3)
    assert ss._line_fraction(freqs, np.zeros(10), 5.0) == 0.0


TW = 3.0 + 0.05 * np.arange(800)  # 40 periods of V/a = 1 (V = a = 0.5), from t = 3
LINES = (0.3 * np.sin(2 * np.pi * TW) + 0.2 * np.cos(4 * np.pi * TW + 1)
         + 0.1 * np.sin(6 * np.pi * TW + 2))


def test_the_washboard_lines_are_the_three_harmonics_of_v_over_a():
    """WASHBOARD_HARMONICS = 3 at f = k·V/a: each line's amplitude (to 1e-5) and its share of
    the power, A_k²/ΣA² (to the window's leakage)."""
    lines = ss._washboard(TW, LINES, 0.5, 0.5, ss._spectrum(LINES, 0.05))
    assert [line.k for line in lines] == [1, 2, 3]
    np.testing.assert_allclose([line.frequency for line in lines], [1.0, 2.0, 3.0])
    np.testing.assert_allclose([line.amplitude for line in lines], [0.3, 0.2, 0.1], rtol=1e-5)
    np.testing.assert_allclose([line.power_fraction for line in lines],
                               np.array([9.0, 4.0, 1.0]) / 14.0, rtol=1e-5)
    assert len(ss.analyse(TW, LINES, 0.5, 0.5).washboard) == 3


def test_washboard_lines_stop_below_the_nyquist_frequency():
    """dt = 0.2 (Nyquist 2.5): the lines at 1 and 2, not 3."""
    t = 3.0 + 0.2 * np.arange(200)
    f = np.sin(2 * np.pi * t)
    lines = ss._washboard(t, f, 0.5, 0.5, ss._spectrum(f, 0.2))
    assert [line.frequency for line in lines] == [1.0, 2.0]


def test_the_washboard_fit_is_the_three_harmonics_and_nothing_else():
    """Over a whole number of periods the lines k = 1 … 3 are orthogonal to a constant and to
    the fourth harmonic: the fit of all of them is the three lines exactly; with no line below
    the Nyquist frequency (dt = 0.6), zero."""
    t = 3.0 + 0.1 * np.arange(400)
    lines = (0.3 * np.sin(2 * np.pi * t) + 0.2 * np.cos(4 * np.pi * t + 1)
             + 0.1 * np.sin(6 * np.pi * t + 2))
    f = lines + 5.0 + 0.7 * np.cos(8 * np.pi * t)
    np.testing.assert_allclose(ss._washboard_fit(t, f, 0.5, 0.5), lines, atol=1e-9)
    coarse = 3.0 + 0.6 * np.arange(100)
    assert not ss._washboard_fit(coarse, np.sin(2 * np.pi * coarse), 0.5, 0.5).any()


# --- the blocked standard error ---------------------------------------------------------------------
def test_blocked_errors_are_the_naive_errors_of_block_means_with_eight_blocks_or_more():
    """MIN_BLOCKS = 8: 16 samples give B = 1 and 2 (8 blocks), 8 samples B = 1, 7 none."""
    x = np.arange(16.0) ** 2
    pairs = x.reshape(8, 2).mean(axis=1)
    np.testing.assert_allclose(ss.blocked_errors(x), [np.std(x, ddof=1) / 4,
                                                      np.std(pairs, ddof=1) / np.sqrt(8)],
                               rtol=1e-12)
    assert len(ss.blocked_errors(np.arange(8.0))) == 1
    assert len(ss.blocked_errors(np.arange(7.0))) == 0


@pytest.mark.parametrize("n, block", [(32, 4), (64, 5)])
def test_the_error_is_read_at_the_first_block_with_b_cubed_over_2n_ratio_to_the_fourth(
        monkeypatch, n, block):
    """s_B/s_1 = 1, 1.6, 2.2, 2.6, 2.8, 2.9, 2.95 at B = 1 … 64: B³ > 2N (s_B/s_1)⁴ first at
    B = 16 for N = 32 (4096 > 3934), at B = 32 for N = 64 (16: 4096 < 7868)."""
    s = 0.01 * np.array([1.0, 1.6, 2.2, 2.6, 2.8, 2.9, 2.95])
    monkeypatch.setattr(ss, "blocked_errors", lambda x: s)
    assert ss.standard_error(np.zeros(n)) == s[block]


def test_the_error_is_zero_only_for_a_constant_series():
    """Pairs of [1.5, −1, −1.5, 1] average to ±0.25 and fours to 0: read at B = 2 (s_4 = 0
    is no constant series); 10 samples (one block size) have no error."""
    x = np.resize([1.5, -1.0, -1.5, 1.0], 32)
    pairs = x.reshape(16, 2).mean(axis=1)
    error = np.std(pairs, ddof=1) / 4
    assert error > 0.06 and ss.standard_error(x) == pytest.approx(error, rel=1e-12)
    assert np.isnan(ss.standard_error(np.random.default_rng(0).normal(size=10)))


# --- the friction signal of a run ------------------------------------------------------------------
def stand_in_run(*pulls: float) -> SimpleNamespace:
    """A load phase of 2 then pulls of 4 each at the speeds ``pulls``; Fx = 3 + step/100 recorded
    every 10 steps (t = step/10) and at steps 65 and 99 besides (off the record trigger)."""
    step = np.r_[np.arange(0, 10 * (2 + 4 * len(pulls)) + 1, 10), 65, 99]
    step.sort()
    phases = [{"name": "load", "duration": 2.0, "ball": "force"}]
    phases += [{"name": f"pull{i}", "duration": 4.0, "ball": "pull", "vx": v}
               for i, v in enumerate(pulls)]
    return SimpleNamespace(
        path="ss.h5", observables={"Fx": SimpleNamespace(time=step / 10, step=step,
                                                         value=3.0 + step / 100)},
        parameters={"scene": {"record_every": 10,
                              "phases": {f"{i:02d}": p for i, p in enumerate(phases)}},
                    "model": {"slab": {"spacing": 1.25}}})


def test_the_last_pull_is_the_scene_s_last_pull_phase():
    assert ss.last_pull(stand_in_run(0.5, -0.5, 0.25)).name == "pull2"
    assert ss.last_pull(stand_in_run(0.5, -0.5)).name == "pull1"
    run = stand_in_run(0.5)
    run.parameters["scene"]["phases"].pop("01")
    assert ss.last_pull(run) is None
    with pytest.raises(ValueError, match="ss.h5: the scene has no pull phase"):
        ss.friction_signal(run)


def test_the_friction_is_minus_sign_v_times_fx_on_the_record_trigger_of_the_last_pull():
    """The last pull runs over t = 6–10 at V = −0.5: its records on the trigger (not those at
    steps 65 and 99), the friction −sign(V)·Fx = +Fx, |V| and a; from t = 8 with a skip of 2."""
    t, friction, v, spacing = ss.friction_signal(stand_in_run(0.5, -0.5))
    np.testing.assert_allclose(t, [6.0, 7.0, 8.0, 9.0, 10.0])
    np.testing.assert_allclose(friction, 3.0 + t / 10)
    assert (v, spacing) == (0.5, 1.25)
    t, friction, _, _ = ss.friction_signal(stand_in_run(-0.5, 0.5), skip=2.0)
    np.testing.assert_allclose(t, [8.0, 9.0, 10.0])
    np.testing.assert_allclose(friction, -(3.0 + t / 10))
