"""Each term's force equals minus the gradient of its energy (central differences, f64)."""
import numpy as np
import pytest

from cases import engine_for, perturbed_case, small_params

GRADIENT_TERMS = ["repulsion", "attraction", "plate", "bonds", "ball_repulsion", "ball_adhesion",
                  "tether"]


@pytest.fixture(scope="module")
def sims():
    out = {}
    for model, extra in (("harmonic", {}), ("eq5", {"R0": 1.5})):
        # The exponential, not the table: a linearly interpolated energy has chord slopes, off
        # the analytic force by O(table step); the table's error is tested in test_engine_oracle.
        params = small_params(bonds={"model": model, **extra}, numerics={"gaussian_table": 0})
        case = perturbed_case(params, seed=3)
        out[model] = (engine_for(params, case), case)
    return out


@pytest.mark.parametrize("model", ["harmonic", "eq5"])
@pytest.mark.parametrize("term", GRADIENT_TERMS)
def test_force_is_minus_energy_gradient(sims, model, term):
    sim, (lat, x, v, ball, attached, anchor) = sims[model]
    sim.set_state(x, v)
    sim.set_attachment(attached, anchor)
    force = sim.compute_forces([term])
    # Automata that carry this term's largest forces, plus a few at random.
    rng = np.random.default_rng(0)
    idx = np.unique(np.concatenate([np.argsort(-np.linalg.norm(force, axis=1))[:6],
                                    rng.choice(lat.n, 6, replace=False)]))
    h = 1e-5
    for i in idx:
        for k in range(2):
            xp, xm = x.copy(), x.copy()
            xp[i, k] += h
            xm[i, k] -= h
            sim.set_state(xp, v)
            ep = sim.potential_energy([term])
            sim.set_state(xm, v)
            em = sim.potential_energy([term])
            numeric = -(ep - em) / (2 * h)
            scale = max(np.abs(force).max(), 1e-8)
            assert abs(numeric - force[i, k]) < 1e-6 * scale, (term, i, k, numeric, force[i, k])
    sim.set_state(x, v)
