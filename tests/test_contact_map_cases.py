"""analysis/contact_map.py beyond tests/test_contact_map.py: the map read from a run's contact
records (a stand-in run of five top-row automata, stored out of order), its grid and its
refusals, and travel's lags, frequency signal and error."""
from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from taichi_adhesion.analysis.contact_map import ContactMap, contact_map, edges, travel

T = np.arange(10.0)
XI_ROW = np.array([2.0, 1.0, 0.0, -1.0, -2.0])
"""The five automata's ball-frame positions, stored right to left."""


def records(value: np.ndarray) -> SimpleNamespace:
    return SimpleNamespace(time=T, value=value)


def contact_run(*pulls: tuple[float, float], R: float = 2.0) -> SimpleNamespace:
    """A load phase of 2 then the ``pulls`` (duration, vx); records at t = 0…9 of the ball at
    X = 10 + t/2 and the row at X + XI_ROW, the automata at ξ = 0 and 1 attached, their
    lab-frame vx = ξ/10."""
    ball = np.stack([10.0 + 0.5 * T, np.full_like(T, 5.0)], axis=1)
    position = np.stack([ball[:, :1] + XI_ROW, np.zeros((len(T), 5))], axis=2)
    attached = np.tile((XI_ROW >= 0) & (XI_ROW <= 1), (len(T), 1)).astype(np.int8)
    velocity = np.stack([np.tile(XI_ROW / 10, (len(T), 1)), np.zeros((len(T), 5))], axis=2)
    phases = [{"name": "load", "duration": 2.0, "ball": "force"}]
    phases += [{"name": f"pull{i}", "duration": d, "ball": "pull", "vx": v}
               for i, (d, v) in enumerate(pulls)]
    return SimpleNamespace(
        path="cm.h5", contact={"ball": records(ball), "position": records(position),
                               "attached": records(attached), "velocity": records(velocity)},
        parameters={"scene": {"phases": {f"{i:02d}": p for i, p in enumerate(phases)}},
                    "model": {"slab": {"spacing": 1.0}, "ball": {"R": R}}})


