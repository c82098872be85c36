"""The adhesion rule (Eqs. 11–12) and the overdamped ball (Eq. 13)."""
import numpy as np
import pytest

from taichi_adhesion import Simulation
from cases import small_params

TINY = 1e-9  # a step this short leaves the state unchanged to ~1e-8: decisions see the input


def ball_over_surface(params, gap: float):
    """Simulation with the ball centred over the slab, its bottom `gap` above the top row."""
    sim = Simulation(params)
    top = sim.lattice.positions[:, 1].max()
    x0 = sim.lattice.positions[:, 0].mean()
    sim.set_ball((x0, top + params.ball.R + gap))
    return sim


def surface_distance(sim):
    return np.linalg.norm(sim.positions - sim.ball.position, axis=1) - sim.params.ball.R


def test_ball_obeys_eq13_when_nothing_touches_it():
    params = small_params(numerics={"dt": 0.01})
    sim = ball_over_surface(params, gap=40.0)
    y0 = sim.ball.position.copy()
    sim.drive(load=25.0, vx=1.0, vertical=True)
    sim.step(100)
    assert sim.ball_force() == (0.0, 0.0)
    expected = y0 + np.array([1.0, -params.ball.gamma * 25.0]) * 1.0
    assert np.allclose(sim.ball.position, expected, rtol=0, atol=1e-12)
    assert np.allclose(sim.ball.velocity, [1.0, -2.5])


