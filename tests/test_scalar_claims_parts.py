"""The scalar claims' parts on hand-built runs with known answers: the margins at and beside
their thresholds, which runs and records each claim reads, the spec texts against the margins
they describe, and the text a claim reports (analysis/scalar_claims.py)."""
import dataclasses
import math
import os
import re

import h5py
import numpy as np
import pytest

from taichi_adhesion.analysis import scalar_claims as S
from taichi_adhesion.analysis.validation_report import LOADS
from taichi_adhesion.io.h5md import RunWriter, open_run
from taichi_adhesion.scene import hold, paper
from taichi_adhesion.simulate.writers import LATTICE
from test_summary import synthetic
from test_validation import (GAMMA, GRID, R_FAR, carried_run, detaching, field_run,
                             lattice_slab, negative, slab_run)


def steady(tmp_path, name, load, D=1.0, A=20.0, dt=0.5, **kw):
    """The paper scene at ``load`` recorded every ``dt``, with D_ind and A constant (numbers)
    unless given as functions of t; ``kw`` as ``synthetic``'s."""
    return synthetic(tmp_path / f"{name}{load}.h5", load, D if callable(D) else lambda t: D,
                     A if callable(A) else lambda t: A, dt=dt, **kw)


def depths(tmp_path, name, by_load):
    """One run per load with D_ind constant at ``by_load[load]`` (A = 10)."""
    return {p: steady(tmp_path, name, p, D=d, A=10.0) for p, d in by_load.items()}


def test_hold_runs_cover_every_non_negative_load_of_the_report():
    """`settled` compares D(12) with D_eq at every P ≥ 0 the report runs."""
    assert S.HOLD_LOADS == tuple(p for p in LOADS if p >= 0)


def test_no_records_is_no_contact_margin():
    assert math.isnan(S.contact_margin(np.zeros(0)))
    assert S.SADDLE_DEPTH_SPEC.result("", S.contact_margin(np.zeros(0))).margin == -math.inf


def test_mean_friction_is_over_the_pull_or_the_mask_and_the_pull_is_the_pulling_phase(tmp_path):
    """|Fx| 1 before the pull (t = 12), 3 during it: the default mean is the pull's; a scene
    whose pulling phase has another name is read the same."""
    def fx(t):
        return -1.0 if t < 12.0 else -3.0

    run = steady(tmp_path, "f", 25.0, Fx_of_t=fx)
    assert S.mean_abs_fx(run) == pytest.approx(3.0)
    before = run.observables["Fx"].time < 11.95
    assert S.mean_abs_fx(run, before) == pytest.approx(1.0)
    base = paper()
    drag = dataclasses.replace(base, phases=(*base.phases[:2],
                                             dataclasses.replace(base.phases[2], name="drag")))
    renamed = steady(tmp_path, "d", 25.0, Fx_of_t=fx, scene=drag)
    assert S.mean_abs_fx(renamed) == pytest.approx(3.0) and S.keeps_contact(renamed)


# ------------------------------------------------ the spec texts state the margins scored

def test_saddle_text_states_the_interval_and_margin_scored(tmp_path):
    """P0 at either edge of the interval the claim states scores 0, at its middle 1, and the
    margin follows the formula the spec's unit states."""
    lo, hi = map(float, re.search(r"lies in \[(\S+), (\S+)\]", S.SADDLE_SPEC.claim).groups())
    mid, half = map(float, re.search(r"1 − \|P0 − (\S+)\| / (\S+) ", S.SADDLE_SPEC.unit).groups())
    assert lo < hi

    def at(p0):
        return S.saddle(depths(tmp_path, f"s{p0:g}_", {p0 - 5.0: -1.0, p0 + 5.0: 1.0})).margin

    assert at(lo) == pytest.approx(0.0, abs=1e-12) and at(hi) == pytest.approx(0.0, abs=1e-12)
    assert at(0.5 * (lo + hi)) == pytest.approx(1.0)
    assert at(-8.0) == pytest.approx(1 - abs(-8.0 - mid) / half)


def test_hold_text_states_the_bonded_margin_scored(tmp_path):
    """Nothing bonded from t = 20 on (80 of the pull's 181 records bonded): the hold margin is
    the bonded margin as the spec's unit writes it."""
    threshold, width = map(float, re.search(
        r"\(\(fraction of records bonded − (\S+)\) / (\S+)\)", S.HOLD.unit).groups())
    lost = negative(tmp_path, "l", -10.0, lambda t: 20.0 if t < 20 else 0.0)
    claim = S.sliding_under_negative_load({-10.0: lost})
    assert claim.margin == pytest.approx((S.bonded_fraction(lost) - threshold) / width)
    assert S.bonded_fraction(lost) == pytest.approx(80 / 181)