def test_the_map_is_the_row_on_a_ball_frame_grid_of_the_last_pull():
    """Default grid: ξ from −R to R at a quarter spacing; the attached state interpolated
    linearly (0.5 half-way between an attached and a free automaton), as the velocity."""
    m = contact_map(contact_run((8.0, 0.5)))
    np.testing.assert_array_equal(m.t, T[2:])
    np.testing.assert_allclose(m.xi, np.arange(-2.0, 2.01, 0.25))
    expected = np.interp(m.xi, [-2.0, -1.0, 0.0, 1.0, 2.0], [0.0, 0.0, 1.0, 1.0, 0.0])
    np.testing.assert_allclose(m.attached, np.tile(expected, (8, 1)))
    assert m.attached[0, list(m.xi).index(-0.5)] == 0.5
    np.testing.assert_allclose(m.vx, np.tile(m.xi / 10, (8, 1)), atol=1e-12)
    assert (m.speed, m.spacing) == (0.5, 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.speed = 1.0


def test_the_grid_can_be_set_and_is_nan_beyond_the_row():
    m = contact_map(contact_run((8.0, 0.5)), half_width=3.0, step=0.5)
    np.testing.assert_allclose(m.xi, np.arange(-3.0, 3.01, 0.5))
    assert np.isnan(m.attached[:, [0, 1, -2, -1]]).all() and np.isfinite(m.attached[:, 2:-2]).all()


def test_the_records_are_those_of_the_last_pull_from_the_skip():
    """Pulls over t = 2–6 at +0.5 and 6–10 at −0.5: the last one, its records from t = 6 (its
    start; its end at 10 is past the records) or from 6 + 1 with the skip."""
    run = contact_run((4.0, 0.5), (4.0, -0.5))
    m = contact_map(run)
    np.testing.assert_array_equal(m.t, T[6:])
    assert m.speed == -0.5
    np.testing.assert_array_equal(contact_map(run, skip=1.0).t, T[7:])


def test_a_map_needs_contact_records_a_pull_and_three_records():
    run = contact_run((8.0, 0.5))
    with pytest.raises(ValueError, match="1 contact-map records after t = 9; at least 3"):
        contact_map(run, skip=7.0)
    with pytest.raises(ValueError, match="2 contact-map records after t = 8; at least 3"):
        contact_map(run, skip=6.0)
    assert len(contact_map(run, skip=5.0).t) == 3
    run.parameters["scene"]["phases"].pop("01")
    with pytest.raises(ValueError, match="cm.h5: the scene has no pull phase"):
        contact_map(run)
    run.contact = {}
    with pytest.raises(ValueError, match="cm.h5 has no contact map"):
        contact_map(run)


TIMES = np.arange(0.0, 40.0, 0.05)
XI = np.arange(-15.0, 15.0, 0.25)
WAVE = (np.sin(2 * np.pi * (XI[None, :] - 0.4 * TIMES[:, None]) / 4.0) > 0) * (np.abs(XI) < 10)


def test_travel_follows_up_to_a_quarter_of_the_records_or_max_lag():
    """A clean wave keeps its correlation peak: every lag up to k/4 (or max_lag) is used."""
    r = travel(WAVE.astype(float), TIMES, XI)
    assert r.lags == len(TIMES) // 4
    assert r.speed_error < 1e-3 * abs(r.speed)
    assert travel(WAVE.astype(float), TIMES, XI, max_lag=10).lags == 10


def test_the_frequency_is_read_from_the_size_signal_when_given():
    """The map's own line is 0.4/4 = 0.1; a size signal at 0.3 gives 0.3."""
    size = np.sin(2 * np.pi * 0.3 * TIMES)
    r = travel(WAVE.astype(float), TIMES, XI, size=size)
    assert r.frequency == pytest.approx(0.3, rel=0.02)
    assert travel(WAVE.astype(float), TIMES, XI).frequency == pytest.approx(0.1, rel=0.02)


def test_a_pattern_needs_min_lags_lags():
    """max_lag = MIN_LAGS (5) is enough; 4 lags are not."""
    assert travel(WAVE.astype(float), TIMES, XI, max_lag=5).lags == 5
    with pytest.raises(ValueError, match=r"followed over 4 lag\(s\), fewer than MIN_LAGS = 5"):
        travel(WAVE.astype(float), TIMES, XI, max_lag=4)


def test_the_strongest_line_is_read_to_an_eighth_of_a_bin():
    """The record is 40 long (bins of 1/40): a line at 12 3/8 bins lies on the eighth-bin grid
    and is read there exactly; one at 2.5 bins is above the Hann window's main lobe (2 bins)
    and is found."""
    for bins in (12.375, 2.5):
        size = np.sin(2 * np.pi * bins / 40.0 * TIMES)
        assert travel(WAVE.astype(float), TIMES, XI, size=size).frequency == pytest.approx(
            bins / 40.0, abs=1e-12)


def test_pulled_backwards_the_front_is_on_the_left_at_any_speed():
    """The edges' sides follow the sign of the pull, at −0.5 as at −1."""
    xi = np.arange(-2.0, 3.0)
    zone = ((xi > -1.5) & (xi < 0.5)).astype(float)[None, :]  # attached at ξ = −1 and 0
    rear, front = edges(ContactMap(T[:1], xi, zone, 0 * zone, speed=-0.5, spacing=1.0))
    assert front[0] < rear[0]
    np.testing.assert_allclose([front[0], rear[0]], [-1.5, 0.5])


def test_a_standing_pattern_is_followed_from_rest():
    """A pattern breathing in place with records 0.8 apart, its peaks 1 apart: the first lag is
    searched from zero speed (the nearest peak at 0), not from a guessed one."""
    t = np.arange(0.0, 80.0, 0.8)
    xi = np.arange(-5.0, 5.0, 0.05)
    field = (1.0 + 0.5 * np.sin(0.02 * t))[:, None] * np.sin(2 * np.pi * xi)[None, :]
    r = travel(field, t, xi)
    assert abs(r.speed) < 1e-6


def test_a_small_line_on_a_large_mean_is_found():
    """The size signal's mean (1000) is removed before its spectrum: the line at 0.3 is found,
    not the window's leakage of the mean."""
    size = 1000.0 + np.sin(2 * np.pi * 0.3 * TIMES)
    assert travel(WAVE.astype(float), TIMES, XI, size=size).frequency == pytest.approx(0.3)


def test_a_travel_is_a_value():
    with pytest.raises(dataclasses.FrozenInstanceError):
        travel(WAVE.astype(float), TIMES, XI).speed = 0.0


def test_the_peak_followed_is_the_one_at_the_predicted_shift():
    """A standing pattern of the shortest wavelength, two grid steps (columns alternate in
    sign): its correlation peaks every two steps, and the one followed is at shift 0, where
    the pattern is, not one a step to either side of the prediction."""
    t = np.arange(0.0, 80.0, 0.8)
    xi = np.arange(-5.0, 5.0, 0.25)
    field = (1.0 + 0.5 * np.sin(0.02 * t))[:, None] * (-1.0) ** np.arange(len(xi))[None, :]
    assert abs(travel(field, t, xi).speed) < 1e-6


def test_the_strongest_line_is_by_power_summed_over_the_columns():
    """A line at 0.3 of amplitude 3 in one column against one at 0.2 of amplitude 2 in two:
    power 9 against 4 + 4, so 0.3 (summed amplitudes would say 0.2: 3 against 4)."""
    line = lambda f, a: a * np.sin(2 * np.pi * f * TIMES)
    size = np.stack([line(0.3, 3.0), line(0.2, 2.0), line(0.2, 2.0)], axis=1)
    assert travel(WAVE.astype(float), TIMES, XI, size=size).frequency == pytest.approx(0.3)
    # in three columns, 0.2 has the power (12 against 9; cubed amplitudes would say 24 < 27)
    size = np.column_stack([size, line(0.2, 2.0)])
    assert travel(WAVE.astype(float), TIMES, XI, size=size).frequency == pytest.approx(0.2)


def test_no_line_is_read_inside_the_window_main_lobe():
    """A line at 1.5 bins lies inside the lowest 2 (zero's main lobe): what is read is above."""
    size = np.sin(2 * np.pi * 1.5 / 40.0 * TIMES)
    assert travel(WAVE.astype(float), TIMES, XI, size=size).frequency >= 2 / 40.0


def test_a_pattern_moving_steps_per_record_is_followed_from_its_first_lag():
    """At 2.5 with records 0.3 apart the wave moves 3 grid steps per record: the first lag's
    peak is a local maximum 3 steps from the prediction (0), not a slope point nearer it."""
    t = np.arange(0.0, 60.0, 0.3)
    wave = (np.sin(2 * np.pi * (XI[None, :] - 2.5 * t[:, None]) / 4.0) > 0) * (np.abs(XI) < 10)
    assert travel(wave.astype(float), t, XI).speed == pytest.approx(2.5, rel=0.01)
