"""The claims and their margins on synthetic runs and on a tiny real slab: each claim can pass
(margin > 0) and fail (margin < 0), with the margin its spec states; a claim without its loads
or files is not evaluated."""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from taichi_adhesion.analysis import claims as C
from taichi_adhesion.analysis import fields
from taichi_adhesion.analysis import field_claims as F
from taichi_adhesion.analysis import scalar_claims as S
from taichi_adhesion.analysis import validation as V
from taichi_adhesion.analysis.runs import FieldFrame
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import Slab
from test_fields import lattice
from test_summary import synthetic

PAPER = Path(__file__).resolve().parents[2] / "shared" / "paper" / "computation-12-00107.md"
GAMMA = {"ball": {"gamma": 0.1, "R": 10.0}}


def by_key(claims):
    return {c.key: c for c in claims}


EXCERPTS = Path(__file__).resolve().parent / "data" / "paper_excerpts.json"


def stored_paragraphs() -> list[str]:
    import json
    doc = json.loads(EXCERPTS.read_text())
    assert "10.3390/computation12050107" in doc["source"] and "CC BY" in doc["license"]
    return doc["paragraphs"]


def test_every_quote_is_verbatim_in_the_papers_stored_paragraphs():
    """In every clone: each claim's quote is word for word in one of the paper's paragraphs
    kept in tests/data (python scripts/paper_excerpts.py), and each paragraph kept is quoted by
    a claim (none stale). The twin: a quote changed by one word is in none."""
    paragraphs = stored_paragraphs()
    used = set()
    for spec in V.SPECS:
        assert spec.quote, spec.key
        for sentence in spec.quote:
            holding = [i for i, p in enumerate(paragraphs) if sentence in p]
            assert holding, (spec.key, sentence)
            used.update(holding)
    assert used == set(range(len(paragraphs)))
    quote = V.SPECS[0].quote[0]
    changed = quote.replace(" were ", " was ", 1)
    assert changed != quote and not any(changed in p for p in paragraphs)


@pytest.mark.skipif(not PAPER.exists(), reason="the paper file (shared/paper) is not beside the repository")
def test_every_quote_and_stored_paragraph_is_verbatim_in_the_paper():
    text = PAPER.read_text()
    for spec in V.SPECS:
        for sentence in spec.quote:
            assert sentence in text, (spec.key, sentence)
    for paragraph in stored_paragraphs():
        assert paragraph in text, paragraph[:80]


def test_specs_are_unique_sourced_and_all_reported():
    keys = [s.key for s in V.SPECS]
    assert len(set(keys)) == len(keys)
    assert {s.source for s in V.SPECS} <= set(V.SOURCES)
    assert "friction_small" not in keys  # the looser twin of levitation, dropped
    assert {by_key(V.SPECS)[k].source for k in ("steady", "tau", "grow")} == {"experiment"}
    with pytest.raises(ValueError, match="source = 'paper' is invalid"):
        V.Spec("x", "1", "claim", "unit", "paper", ("q",))
    # evaluate + evaluate_fields report every spec once, in SPECS' order, even with nothing run
    assert [c.key for c in V.evaluate({}) + V.evaluate_fields(Path("/nonexistent"))] == keys


def test_margin_sign_is_the_verdict_and_the_total_clips():
    spec = V.SPECS[0]
    good, bad, none = spec.result("", 0.4), spec.result("", -7.0), spec.not_evaluated("why")
    assert good.passed and good.status == "pass" and not bad.passed and bad.status == "fail"
    assert none.status == "not evaluated" and not none.passed and not none.evaluated
    assert spec.result("", math.nan).margin == -math.inf  # nothing measurable fails
    assert V.total_margin([good, bad, none]) == pytest.approx(0.4 - 1.0)


def test_a_sanity_check_is_reported_beside_the_score_not_counted_in_it():
    """docs/validation.md: fig4_pair is the one sanity check (the indent scene's mirror symmetry
    gives it); slab_flat, which the slab's K0 makes fail, stays scored."""
    specs = by_key(V.SPECS)
    assert {s.key for s in V.SPECS if s.sanity} == {"fig4_pair"} and specs["slab_flat"].sanity == ""
    pair, flat = specs["fig4_pair"], specs["slab_flat"]
    claims = [flat.result("", 0.4), pair.result("", 0.9)]
    assert not claims[1].scored and claims[0].scored
    assert V.total_margin(claims) == pytest.approx(0.4)  # not 1.3
    assert C.sanity_report(claims) == "sanity checks, not scored: `fig4_pair` pass"
    failing = [flat.result("", 0.4), pair.result("", -3.0)]
    assert V.total_margin(failing) == pytest.approx(0.4)  # its failure is reported, not scored
    assert C.sanity_report(failing) == "sanity checks, not scored: `fig4_pair` fail"
    assert C.sanity_report([flat.result("", 0.4), pair.not_evaluated("no run")]) == ""