# ------------------------------------------------ regime 1: growth and settling

def test_growth_needs_two_non_negative_loads_and_reads_small_and_flat_steps(tmp_path):
    """D 1.25 → 1.5 (a step under 1: still even growth), A and |Fx| growing too: margin +1 at
    P = 0, 25 alone; a run at P = −1 is not in the series; a flat series scores 0."""
    def grown(name, by_load):
        return {p: steady(tmp_path, name, p, D=d, A=10.0 + p) for p, d in by_load.items()}

    two = S.positive_loads(grown("g", {0.0: 1.25, 25.0: 1.5}))
    assert two.margin == pytest.approx(1.0)
    assert "P = [0.0, 25.0]: D(t=12) = [1.25, 1.5] (margin +1.00)" in two.measured
    below = S.positive_loads(grown("b", {-1.0: 9.0, 0.0: 1.25, 25.0: 1.5}))
    assert below.margin == pytest.approx(1.0)
    flat = S.positive_loads(grown("f", {0.0: 1.0, 25.0: 1.0, 50.0: 1.0}))
    assert flat.margin == pytest.approx(0.0)


def test_growth_reports_the_loads_to_a_tenth_and_the_series_to_hundredths(tmp_path):
    """P = 12.5 is reported as run, D = 1.234 as 1.23."""
    runs = {p: steady(tmp_path, "t", p, D=d, A=10.0 + p)
            for p, d in {0.0: 1.234, 12.5: 1.5}.items()}
    measured = S.positive_loads(runs).measured
    assert measured.startswith("P = [0.0, 12.5]: D(t=12) = [1.23, 1.5] (margin +1.00)")


def test_settled_reads_non_negative_loads_and_reports_the_rate_to_three_digits(tmp_path):
    """dD/dt = 0.0123 at the end of the load: margin 1 − 0.0123/0.05; a creeping run at
    P = −1 is not read."""
    creeping = steady(tmp_path, "c", -1.0, D=lambda t: 0.4 * t)
    slow = steady(tmp_path, "s", 25.0, D=lambda t: 1.0 + 0.0123 * t)
    claim = S.settled({-1.0: creeping, 25.0: slow})
    assert claim.margin == pytest.approx(1 - 0.0123 / 0.05)
    assert "dD/dt at the end of the load: [0.012] at P = [25.0]" in claim.measured


def test_settled_reads_the_rate_at_p0_and_reports_the_loads_to_a_tenth(tmp_path):
    """P = 0 creeping at 0.0123, P = 12.5 still: the margin is P = 0's, 1 − 0.0123/0.05."""
    runs = {0.0: steady(tmp_path, "c", 0.0, D=lambda t: 1.0 + 0.0123 * t),
            12.5: steady(tmp_path, "s", 12.5)}
    claim = S.settled(runs)
    assert claim.margin == pytest.approx(1 - 0.0123 / 0.05)
    assert "at P = [0.0, 12.5]" in claim.measured


def held(tmp_path, name, D):
    """A hold run (scene.hold, to t = 40) at P = 25 with D_ind constant at ``D``."""
    return {25.0: steady(tmp_path, name, 25.0, D=D, A=30.0, t_end=40.0, scene=hold())}


def test_settled_scores_the_peak_to_peak_and_fails_without_an_equilibrium_depth(tmp_path):
    """D dips by 0.05 at t = 11, symmetric in the last 2 units of the load (rate 0), back at
    D_eq = 2 by t = 12: margin 1 − 0.05/(0.05·2); D_eq = 0 is no scale: fails."""
    dip = steady(tmp_path, "d", 25.0, D=lambda t: 2.0 - 0.05 * max(0.0, 1.0 - abs(t - 11.0)))
    claim = S.settled({25.0: dip}, held(tmp_path, "h2", 2.0))
    assert claim.margin == pytest.approx(1 - 0.05 / (0.05 * 2.0), abs=1e-6)
    zero = S.settled({25.0: dip}, held(tmp_path, "h0", 0.0))
    assert zero.margin == -math.inf and "P = 25: D_eq = 0" in zero.measured
    off = S.settled({25.0: steady(tmp_path, "o", 25.0, D=2.0)}, held(tmp_path, "h1", 2.02))
    assert "D(12) = 2.000, D_eq = 2.020 (-1.0%)" in off.measured


