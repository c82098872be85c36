"""The sliding bond (Adhesion.rule = 'tether' with anchor = 'surface', slip = 'tangential',
detach = 'tension', rearm = 'leave', contact = 'replaced'): attach, slip, peel, stay released,
re-capture, on a few automata (docs/model.md, "A bond that slides")."""
import numpy as np
import pytest

from cases import small_params
from test_adhesion import TINY, ball_over_surface, surface_distance

BOND = {"rule": "tether", "anchor": "surface", "slip": "tangential", "detach": "tension",
        "rearm": "leave", "dv_crit": np.inf}


def bond_params(**adhesion):
    return small_params(adhesion={**BOND, **adhesion}, numerics={"dt": TINY})


def captured(params, gap: float = 0.3):
    sim = ball_over_surface(params, gap=gap)
    sim.step()
    held = sim.attached.copy()
    assert held.sum() >= 3
    return sim, held


def offsets(sim):
    return sim.positions - sim.ball.position


@pytest.mark.parametrize("rest", [0.0, 0.2, -0.3])
def test_surface_anchor_sits_on_the_automatons_radius_at_rest_beyond_the_surface(rest):
    params = bond_params(rest=rest)
    sim, held = captured(params)
    d = offsets(sim)[held]
    a = sim.anchors[held]
    R = params.ball.R
    assert np.allclose(np.linalg.norm(a, axis=1), R + rest, rtol=0, atol=1e-9)
    assert np.allclose(a / np.linalg.norm(a, axis=1)[:, None], d / np.linalg.norm(d, axis=1)[:, None],
                       rtol=0, atol=1e-9)
    # The captured springs were stretched: the energy the rule put in is their ½k|e|².
    e = d - a
    assert sim.bond_energies()[0] == pytest.approx(0.5 * params.adhesion.k * (e ** 2).sum(), rel=1e-6)


def test_attach_anchor_starts_unstretched_and_puts_in_no_energy():
    params = bond_params(anchor="attach")
    sim, held = captured(params)
    assert np.allclose(sim.anchors[held], offsets(sim)[held], rtol=0, atol=1e-9)
    assert sim.bond_energies()[0] == 0.0


@pytest.mark.parametrize("slip", ["tangential", "none"])
def test_slip_caps_the_tangential_spring_force_at_f_shear(slip):
    params = bond_params(slip=slip, f_shear=0.6)
    sim, held = captured(params)
    radius = np.linalg.norm(sim.anchors[held], axis=1)
    sim.set_ball(sim.ball.position + [0.5, 0.0])  # a tangential stretch of ≈ 0.5 under the ball
    sim.step()
    assert sim.attached[held].all()  # tension only: sliding never releases
    d = offsets(sim)[held]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    e = d - sim.anchors[held]
    tangential = params.adhesion.k * np.linalg.norm(e - (e * n).sum(1)[:, None] * n, axis=1)
    if slip == "tangential":
        assert tangential.max() <= 0.6 + 1e-9
        assert np.allclose(tangential, 0.6, rtol=0, atol=1e-6)  # every one slipped to the cap
        assert np.allclose(np.linalg.norm(sim.anchors[held], axis=1), radius, rtol=0, atol=1e-9)
    else:
        assert tangential.min() > 1.2  # ≈ k·0.5: dragged, not slipped


@pytest.mark.parametrize("lift", [0.9, 1.1, -0.8])
def test_tension_releases_on_the_normal_pull_only(lift):
    """Anchor at the surface (rest 0): the normal stretch is the gap s; k·s > f_crit = 3 with
    k = 3 releases at s > 1. Pressing the ball in (lift < 0) compresses: never released."""
    params = bond_params(rest=0.0)
    sim, held = captured(params, gap=0.0)
    s0 = surface_distance(sim)[held]
    sim.set_ball(sim.ball.position + [0.0, lift - s0.max()])
    sim.step()
    s = surface_distance(sim)[held]
    expected = s <= 1.0 if lift > 0 else np.ones(held.sum(), bool)
    assert np.array_equal(sim.attached[held], expected)
    assert expected.all() == (lift < 1.0)


@pytest.mark.parametrize("rearm", ["leave", "immediate"])
def test_a_peeled_automaton_stays_released_until_it_leaves_the_belt(rearm):
    """f_crit = 0.45, k = 3: captured at s ≈ 0.3 the spring pulls with 0.9 > 0.45, so it peels
    in the next step while still within δR_crit = 1. 'leave' keeps it released there; it is
    captured again only after it has been farther than δR_crit and came back; 'immediate'
    captures it again at once."""
    params = bond_params(rearm=rearm, f_crit=0.45)
    sim, held = captured(params)
    sim.step()
    assert not sim.attached[held].any()
    sim.step(3)
    assert sim.attached[held].all() == (rearm == "immediate")
    if rearm == "leave":
        home = sim.ball.position.copy()
        sim.set_ball(home + [0.0, 5.0])  # out of the belt: re-armed
        sim.step()
        assert not sim.attached[held].any()
        sim.set_ball(home)
        sim.step()
        assert sim.attached[held].all()


@pytest.mark.slow
def test_replaced_contact_leaves_the_bond_as_the_only_ball_force_on_a_bonded_automaton():
    terms = ("ball_repulsion", "ball_adhesion", "tether")
    forces = {}
    for contact in ("kept", "replaced"):
        sim, held = captured(bond_params(contact=contact))
        e = offsets(sim) - sim.anchors
        forces[contact] = (sim.compute_forces(terms), -sim.params.adhesion.k * e, held)
    f, spring, held = forces["replaced"]
    assert np.allclose(f[held], spring[held], rtol=0, atol=1e-12)
    f_kept, spring_kept, held_kept = forces["kept"]
    assert np.abs(f_kept[held_kept] - spring_kept[held_kept]).max() > 0.1  # Eq. 6 as well
    free = ~held
    assert np.allclose(f[free], f_kept[free], rtol=0, atol=1e-12)


@pytest.mark.slow
def test_the_disarmed_state_and_the_bond_energy_survive_a_checkpoint():
    params = bond_params(f_crit=0.45)
    sim, held = captured(params)
    sim.step()
    cp = sim.checkpoint()
    assert (cp["rule_armed"][held] == 0).all()
    from taichi_adhesion import Simulation
    other = Simulation(params)
    other.restore(cp)
    other.step(3)
    sim.step(3)
    assert not other.attached[held].any()
    assert other.bond_energies()[0] == sim.bond_energies()[0] > 0


@pytest.mark.parametrize("change,name", [({"rule": "glue", "detach": "displacement"}, "anchor"),
                                         ({"anchor": "attach", "rule": "glue", "detach": "displacement"}, "slip"),
                                         ({"anchor": "attach", "slip": "none", "rule": "glue"}, "detach"),
                                         ({"rest": 1.5}, "rest"), ({"rearm": "later"}, "rearm"),
                                         ({"contact": "both"}, "contact")])
def test_bad_bond_settings_are_refused_by_name(change, name):
    with pytest.raises(ValueError, match=f"Adhesion.{name} = "):
        small_params(adhesion={**BOND, **change})
