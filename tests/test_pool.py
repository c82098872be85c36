"""Engines are reused (engine/pool.py): a Simulation built on the engine a closed one left — of
the same parameters or of other values in the same structure — compiles nothing and runs
bitwise as on a fresh engine, and never shares an engine with a live Simulation."""
import gc

import numpy as np
import pytest
from taichi.lang import kernel_impl

from cases import small_params
from taichi_adhesion import Simulation, runtime
from taichi_adhesion.engine.pool import POOL, Engine, EngineKey, Pool
from taichi_adhesion.engine.structure import Structure
from taichi_adhesion.lattice import triangular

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


@pytest.mark.slow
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


@pytest.mark.slow
def test_a_collected_simulation_gives_its_engine_back():
    POOL.clear()
    sim = Simulation(PARAMS)
    state = sim.state
    del sim
    assert Simulation(PARAMS).state is state


@pytest.mark.slow
def test_a_simulation_in_a_reference_cycle_gives_its_engine_back_when_collected():
    POOL.clear()
    holder = {"sim": Simulation(PARAMS)}
    holder["self"] = holder  # only the cycle collector frees it
    state = holder["sim"].state
    del holder
    gc.collect()
    assert Simulation(PARAMS).state is state


@pytest.mark.slow
def test_live_simulations_never_share_an_engine():
    a = Simulation(PARAMS)
    b = Simulation(PARAMS)
    assert a.state is not b.state
    before = b.positions
    a.drive(load=5.0, vertical=True)
    a.step(20)
    assert np.array_equal(b.positions, before)


# Other values of every kind of parameter the engine reads, in the same structure as PARAMS:
# the pair and plate potentials, bonds, ball, dissipation, mass, mobility, every threshold of
# the rule, its seed, and the tables' and mesh's contents.
OTHER_VALUES = PARAMS.replace(
    pair={"C": 12.0, "c": 0.95, "D": 0.12, "repulsion_cutoff": 2.4},
    plate={"C": 11.0, "c": 0.9}, bonds={"K0": 2.5}, dissipation={"eta": 0.3, "cv": 1.8},
    ball={"R": 25.0, "U0rep": 1.2, "Rrep": 0.9, "U0adh": -0.2, "Radh": 0.15, "gamma": 0.12},
    slab={"mass": 0.12},
    adhesion={"k": 3.5, "f_crit": 2.4, "f_shear": 0.25, "dR_crit": 0.9, "dv_crit": 1.5,
              "rest": -0.2, "refractory": 0.2, "spread": 0.3, "seed": 7})


class Compiles:
    """Counts the kernels Taichi compiles (``Kernel.materialize`` of a new instantiation)."""

    def __init__(self, monkeypatch) -> None:
        self.names: list[str] = []
        original = kernel_impl.Kernel.materialize

        def counted(kernel, key=None, *args, **kwargs):
            if key is None or key not in kernel.compiled_kernels:
                self.names.append(kernel.func.__name__)
            return original(kernel, key, *args, **kwargs)

        monkeypatch.setattr(kernel_impl.Kernel, "materialize", counted)


@pytest.mark.slow
def test_other_values_of_the_same_structure_compile_nothing_and_run_as_on_a_fresh_engine(
        monkeypatch):
    assert Structure.of(OTHER_VALUES) == Structure.of(PARAMS)
    POOL.clear()
    with Simulation(PARAMS) as first:  # every kernel of the protocol compiled
        fresh = protocol(first)
        state = first.state
    Simulation(PARAMS).close()  # a reuse compiles the reset kernel, once per engine
    compiles = Compiles(monkeypatch)
    with Simulation(OTHER_VALUES) as other:
        assert other.state is state  # the pool lent the closed one's engine across the values
        reused = protocol(other)
    assert compiles.names == []
    back = Simulation(PARAMS)  # the same engine again: it forgets the values it ran with
    assert back.state is state
    assert_same(protocol(back), fresh)
    with Simulation(OTHER_VALUES) as alive:  # `back` is alive: an engine of its own, compiled
        assert compiles.names
        assert_same(protocol(alive), reused)  # a fresh engine runs as the reused one did
    back.close()


@pytest.mark.slow
def test_another_structure_gets_another_engine():
    for other in (PARAMS.replace(adhesion={"slip": "none"}),         # a reading
                  PARAMS.replace(slab={"columns": 16}),              # automata
                  PARAMS.replace(dissipation={"cutoff": 3.5}),       # the list's radius
                  PARAMS.replace(pair={"pm_spacing": 1.25})):        # the mesh
        assert EngineKey.of(runtime.current(), other, triangular(other.slab), 1) != \
            EngineKey.of(runtime.current(), PARAMS, triangular(PARAMS.slab), 1)
    assert Structure.of(PARAMS.replace(adhesion={"f_crit": 2.5})) == Structure.of(PARAMS)
    POOL.clear()
    with Simulation(PARAMS) as sim:
        state = sim.state
    with Simulation(PARAMS.replace(adhesion={"slip": "none"})) as built:
        assert built.state is not state


def test_an_engine_refuses_values_of_another_structure():
    engine = Engine(EngineKey.of(runtime.current(), PARAMS, triangular(PARAMS.slab), 1))
    with pytest.raises(ValueError, match="another structure"):
        engine.load(PARAMS.replace(adhesion={"slip": "none"}), triangular(PARAMS.slab))
    engine.free()


def test_a_closed_simulation_says_so():
    sim = Simulation(PARAMS)
    sim.close()
    with pytest.raises(RuntimeError, match="closed"):
        sim.step(1)
    with pytest.raises(AttributeError, match="no_such"):
        sim.no_such  # noqa: B018 (the access itself must raise)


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


@pytest.mark.slow
def test_a_restart_drops_the_engines_built_before_it():
    POOL.clear()
    kept = Simulation(PARAMS)          # alive across the restart, collected after it
    with Simulation(PARAMS) as closed:  # in the pool when Taichi restarts
        closed.step(1)
        old = closed.state
    runtime.restart()
    with Simulation(PARAMS) as new:    # the pool never lends it: a new engine, and it runs
        assert new.state is not old
        new.step(5)
        assert np.isfinite(new.positions).all()
    del kept
    gc.collect()                       # its engine is not taken back
    assert all(e.alive for e in POOL._free.values())