def test_contact_and_band_margins():
    assert S.contact_margin(np.array([10.0, 20.0, 30.0])) == pytest.approx(0.5)
    assert S.contact_margin(np.array([10.0, 0.0, 0.0, 10.0])) == pytest.approx(-0.5)
    assert S.band_margin(0.2, 0.01, 0.5) == pytest.approx(0.6)
    assert S.band_margin(0.0, 0.01, 0.5) == pytest.approx(-1.0)


def detaching(tmp_path, name, load, rate, Fz=0.0, gamma=0.1):
    return synthetic(tmp_path / f"{name}{load}.h5", load,
                     lambda t: 0.0 if t < 12 else -rate * abs(load) * (t - 12),
                     lambda t: 20.0 if t < 13 else 0.0, Fz_of_t=lambda t: Fz if t >= 13 else load,
                     model={"ball": {"gamma": gamma}})


def test_detachment_scores_the_contact_lost_and_reports_rate_and_force(tmp_path):
    # contact lost at t = 5 (load phase 2 … 12): (12 − 4.9)/10
    quick = {p: synthetic(tmp_path / f"q{p}.h5", p, lambda t: 0.0 if t < 5 else -4.5 * (t - 5),
                          lambda t: 20.0 if t < 5 else 0.0, model={"ball": {"gamma": 0.1}})
             for p in (-45.0, -50.0)}
    claim = S.detachment(quick)
    assert claim.passed and claim.margin == pytest.approx(0.71, abs=0.011)
    assert "last contact at t = 4.9 (pull from t = 12)" in claim.measured
    # lost only once the ball is dragged (t = 12.9): "quickly ... after a short transient" fails
    good = {p: detaching(tmp_path, "g", p, 0.1) for p in (-45.0, -50.0)}
    late = S.detachment(good)
    assert not late.passed and late.margin == pytest.approx(-0.09, abs=0.011)
    assert "dD/dt = -4.500 (−γ|P| = -4.5)" in late.measured
    # the rate and Fz are identities of Eq. 13 for a free ball: reported, not scored
    slow = {p: detaching(tmp_path, "s", p, 0.05, Fz=-1e-3) for p in (-45.0, -50.0)}
    assert S.detachment(slow).margin == pytest.approx(late.margin)
    held = {p: synthetic(tmp_path / f"h{p}.h5", p, lambda t: 1.0, lambda t: 20.0,
                         model={"ball": {"gamma": 0.1}}) for p in (-45.0, -50.0)}
    assert S.detachment(held).margin == -1.0  # contact to the end
    assert S.detachment({}).status == "not evaluated"


