"""The automated claims on synthetic runs: each check can pass and can fail."""
import numpy as np
import pytest

from taichi_adhesion.validation import detachment, positive_loads, shear_stress
from test_summary import synthetic


def test_detachment_passes_only_at_the_overdamped_rate(tmp_path):
    good = {p: synthetic(tmp_path / f"g{p}.h5", p, lambda t, p=p: 0.0 if t < 12 else -0.1 * abs(p) * (t - 12),
                         lambda t: 20.0 if t < 13 else 0.0) for p in (-45.0, -50.0)}
    assert detachment(good).passed is False  # Fz = P in the synthetic file, not 0
    # With Fz = 0 after detaching the claim holds; a slower rise fails it.
    for p, run in good.items():
        run.observables["Fz"].value[:] = 0.0
    assert detachment(good).passed
    slow = {p: synthetic(tmp_path / f"s{p}.h5", p, lambda t, p=p: -0.05 * abs(p) * max(t - 12, 0),
                         lambda t: 0.0) for p in (-45.0, -50.0)}
    for run in slow.values():
        run.observables["Fz"].value[:] = 0.0
    assert not detachment(slow).passed


def test_positive_loads_need_monotonic_growth_and_settling(tmp_path):
    runs = {p: synthetic(tmp_path / f"p{p}.h5", p, lambda t, p=p: min(t, 4.0) * (1 + p / 50),
                         lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert positive_loads(runs).passed
    creeping = {p: synthetic(tmp_path / f"c{p}.h5", p, lambda t, p=p: 0.2 * t * (1 + p / 50),
                             lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert not positive_loads(creeping).passed


def test_shear_stress_needs_one_tau_and_a_steady_slide(tmp_path):
    # synthetic(): Fx = −0.5·A, so Fx/A = 0.5 at every load and constant in time
    runs = {p: synthetic(tmp_path / f"t{p}.h5", p, lambda t: 1.0, lambda t, p=p: 10.0 + p)
            for p in (0.0, 25.0, 50.0)}
    claim = shear_stress(runs)
    assert claim.passed and "τ0 = 0.50" in claim.measured
    growing = {p: synthetic(tmp_path / f"u{p}.h5", p, lambda t: 1.0, lambda t, p=p: (10.0 + p) * (1 + t / 10))
               for p in (0.0, 25.0, 50.0)}
    assert not shear_stress(growing).passed


# ------------------------------------------------ regime 6: field statistics on synthetic flows

from taichi_adhesion import fields, validation as V
from taichi_adhesion.figures import FieldFrame
from test_fields import lattice

R = 16.0
SLAB, _ = lattice(nx=100, ny=20)  # spacing 1: 100 × 16.5, the ball (R = 16) touching its top
TOP = float(SLAB[:, 1].max())
BALL = np.array([50.0, TOP + R])


def snap(v: np.ndarray, direction: float = 1.0) -> V.FieldSnapshot:
    """The synthetic velocity field v [N, 2] on SLAB, in the ball's frame."""
    frame = FieldFrame(time=0.0, phase="pull", positions=SLAB, velocity=v,
                       speed=fields.speed_ratio(v, 1.0), vorticity=fields.vorticity(SLAB, v),
                       divergence=fields.divergence(SLAB, v), ball=BALL, R=R, vx=1.0, load=0.0)
    return V.in_ball_frame(frame, TOP, direction)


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
    assert V.box_mean(snap(spin), "vorticity", -0.5, 0.5) == pytest.approx(1.0, abs=1e-9)
    assert V.box_mean(snap(-spin), "vorticity", -0.5, 0.5) == pytest.approx(-1.0, abs=1e-9)
    assert V.box_mean(snap(spin, direction=-1.0), "vorticity", -0.5, 0.5) == pytest.approx(-1.0)
    assert V.mirror_correlation(snap(spin), "vorticity") == pytest.approx(-1.0)  # symmetric


def test_fig3_vortices_need_clockwise_under_and_counter_clockwise_behind():
    flow = vortices((0.0, 0.25, -1.0), (-1.0, 0.25, 1.0))
    values, ok = V.sliding_vortices(snap(flow))
    assert ok and values["ω under"] < -0.1 < 0.1 < values["ω behind"]
    assert not V.sliding_vortices(snap(-flow))[1]
    assert not V.sliding_vortices(snap(flow, direction=-1.0))[1]  # the ball pulled to −x
    assert not V.sliding_vortices(snap(vortices((0.0, 0.25, -1.0))))[1]  # nothing behind


def test_fig3_compression_in_front_and_alternation_behind():
    assert V.front_compression(snap(radial(-0.1)))[1]
    assert not V.front_compression(snap(radial(0.1)))[1]
    k = 2 * np.pi / R  # ∇·v = 0.1 k cos(k (x − X)): extension and compression every R/2
    wave = np.stack([0.1 * np.sin(k * (SLAB[:, 0] - BALL[0])), np.zeros(len(SLAB))], axis=1)
    assert V.wake_waves(snap(wave))[1] and V.wake_waves(snap(-wave))[1]
    assert not V.wake_waves(snap(radial(0.1)))[1]


def test_fig4_pair_must_be_opposite_and_mirror_antisymmetric():
    pair = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, -1.0))
    values, ok = V.indentation_pair(snap(pair))
    assert ok and values["antisymmetry"] > 0.9 and values["ω left"] > 0 > values["ω right"]
    same = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, 1.0))
    values, ok = V.indentation_pair(snap(same))
    assert not ok and values["antisymmetry"] < -0.9
    lopsided = vortices((-1.0, 0.5, 1.0), (1.0, 0.5, -0.02))
    assert not V.indentation_pair(snap(lopsided))[1]


