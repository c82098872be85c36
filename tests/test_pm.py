"""Particle–mesh attraction against the uncut direct sum of the NumPy oracle."""
import numpy as np
import pytest

from taichi_adhesion import Simulation, reference
from taichi_adhesion.engine.pm import corrected_kernels
from taichi_adhesion.lattice import triangular
from cases import FULL_TERMS, check_terms, engine_for, perturbed_case, small_params

UNCUT = {"attraction": "direct", "attraction_cutoff": 1e4}


def pm_case(h: float, seed: int = 1):
    params = small_params(slab={"columns": 30, "rows": 12},
                          pair={"attraction": "pm", "pm_spacing": h})
    case = perturbed_case(params, seed=seed)
    return params, case, engine_for(params, case)


def rms(a):
    return float(np.sqrt((np.linalg.norm(a, axis=1) ** 2).mean()))


# (spacing, RMS bound, max bound): measured 4.6e-5/9.3e-5 (h = 2) and 2.6e-6/5.7e-6 (h = 1) on
# this 360-automaton slab, where edge automata (~2x the interior error) are a large fraction.
@pytest.mark.parametrize("h,rms_bound,max_bound", [
    (2.0, 1e-4, 2e-4), pytest.param(1.0, 5e-6, 1e-5, marks=pytest.mark.slow)])
def test_pm_force_matches_uncut_direct_sum(h, rms_bound, max_bound):
    params, (lat, x, v, ball, att, anc), sim = pm_case(h)
    ref = reference.term_forces(params.replace(pair=UNCUT), lat.bonds, sim.positions, v, ball,
                                att, anc, "attraction")
    err = sim.compute_forces(["attraction"]) - ref
    assert rms(err) < rms_bound * rms(ref)
    assert np.linalg.norm(err, axis=1).max() < max_bound * rms(ref)


def test_pm_energy_matches_uncut_direct_sum():
    params, (lat, x, v, ball, att, anc), sim = pm_case(2.0)
    e_ref = reference.term_energy(params.replace(pair=UNCUT), lat.bonds, sim.positions, ball, att,
                                  anc, "attraction")
    assert abs(sim.potential_energy(["attraction"]) - e_ref) < 1e-5 * abs(e_ref)


@pytest.mark.slow
def test_pm_forces_sum_to_zero_and_pair_is_antisymmetric():
    params, _, sim = pm_case(2.0)
    f = sim.compute_forces(["attraction"])
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * np.abs(f).sum()
    # Two automata only (others far away would still attract): use a two-automaton lattice.
    two = small_params(slab={"columns": 2, "rows": 2}, pair={"attraction": "pm"})
    lat = triangular(two.slab)
    s2 = Simulation(two, lattice=lat)
    x = lat.positions.copy()
    x[1] = x[0] + [3.3, 1.7]
    x[2:] = x[0] + [[-7.1, 4.4], [6.2, -2.9]]
    s2.set_state(x)
    f = s2.compute_forces(["attraction"])
    exact = reference.term_forces(two.replace(pair=UNCUT), lat.bonds, x, np.zeros_like(x),
                                  s2.ball.position, np.zeros(4, bool), np.zeros_like(x), "attraction")
    assert np.abs(f.sum(axis=0)).max() < 1e-14
    assert np.abs(f - exact).max() < 2e-4 * np.abs(exact).max()


@pytest.mark.slow
def test_single_automaton_feels_no_self_force():
    one = small_params(slab={"columns": 2, "rows": 2}, pair={"attraction": "pm"},
                       numerics={"margin": 100.0})
    lat = triangular(one.slab)
    s = Simulation(one, lattice=lat)
    x = lat.positions.copy()
    x[1:] = x[0] + [[90.0, 0.0], [0.0, 90.0], [90.0, 90.0]]  # beyond the kernel's taps (< 8d)
    for shift in ([0.0, 0.0], [0.37, 0.81], [1.5, 1.99]):
        x[0] = lat.positions[0] + shift
        s.set_state(x)
        assert np.abs(s.compute_forces(["attraction"])[0]).max() < 1e-14


def test_corrected_kernel_is_even_and_its_derivative_odd():
    off, k, kp = corrected_kernels(10.0, 2.0)
    assert np.allclose(off, -off[::-1])
    assert np.allclose(k, k[::-1], rtol=0, atol=1e-15) and np.allclose(kp, -kp[::-1], rtol=0, atol=1e-15)
    # the correction sharpens the Gaussian: peak above exp(0) = 1, tails at the kernel's reach ~0
    assert k[len(k) // 2] > 1.0 and abs(k[0]) < 1e-12


def test_full_model_with_pm_matches_oracle_with_uncut_attraction():
    params, (lat, x, v, ball, att, anc), sim = pm_case(2.0, seed=2)
    check_terms(sim, FULL_TERMS)  # the full model, attraction by the particle mesh
    ref = reference.forces(params.replace(pair=UNCUT), lat.bonds, sim.positions, v, ball, att,
                           anc, FULL_TERMS)
    f = sim.compute_forces()
    assert np.abs(f - ref).max() < 1e-5 * np.abs(ref).max()
