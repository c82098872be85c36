"""Engines are reused (engine/pool.py): a Simulation built on the engine a closed one left runs
bitwise as on a fresh engine, and never shares an engine with a live Simulation."""
import gc

import numpy as np
import pytest

from cases import small_params
from taichi_adhesion import Simulation
from taichi_adhesion.engine.pool import POOL, Engine, EngineKey, Pool

# Everything the reset must restore: a tethered ball with a surface anchor that slides and
# re-arms on leaving (rule fields factor/count/armed/made), a refractory countdown (wait), a
# threshold spread (the hash counter), the PM attraction (its boxes), the vertical ball (K, W).
PARAMS = small_params(
    pair={"attraction": "pm", "pm_spacing": 1.0},
    adhesion={"rule": "tether", "anchor": "surface", "slip": "tangential", "rearm": "leave",
              "refractory": 0.3, "spread": 0.2, "f_crit": 2.0, "f_shear": 0.3})


def protocol(sim: Simulation) -> dict[str, np.ndarray]:
    """Press, slide and pull the ball off; the final checkpoint."""
    x = sim.positions
    top = x[sim.lattice.top, 1].max()
    sim.set_ball((x[:, 0].mean(), top + sim.params.ball.R + 0.3))
    sim.drive(load=5.0, vertical=True)
    sim.step(150)
    sim.drive(vx=1.0)
    sim.step(150)
    sim.drive(load=-20.0)
    sim.step(150)
    assert sim.state.captures.to_numpy().sum() > 0  # captures happened
    return sim.checkpoint()


def assert_same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert np.array_equal(a[name], b[name]), name


def test_a_reused_engine_runs_bitwise_as_a_fresh_one():
    POOL.clear()
    first = Simulation(PARAMS)
    engine_state = first.state
    fresh = protocol(first)
    first.close()
    second = Simulation(PARAMS)
    assert second.state is engine_state  # the pool lent the closed one's engine
    assert_same(protocol(second), fresh)
    second.close()


def test_a_collected_simulation_gives_its_engine_back():
    POOL.clear()
    sim = Simulation(PARAMS)
    state = sim.state
    del sim
    assert Simulation(PARAMS).state is state


def test_a_simulation_in_a_reference_cycle_gives_its_engine_back_when_collected():
    POOL.clear()
    holder = {"sim": Simulation(PARAMS)}
    holder["self"] = holder  # only the cycle collector frees it
    state = holder["sim"].state
    del holder
    gc.collect()
    assert Simulation(PARAMS).state is state


def test_live_simulations_never_share_an_engine():
    a = Simulation(PARAMS)
    b = Simulation(PARAMS)
    assert a.state is not b.state
    before = b.positions
    a.drive(load=5.0, vertical=True)
    a.step(20)
    assert np.array_equal(b.positions, before)


def test_another_structure_gets_another_engine():
    POOL.clear()
    sim = Simulation(PARAMS)
    state = sim.state
    sim.close()
    other = Simulation(PARAMS.replace(adhesion={"f_crit": 2.5}))
    assert other.state is not state  # the constants are compiled in: another key
    wider = Simulation(PARAMS.replace(slab={"columns": 16}))
    assert wider.state is not state


def test_a_closed_simulation_says_so():
    sim = Simulation(PARAMS)
    sim.close()
    with pytest.raises(RuntimeError, match="closed"):
        sim.step(1)
    with pytest.raises(AttributeError, match="no_such"):
        sim.no_such


def test_the_pool_frees_the_oldest_beyond_its_limit():
    sim = Simulation(PARAMS)
    key = EngineKey.of(sim.runtime, PARAMS, sim.lattice, 1)
    pool = Pool(limit=2 * key.per)
    engines = [Engine(key) for _ in range(3)]
    for e in engines:
        pool.release(e)
    assert pool.kept() == 2 * key.per
    assert engines[0].arena._tree is None  # the oldest was given back to Taichi
    assert pool.acquire(key) is engines[1]
    pool.clear()
    assert engines[2].arena._tree is None