def test_positive_loads_grow_and_settle(tmp_path):
    runs = {p: synthetic(tmp_path / f"p{p}.h5", p, lambda t, p=p: min(t, 4.0) * (1 + p / 50),
                         lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert S.positive_loads(runs).margin == pytest.approx(1.0)  # even growth in all three
    assert S.settled(runs).margin == pytest.approx(1.0)
    shrinking = {p: synthetic(tmp_path / f"q{p}.h5", p, lambda t, p=p: min(t, 4.0) * (1 + p / 50),
                              lambda t, p=p: 60.0 - p) for p in (0.0, 25.0, 50.0)}
    assert S.positive_loads(shrinking).margin == pytest.approx(-1.0)
    creeping = {p: synthetic(tmp_path / f"c{p}.h5", p, lambda t, p=p: 0.2 * t * (1 + p / 50),
                             lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert S.settled(creeping).margin == pytest.approx(1 - 0.4 / 0.05)  # dD/dt 0.4 at P = 50
    assert S.positive_loads({25.0: runs[25.0]}).status == "not evaluated"


def test_settled_also_needs_the_equilibrium_indentation_of_a_hold_run(tmp_path):
    """D(12) and D's peak-to-peak over t = 10-12 within 5 % of D_eq, the mean D over the last 10
    time units of a run holding the load to t = 40 (scene.hold)."""
    from taichi_adhesion.scene import hold

    pressed = {25.0: synthetic(tmp_path / "p.h5", 25.0, lambda t: min(t, 4.0) / 2, lambda t: 30.0)}
    def held(name, D):
        return {25.0: synthetic(tmp_path / f"{name}.h5", 25.0, D, lambda t: 30.0, t_end=40.0,
                                scene=hold())}
    assert S.equilibrium_depth(held("h0", lambda t: 2.0 if t < 30 else 2.02)[25.0]) == pytest.approx(2.02)
    near = S.settled(pressed, held("h1", lambda t: min(t, 4.0) / 2 + (0.02 if t > 20 else 0.0)))
    assert near.margin == pytest.approx(1 - 0.02 / (0.05 * 2.02))  # D(12) 1 % off D_eq
    assert "D_eq = 2.020" in near.measured
    deeper = S.settled(pressed, held("h2", lambda t: min(t, 4.0) / 2 + (0.3 if t > 20 else 0.0)))
    assert deeper.margin == pytest.approx(1 - 0.3 / (0.05 * 2.3)) and not deeper.passed
    ringing = {25.0: synthetic(tmp_path / "r.h5", 25.0,
                               lambda t: 2.0 + 0.3 * math.sin(2 * math.pi * t / 7.0), lambda t: 30.0)}
    rings = S.settled(ringing, held("h3", lambda t: 2.0 + 0.3 * math.sin(2 * math.pi * t / 7.0)))
    t = np.arange(10.0, 12.0 + 1e-9, 0.1)
    ptp = np.ptp(2.0 + 0.3 * np.sin(2 * np.pi * t / 7.0))
    assert rings.margin <= 1 - ptp / (0.05 * 2.0) + 0.1 and not rings.passed
    alone = S.settled(pressed)  # no hold run: the rate alone, and it says so
    assert alone.margin == pytest.approx(1.0) and "not evaluated at P = 25 (no hold run)" in alone.measured


def test_shear_stress_and_steady_friction(tmp_path):
    # synthetic(): Fx = −0.5·A, so Fx/A = 0.5 at every load and constant in time
    runs = {p: synthetic(tmp_path / f"t{p}.h5", p, lambda t: 1.0, lambda t, p=p: 10.0 + p, t_end=35.0)
            for p in (0.0, 25.0, 50.0)}
    claim = S.shear_stress(runs)
    assert claim.margin == pytest.approx(1.0) and "τ0 = 0.50" in claim.measured
    assert S.steady_friction(runs).margin == pytest.approx(1.0)
    spread = {p: synthetic(tmp_path / f"s{p}.h5", p, lambda t: 1.0, lambda t: 20.0,
                           Fx_of_t=lambda t, p=p: -10.0 * (1 + p / 50)) for p in (0.0, 25.0, 50.0)}
    assert S.shear_stress(spread).margin == pytest.approx(1 - (1 / 3) / 0.25)  # τ 0.5, 0.75, 1
    growing = {p: synthetic(tmp_path / f"u{p}.h5", p, lambda t: 1.0,
                            lambda t, p=p: (10.0 + p) * (1 + t / 10), t_end=35.0)
               for p in (0.0, 25.0, 50.0)}
    # mean |Fx| over (25, 35] against (15, 25]: (1 + 3.005)/(1 + 2.005) → 1 − 0.333/0.1
    assert S.steady_friction(growing).margin == pytest.approx(1 - (4.005 / 3.005 - 1) / 0.1)
    short = {25.0: synthetic(tmp_path / "short.h5", 25.0, lambda t: 1.0, lambda t: 10.0, t_end=25.0)}
    assert S.steady_friction(short).status == "not evaluated"  # 13 units of pull < 2 windows


def negative(tmp_path, name, load, A, Fx=None, D=1.0, bonded=None, raise_by=1.0, rough=0.1):
    """The paper scene at ``load`` on GRID (top row at y = 19) with the ball (R = 10) over
    x = 50, D_ind = ``D`` (a number or a function of t): the top row within R of it raised by
    ``raise_by``, the rest of the top row
    alternating by ±``rough`` (its RMS beyond 2 R)."""
    x0 = GRID.copy()
    top = np.arange(1900, 2000)
    x0[top[np.abs(x0[top, 0] - 50.0) <= R_FAR], 1] += raise_by
    far = top[np.abs(x0[top, 0] - 50.0) > 2 * R_FAR]
    x0[far, 1] += rough * (-1.0) ** np.arange(len(far))
    return synthetic(tmp_path / f"{name}{load}.h5", load, D if callable(D) else lambda t: D, A, Fx_of_t=Fx,
                     bonded_of_t=bonded, slab=lambda t: (x0, np.zeros_like(x0)),
                     model={"ball": {"R": R_FAR, "gamma": 0.1},
                            "slab": {"columns": 100, "rows": 20, "spacing": 1.0}},
                     reference={"surface_y": 19.0, "top": top.tolist()},
                     ball_of_t=lambda t: (50.0, 29.5))


def test_negative_loads_hold_small_contact_and_small_friction(tmp_path):
    runs = {p: negative(tmp_path, "n", p, lambda t: 20.0) for p in (-10.0, -5.0)}
    runs[25.0] = negative(tmp_path, "n", 25.0, lambda t: 30.0)
    claims = by_key(V.evaluate(runs))
    assert claims["hold"].margin == pytest.approx(1.0)  # bonded at every record, Fz = P
    assert claims["small_contact"].margin == pytest.approx(1 - 20 / 30)
    # raised by 1 against 3 × 0.1: passes by 2.33, the bonded margin (1) is the smaller; by 0.2
    # it fails (the far row's RMS about its own mean: 0.1 to 1e-3 for an odd count of ±0.1)
    flat = {**runs, -5.0: negative(tmp_path, "f", -5.0, lambda t: 20.0, raise_by=0.2)}
    assert S.sliding_under_negative_load(flat).margin == pytest.approx((0.2 - 0.3) / 0.3, rel=1e-3)
    assert "−10, −5" in claims["hold"].claim
    lost = {**runs, -10.0: negative(tmp_path, "l", -10.0, lambda t: 20.0 if t < 20 else 0.0)}
    # nothing bonded from t = 20 to 30: 101 of the pull's 181 records, 80/181 bonded
    assert S.sliding_under_negative_load(lost).margin == pytest.approx((80 / 181 - 0.95) / 0.05)
    # the capture belt in reach (A > 0) but nothing bonded in 10 % of the records: not kept
    belt = {**runs, -5.0: negative(tmp_path, "b", -5.0, lambda t: 20.0,
                                   bonded=lambda t: 0.0 if 20.0 <= t < 21.8 else 3.0)}
    assert S.keeps_contact(belt[-5.0]) and not S.keeps_bonded(belt[-5.0])
    assert S.sliding_under_negative_load(belt).margin == pytest.approx((163 / 181 - 0.95) / 0.05)
    assert not S.small_contact(belt).passed  # small, but not non-zero
    only = S.sliding_under_negative_load({-5.0: runs[-5.0]})
    assert only.passed and "not run: P = -10" in only.measured


def test_levitation_friction_needs_very_small_non_zero_friction(tmp_path):
    ref = negative(tmp_path, "r", 25.0, lambda t: 30.0)  # |Fx| = 15
    low = negative(tmp_path, "v", -20.0, lambda t: 20.0, Fx=lambda t: -0.75, D=-1.0)  # 5 %
    assert S.levitation_friction({25.0: ref, -20.0: low}).margin == pytest.approx(1 - 0.05 / 0.25)
    none = negative(tmp_path, "z", -20.0, lambda t: 20.0, Fx=lambda t: 0.0, D=-1.0)
    assert S.levitation_friction({25.0: ref, -20.0: none}).margin == pytest.approx(-1.0)
    pressed = negative(tmp_path, "w", -20.0, lambda t: 20.0, D=1.0)  # D > 0: not levitating
    claim = S.levitation_friction({25.0: ref, -20.0: pressed})
    assert claim.margin == -1.0 and "no load levitates" in claim.measured  # none levitates: fails
    assert "not run: P = -30" in claim.measured
    # D < 0 at the end of the load but not through the pull: not levitating either
    rising = negative(tmp_path, "u", -30.0, lambda t: 20.0, Fx=lambda t: -0.75,
                      D=lambda t: -1.0 if t < 20 else 0.5)
    assert S.levitation_friction({25.0: ref, -30.0: rising}).margin == -1.0
    # levitating at -10 (not a levitation load) counts once -20 or -30 was run
    assert S.levitation_friction({25.0: ref, -30.0: rising, -10.0: low}).passed
    assert S.levitation_friction({25.0: ref, -10.0: low}).status == "not evaluated"


def test_saddle_is_interpolated_and_bounded(tmp_path):
    def at(depths):
        at.calls += 1
        return {p: synthetic(tmp_path / f"d{at.calls}_{p}.h5", p, lambda t, d=d: d, lambda t: 10.0)
                for p, d in depths.items()}

    at.calls = 0

    runs = at({-10.0: -1.0, -5.0: 1.0, 25.0: 4.0})
    claim = S.saddle(runs)
    assert "P0 = -7.5" in claim.measured and claim.margin == pytest.approx(1 - 2.5 / 5)
    assert S.saddle(at({-10.0: 1.0, 25.0: 4.0})).status == "not evaluated"  # P0 < −10: in or out?
    below = S.saddle(at({-50.0: 1.0, 25.0: 4.0}))  # P0 < −50
    assert below.margin == pytest.approx(1 - 40 / 5)
    assert "saddle: P0 = -7.5" in V.thresholds(runs)


def test_detachment_bracket_is_reported_apart(tmp_path):
    runs = {-45.0: detaching(tmp_path, "b", -45.0, 0.1)}
    runs.update({p: negative(tmp_path, "k", p, lambda t: 20.0) for p in (-10.0, 25.0)})
    assert S.detachment_bracket(runs) == (-45.0, -10.0)
    assert "between -45 (detaches) and -10 (keeps contact)" in V.thresholds(runs)


# ------------------------------------------------ far field and the starting slab

R_FAR = 10.0
GRID = np.stack(np.meshgrid(np.arange(0.0, 100.0), np.arange(0.0, 20.0)), axis=-1).reshape(-1, 2)


def field_run(tmp_path, name, speed_behind, speed_ahead, slab=None):
    """P = 25 with snapshots every 5 units; the ball at x = 50 (R = 10): automata more than 15
    behind move at ``speed_behind`` along x, more than 15 ahead at ``speed_ahead``."""
    x0 = GRID if slab is None else slab

    def state(t):
        v = np.zeros_like(x0)
        v[x0[:, 0] < 35, 0] = speed_behind
        v[x0[:, 0] > 65, 0] = speed_ahead
        return x0, v

    return synthetic(tmp_path / f"{name}.h5", 25.0, lambda t: 1.0, lambda t: 20.0, slab=state,
                     model={"ball": {"R": R_FAR, "gamma": 0.1},
                            "slab": {"columns": 100, "rows": 20, "spacing": 1.0}},
                     reference={"surface_y": 19.0, "top": list(range(1900, 2000))},
                     ball_of_t=lambda t: (50.0, 29.0))


def test_far_field_margin_is_the_fastest_side(tmp_path):
    assert S.far_field({25.0: field_run(tmp_path, "rest", 0.02, 0.05)}).margin == pytest.approx(0.5)
    dragged = S.far_field({25.0: field_run(tmp_path, "drag", 0.4, 0.0)})
    assert dragged.margin == pytest.approx(1 - 0.4 / 0.1) and "behind [0.4, 0.4, 0.4]" in dragged.measured
    bare = {25.0: synthetic(tmp_path / "bare.h5", 25.0, lambda t: 1.0, lambda t: 20.0)}
    assert S.far_field(bare).status == "not evaluated"  # no snapshots


def test_far_field_ratio_needs_the_contact_to_move_more_than_the_far_slab(tmp_path):
    # field_run's automata near the ball (|x − 50| ≤ 15) are at rest: a far field moving at
    # all is a ratio far above 0.1 — a slab at rest everywhere but far off does not pass
    still = S.far_field_ratio({25.0: field_run(tmp_path, "still", 0.02, 0.05)})
    assert not still.passed
    moving = carried_run(tmp_path, "moving", belt_speed=1.0, far_speed=0.05, near_speed=0.8)
    claim = S.far_field_ratio({25.0: moving})
    # the band within 0.5 R of the surface at 0.8–1 Vx, the far slab at 0.05: ratio ≈ 0.06
    assert claim.passed and 0 < claim.margin < 0.5
    dragged = carried_run(tmp_path, "dragged", belt_speed=1.0, far_speed=0.5, near_speed=0.8)
    assert not S.far_field_ratio({25.0: dragged}).passed


def carried_run(tmp_path, name, belt_speed, far_speed=0.0, bonded=1.0, near_speed=None):
    """P = 25 on GRID with the ball (R = 10) at (50, 29.5) from the pull on: automata within
    δR_crit = 1 of its surface bonded (a fraction ``bonded`` of them) and moving along x at
    ``belt_speed``, with the top row inside the contact; the others within 0.5 R of the surface
    at ``near_speed`` (default ``far_speed``), the rest at ``far_speed``."""
    x0 = GRID
    centre = np.array([50.0, 29.5])
    gap = np.abs(np.linalg.norm(x0 - centre, axis=1) - R_FAR)
    belt = gap <= 1.0
    chosen = belt & (np.cumsum(belt) <= bonded * belt.sum())

    def state(t):
        v = np.zeros_like(x0)
        v[:, 0] = far_speed
        v[gap <= 0.5 * R_FAR, 0] = far_speed if near_speed is None else near_speed
        v[belt, 0] = belt_speed
        return x0, v, chosen.astype(np.int8)

    return synthetic(tmp_path / f"{name}.h5", 25.0, lambda t: 1.0, lambda t: 20.0, slab=state,
                     model={"ball": {"R": R_FAR, "gamma": 0.1},
                            "slab": {"columns": 100, "rows": 20, "spacing": 1.0},
                            "adhesion": {"dR_crit": 1.0}},
                     reference={"surface_y": 19.0, "top": list(range(1900, 2000))},
                     ball_of_t=lambda t: tuple(centre))


def test_carried_needs_the_belt_bonded_and_moving_with_the_ball(tmp_path):
    claim = S.carried({25.0: carried_run(tmp_path, "with", 0.8)})
    assert claim.margin == pytest.approx((0.8 - 0.5) / 0.5)  # all bonded, all at 0.8 Vx
    lagging = S.carried({25.0: carried_run(tmp_path, "lag", 0.1)})  # bonded segments that slip
    assert lagging.margin == pytest.approx((0.1 - 0.5) / 0.5)
    few = S.carried({25.0: carried_run(tmp_path, "few", 1.0, bonded=0.3)})  # a few attached
    assert few.margin == pytest.approx((0.3 - 0.5) / 0.5, abs=0.05)
    nothing = synthetic(tmp_path / "none.h5", 25.0, lambda t: 1.0, lambda t: 20.0,
                        bonded_of_t=lambda t: 0.0)
    assert S.carried({25.0: nothing}).status == "not evaluated"


def lattice_slab(columns=40, rows=8):
    lat = triangular(Slab(columns=columns, rows=rows))
    return lat.positions.copy(), lat.top


def slab_run(tmp_path, name, x, top, columns=40, rows=8):
    return synthetic(tmp_path / f"{name}.h5", 25.0, lambda t: 1.0, lambda t: 20.0,
                     slab=lambda t: (x, np.zeros_like(x)),
                     model={"slab": {"columns": columns, "rows": rows, "spacing": 1.0}},
                     reference={"surface_y": float(x[top, 1].mean()), "top": top.tolist()})


def test_slab_shape_against_the_lattice_as_built(tmp_path):
    x, top = lattice_slab()
    runs = {25.0: slab_run(tmp_path, "built", x, top)}
    # as built: 39.5 wide (1 %), 7·√3/2 = 6.06 thick against 8·√3/2 = 6.93 (12.5 %)
    assert S.slab_size(runs).margin == pytest.approx(1 - 0.125 / 0.15, abs=1e-6)
    assert S.slab_flat(runs).margin == pytest.approx(1.0)
    swollen = x * np.array([1.0, 1.5])
    assert S.slab_size({25.0: slab_run(tmp_path, "swollen", swollen, top)}).margin == \
        pytest.approx(1 - (1.5 * 7 / 8 - 1) / 0.15, abs=1e-6)
    bent = x.copy()
    bent[top[len(top) // 2], 1] += 3.0  # one top automaton 3 up in the middle
    assert S.slab_flat({25.0: slab_run(tmp_path, "bent", bent, top)}).margin == pytest.approx(1 - 3 / 2)


def test_paper_slab_is_compared_with_lx_ly(tmp_path):
    x, top = lattice_slab(200, 40)
    claim = S.slab_size({25.0: slab_run(tmp_path, "paper", x, top, 200, 40)})
    # 199.5 × 33.77 against 200 × 35: 3.5 %
    assert "Lx, Ly 200 × 35" in claim.measured
    assert claim.margin == pytest.approx(1 - (1 - 39 * math.sqrt(3) / 2 / 35) / 0.15, abs=1e-6)


@pytest.fixture(scope="module")
def tiny_slabs(tmp_path_factory):
    """The starting slab of a 40 × 8 slab (ball R = 8) as the runner builds it (minimised), at
    K0 = 1 (swells: the issue's 232 × 55 at full size) and K0 = 30 (keeps its shape)."""
    from taichi_adhesion.presets import preset
    from taichi_adhesion.simulate.driver import run
    from taichi_adhesion.scene import paper

    out = {}
    for K0 in (1.0, 30.0):
        params = preset("paper").replace(slab={"columns": 40, "rows": 8}, ball={"R": 8.0},
                                         bonds={"K0": K0})
        path = tmp_path_factory.mktemp("tiny") / f"K0_{K0:g}.h5"
        run(path, params, paper(25.0).truncated(0.1), progress=False)
        out[K0] = {25.0: open_run(path)}
    return out


@pytest.mark.slow
def test_real_slab_shape_fails_soft_and_passes_stiff(tiny_slabs):
    soft, stiff = by_key(V.evaluate(tiny_slabs[1.0])), by_key(V.evaluate(tiny_slabs[30.0]))
    assert soft["slab_size"].margin < -1 and soft["slab_flat"].margin < 0
    assert stiff["slab_size"].margin > 0 and stiff["slab_flat"].margin > 0
    # a scene cut before the load: what needs the load or the pull is not evaluated
    assert soft["hold"].status == soft["far_field"].status == soft["settled"].status == "not evaluated"


# ------------------------------------------------ regime 6: field statistics on synthetic flows


R = 16.0
SLAB, _ = lattice(nx=100, ny=20)  # spacing 1: 100 × 16.5, the ball (R = 16) touching its top
TOP = float(SLAB[:, 1].max())
BALL = np.array([50.0, TOP + R])


def snap(v: np.ndarray, direction: float = 1.0) -> F.FieldSnapshot:
    """The synthetic velocity field v [N, 2] on SLAB, in the ball's frame."""
    frame = FieldFrame(time=0.0, phase="pull", positions=SLAB, velocity=v,
                       speed=fields.speed_ratio(v, 1.0), vorticity=fields.vorticity(SLAB, v),
                       divergence=fields.divergence(SLAB, v), ball=BALL, R=R, vx=1.0, load=0.0)
    return F.in_ball_frame(frame, TOP, direction)


def vortices(*cores: tuple[float, float, float]) -> np.ndarray:
    """Velocity of Lamb–Oseen vortices at (u, depth below the surface), both in units of R, with
    strength s (> 0 counter-clockwise): v_θ = s (1 − exp(−r²/σ²)) / r, σ = R/3, whose vorticity
    ω = (2s/σ²) exp(−r²/σ²) has the sign of s everywhere."""
    v = np.zeros_like(SLAB)
    for u, depth, s in cores:
        d = SLAB - (BALL[0] + u * R, TOP - depth * R)
        r2 = np.maximum(np.sum(d * d, axis=1), 1e-12)
        v_over_r = s * (1.0 - np.exp(-r2 / (R / 3) ** 2)) / r2
        v += v_over_r[:, None] * np.stack([-d[:, 1], d[:, 0]], axis=1)
    return v


def radial(rate: float) -> np.ndarray:
    """v = rate·(x − ball): ∇·v = 2·rate everywhere (< 0 compression)."""
    return rate * (SLAB - BALL)


def test_rigid_rotation_has_uniform_vorticity_of_its_sign():
    spin = np.stack([-(SLAB[:, 1] - BALL[1]), SLAB[:, 0] - BALL[0]], axis=1)  # ω = 2 > 0
    assert F.box_mean(snap(spin), "vorticity", -0.5, 0.5) == pytest.approx(1.0, abs=1e-9)
    assert F.box_mean(snap(-spin), "vorticity", -0.5, 0.5) == pytest.approx(-1.0, abs=1e-9)
    assert F.box_mean(snap(spin, direction=-1.0), "vorticity", -0.5, 0.5) == pytest.approx(-1.0)
    assert F.mirror_correlation(snap(spin), "vorticity") == pytest.approx(-1.0)  # symmetric


def test_fig3_vortices_need_clockwise_under_and_counter_clockwise_behind():
    flow = vortices((0.0, 0.25, -1.0), (-1.0, 0.25, 1.0))
    values, margin = F.sliding_vortices(snap(flow))
    assert values["ω under"] < -0.1 < 0.1 < values["ω behind"]
    assert margin == pytest.approx(min(-values["ω under"], values["ω behind"]) / 0.1 - 1)
    assert F.sliding_vortices(snap(-flow))[1] < 0
    assert F.sliding_vortices(snap(flow, direction=-1.0))[1] < 0  # the ball pulled to −x
    assert F.sliding_vortices(snap(vortices((0.0, 0.25, -1.0))))[1] < 0  # nothing behind


def test_fig3_compression_in_front_and_alternation_behind():
    values, margin = F.front_compression(snap(radial(-0.1)))
    assert margin == pytest.approx(-values["∇·v in front"] / 0.1 - 1) and margin > 0
    assert F.front_compression(snap(radial(0.1)))[1] < 0
    k = 2 * np.pi / R  # ∇·v = 0.1 k cos(k (x − X)): extension and compression every R/2
    wave = np.stack([0.1 * np.sin(k * (SLAB[:, 0] - BALL[0])), np.zeros(len(SLAB))], axis=1)
    assert F.wake_waves(snap(wave))[1] > 0 and F.wake_waves(snap(-wave))[1] > 0
    assert F.wake_waves(snap(radial(0.1)))[1] < 0


def test_fig4_pair_must_be_opposite_and_mirror_antisymmetric():
    pair = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, -1.0))
    values, margin = F.indentation_pair(snap(pair))
    assert margin > 0 and values["antisymmetry"] > 0.9 and values["ω left"] > 0 > values["ω right"]
    same = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, 1.0))
    values, margin = F.indentation_pair(snap(same))
    assert values["antisymmetry"] < -0.9
    # same signs: the weaker has to flip and reach 0.1; the correlation fails by more
    weaker = min(abs(values["ω left"]), abs(values["ω right"]))
    assert margin == pytest.approx(min(-(weaker + 0.1) / 0.1, values["antisymmetry"] / 0.5 - 1))
    lopsided = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, -0.02))
    assert F.indentation_pair(snap(lopsided))[1] < 0