def test_equilibrium_depth_includes_the_record_ten_units_before_the_end(tmp_path):
    """A hold run to t = 40 recorded every 0.5, D = 2 but +1 at t = 30 and +3 at 29.5: the
    last 10 units are the 21 records t = 30…40, their mean 2 + 1/21."""
    def D(t):
        return 2.0 + (1.0 if abs(t - 30.0) < 0.01 else 0.0) + (3.0 if abs(t - 29.5) < 0.01 else 0.0)

    assert S.equilibrium_depth(held(tmp_path, "w", D)[25.0]) == pytest.approx(2.0 + 1.0 / 21)


def test_load_end_depth_reads_the_last_two_units_of_the_load(tmp_path):
    """Records every 0.5: D = 2 but +1 at t = 9.5 and +2 at 12.5 (outside t = 10…12), +0.3 at
    10 and −0.2 at 11.5 (inside): D(12) = 2 and peak-to-peak 0.5."""
    bumps = {9.5: 1.0, 10.0: 0.3, 11.5: -0.2, 12.5: 2.0}

    def D(t):
        return 2.0 + sum(b for at, b in bumps.items() if abs(t - at) < 0.01)

    d12, ptp = S.load_end_depth(steady(tmp_path, "e", 25.0, D=D))
    assert d12 == pytest.approx(2.0) and ptp == pytest.approx(0.5)


# ------------------------------------------------ regime 2: the saddle

def test_saddle_depth_reads_the_contact_of_the_last_two_units_of_the_load(tmp_path):
    """No contact before t = 10 nor in the pull; within t = 10…12 (5 records) A = 20 but 10 at
    t = 11: the contact margin is 10 / 18; with A constant the depth margin 1 − |D| scores."""
    def A(t):
        return 0.0 if t < 9.95 or t > 12.05 else (10.0 if abs(t - 11.0) < 0.01 else 20.0)

    thin = S.saddle_depth({-10.0: steady(tmp_path, "t", -10.0, D=0.1, A=A)})
    assert thin.margin == pytest.approx(10.0 / 18.0)
    deep = S.saddle_depth({-10.0: steady(tmp_path, "d", -10.0, D=0.5)})
    assert deep.margin == pytest.approx(0.5)


def test_zero_depth_load_is_the_highest_crossing_interpolated(tmp_path):
    runs = depths(tmp_path, "z", {-10.0: -0.5, -5.0: 1.5, 25.0: 4.0})
    p0, text = S.zero_depth_load(runs)
    assert p0 == pytest.approx(-10.0 + 5.0 * 0.5 / 2.0)
    assert text == "P0 = -8.8 (D = -0.50 at P = -10, 1.50 at P = -5)"
    twice = depths(tmp_path, "w", {-20.0: -1.0, -10.0: 1.0, -5.0: -1.0, 0.0: 1.0})
    assert S.zero_depth_load(twice)[0] == pytest.approx(-2.5)
    shallow = depths(tmp_path, "s", {-10.0: 0.5, 0.0: 0.2})
    assert S.zero_depth_load(shallow)[1].endswith("(≥ 0)")


def test_saddle_bounds_without_a_crossing(tmp_path):
    """D < 0 at every load up to −5 (the interval's upper edge): P0 > −5, margin 0; up to −10
    only, or D ≥ 0 falling without a crossing: P0 not located."""
    above = S.saddle(depths(tmp_path, "a", {-30.0: -3.0, -25.0: -2.0, -5.0: -1.0}))
    assert above.margin == pytest.approx(0.0) and above.measured.endswith(": P0 > -5")
    inside = S.saddle(depths(tmp_path, "i", {-20.0: -2.0, -10.0: -1.0}))
    assert inside.status == "not evaluated"
    falling = S.saddle(depths(tmp_path, "f", {-10.0: 0.5, 0.0: 0.2}))
    assert falling.status == "not evaluated"


def test_saddle_needs_two_loads_and_bounds_by_the_lowest_or_highest(tmp_path):
    """One load locates nothing; D < 0 (but above −1) up to −10 only: P0 > −10, in or out of
    the interval; D ≥ 0 from −50 on: P0 < −50, the margin and text of the lowest load."""
    one = S.saddle(depths(tmp_path, "o", {-20.0: 1.0}))
    assert one.measured == "not evaluated: needs at least two loads"
    shallow = S.saddle(depths(tmp_path, "s", {-20.0: -0.5, -10.0: -0.5}))
    assert shallow.status == "not evaluated"
    below = S.saddle(depths(tmp_path, "b", {-50.0: 1.0, -30.0: 1.0, 25.0: 4.0}))
    assert below.measured.endswith(": P0 < -50") and below.margin == pytest.approx(1 - 40 / 5)


