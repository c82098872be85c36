"""Simulation.checkpoint / restore: a restored simulation continues bitwise like the original."""
import numpy as np
import pytest

from taichi_adhesion import Simulation
from taichi_adhesion.engine.state import AUTOMATON_ROWS, MEMBER_ROWS
from cases import perturbed_case, small_params


def _driven(params):
    lat, x, v, ball, attached, anchor = perturbed_case(params, seed=3)
    sim = Simulation(params, lattice=lat, ball_position=ball)
    sim.set_state(x, v)
    sim.set_attachment(attached, anchor)
    sim.drive(load=5.0, vx=0.7, vertical=True)
    return sim


def _perturbed(sim):
    """The twin made unlike the original before it is restored: another protocol stepped for
    a while (clock, counters, drive, positions), then every checkpointed field of the state
    overwritten with values no run has, so that a field the restore skips keeps them."""
    sim.drive(load=12.0, vx=-0.4)
    sim.step(7)
    rng = np.random.default_rng(11)
    for name in (*AUTOMATON_ROWS, *MEMBER_ROWS):
        field = getattr(sim.state, name)
        like = field.to_numpy()
        if np.issubdtype(like.dtype, np.integer):
            value = rng.integers(2, 9, like.shape)  # no 0/1 flag, no plausible count
        else:
            value = like + rng.uniform(0.5, 1.5, like.shape)
        field.from_numpy(value.astype(like.dtype))
    return sim


@pytest.mark.parametrize("adhesion", [
    {"rule": "glue", "detach": "displacement"},
    pytest.param({"rule": "tether", "detach": "stretch"}, marks=pytest.mark.slow)])
def test_restore_continues_bitwise(adhesion):
    params = small_params(adhesion={**adhesion, "spread": 0.3})
    a = _driven(params)
    a.step(40)
    snap = a.checkpoint()
    a.step(60)
    b = _perturbed(_driven(params))
    b.restore(snap)
    assert b.steps == 40 and b.time == pytest.approx(40 * params.numerics.dt)
    again = b.checkpoint()  # every field restored: none keeps the twin's own value
    assert again.keys() == snap.keys()
    for key in snap:
        np.testing.assert_array_equal(again[key], snap[key], err_msg=key)
    b.step(60)
    assert snap["attached"].sum() > 0  # the adhesion state was part of what was restored
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    np.testing.assert_array_equal(a.ball.position, b.ball.position)
    np.testing.assert_array_equal(a.attached, b.attached)
    assert a.steps == b.steps == 100


def test_restore_rejects_a_foreign_checkpoint():
    sim = _driven(small_params())
    snap = sim.checkpoint()
    other = Simulation(small_params(slab={"columns": 10, "rows": 5}))
    with pytest.raises(ValueError, match="checkpoint field x has shape"):
        other.restore(snap)
    del snap["drive"]
    with pytest.raises(ValueError, match="lacks drive"):
        sim.restore(snap)