def test_fig4_compression_under_the_ball():
    assert F.indentation_compression(snap(radial(-0.1)))[1] > 0
    assert F.indentation_compression(snap(radial(0.1)))[1] < 0


def test_fig5_pairs_on_each_side():
    four = vortices((-0.5, 0.25, 1.0), (-1.5, 0.25, -1.0), (0.5, 0.25, -1.0), (1.5, 0.25, 1.0))
    assert F.lift_pairs(snap(four))[1] > 0 and F.lift_pairs(snap(-four))[1] > 0
    inner = vortices((-0.5, 0.25, 1.0), (0.5, 0.25, -1.0))  # one vortex a side: Fig. 5 here
    assert F.lift_pairs(snap(inner))[1] < 0


def test_fig5_needs_three_speed_maxima():
    def bumps(*centres: tuple[float, float]) -> np.ndarray:
        vy = sum(a * np.exp(-((SLAB[:, 0] - BALL[0] - u * R) / (R / 4)) ** 2) for u, a in centres)
        return np.stack([np.zeros(len(SLAB)), vy], axis=1)

    values, margin = F.lift_speed_maxima(snap(bumps((0.0, 1.0), (-1.0, 0.6), (1.0, 0.6))))
    assert margin > 0 and values == {"maxima under": 1, "maxima left": 1, "maxima right": 1}
    assert F.lift_speed_maxima(snap(bumps((0.0, 1.0))))[1] == -1.0  # no maximum on the sides
    assert F.lift_speed_maxima(snap(bumps((0.0, 1.0), (-1.0, 0.6))))[1] == -1.0