def test_zero_depth_load_without_a_crossing_says_on_which_side_d_lies(tmp_path):
    """D ≥ 0 everywhere (0.456 reported 0.46; above and below 1: a crossing of 1 is not one of
    0), D < 0 everywhere (above −1 at one load), or D falling through 0: no P0."""
    cases = {"p": ({-10.0: 0.456, -5.0: 1.5}, "[0.46, 1.5] at P = [-10.0, -5.0] (≥ 0)"),
             "n": ({-20.0: -2.0, -10.0: -0.5}, "[-2.0, -0.5] at P = [-20.0, -10.0] (< 0)"),
             "m": ({-10.0: 0.5, 0.0: -1.0}, "[0.5, -1.0] at P = [-10.0, 0.0] (mixed)")}
    for name, (by_load, text) in cases.items():
        assert S.zero_depth_load(depths(tmp_path, name, by_load)) == \
            (None, f"no crossing: D(t=12) = {text}")


# ------------------------------------------------ regimes 3–4: negative loads

def intermittent(tmp_path, name, load):
    """Contact lost for one unit of the pull (t = 15…16), back to the end: neither kept nor
    detached."""
    return steady(tmp_path, name, load, A=lambda t: 0.0 if 15.0 <= t < 16.0 else 20.0)


def test_detachment_bracket_reads_detaching_loads_below_the_contact_kept(tmp_path):
    gone = {p: detaching(tmp_path, "g", p, 0.1) for p in (-45.0, -50.0)}
    assert S.detachment_bracket(gone) == (-45.0, None)
    mixed = {-45.0: gone[-45.0], -30.0: intermittent(tmp_path, "i", -30.0),
             -10.0: steady(tmp_path, "k", -10.0)}
    assert S.detachment_bracket(mixed) == (-45.0, -10.0)
    assert "saddle: P0 = -7.5" in S.thresholds(depths(tmp_path, "t", {-10.0: -1.0, -5.0: 1.0}))


def test_thresholds_name_the_end_the_loads_do_not_bracket(tmp_path):
    gone = {p: detaching(tmp_path, "g", p, 0.1) for p in (-45.0, -50.0)}
    assert S.thresholds(gone).endswith("detachment threshold not bracketed by the loads run "
                                       "(detaches: -45, keeps contact: none)")
    kept = {p: steady(tmp_path, "k", p) for p in (-10.0, 25.0)}
    assert S.thresholds(kept).endswith("(detaches: none, keeps contact: from -10)")


def test_hold_without_snapshots_in_the_pull_fails(tmp_path):
    """Bonded at every record, but no snapshot measures the surface's raise: −inf."""
    bare = steady(tmp_path, "b", -10.0, model={"ball": {"R": R_FAR, "gamma": 0.1}},
                  reference={"surface_y": 19.0, "top": list(range(1900, 2000))})
    claim = S.sliding_under_negative_load({-10.0: bare})
    assert claim.margin == -math.inf
    assert "surface raised [] against the far RMS [] (margin -inf)" in claim.measured


def test_surface_raise_takes_the_rms_beyond_two_radii(tmp_path):
    """The top row (y = 19, x 0…99; the ball at x = 50, R = 10) raised 1 within R, alternating
    ±0.1 only at 2 R < |x − 50| ≤ 3 R (x 20…29, 71…80: 20 automata of the 59 beyond 2 R, their
    mean 0): the raise 1 and the RMS 0.1·√(20/59) in each snapshot."""
    x0 = GRID.copy()
    top = np.arange(1900, 2000)
    u = np.abs(x0[top, 0] - 50.0)
    x0[top[u <= R_FAR], 1] += 1.0
    rough = top[(u > 2 * R_FAR) & (u <= 3 * R_FAR)]
    x0[rough, 1] += 0.1 * (-1.0) ** np.arange(len(rough))
    measured = S.surface_raise(field_run(tmp_path, "rms", 0.0, 0.0, slab=x0))
    assert np.array(measured) == pytest.approx(np.tile([1.0, 0.1 * math.sqrt(20 / 59)], (3, 1)))


