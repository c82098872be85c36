"""Integrator properties: momentum conservation, second-order energy error, dissipation, and
a minimised slab that keeps its shape."""
import numpy as np
import pytest

from taichi_adhesion import Simulation
from cases import perturbed_case, small_params

CONSERVATIVE = dict(
    slab={"columns": 10, "rows": 5, "anchor": "free"},
    # Cutoffs beyond any pair distance reached (or negligible there): no energy jumps.
    pair={"repulsion_cutoff": 6.0, "attraction_cutoff": 60.0},
    dissipation={"eta": 0.0},
)
SLAB_ONLY = ("repulsion", "attraction", "bonds")


def conservative_sim(dt: float) -> Simulation:
    params = small_params(**CONSERVATIVE, numerics={"margin": 20.0, "dt": dt})
    lat, x, v, *_ = perturbed_case(params, seed=4, amplitude=0.1)
    sim = Simulation(params, lattice=lat)
    sim.set_terms(SLAB_ONLY)
    sim.set_state(x, v - v.mean(axis=0))
    return sim


def energy_error(dt: float, t_end: float = 2.0) -> float:
    sim = conservative_sim(dt)
    e0 = sim.kinetic_energy() + sim.potential_energy()
    worst = 0.0
    for _ in range(int(round(t_end / dt))):
        sim.step()
        worst = max(worst, abs(sim.kinetic_energy() + sim.potential_energy() - e0))
    return worst


def test_momentum_is_conserved_without_ball_plate_and_anchor():
    sim = conservative_sim(0.01)
    p0 = sim.momentum()
    scale = 0.1 * np.abs(sim.velocities).sum()
    for _ in range(5):
        sim.step(40)
        assert np.abs(sim.momentum() - p0).max() < 1e-12 * max(scale, 1.0)


def test_velocity_verlet_energy_error_is_second_order():
    errs = [energy_error(dt) for dt in (0.02, 0.01, 0.005)]
    orders = [np.log2(errs[k] / errs[k + 1]) for k in range(2)]
    assert all(1.8 <= q <= 2.2 for q in orders), (errs, orders)


@pytest.mark.slow
def test_dissipation_never_increases_the_energy():
    """Glued bottom row, plate, pair terms, bonds, dissipation, no ball: no external work, so the
    energy may only fall. Tolerance: the same integrator's energy error without dissipation."""
    dt = 0.01
    params = small_params(slab={"columns": 10, "rows": 5},
                          pair={"repulsion_cutoff": 6.0, "attraction_cutoff": 60.0},
                          numerics={"margin": 20.0, "dt": dt})
    lat, x, v, *_ = perturbed_case(params, seed=5, amplitude=0.1)
    sim = Simulation(params, lattice=lat)
    sim.set_terms(("repulsion", "attraction", "plate", "bonds", "dissipation"))
    v[lat.fixed] = 0.0
    x[lat.fixed] = lat.positions[lat.fixed]
    sim.set_state(x, v)
    tol = energy_error(dt)
    energies = [sim.kinetic_energy() + sim.potential_energy()]
    for _ in range(300):
        sim.step()
        energies.append(sim.kinetic_energy() + sim.potential_energy())
    e = np.array(energies)
    running_min = np.minimum.accumulate(e)
    assert np.all(e <= running_min + tol), (e.max() - e[0], tol)
    assert e[-1] < e[0] - 10 * tol  # and it really dissipates


@pytest.mark.slow
def test_minimised_slab_keeps_its_shape_for_t20():
    params = small_params(slab={"columns": 30, "rows": 10},
                          pair={"repulsion_cutoff": 3.5, "attraction_cutoff": 30.0},
                          dissipation={"cutoff": 6.0})
    sim = Simulation(params)
    sim.set_terms(("repulsion", "attraction", "plate", "bonds", "dissipation"))
    result = sim.minimise(ftol=1e-7)
    assert result.converged, result
    x_eq = sim.positions
    thickness = np.ptp(x_eq[:, 1])
    width = np.ptp(x_eq[:, 0])
    sim.step(int(round(20.0 / sim.dt)))
    x = sim.positions
    assert np.abs(x - x_eq).max() < 0.01 * thickness
    assert abs(np.ptp(x[:, 1]) - thickness) < 0.01 * thickness
    assert abs(np.ptp(x[:, 0]) - width) < 0.01 * width


@pytest.mark.slow
def test_minimisation_lowers_the_energy_to_a_force_free_state():
    params = small_params(slab={"columns": 12, "rows": 6})
    sim = Simulation(params)
    sim.set_terms(("repulsion", "attraction", "plate", "bonds"))
    e0 = sim.potential_energy()
    result = sim.minimise(ftol=1e-8)
    assert result.converged and result.energy < e0
    f = sim.compute_forces()
    free = ~sim.lattice.fixed
    assert np.abs(f[free]).max() < 1e-8
    assert np.abs(sim.velocities).max() == 0.0