def test_maxima_by_prominence():
    p = np.array([0.0, 2.0, 1.0, 3.0, np.nan, 0.0])
    assert F.maxima(p, 0.5).tolist() == [1, 3]
    assert F.maxima(p, 1.5).tolist() == [3]  # the first stands only 1 above the dip at 1
    idx, prom = F.prominences(p)
    assert idx.tolist() == [1, 3] and prom.tolist() == [1.0, 3.0]


def test_field_claim_holds_in_most_snapshots():
    check = next(c for c in F.FIELD_CHECKS if c.measure is F.front_compression)
    squeeze, swell = snap(radial(-0.1)), snap(radial(0.1))
    claim = F.field_claim(check, [squeeze, swell, squeeze], "t = 0")
    assert claim.passed and claim.measured.startswith("holds in 2 of 3 snapshots")
    assert claim.margin == pytest.approx(F.front_compression(squeeze)[1])  # the majority's weakest
    against = F.field_claim(check, [squeeze, swell, swell], "t = 0")
    assert not against.passed and against.margin == pytest.approx(F.front_compression(swell)[1])


FIELD_FILES = {"fig3_vortices": "paper_P+25.h5", "fig3_front": "paper_P+25.h5",
               "fig3_wake": "paper_P+25.h5", "fig4_pair": "indent_P+100_snap20.h5",
               "fig4_compression": "indent_P+100_snap20.h5",
               "fig5_pairs": "lift_P-40_snap20.h5", "fig5_maxima": "lift_P-40_snap20.h5"}