def test_fig4_compression_under_the_ball():
    assert V.indentation_compression(snap(radial(-0.1)))[1]
    assert not V.indentation_compression(snap(radial(0.1)))[1]


def test_fig5_pairs_on_each_side():
    four = vortices((-0.5, 0.25, 1.0), (-1.5, 0.25, -1.0), (0.5, 0.25, -1.0), (1.5, 0.25, 1.0))
    assert V.lift_pairs(snap(four))[1] and V.lift_pairs(snap(-four))[1]
    inner = vortices((-0.5, 0.25, 1.0), (0.5, 0.25, -1.0))  # one vortex a side: Fig. 5 here
    assert not V.lift_pairs(snap(inner))[1]


def test_fig5_needs_three_speed_maxima():
    def bumps(*centres: tuple[float, float]) -> np.ndarray:
        vy = sum(a * np.exp(-((SLAB[:, 0] - BALL[0] - u * R) / (R / 4)) ** 2) for u, a in centres)
        return np.stack([np.zeros(len(SLAB)), vy], axis=1)

    values, ok = V.lift_speed_maxima(snap(bumps((0.0, 1.0), (-1.0, 0.6), (1.0, 0.6))))
    assert ok and values == {"maxima under": 1, "maxima left": 1, "maxima right": 1}
    assert not V.lift_speed_maxima(snap(bumps((0.0, 1.0))))[1]
    assert not V.lift_speed_maxima(snap(bumps((0.0, 1.0), (-1.0, 0.6))))[1]


def test_maxima_by_prominence():
    p = np.array([0.0, 2.0, 1.0, 3.0, np.nan, 0.0])
    assert V.maxima(p, 0.5).tolist() == [1, 3]
    assert V.maxima(p, 1.5).tolist() == [3]  # the first stands only 1 above the dip at 1


def test_field_claim_holds_in_most_snapshots():
    check = next(c for c in V.FIELD_CHECKS if c.measure is V.front_compression)
    squeeze, swell = snap(radial(-0.1)), snap(radial(0.1))
    claim = V.field_claim(check, [squeeze, swell, squeeze], "t = 0")
    assert claim.passed and claim.measured.startswith("holds in 2 of 3 snapshots")
    assert not V.field_claim(check, [squeeze, swell, swell], "t = 0").passed


def test_missing_field_runs_are_reported_not_raised(tmp_path):
    claims = V.evaluate_fields(tmp_path)
    assert len(claims) == len(V.FIELD_CHECKS)
    assert all(not c.passed and c.measured.startswith("not checked") for c in claims)
