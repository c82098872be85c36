"""The Taichi kernels against the plain-NumPy oracle (taichi_adhesion.reference), term by term
and in total, with the ball close to the slab, for both bond models and both adhesion rules."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cases import (FULL_TERMS, GLUE_TERMS, NO_ATTRACTION_TERMS, check_terms, engine_for,
                   oracle_errors, perturbed_case, small_params)

CONFIGS = {
    "harmonic-tether": {},
    "harmonic-bond": {"adhesion": {"contact": "replaced"}},
    "harmonic-glue": {"adhesion": {"rule": "glue", "detach": "force"}},
    "eq5-tether": {"bonds": {"model": "eq5", "R0": 1.5}},
    "eq5-glue": {"bonds": {"model": "eq5", "R0": 1.5}, "adhesion": {"rule": "glue", "detach": "force"}},
    "eq5-literal": {"bonds": {"model": "eq5"}},
    "no-attraction": {"pair": {"attraction": "off"}},
}
TERMS_OF = {"harmonic-tether": FULL_TERMS, "harmonic-bond": FULL_TERMS, "harmonic-glue": GLUE_TERMS,
            "eq5-tether": FULL_TERMS, "eq5-glue": GLUE_TERMS, "eq5-literal": FULL_TERMS,
            "no-attraction": NO_ATTRACTION_TERMS}
"""Each configuration's active terms, written out (not the engine's choice)."""


def _exact(groups: dict) -> dict:
    """groups with the pair Gaussian evaluated by its exponential, not the table."""
    return {**groups, "numerics": {**groups.get("numerics", {}), "gaussian_table": 0}}


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_kernels_match_oracle_f64(name):
    errors = oracle_errors(small_params(**_exact(CONFIGS[name])), TERMS_OF[name], seed=1)
    bad = {k: v for k, v in errors.items() if not v < 1e-10}
    assert not bad, bad


@pytest.mark.parametrize("name", ["harmonic-tether", "harmonic-glue", "no-attraction"])
@pytest.mark.parametrize("intervals", [256, 16384])
def test_tabulated_gaussian_is_within_its_stated_error(name, intervals):
    """With the tables (Numerics.gaussian_table = M), every term stays within the stated
    relative error ε = (rc²/(s²·M))²/8 of its table (the weight: rc of the dissipation, s = cv;
    the repulsion: its own rc, s = c), times 5 for sums of pairs and rounding, and a coarse
    table is measurably worse, so both tables are really used."""
    groups = {**CONFIGS[name], "numerics": {"gaussian_table": intervals}}
    params = small_params(**groups)
    span = max((params.dissipation.cutoff / params.dissipation.cv) ** 2,
               (params.pair.repulsion_cutoff / params.pair.c) ** 2)
    eps = (span / intervals) ** 2 / 8
    errors = oracle_errors(params, TERMS_OF[name], seed=1)
    bad = {k: v for k, v in errors.items() if not v < 5 * eps + 1e-10}
    assert not bad, (eps, bad)
    if intervals == 256:
        assert errors["force:dissipation"] > 1e-3 * eps
        assert errors["force:repulsion"] > 1e-3 * eps


@pytest.mark.parametrize("groups", [{"pair": {"repulsion_cutoff": 5.6e-9}},
                                    {"dissipation": {"cutoff": 1e-8}}], ids=["repulsion", "dissipation"])
def test_a_table_of_a_tiny_reach_is_zero_beyond_it(groups):
    """A cutoff of 1e-8 (the fuzzed model parameters drew 5.6e-9) makes the table's scale
    M/rc² ~ 1e20, and r²·scale overflows the index's i32: the lookup clamps before it casts,
    so the term is 0 beyond its reach as the oracle says (it read out of bounds and crashed)."""
    errors = oracle_errors(small_params(**{**groups, "numerics": {"gaussian_table": 16384}}),
                           FULL_TERMS, seed=1)
    bad = {k: v for k, v in errors.items() if not v < 1e-6}
    assert not bad, bad


def test_kernels_match_oracle_without_ball():
    """Ball far away: no ball force at all, slab terms still match."""
    params = small_params(**_exact({}))
    lat, x, v, _, attached, anchor = perturbed_case(params, seed=2)
    sim = engine_for(params, (lat, x, v, np.array([0.0, 500.0]), np.zeros(lat.n, bool), anchor))
    check_terms(sim, FULL_TERMS)
    assert sim.ball_force() == (0.0, 0.0)
    from taichi_adhesion import reference
    ref = reference.forces(params, lat.bonds, x, v, np.array([0.0, 500.0]), np.zeros(lat.n, bool),
                           anchor, FULL_TERMS)
    assert np.abs(sim.compute_forces() - ref).max() < 1e-10 * np.abs(ref).max()


F32_SCRIPT = """
import json, sys
sys.path.insert(0, {tests!r})
from taichi_adhesion import runtime
runtime.init(precision="f32")
from cases import oracle_errors, small_params
out = {{}}
for name, (groups, terms) in json.loads({configs!r}).items():
    out[name] = oracle_errors(small_params(**groups), terms, seed=1, floor=1e-3)
print(json.dumps(out))
"""


@pytest.mark.slow
def test_kernels_match_oracle_f32():
    """f32 kernels agree with the f64 oracle to < 1e-4 relative (run in a fresh process).
    Scales below 1e-3 (forces are O(1–10) here) count as 1e-3, so a term that is ~1e-28 on
    every automaton is judged by its absolute error."""
    configs = {k: (CONFIGS[k], TERMS_OF[k]) for k in ("harmonic-tether", "harmonic-glue", "eq5-tether")}
    script = F32_SCRIPT.format(tests=os.path.dirname(__file__), configs=json.dumps(configs))
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    bad = {(n, k): v for n, errs in out.items() for k, v in errs.items() if not v < 1e-4}
    assert not bad, bad