"""The seven field claims (Figures 3–5) and the run file each is drawn from (scripts/make_runs.py),
written out."""


def test_missing_field_runs_are_not_evaluated(tmp_path):
    """In an empty directory each of the seven field claims is not evaluated, naming the run
    file of its own figure (and no other's)."""
    claims = V.evaluate_fields(tmp_path)
    assert [c.key for c in claims] == [c.spec.key for c in F.FIELD_CHECKS]
    assert sorted(c.key for c in claims) == sorted(FIELD_FILES)
    for c in claims:
        assert c.status == "not evaluated", (c.key, c.status)
        assert c.measured.startswith(f"not evaluated: {FIELD_FILES[c.key]}: "), (c.key, c.measured)
        assert c.regime == f"6 (Fig. {c.key[3]})", (c.key, c.regime)


def test_field_thresholds_rise_to_the_null_sets_quantile():
    """The null set (still runs) sets each field threshold: the critical threshold of a snapshot
    is the largest at which the test holds (for fig3_wake the weaker lobe); the threshold is the
    larger of the written 0.1 and the null's 95 % quantile: white noise, which passes the written
    test, then fails, and a clear wave still passes."""
    check = next(c for c in F.FIELD_CHECKS if c.spec.key == "fig3_wake")
    k = 2 * np.pi / R
    wave = np.stack([0.1 * np.sin(k * (SLAB[:, 0] - BALL[0])), np.zeros(len(SLAB))], axis=1)
    values, _ = F.wake_waves(snap(wave))
    weaker = min(values["strongest extension"], -values["strongest compression"])
    assert F.critical_threshold(check, snap(wave)) == pytest.approx(weaker, rel=1e-6)
    assert F.critical_threshold(check, snap(radial(0.1))) == 0.0  # extension only: never holds
    rng = np.random.default_rng(1)
    nulls = [snap(rng.normal(0.0, 1.0, SLAB.shape)) for _ in range(20)]
    critical = np.array([F.critical_threshold(check, s) for s in nulls])
    at, rate, quantile = F.null_threshold(check, nulls)
    assert quantile == pytest.approx(np.quantile(critical, 0.95)) and at == max(0.1, quantile)
    assert rate == pytest.approx(np.mean(critical > 0.1))
    assert rate > 0.5 and at > 0.1  # white noise passes the written test: the threshold rises
    noise = nulls[int(np.flatnonzero((critical > 0.1) & (critical < at))[0])]
    assert F.field_claim(check, [noise] * 3, "t").passed  # noise passes the written 0.1 …
    claim = F.field_claim(check, [noise] * 3, "t", at, " (null)")
    assert not claim.passed and f"at threshold {at:.3g} (null)" in claim.measured  # … not this
    assert F.field_claim(check, [snap(wave)] * 3, "t", at).passed  # the wave (0.93) still does
    # a threshold never falls below the written one
    calm = [snap(np.zeros_like(SLAB) + [1.0, 0.0])] * 20  # uniform flow: no gradients at all
    assert F.null_threshold(check, calm)[0] == 0.1


