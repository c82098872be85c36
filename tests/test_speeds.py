"""A speed study's points over seeds (analysis/speeds.py): grouping, spreads, the τ(V) shape."""
import math

import numpy as np

from taichi_adhesion.analysis import speeds, stickslip


def fake_span(tau: float, regime_signal: str = "flat") -> speeds.Span:
    t = np.arange(200) * 0.1
    f = np.full(200, 1.0) if regime_signal == "flat" else 1.0 + (t % 2.7)  # slips of 2.7 a
    return speeds.Span(tau, 0.0, 1.0, 3.0, tau, stickslip.analyse(t, f, 1.0, 1.0))


def test_points_group_by_load_and_speed_with_the_spread_over_seeds():
    spans = [(25.0, 1.0, 2, fake_span(0.3)), (25.0, 0.1, 0, fake_span(0.2)),
             (25.0, 1.0, 0, fake_span(0.5)), (-5.0, 1.0, 0, fake_span(0.1)),
             (25.0, 1.0, 1, fake_span(0.4, "saw"))]
    pts = speeds.over_seeds(spans)
    assert [(p.load, p.speed, p.seeds) for p in pts] == [(-5.0, 1.0, (0,)), (25.0, 0.1, (0,)),
                                                          (25.0, 1.0, (0, 1, 2))]
    fast = pts[2]
    assert math.isclose(fast.tau, 0.4) and math.isclose(fast.tau_sd, 0.1)
    assert fast.regimes == ("steady", "periodic", "steady")   # in seed order
    assert math.isnan(pts[0].tau_sd)                            # one seed: no spread
    # the one seed that drops (by the sawtooth's 2.7, 2.6 as sampled) against 0.4 per 3 bonds
    drop = spans[4][3].stick_slip.drop_median
    assert 2.5 < drop < 2.7 and math.isclose(fast.drop_bonds, drop / (0.4 / 3))
    assert math.isnan(pts[0].drop_bonds)                        # no drop at all


def test_shape_is_the_largest_over_the_smallest_and_their_gap_in_spreads():
    pts = speeds.over_seeds([(25.0, 0.1, s, fake_span(0.2 + 0.01 * s)) for s in range(3)]
                            + [(25.0, 1.0, s, fake_span(0.3 + 0.02 * s)) for s in range(3)])
    ratio, spreads = speeds.shape(pts)
    assert math.isclose(ratio, 0.32 / 0.21)
    assert math.isclose(spreads, (0.32 - 0.21) / 0.02)