def test_surface_raise_needs_the_top_row_near_and_far_from_the_ball(tmp_path):
    """The slab moved 200 along x (no top row within R of the ball), or squeezed into x 40…60
    (none beyond 2 R): no snapshot measures the raise."""
    off = field_run(tmp_path, "off", 0.0, 0.0, slab=GRID + np.array([200.0, 0.0]))
    squeezed = field_run(tmp_path, "sq", 0.0, 0.0, slab=GRID * np.array([0.2, 1.0]) + [40.0, 0.0])
    assert S.surface_raise(off) == [] and S.surface_raise(squeezed) == []


def test_small_contact_reads_both_loads_and_fails_against_no_reference_contact(tmp_path):
    runs = {-10.0: steady(tmp_path, "a", -10.0, A=20.0), -5.0: steady(tmp_path, "a", -5.0, A=10.0),
            25.0: steady(tmp_path, "a", 25.0, A=30.0)}
    assert S.small_contact(runs).margin == pytest.approx(1 - 20 / 30)
    bare = {**runs, 25.0: steady(tmp_path, "z", 25.0, A=0.0)}
    assert S.small_contact(bare).margin == -math.inf
    thin = {-10.0: steady(tmp_path, "t", -10.0, A=0.25), 25.0: steady(tmp_path, "t", 25.0, A=0.5)}
    assert S.small_contact(thin).margin == pytest.approx(1 - 0.25 / 0.5)  # A(25) < 1 scales too


def test_levitation_band_against_the_reference_friction(tmp_path):
    """|Fx| 0.04 levitating against P = 25's 0.8: 5 %, margin min(0.04/0.008 − 1, 1 − 0.2);
    against a P = 25 with no friction: fails."""
    low = steady(tmp_path, "v", -20.0, D=-1.0, Fx_of_t=lambda t: -0.04)
    ref = steady(tmp_path, "r", 25.0, A=30.0, Fx_of_t=lambda t: -0.8)
    claim = S.levitation_friction({25.0: ref, -20.0: low})
    assert claim.margin == pytest.approx(0.8)
    assert "P = -20: mean |Fx| = 0.04 (5% of P = 25's 0.8)" in claim.measured
    still = steady(tmp_path, "s", 25.0, A=30.0, Fx_of_t=lambda t: 0.0)
    assert S.levitation_friction({25.0: still, -20.0: low}).margin == -math.inf


def test_levitation_band_scores_its_lower_edge_in_units_of_it(tmp_path):
    """|Fx| 0.012 against P = 25's 0.8: 1.5 %, above the 1 % floor (0.008) by half of it:
    margin 0.5 (the upper edge, 1 − 0.012/0.2, is farther)."""
    low = steady(tmp_path, "v", -20.0, D=-1.0, Fx_of_t=lambda t: -0.012)
    ref = steady(tmp_path, "r", 25.0, A=30.0, Fx_of_t=lambda t: -0.8)
    assert S.levitation_friction({25.0: ref, -20.0: low}).margin == pytest.approx(0.5)


def test_no_load_levitating_reports_each_loads_depth_and_bonding(tmp_path):
    ref = steady(tmp_path, "r", 25.0, A=30.0)
    claim = S.levitation_friction({25.0: ref, -20.0: steady(tmp_path, "p", -20.0, D=1.0)})
    assert claim.margin == -1.0
    assert claim.measured == ("no load levitates: P = -20: max D over the pull 1.00, bonded in "
                              "100% of the records; not run: P = -30")


def test_levitation_reads_every_negative_load_and_no_other(tmp_path):
    """P = −30 pressed (D > 0), P = −1 levitating at 5 % of P = 25's friction: passes by 0.8;
    a frictionless "levitating" run at P = 0 is not a levitation load."""
    ref = steady(tmp_path, "r", 25.0, A=30.0)  # |Fx| = A/2 = 15
    runs = {25.0: ref, -30.0: steady(tmp_path, "p", -30.0, D=1.0),
            -1.0: steady(tmp_path, "v", -1.0, D=-1.0, Fx_of_t=lambda t: -0.75),
            0.0: steady(tmp_path, "z", 0.0, D=-1.0, Fx_of_t=lambda t: 0.0)}
    assert S.levitation_friction(runs).margin == pytest.approx(1 - 0.05 / 0.25)


