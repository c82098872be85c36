"""Each Simulation holds its Taichi fields in one SNode tree and gives it back on close (a
process holds at most 512 trees; before, ~100 Simulations of 4–5 implicit trees each crashed
the process with a segmentation fault)."""
import numpy as np
import pytest
import taichi as ti
from taichi.lang import impl

from cases import FULL_TERMS, relative_error, small_params
from taichi_adhesion import Simulation, reference
from taichi_adhesion.engine.arena import Arena


def trees() -> int:
    return impl.get_runtime().prog.get_snode_tree_size()


@pytest.mark.slow
def test_a_simulation_takes_one_tree_and_close_gives_it_back():
    """A Simulation holds one SNode tree; closed, with the pool emptied (pool.POOL keeps free
    engines for reuse), its tree's slot is taken by the next one. ``trees()`` counts the slots
    ever used: it grows only when no freed slot is there."""
    from taichi_adhesion.engine.pool import POOL

    params = small_params()
    with Simulation(params) as sim:  # compile once, so later counts see no kernel's tree
        sim.step(1)
    POOL.clear()  # its engine freed: one free slot
    before = trees()
    sim = Simulation(params)
    sim.step(2)
    sim.minimise(ftol=1e2)
    assert trees() == before  # the freed slot taken
    with Simulation(params) as other:  # no free slot while ``sim`` is open: exactly one new tree
        other.step(1)
        assert trees() == before + 1
    sim.close()
    for _ in range(3):
        POOL.clear()
        with Simulation(params) as again:
            again.step(1)
    assert trees() == before + 1  # closed Simulations leave no tree behind


def test_a_closed_simulation_frees_only_its_own_fields():
    """Closing one Simulation leaves another's fields as they were: it steps on exactly like a
    twin that no other Simulation disturbed (the twin takes the closed one's engine from the
    pool), and its forces are the oracle's for its state (zeroed fields were finite too)."""
    params = small_params()
    keep = Simulation(params)
    keep.step(3)
    with Simulation(params) as other:
        other.step(1)
    keep.step(1)  # still usable (its kernels are recompiled after the other tree went)
    with Simulation(params) as twin:
        twin.step(3)
        twin.step(1)
        np.testing.assert_array_equal(keep.positions, twin.positions)
        np.testing.assert_array_equal(keep.velocities, twin.velocities)
        np.testing.assert_array_equal(keep.ball.position, twin.ball.position)
    assert np.abs(keep.positions - keep.lattice.positions).max() > 1e-6  # it moved
    lat = keep.lattice
    expected = reference.forces(params, lat.bonds, keep.positions, keep.velocities,
                                keep.ball.position, keep.attached, keep.anchors, FULL_TERMS)
    assert relative_error(keep.compute_forces(FULL_TERMS), expected) < 1e-6
    keep.close()


def test_arena_writes_initial_values_and_refuses_late_fields():
    arena = Arena()
    a = arena.field(ti.i32, 4, init=7)
    b = arena.vector(2, ti.f64, 3, init=np.arange(6.0).reshape(3, 2))
    c = arena.field(ti.f64)
    arena.finalize()
    assert (a.to_numpy() == 7).all()
    assert np.array_equal(b.to_numpy(), np.arange(6.0).reshape(3, 2))
    c[None] = 2.5
    assert c[None] == 2.5
    with pytest.raises(RuntimeError, match="finalized"):
        arena.field(ti.f64, 2)
    arena.free()
    arena.free()  # idempotent
