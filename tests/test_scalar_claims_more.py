"""The scalar claims' parts on hand-built runs, continued (tests/test_scalar_claims_parts.py):
regime 5's steady friction and τ0, the far field of Fig. 3, the carried contact and the starting
slab's flatness — which loads and snapshots each reads, its edges and the text it reports
(analysis/scalar_claims.py)."""
import numpy as np
import pytest

from taichi_adhesion.analysis import scalar_claims as S
from test_scalar_claims_parts import GAP, sliding, speeds, steady
from test_validation import GRID, carried_run, field_run, lattice_slab, slab_run

# ------------------------------------------------ regime 5: steady friction


def rising(base, slope, before=None):
    """|Fx| = ``before`` (default ``base``) to t = 25, then rising at ``slope`` per unit about
    ``base`` over the last window of a run to t = 35 (records t = 25.5…35, their mean t 30.25)."""
    first = base if before is None else before
    return lambda t: -first if t <= 25.0 else -(base + slope * (t - 30.25))


def test_steady_friction_reads_every_p_ge_0_and_a_negative_load_only_if_it_keeps_contact(
        tmp_path):
    """P = 0 losing contact at one record (t = 15), |Fx| 8 in the window before the last and 10
    rising at 0.1 in it: read, +25 % (margin 1 − 0.25/0.1), change 0.1·10/10; P = −30 losing
    contact for a unit, its |Fx| doubling from 5 to 10: not read."""
    flicker = steady(tmp_path, "f", 0.0, A=lambda t: 0.0 if abs(t - 15.0) < 0.01 else 20.0,
                     Fx_of_t=rising(10.0, 0.1, before=8.0), t_end=35.0)
    lost = steady(tmp_path, "l", -30.0, A=lambda t: 0.0 if 15.0 <= t < 16.0 else 20.0,
                  Fx_of_t=lambda t: -5.0 if t <= 25.0 else -10.0, t_end=35.0)
    assert not S.keeps_contact(flicker) and not S.keeps_contact(lost)
    claim = S.steady_friction({0.0: flicker, -30.0: lost})
    assert claim.margin == pytest.approx(1 - 0.25 / 0.1)
    assert claim.measured == "P = 0: 8.0 → 10.0 (+25%), change 10%"


def test_steady_friction_drift_is_relative_to_a_mean_below_one(tmp_path):
    """|Fx| 0.5 rising at 0.005 per unit: change 0.005·10/0.5 = 10 %, margin 1 − 0.1/0.2."""
    run = steady(tmp_path, "q", 25.0, Fx_of_t=rising(0.5, 0.005), t_end=35.0)
    claim = S.steady_friction({25.0: run})
    assert claim.margin == pytest.approx(0.5) and "change 10%" in claim.measured


def test_steady_friction_needs_two_windows_of_pull(tmp_path):
    """The pull from t = 12: a run to t = 32 holds the two windows exactly and is read, one
    to 31.5 is half a unit short."""
    exact = S.steady_friction({25.0: steady(tmp_path, "e", 25.0, t_end=32.0)})
    assert exact.margin == pytest.approx(1.0)
    short = S.steady_friction({25.0: steady(tmp_path, "s", 25.0, t_end=31.5)})
    assert short.measured == "not evaluated: the pull is shorter than 20 time units"


def test_shear_stress_reads_a_contact_shorter_than_one(tmp_path):
    """A = 0.5 at P = 0 (|Fx| 0.25), 20 at P = 25 (|Fx| 10): τ 0.5 at both, one τ0."""
    runs = {0.0: steady(tmp_path, "a", 0.0, A=0.5), 25.0: steady(tmp_path, "a", 25.0)}
    claim = S.shear_stress(runs)
    assert claim.margin == pytest.approx(1.0) and "at P = [0.0, 25.0]" in claim.measured


# ------------------------------------------------ the far field

def test_far_field_reads_p25_even_when_it_loses_contact(tmp_path):
    """P = 25 losing contact at one record of the pull (t = 15), its far slab behind at 0.05."""
    run = sliding(tmp_path, "k", lambda t: speeds(behind=0.05),
                  A=lambda t: 0.0 if abs(t - 15.0) < 0.01 else 20.0)
    assert not S.keeps_contact(run)
    assert S.far_field({25.0: run}).margin == pytest.approx(1 - 0.05 / 0.1)


def test_far_speeds_read_the_upper_half_of_the_slab(tmp_path):
    """The far slab behind moving at 0.5 Vx below the median height (y < 9.5), at rest above
    it: at rest."""
    lower = sliding(tmp_path, "lo", lambda t: np.where(GRID[:, 1] < 9.5, speeds(behind=0.5), 0.0))
    behind, ahead = S.far_speeds(lower)
    assert behind.tolist() == [0.0] * 3 and ahead.tolist() == [0.0] * 3


def test_far_speeds_start_one_and_a_half_radii_from_the_centre(tmp_path):
    """The slab moving at 0.05 Vx only at 1.5 R < |x − 50| ≤ 2.5 R (10 of the 35 columns x < 35
    behind, 10 of the 34 columns x > 65 ahead): their share of the far means."""
    u = np.abs(GRID[:, 0] - 50.0)
    band = sliding(tmp_path, "band", lambda t: np.where((u > 15.0) & (u <= 25.0), 0.05, 0.0))
    behind, ahead = S.far_speeds(band)
    assert behind == pytest.approx([0.05 * 10 / 35] * 3)
    assert ahead == pytest.approx([0.05 * 10 / 34] * 3)