def test_detachment_reads_both_loads_thin_contacts_and_clips(tmp_path):
    """Load phase t = 2…12, records every 0.5. Lost late at P = −50: its margin scores; a thin
    contact (A = 0.5) to t = 8 is contact: (12 − 7.5)/10; lost in the relax phase, or never
    made: +1."""
    def lost(name, A):
        return {p: steady(tmp_path, name, p, D=0.0, A=A, model=GAMMA) for p in (-45.0, -50.0)}

    quick = steady(tmp_path, "q", -45.0, D=0.0, A=lambda t: 20.0 if t < 5 else 0.0, model=GAMMA)
    late = {-45.0: quick, -50.0: detaching(tmp_path, "l", -50.0, 0.1)}
    assert S.detachment(late).margin == pytest.approx(-0.09, abs=0.011)
    thin = S.detachment(lost("t", lambda t: 0.5 if t < 8 else 0.0))
    assert thin.margin == pytest.approx(0.45)
    assert S.detachment(lost("r", lambda t: 20.0 if t < 1 else 0.0)).margin == 1.0
    never = S.detachment(lost("n", 0.0))
    assert never.margin == 1.0 and "last contact at t = -inf" in never.measured


# ------------------------------------------------ regime 5: steady friction, one τ0

def test_steady_friction_scores_the_drift_and_small_or_zero_friction(tmp_path):
    """|Fx| 10 to t = 25, then rising at 0.1 per unit about a mean of 10 over the last window
    (records t = 25.5…35, mean t 30.25): change 0.1·10/10, margin 1 − 0.1/0.2 (the ratio to the
    window before, 1, is not the smaller); |Fx| constant at 0.5 or 0: steady, +1, its change 0 %."""
    def fx(t):
        return -10.0 if t <= 25.0 else -(10.0 + 0.1 * (t - 30.25))

    rising = steady(tmp_path, "r", 25.0, Fx_of_t=fx, t_end=35.0)
    assert S.steady_friction({25.0: rising}).margin == pytest.approx(0.5)
    for f in (0.5, 0.0):
        run = steady(tmp_path, f"c{f:g}_", 25.0, Fx_of_t=lambda t, f=f: -f, t_end=35.0)
        claim = S.steady_friction({25.0: run})
        assert claim.margin == pytest.approx(1.0)
        assert "change 0%" in claim.measured  # no friction: no drift, not an undefined one


def test_steady_friction_skips_a_short_run_and_reads_the_next(tmp_path):
    runs = {0.0: steady(tmp_path, "s", 0.0, t_end=25.0), 25.0: steady(tmp_path, "l", 25.0, t_end=35.0)}
    claim = S.steady_friction(runs)
    assert claim.margin == pytest.approx(1.0) and "pull too short at P = 0" in claim.measured


def test_shear_stress_leaves_out_a_load_without_contact(tmp_path):
    runs = {0.0: steady(tmp_path, "n", 0.0, A=0.0, Fx_of_t=lambda t: -1.0),
            25.0: steady(tmp_path, "c", 25.0)}
    assert S.shear_stress(runs).status == "not evaluated"


# ------------------------------------------------ the far field and the carried contact

CENTRE = np.array([50.0, 29.5])
GAP = np.abs(np.linalg.norm(GRID - CENTRE, axis=1) - R_FAR)  # distance to the ball's surface
NEAR = GAP <= 0.5 * R_FAR


def sliding(tmp_path, name, vx_of_t, attached=None, *, A=20.0, x=GRID, **kw):
    """P = 25 on GRID (top row y = 19; or the automata at ``x``) with the ball (R = 10,
    δR_crit = 1) at CENTRE, snapshot x-velocities ``vx_of_t(t)`` [n] and bonded flags
    ``attached`` [n] (none by default); ``kw`` as ``synthetic``'s (t_end, snapshot_dt, scene)."""
    flags = np.zeros(len(x)) if attached is None else attached

    def state(t):
        v = np.zeros_like(x)
        v[:, 0] = vx_of_t(t)
        return x, v, flags

    return steady(tmp_path, name, 25.0, A=A, slab=state,
                  model={"ball": {"R": R_FAR, "gamma": 0.1}, "adhesion": {"dR_crit": 1.0},
                         "slab": {"columns": 100, "rows": 20, "spacing": 1.0}},
                  reference={"surface_y": 19.0, "top": list(range(1900, 2000))},
                  ball_of_t=lambda t: tuple(CENTRE), **kw)


def speeds(near=0.0, behind=0.0, ahead=0.0):
    """x-velocities: ``near`` within 0.5 R of the ball's surface, ``behind`` at x < 35,
    ``ahead`` at x > 65, at rest elsewhere."""
    v = np.where(NEAR, near, 0.0)
    return np.where(GRID[:, 0] < 35, behind, np.where(GRID[:, 0] > 65, ahead, v))


