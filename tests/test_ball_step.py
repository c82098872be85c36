"""The implicit ball step's Jacobian (K = −∂F_y/∂Y, W = −∂F_y/∂V_y) against finite differences,
and the stability it buys."""
import numpy as np
import pytest

from taichi_adhesion import Simulation
from cases import perturbed_case, small_params

NO_ATT = ("repulsion", "plate", "bonds", "ball_repulsion", "ball_adhesion", "tether", "dissipation")


def case_sim(rule: str):
    extra = {"adhesion": {"rule": rule, "detach": "force" if rule == "glue" else "stretch",
                          "dv_crit": np.inf}}
    # The exponential, not the table: finite differences of a linearly interpolated force are
    # chord slopes, off the analytic Hessian by O(table step).
    params = small_params(**extra, ball={"R": 12.0, "Radh": 0.8, "U0adh": -0.5},
                          numerics={"gaussian_table": 0})
    lat, x, v, ball, attached, anchor = perturbed_case(params, seed=11)
    sim = Simulation(params, lattice=lat, ball_position=ball)
    sim.set_terms(t for t in NO_ATT if t != "tether" or rule == "tether")
    sim.set_state(x, np.zeros_like(v))
    sim.set_attachment(attached, anchor)
    return sim, x, attached


def fy_at(sim, x, attached, dy: float) -> float:
    glue = sim.params.adhesion.rule == "glue"
    b = sim.ball.position
    xs = x.copy()
    if glue:
        xs[attached] += [0.0, dy]
    sim.set_ball(b + [0.0, dy])
    sim.set_state(xs)
    fy = sim.ball_force()[1]
    sim.set_ball(b)
    sim.set_state(x)
    return fy


@pytest.mark.parametrize("rule", ["tether", "glue"])
def test_stiffness_matches_finite_differences(rule):
    sim, x, attached = case_sim(rule)
    assert attached.sum() >= 3
    K, _ = sim.ball_stiffness()
    h = 1e-5
    fd = -(fy_at(sim, x, attached, h) - fy_at(sim, x, attached, -h)) / (2 * h)
    assert abs(K) > 1.0
    assert abs(K - fd) < 1e-6 * abs(fd), (K, fd)


def test_glued_damping_matches_the_velocity_derivative():
    sim, x, attached = case_sim("glue")
    _, W = sim.ball_stiffness()
    dv = 1e-3
    forces = []
    for sign in (+1, -1):
        v = np.zeros_like(x)
        v[attached] = [0.0, sign * dv]
        sim.set_state(x, v)
        forces.append(sim.ball_force()[1])
    fd = -(forces[0] - forces[1]) / (2 * dv)
    assert W > 0 and abs(W - fd) < 1e-8 * fd, (W, fd)


@pytest.mark.slow
def test_stiff_glued_contact_settles_at_the_load():
    """Glued contact on a stiff slab: γ·dt·K > 2 and γ·W > 1 (an explicit step diverges); the
    implicit step settles with the slab's force equal to the load. (K0 = 60: at 30, γ·dt·K was
    1.46, and only γ·W > 1 held.)"""
    params = small_params(slab={"columns": 40, "rows": 8}, bonds={"K0": 60.0},
                          ball={"R": 12.0},
                          adhesion={"rule": "glue", "detach": "displacement", "k": 0.5},
                          numerics={"dt": 0.02})
    sim = Simulation(params)
    sim.set_state(sim.minimise(ftol=1e-4) and sim.positions)
    top = sim.positions[:, 1].max()
    sim.set_ball((sim.positions[:, 0].mean(), top + params.ball.R - 0.3))
    sim.drive(load=30.0, vertical=True)
    sim.step(50)
    K, W = sim.ball_stiffness()
    gamma = params.ball.gamma
    assert sim.n_attached >= 5, sim.n_attached
    assert gamma * sim.dt * K > 2 and gamma * W > 1, (gamma * sim.dt * K, gamma * W)
    sim.step(1500)
    fy = [sim.ball_force()[1] for _ in range(20) if sim.step(5) is None]
    assert np.all(np.isfinite(fy)) and abs(np.mean(fy) - 30.0) < 0.05 * 30.0, np.mean(fy)