def test_far_speeds_with_no_automaton_on_one_side_are_at_rest_there(tmp_path):
    """The slab moved 40 to −x (x −40…59, the ball at x = 50): none beyond 1.5 R ahead."""
    run = field_run(tmp_path, "ahead", 0.05, 0.3, slab=GRID - np.array([40.0, 0.0]))
    behind, ahead = S.far_speeds(run)
    assert behind == pytest.approx([0.05] * 3) and ahead.tolist() == [0.0] * 3


def test_far_field_ratio_skips_a_load_without_snapshots_and_reports_to_three_digits(tmp_path):
    """A run keyed at P = −10 that keeps contact but has no snapshot in the pull, then P = 25:
    the near band at Vx, the far slab ahead at 0.0456: ratio 0.0456, reported 0.046."""
    bare = sliding(tmp_path, "bare", lambda t: np.zeros(len(GRID)), snapshot_dt=50.0)
    moving = sliding(tmp_path, "mv", lambda t: speeds(near=1.0, ahead=0.0456))
    claim = S.far_field_ratio({-10.0: bare, 25.0: moving})
    assert claim.margin == pytest.approx(1 - 0.0456 / 0.1)
    assert claim.measured == "P = 25: near [1.0, 1.0, 1.0], far/near [0.046, 0.046, 0.046]"


def test_far_field_ratio_fails_a_slab_at_rest_everywhere(tmp_path):
    """The whole slab at rest: far/near is 0/0, read as 0 (the floor 1e-300), so the ratio alone
    would pass (+1); the band near the contact moving at 0 < 0.1 Vx fails it: margin
    0/0.1 − 1 = −1 (the spec: "a slab that barely moves anywhere does not pass")."""
    run = sliding(tmp_path, "rest", lambda t: speeds())
    assert S.far_field_ratio({25.0: run}).margin == pytest.approx(-1.0)


def test_far_field_ratio_needs_the_near_band_at_the_far_field_rest_speed(tmp_path):
    """The far slab at rest, the near band at 0.05 Vx (under FAR_SPEED = 0.1, the speed below
    which `far_field` calls the slab at rest): margin 0.05/0.1 − 1 = −0.5 although the ratio is
    0; at 0.2 Vx the ratio's +1 and the band's 0.2/0.1 − 1 = +1 give +1."""
    slow = sliding(tmp_path, "slow", lambda t: speeds(near=0.05))
    assert S.far_field_ratio({25.0: slow}).margin == pytest.approx(-0.5)
    moving = sliding(tmp_path, "moving", lambda t: speeds(near=0.2))
    assert S.far_field_ratio({25.0: moving}).margin == pytest.approx(1.0)


def test_far_field_ratio_over_a_near_band_at_rest_is_floored(tmp_path):
    """The band near the contact at rest, the far slab ahead at 0.05: the ratio divides by the
    floor 1e-300, a finite failing margin, not −inf."""
    run = sliding(tmp_path, "rest", lambda t: speeds(ahead=0.05))
    claim = S.far_field_ratio({25.0: run})
    assert claim.margin == pytest.approx(1 - 0.05 / 1e-300 / 0.1)


# ------------------------------------------------ the carried contact

def test_carried_measures_are_zero_without_a_bonded_belt(tmp_path):
    """The belt there but none of it bonded, or no automaton in the belt at all (the slab moved
    200 along x): (0, 0, 0) in each of the 3 snapshots."""
    unbonded = carried_run(tmp_path, "u", 1.0, bonded=0.0)
    away = sliding(tmp_path, "away", lambda t: np.ones(len(GRID)), x=GRID + np.array([200.0, 0.0]))
    for run in (unbonded, away):
        assert np.array(S.carried_measures(run)) == pytest.approx(np.zeros((3, 3)))


def test_top_row_inside_the_contact_is_within_half_the_bonded_extent(tmp_path):
    """The belt (GAP ≤ 1: the top row at x 47…53) bonded, at Vx but for its automaton at x = 50
    at 0.2 Vx: inside the contact (|x − 50| < 3) is the top row at x 48…52, mean (4 + 0.2)/5;
    the belt's mean (6 + 0.2)/7."""
    belt = GAP <= 1.0
    assert np.flatnonzero(belt).tolist() == list(range(1947, 1954))
    v = np.where(belt, 1.0, 0.0)
    v[1950] = 0.2
    measures = np.array(S.carried_measures(sliding(tmp_path, "w", lambda t: v, attached=belt)))
    assert measures == pytest.approx(np.tile([1.0, 6.2 / 7, 4.2 / 5], (3, 1)))


# ------------------------------------------------ the starting slab

def test_slab_flat_reports_the_middle_it_measured(tmp_path):
    """The 40 × 8 lattice stretched to x 0…40: the middle 80 % is x 4…36."""
    x, top = lattice_slab()
    wide = slab_run(tmp_path, "wide", x * np.array([40.0 / 39.5, 1.0]), top)
    assert S.slab_flat({25.0: wide}).measured.startswith("top row's height range over x 4.0…36.0: ")