def test_far_speeds_read_the_last_ten_units_of_the_pull(tmp_path):
    """Pull to t = 30.5, snapshots every 5: those at 25 and 30, not the one at 20 (where the
    far slab moves)."""
    run = sliding(tmp_path, "w", lambda t: speeds(behind=0.5 if abs(t - 20) < 1 else 0.0),
                  t_end=30.5)
    behind, _ = S.far_speeds(run)
    assert behind.tolist() == [0.0, 0.0]


def test_speeds_are_in_units_of_the_pull_speed(tmp_path):
    """Pulled at Vx = 2: the band near the contact and the bonded belt at 1 are at 0.5 Vx."""
    run = sliding(tmp_path, "v2", lambda t: np.ones(len(GRID)), attached=GAP <= 1.0,
                  scene=paper().with_vx(2.0))
    assert S.near_speeds(run) == pytest.approx([0.5] * 3)
    assert np.array(S.carried_measures(run)) == pytest.approx(np.tile([1.0, 0.5, 0.5], (3, 1)))


def test_no_band_near_the_ball_is_at_rest(tmp_path):
    off = field_run(tmp_path, "off", 0.3, 0.3, slab=GRID + np.array([200.0, 0.0]))
    assert S.near_speeds(off).tolist() == [0.0, 0.0, 0.0]


def test_far_field_ratio_is_the_faster_far_side_over_the_near_band(tmp_path):
    """The near band at Vx, one far side at 0.045: ratio 0.045, margin 1 − 0.045/0.1, whichever
    side moves."""
    for side in ("behind", "ahead"):
        run = sliding(tmp_path, side, lambda t, side=side: speeds(near=1.0, **{side: 0.045}))
        claim = S.far_field_ratio({25.0: run})
        assert claim.margin == pytest.approx(1 - 0.045 / 0.1)
        assert "far/near [0.045, 0.045, 0.045]" in claim.measured


def test_far_field_ratio_reads_p25_and_every_load_keeping_contact(tmp_path):
    """P = 25 losing contact at one record is read; a P = −10 that keeps contact, its far slab
    dragged, fails the claim."""
    flicker = sliding(tmp_path, "k", lambda t: speeds(near=1.0),
                      A=lambda t: 0.0 if abs(t - 15.0) < 0.01 else 20.0)
    assert not S.keeps_contact(flicker)
    assert S.far_field_ratio({25.0: flicker}).margin == pytest.approx(1.0)
    moving = carried_run(tmp_path, "m", belt_speed=1.0, far_speed=0.05, near_speed=0.8)
    dragged = carried_run(tmp_path, "d", belt_speed=1.0, far_speed=0.5, near_speed=0.8)
    assert S.far_field_ratio({25.0: moving}).passed
    assert not S.far_field_ratio({25.0: moving, -10.0: dragged}).passed


def test_carried_without_a_bonded_belt_or_contact_width(tmp_path):
    """No belt automaton bonded: all three measures 0, margin −1; one bonded (a contact of no
    width): no top row inside it, the top row's measure 0."""
    none = S.carried({25.0: carried_run(tmp_path, "n", 1.0, bonded=0.0)})
    assert none.margin == pytest.approx(-1.0)
    one = np.zeros(len(GRID), dtype=bool)
    one[np.flatnonzero(GAP <= 1.0)[0]] = True
    single = sliding(tmp_path, "one", lambda t: np.ones(len(GRID)), attached=one)
    assert [m[2] for m in S.carried_measures(single)] == [0.0, 0.0, 0.0]


def test_carried_skips_a_load_without_snapshots_and_reads_the_next(tmp_path):
    bare = sliding(tmp_path, "bare", lambda t: np.zeros(len(GRID)), snapshot_dt=50.0)
    claim = S.carried({-5.0: bare, 25.0: carried_run(tmp_path, "c", 0.8)})
    assert claim.margin == pytest.approx((0.8 - 0.5) / 0.5) and "P = -5" not in claim.measured


# ------------------------------------------------ the starting slab

def test_starting_slab_is_none_without_a_copy_or_a_readable_file(tmp_path):
    bare = steady(tmp_path, "b", 25.0)
    assert S.starting_slab(bare) is None
    gone = steady(tmp_path, "g", 25.0)
    os.remove(gone.path)
    assert S.starting_slab(gone) is None
    spoilt = steady(tmp_path, "s", 25.0)
    with open(spoilt.path, "wb") as f:
        f.write(b"not an HDF5 file")
    assert S.starting_slab(spoilt) is None