def test_null_snapshots_need_the_hold_runs(tmp_path):
    assert F.null_snapshots(tmp_path) == ([], "")


def test_thresholds_of_runs_cut_before_the_pull_say_so(tmp_path):
    """A screening cut at the end of the load (no pull phase) still gets its thresholds line."""
    runs = {p: synthetic(tmp_path / f"c{p}.h5", p, lambda t: 1.0, lambda t: 20.0, t_end=12.0)
            for p in (25.0,)}
    text = V.thresholds(runs)
    assert "detachment threshold not measured" in text and "no pull phase" in text
    assert S.detachment(runs).status == "not evaluated"


def test_specs_and_claims_are_frozen():
    spec = V.SPECS[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.key = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.result("measured", 0.5).margin = 1.0


def test_complete_by_load_keeps_the_complete_runs_past_an_unreadable_file(tmp_path):
    """An unreadable file (first, so that skipping it must go on to the rest) and a run that
    did not finish are left out; the complete ones are keyed by their load."""
    import h5py
    from test_summary import synthetic

    (tmp_path / "a_garbage.h5").write_bytes(b"not an HDF5 file")
    for load in (25.0, -5.0, 50.0):
        synthetic(tmp_path / f"b_P{load:+g}.h5", load, lambda t: 1.0, lambda t: 20.0, t_end=2.0)
    with h5py.File(tmp_path / "b_P+50.h5", "r+") as f:  # one that did not finish
        f["taichi_adhesion/status"][()] = np.bytes_("interrupted")
    runs = C.complete_by_load(sorted(tmp_path.glob("*.h5")))
    assert sorted(runs) == [-5.0, 25.0]
    assert all(r.complete for r in runs.values())
