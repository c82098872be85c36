"""The model's quasi-static indentation without adhesion (studies/indentation.py, issue 22 item 2)
on test_equilibrium's small slab (the same engine structure: no new compile)."""
from __future__ import annotations

import numpy as np
import pytest
from cases import small_params

from taichi_adhesion.analysis.layer import half_width
from taichi_adhesion.studies.indentation import TERMS, indent, without_adhesion

FTOL = 1e-5


@pytest.fixture(scope="module")
def params():
    base = small_params(slab={"columns": 16, "rows": 6}, bonds={"K0": 10.0})
    return without_adhesion(base, R=4.0, Rrep=0.1)


@pytest.fixture(scope="module")
def curve(params, tmp_path_factory, monkeypatch_module):
    monkeypatch_module.setenv("TAICHI_ADHESION_CACHE", str(tmp_path_factory.mktemp("cache")))
    return indent(params, [0.1, 0.3, 0.6], ftol=FTOL)


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


def test_no_adhesion_term_acts(params):
    assert params.adhesion.rule == "off" and params.ball.U0adh == 0.0
    assert not {"ball_adhesion", "tether", "dissipation"} & set(TERMS)


@pytest.mark.slow
def test_the_load_grows_with_depth_and_every_depth_converged(curve):
    assert np.all(np.diff(curve.load) > 0) and curve.load[0] > 0
    assert np.all(np.diff(curve.half_width) > 0)
    assert np.all(curve.residual <= FTOL) and np.all(curve.steps > 0)
    assert np.all(np.diff(curve.loaded) >= 0)


def test_the_load_is_the_wall_forces_on_the_automata(curve):
    # the ball's force (Eq. 13's F_y, from the engine) against the sum of the Eq. 6 forces it
    # exerts on the automata (the profile keeps those above 1 % of the largest: ≲ 1 % left out)
    for P, a, (x, f) in zip(curve.load, curve.half_width, curve.profiles):
        assert f.sum() == pytest.approx(P, rel=2e-2)
        assert half_width(x, f) == pytest.approx(a, rel=2e-2)
        # the profile is centred under the ball (the slab's middle), to the lattice's offset
        assert abs(np.sum(f * x) / f.sum()) < 0.5


def test_depths_must_increase(params):
    with pytest.raises(ValueError, match="increasing"):
        indent(params, [0.5, 0.2])