def checkpointed(path, x0):
    """A run file whose first snapshot (step 50) is x0 + 0.2, with x0 in its checkpoint."""
    w = RunWriter(path, n_particles=3, box=np.array([[0.0, 0.0], [2.0, 2.0]]), parameters={},
                  metadata={"creator_version": "t"}, observables={"Fx": ()},
                  checkpoint={LATTICE: np.zeros((3, 2))})
    w.write_observables(50, 0.5, {"Fx": 0.0})
    w.write_snapshot(50, 0.5, position=x0 + 0.2, velocity=np.zeros((3, 2)))
    w.write_checkpoint(50, {LATTICE: x0})
    w.set_status("complete")
    w.close()
    return open_run(path)


X0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.87]])


def test_starting_slab_from_the_checkpoint_when_the_first_snapshot_is_later(tmp_path):
    assert S.starting_slab(checkpointed(tmp_path / "ck.h5", X0)) == pytest.approx(X0)


def test_starting_slab_is_none_when_the_only_checkpoint_is_damaged(tmp_path):
    """Its slot's bytes changed after its CRC32 was stored (read_checkpoint: a ValueError)."""
    run = checkpointed(tmp_path / "bad.h5", X0)
    with h5py.File(run.path, "r+") as f:
        group = f["taichi_adhesion/checkpoint"]
        group[f"slot{int(group['current'][()])}/{LATTICE}"][0, 0] += 1.0
    assert S.starting_slab(run) is None


def test_starting_slab_is_the_snapshot_at_step_0_not_a_later_one(tmp_path):
    """The lattice at t = 0, swollen 1.5-fold in every later snapshot: the one at t = 0."""
    x, _ = lattice_slab()
    run = synthetic(tmp_path / "grown.h5", 25.0, lambda t: 1.0, lambda t: 20.0,
                    slab=lambda t: (x * (1.0 if t == 0.0 else 1.5), np.zeros_like(x)))
    assert S.starting_slab(run) == pytest.approx(x)


def test_slab_shape_does_not_depend_on_where_the_slab_lies(tmp_path):
    """The 40 × 8 lattice moved 10 (size) or 100 (flatness) along x: the same margins, and the
    x range reported is where it lies."""
    x, top = lattice_slab()
    shifted = slab_run(tmp_path, "sh", x + np.array([10.0, 0.0]), top)
    size = S.slab_size({25.0: shifted})
    assert size.margin == pytest.approx(1 - 0.125 / 0.15, abs=1e-6)
    assert "(x 10.0…49.5)" in size.measured and "(y 1.0…7.1)" in size.measured
    far = slab_run(tmp_path, "far", x + np.array([100.0, 0.0]), top)
    assert S.slab_flat({25.0: far}).margin == pytest.approx(1.0)


def test_slab_flat_reads_the_middle_80_percent(tmp_path):
    """One top automaton raised 3 (1.5 spacings over the limit of 2): counted at x = 6 (inside
    the middle 80 % of 39.5), not at either end (the outer 10 %)."""
    x, top = lattice_slab()
    xs = x[top, 0]

    def raised(i):
        bent = x.copy()
        bent[top[i], 1] += 3.0
        return S.slab_flat({25.0: slab_run(tmp_path, f"r{i}", bent, top)}).margin

    assert raised(int(np.argmin(xs))) == pytest.approx(1.0)
    assert raised(int(np.argmax(xs))) == pytest.approx(1.0)
    assert raised(int(np.argmin(np.abs(xs - 6.0)))) == pytest.approx(1 - 3 / 2)


def test_slab_flat_cuts_a_tenth_of_the_width_at_each_end(tmp_path):
    """The 40 × 8 lattice (x 0…39.5: the middle 80 % is x 3.95…35.55) with one top automaton
    raised 3: at x ≈ 2 or 37.5, in an outer tenth, not counted; moved to x 100…139.5, the one
    at x ≈ 130 is (its middle is x 103.95…135.55, wherever the slab's y lies)."""
    x, top = lattice_slab()

    def raised(shift, at):
        bent = x + np.array([shift, 0.0])
        bent[top[int(np.argmin(np.abs(bent[top, 0] - at)))], 1] += 3.0
        return S.slab_flat({25.0: slab_run(tmp_path, f"c{shift:g}_{at:g}", bent, top)}).margin

    assert raised(0.0, 2.0) == pytest.approx(1.0) and raised(0.0, 37.5) == pytest.approx(1.0)
    assert raised(100.0, 130.0) == pytest.approx(1 - 3 / 2)
