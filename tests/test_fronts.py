"""analysis/fronts.py beyond the travelling front of tests/test_stickslip.py: the map's shape
checks, the rising edge, interpolation between grid points, unfinished rows and the fit's
error (exact values from hand-built maps)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from taichi_adhesion.analysis import fronts

X = np.array([0.0, 1.0, 2.0, 3.0])


@pytest.mark.parametrize("m, x", [(np.ones(4), X), (np.ones((2, 4)), X[:3]),
                                  (np.ones((2, 1)), X[:1]), (np.ones((2, 4)), X.reshape(2, 2))])
def test_a_map_that_is_not_t_by_x_is_refused(m, x):
    """Each bad shape alone is refused: a 1-D map, an x of the wrong length, x of one point,
    an x that is not 1-D."""
    with pytest.raises(ValueError, match="the map must be"):
        fronts.front_positions(m, x)


def test_two_grid_points_are_enough_for_a_front():
    """A map of two columns has one interval, so a crossing in it: interpolated at 0.5."""
    np.testing.assert_allclose(fronts.front_positions([[1.0, 0.0]], [0.0, 1.0]), [0.5])


def test_x_must_increase_and_the_edge_be_known():
    with pytest.raises(ValueError, match="increasing"):
        fronts.front_positions(np.ones((1, 4)), [0.0, 1.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="edge = 'up' is invalid"):
        fronts.front_positions(np.ones((1, 4)), X, edge="up")


def test_the_crossing_is_interpolated_linearly_and_the_first_one_is_taken():
    """Row 0 falls from 1 to 0.25 between x = 1 and 2: 0.5 lies at x = 1 + 0.5/0.75 = 5/3.
    Row 1 falls twice (x ≈ 0.5 and 2.5): the first counts. Row 2 never falls: NaN. Rising:
    row 2 rises from 0.2 to 0.8 between x = 2 and 3, at x = 2.5."""
    m = np.array([[1.0, 1.0, 0.25, 0.0], [1.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.2, 0.8]])
    falling = fronts.front_positions(m, X)
    np.testing.assert_allclose(falling[:2], [5.0 / 3.0, 0.5], rtol=1e-12)
    assert np.isnan(falling[2])
    rising = fronts.front_positions(m, X, edge="rising")
    np.testing.assert_allclose(rising, [np.nan, 1.5, 2.5], rtol=1e-12)
    # at another level: 0.75 between 1 and 0.25 lies at x = 1 + 1/3
    np.testing.assert_allclose(fronts.front_positions(m[:1], X, level=0.75), [4.0 / 3.0])


def test_a_crossing_into_a_missing_value_is_not_a_front():
    """NaN ahead of the edge (unrecorded) is not "below the level": no front in that row."""
    m = np.array([[1.0, 1.0, np.nan, np.nan], [1.0, 1.0, 0.0, 0.0]])
    positions = fronts.front_positions(m, X)
    assert np.isnan(positions[0]) and positions[1] == pytest.approx(1.5)


def test_the_fit_error_of_a_noisy_front_is_its_standard_error():
    """Positions 3t + (+e, −e, −e, +e): the line fit is exact in slope (the pattern is
    orthogonal to t, so speed = 3), residual RMS e and standard error
    sqrt(Σr²/(n − 2) / Σ(t − t̄)²) = sqrt(4e²/2 / 5)."""
    t = np.array([0.0, 1.0, 2.0, 3.0])
    e = 0.1
    x = np.linspace(-1.0, 20.0, 2101)
    edge = 3.0 * t + e * np.array([1.0, -1.0, -1.0, 1.0])
    m = (x[None, :] < edge[:, None]).astype(float)
    front = fronts.front_speed(m, t, x)
    np.testing.assert_allclose(front.positions, edge, atol=0.011)
    assert front.speed == pytest.approx(3.0, abs=0.01)
    assert front.intercept == pytest.approx(0.0, abs=0.02)
    assert front.residual == pytest.approx(e, rel=0.1)
    assert front.speed_error == pytest.approx(np.sqrt(4 * e**2 / 2 / 5), rel=0.1)
    np.testing.assert_array_equal(front.times, t)


def test_three_rows_are_the_fewest_and_their_times_must_match():
    t = np.array([0.0, 1.0, 2.0])
    m = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0], [1.0, 1.0, 1.0, 0.0]])
    front = fronts.front_speed(m, t, X)
    assert front.speed == pytest.approx(1.0) and front.residual == pytest.approx(0.0, abs=1e-12)
    assert front.speed_error == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="is in 2 rows: at least 3"):
        fronts.front_speed(m[:2], t[:2], X)
    with pytest.raises(ValueError, match="one entry per row"):
        fronts.front_speed(m, t[:2], X)


def test_three_rows_leave_one_degree_of_freedom():
    """Three noisy rows x = t + (e, −2e, e) (orthogonal to 1 and t: slope 1 exactly): the
    standard error is sqrt(Σr²/(3 − 2) / Σ(t − t̄)²) = sqrt(6e²/2) = √3·e."""
    t, e = np.array([0.0, 1.0, 2.0]), 0.1
    x = np.linspace(-1.0, 5.0, 6001)
    edge = t + e * np.array([1.0, -2.0, 1.0])
    front = fronts.front_speed((x[None, :] < edge[:, None]).astype(float), t, x)
    assert front.speed == pytest.approx(1.0, abs=1e-3)
    assert front.speed_error == pytest.approx(np.sqrt(3.0) * e, rel=0.02)


def test_a_front_is_a_value():
    front = fronts.front_speed(np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0],
                                         [1.0, 1.0, 1.0, 0.0]]), np.arange(3.0), X)
    with pytest.raises(dataclasses.FrozenInstanceError):
        front.speed = 0.0