def test_attach_within_dR_and_below_dv():
    """Eq. 11's speed test is on the speed relative to the ball, |v_i − V| <= δv_crit: with the
    ball sliding at V = 1.5 > δv_crit = 1, an automaton moving with the ball attaches, one at
    rest in the lab (relative speed 1.5) does not, nor one at 2.5 relative to the ball."""
    params = small_params(numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    V = np.array([1.5, 0.0])
    sim.drive(vx=V[0])
    kind = np.arange(sim.n) % 3
    v = np.zeros((sim.n, 2))  # kind 2: at rest in the lab, 1.5 relative to the ball
    v[kind == 0] = V + [0.0, 2.5]  # fast relative to the ball, and in the lab
    v[kind == 1] = V  # at rest relative to the ball, 1.5 > dv_crit in the lab
    sim.set_state(sim.positions, v)
    s = surface_distance(sim)
    sim.step()
    assert np.allclose(sim.ball.velocity, V)
    close = (np.abs(s) <= params.adhesion.dR_crit) & ~sim.lattice.fixed
    expected = close & (kind == 1)
    assert expected.sum() >= 3 and (close & (kind == 2)).sum() >= 3
    assert np.array_equal(sim.attached, expected)
    assert sim.n_attached == expected.sum()


def test_rule_off_attaches_nothing():
    params = small_params(adhesion={"rule": "off"}, numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    assert not sim.attached.any()


@pytest.mark.parametrize("lift,still_attached", [(0.9, True), (1.1, False)])
def test_tether_breaks_when_k_stretch_exceeds_f_crit(lift, still_attached):
    params = small_params(adhesion={"dv_crit": np.inf}, numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    held = sim.attached.copy()
    assert held.sum() >= 3
    sim.set_ball(sim.ball.position + [0.0, lift])  # stretch = lift (f_crit/k = 1)
    sim.step()
    assert np.array_equal(sim.attached[held], np.full(held.sum(), still_attached))


def test_glued_automata_move_with_the_ball():
    params = small_params(adhesion={"rule": "glue", "detach": "displacement", "dv_crit": np.inf})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    glued = sim.attached.copy()
    assert glued.sum() >= 3
    sim.drive(vx=1.0)
    sim.step(20)  # 0.4 of sliding: below the displacement limit f_crit/k = 1
    still = sim.attached & glued
    assert still.sum() == glued.sum()
    x = sim.positions
    assert np.allclose(x[still], sim.ball.position + sim.anchors[still], atol=1e-12)
    assert np.allclose(sim.velocities[still], sim.ball.velocity, atol=1e-12)


def test_glue_displacement_criterion_releases_after_f_crit_over_k():
    params = small_params(adhesion={"rule": "glue", "detach": "displacement", "dv_crit": np.inf},
                          numerics={"dt": 0.01})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    glued = np.flatnonzero(sim.attached)
    sim.drive(vx=1.0)
    sim.step(95)  # 0.95 of sliding: all still held
    assert sim.attached[glued].all()
    first = sim.state.x_attach.to_numpy()[glued]
    sim.step(10)  # past 1.0 = f_crit/k: released; at rest relative to the ball and still within
    # dR_crit, each is re-glued in the next step, at a new lab-frame attachment point.
    moved = sim.state.x_attach.to_numpy()[glued] - first
    assert np.all((moved[:, 0] > 1.0) & (moved[:, 0] < 1.1)), moved


def test_refractory_time_keeps_a_released_automaton_free():
    """Adhesion.refractory = 0.255 at dt = 0.01: a released automaton stays free for 26 steps
    (where with 0 it is re-glued in the next step, as above), then may attach again."""
    params = small_params(adhesion={"rule": "glue", "detach": "displacement", "dv_crit": np.inf,
                                    "refractory": 0.255}, numerics={"dt": 0.01})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    glued = np.flatnonzero(sim.attached)
    sim.drive(vx=1.0)
    sim.step(95)
    assert sim.attached[glued].all()
    history = []
    for _ in range(100):
        sim.step()
        history.append(sim.attached[glued])
    history = np.array(history)  # [step, automaton]
    released = np.argmin(history, axis=0)  # first step each is free
    assert (history[released, np.arange(len(glued))] == 0).all()
    assert released.max() + 27 < len(history)
    for k, r in enumerate(released):
        # Free in the release step and the 26 after it (0.255 / 0.01 rounded up), glued again
        # in the 27th after it (at rest relative to the ball and within dR_crit): a
        # refractory time counted too long or too short moves that step.
        back = r + np.flatnonzero(history[r:, k])
        assert back.size and back[0] == r + 27, (k, r, history[r:r + 30, k])


def _glued_and_slab_force(f_crit: float):
    params = small_params(adhesion={"rule": "glue", "detach": "force", "dv_crit": np.inf,
                                    "f_crit": f_crit}, numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    slab_terms = ("repulsion", "attraction", "plate", "bonds", "dissipation")
    return sim, sim.attached.copy(), np.linalg.norm(sim.compute_forces(slab_terms), axis=1)


@pytest.mark.slow
def test_glue_force_criterion_uses_the_slab_force():
    _, glued, f_slab = _glued_and_slab_force(f_crit=1e6)
    # Releases about half of them: a threshold midway between two of the forces, not on one
    # (the median of an odd count is one of them, a tie that rounding then decides).
    ordered = np.sort(f_slab[glued])
    k = len(ordered) // 2
    threshold = float(0.5 * (ordered[k - 1] + ordered[k]))
    sim, glued2, f_slab2 = _glued_and_slab_force(f_crit=threshold)
    assert np.array_equal(glued, glued2) and np.allclose(f_slab, f_slab2)
    sim.step()
    expect_release = glued & (f_slab > threshold)
    assert expect_release.any() and (glued & ~expect_release).any()
    assert np.array_equal(sim.attached[glued], ~expect_release[glued])


SLAB_TERMS = ("repulsion", "attraction", "plate", "bonds", "dissipation")


def _glued_shear(f_shear: float, f_crit: float, spread: float = 0.0):
    """Glued automata (ball at rest 0.3 above the slab) under the shear criterion, their
    outward normals n = (r − X)/|r − X| and tangents t (n turned by +90°)."""
    params = small_params(adhesion={"rule": "glue", "detach": "shear", "dv_crit": np.inf,
                                    "f_shear": f_shear, "f_crit": f_crit, "spread": spread},
                          numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    glued = sim.attached.copy()
    d = sim.positions - sim.ball.position
    n = d / np.linalg.norm(d, axis=1)[:, None]
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    return sim, glued, n, t


@pytest.mark.slow
def test_glue_shear_criterion_splits_the_slab_force_along_the_ball_normal():
    """The slab's own forces on the glued top row press them into the ball (f·n < 0) with
    tangential parts that differ between automata: a shear threshold midway between two of
    them releases exactly those above it, and a tiny f_crit releases none for the pressure."""
    sim, glued, n, t = _glued_shear(f_shear=1e6, f_crit=1e6)
    f = sim.compute_forces(SLAB_TERMS)
    normal = np.sum(f * n, axis=1)
    tangential = np.abs(np.sum(f * t, axis=1))
    assert glued.sum() >= 5 and np.all(normal[glued] < -1.0)  # compression, well above 1e-3
    ordered = np.sort(tangential[glued])
    k = len(ordered) // 2
    threshold = float(0.5 * (ordered[k - 1] + ordered[k]))
    sim2, glued2, _, _ = _glued_shear(f_shear=threshold, f_crit=1e-3)
    assert np.array_equal(glued, glued2) and np.allclose(sim2.compute_forces(SLAB_TERMS), f)
    sim2.step()
    expect_release = glued & (tangential > threshold)
    assert expect_release.any() and (glued & ~expect_release).any()
    assert np.array_equal(sim2.attached[glued], ~expect_release[glued])


@pytest.mark.parametrize("f_shear,f_crit,released", [
    (1.0, 1e6, "tangential"),   # |f| ≈ 2 for all: only the tangential ones slip
    (0.5, 1e6, "tangential"),   # the normal ones' tangential part 0.3 < 0.5 holds
    (1e6, 1.5, "normal"),       # tension 2 > 1.5 pulls the normal ones off; shear holds
    (1.0, 1.5, "both"),
    (3.0, 3.0, "none"),
])
def test_glue_shear_criterion_holds_in_tension_and_slips_in_shear(f_shear, f_crit, released):
    """Forces set on the glued automata before a step: alternately mostly tangential (±2 along
    t, 0.3 outward) and mostly normal (0.3 along t, 2 outward), plus one pressed into the ball
    (−5 along n, 0.05 along t), which no threshold releases."""
    sim, glued, n, t = _glued_shear(f_shear, f_crit)
    idx = np.flatnonzero(glued)
    assert len(idx) >= 5
    kind = np.array(["tangential", "normal", "pressed"])[np.arange(len(idx)) % 3]
    sign = np.where(np.arange(len(idx)) % 2 == 0, 1.0, -1.0)  # both senses of shear
    ft = np.select([kind == "tangential", kind == "normal"], [2.0 * sign, 0.3], 0.05)
    fn = np.select([kind == "tangential", kind == "normal"], [0.3, 2.0], -5.0)
    f = sim.state.f.to_numpy()
    assert np.all(sim.state.f_ball.to_numpy()[idx] == 0.0)  # glued: no Eqs. 6–7
    f[idx] = ft[:, None] * t[idx] + fn[:, None] * n[idx]
    sim.state.f.from_numpy(f)
    sim.step()
    expected = {"tangential": kind == "tangential", "normal": kind == "normal",
                "both": kind != "pressed", "none": np.zeros(len(idx), bool)}[released]
    assert np.array_equal(~sim.attached[idx], expected)


def test_glue_shear_thresholds_take_the_attachment_spread_factor():
    """Alternately a purely tangential force 1 and a purely tensile one 2 on the glued
    automata: with f_shear = 1, f_crit = 2 and spread 0.5 exactly those whose drawn factor q
    is below 1 let go, for either threshold."""
    sim, glued, n, t = _glued_shear(f_shear=1.0, f_crit=2.0, spread=0.5)
    idx = np.flatnonzero(glued)
    q = sim.state.factor.to_numpy()[idx]
    assert (q < 1).any() and (q > 1).any()
    f = sim.state.f.to_numpy()
    shear = np.arange(len(idx)) % 2 == 0
    f[idx] = np.where(shear[:, None], t[idx], 2.0 * n[idx])
    assert (q[shear] < 1).any() and (q[~shear] < 1).any()
    sim.state.f.from_numpy(f)
    sim.step()
    assert np.array_equal(~sim.attached[idx], q < 1)


def test_spread_draws_reproducible_thresholds_within_bounds():
    def thresholds(seed):
        params = small_params(adhesion={"dv_crit": np.inf, "spread": 0.5, "seed": seed},
                              slab={"columns": 40, "rows": 7}, ball={"R": 60.0},
                              numerics={"dt": TINY})
        sim = ball_over_surface(params, gap=0.3)
        sim.step()
        held = sim.attached
        return held, sim.state.factor.to_numpy()[held]
    held, q = thresholds(0)
    assert held.sum() >= 15
    assert np.all((q >= 0.5) & (q <= 1.5)) and np.ptp(q) > 0.5  # spread over the range
    held2, q2 = thresholds(0)
    assert np.array_equal(held, held2) and np.array_equal(q, q2)  # reproducible
    _, q3 = thresholds(7)
    assert not np.array_equal(q, q3)  # the seed matters


def test_spread_staggers_the_release():
    """With spread, a tether contact lets go over a range of stretches, not in one step."""
    params = small_params(adhesion={"dv_crit": np.inf, "spread": 0.5},
                          slab={"columns": 40, "rows": 7}, ball={"R": 60.0},
                          numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    held = sim.attached.copy()
    q = sim.state.factor.to_numpy()
    released_at = []
    for lift in (0.6, 0.9, 1.2, 1.45):
        sim.set_ball(sim.ball.position + [0.0, lift - (released_at[-1][0] if released_at else 0.0)])
        sim.step()
        released_at.append((lift, int((held & ~sim.attached).sum())))
    counts = [c for _, c in released_at]
    assert counts[0] < counts[1] < counts[2] < counts[3]  # measured 2 < 7 < 12 < 18 of 18
    assert counts[0] == int((held & (q < 0.6)).sum())


@pytest.mark.parametrize("rule", ["glue", "tether"])
def test_origin_criterion_releases_at_f_crit_over_k_from_the_starting_place(rule):
    """detach = "origin" (Eq. 11 with r0 the automaton's starting place): the ball carries the
    captured automata; no automaton is ever held farther than f_crit/k = 1 from where the run
    began (from where it was captured, "displacement", a re-captured one is carried on); put
    back at its starting place it is captured again. K0 = 30: the paper's K0 = 1 slab, not minimised here, swells by ~3 in 0.4 time units
    and would carry the automata away itself; the tether stiff (k = f_crit = 300, the limit
    still 1) so that it holds them to the ball against what is left of that swelling."""
    k = 300.0 if rule == "tether" else 3.0
    params = small_params(adhesion={"rule": rule, "detach": "origin", "dv_crit": np.inf,
                                    "k": k, "f_crit": k},
                          bonds={"K0": 30.0}, numerics={"dt": 0.01})
    sim = ball_over_surface(params, gap=0.3)
    start = sim.positions.copy()
    sim.step()
    held = np.flatnonzero(sim.attached)
    assert len(held) >= 3
    sim.drive(vx=1.0)
    released = np.zeros(len(held), dtype=bool)
    farthest = np.zeros(len(held))
    for n in range(200):  # 2 units of sliding at dt = 0.01
        sim.step()
        attached = sim.attached
        away = np.linalg.norm(sim.positions - start, axis=1)
        assert np.all(away[attached] <= 1.0 + 1e-9), away[attached].max()
        farthest = np.maximum(farthest, np.where(attached[held], away[held], 0.0))
        released |= ~attached[held]
        if n == 39:  # 0.4 of sliding: still held, carried with the ball
            assert attached[held].all()
            assert np.all(sim.positions[held, 0] - start[held, 0] > 0.3)
    assert released.all()
    assert np.all(farthest > 0.9), farthest  # each was carried to near the limit first
    # Back at the starting places, at rest, the ball back over them: captured again.
    sim.drive(vx=0.0)
    sim.set_state(start, np.zeros_like(start))
    sim.set_ball(sim.ball.position - [2.0, 0.0])
    sim.step()
    assert sim.attached[held].sum() >= len(held) // 2


def test_origin_criterion_refuses_a_capture_beyond_the_limit():
    """An automaton within δR_crit of the surface but already f_crit/k from its starting place
    (the slab moved under a resting ball) is not captured: Eq. 11's product is one condition."""
    params = small_params(adhesion={"rule": "glue", "detach": "origin", "dv_crit": np.inf},
                          numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    sim.set_state(sim.positions + [1.2, 0.0], np.zeros((sim.n, 2)))
    sim.set_ball(sim.ball.position + [1.2, 0.0])
    sim.step()
    assert not sim.attached.any()
    sim.set_state(sim.positions - [0.5, 0.0], np.zeros((sim.n, 2)))  # 0.7 from the start
    sim.set_ball(sim.ball.position - [0.5, 0.0])
    sim.step()
    assert sim.attached.sum() >= 3
