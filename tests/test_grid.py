"""The cell list / neighbour list finds exactly the brute-force pair set within its cutoff."""
import numpy as np
import pytest

from taichi_adhesion import GridEscape, Simulation
from taichi_adhesion.lattice import triangular
from cases import small_params


def brute_pairs(x, cutoff):
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    i, j = np.nonzero((d < cutoff) & ~np.eye(len(x), dtype=bool))
    return set(zip(i.tolist(), j.tolist()))


@pytest.fixture(scope="module")
def sim():
    params = small_params(slab={"columns": 16, "rows": 8}, numerics={"margin": 6.0})
    return Simulation(params)


def _check(sim, x):
    sim.set_state(x)
    got = set(map(tuple, sim.grid.pairs().tolist()))
    want = brute_pairs(sim.positions, sim.grid.cutoff)
    assert got == want


@pytest.mark.parametrize("seed", range(4))
def test_random_configurations(sim, seed):
    rng = np.random.default_rng(seed)
    lo, hi = sim.grid.lo, sim.grid.hi
    x = rng.uniform(lo, hi - 1e-9, size=(sim.n, 2))
    # Cluster half of them to get dense cells as well as empty ones.
    x[: sim.n // 2] = rng.normal((lo + hi) / 2, 2.0, size=(sim.n // 2, 2))
    x = np.clip(x, lo, hi - 1e-9)
    _check(sim, x)


def test_cell_borders_and_grid_edges(sim):
    """Automata exactly on cell boundaries, on the lower grid edge and just below the upper."""
    rng = np.random.default_rng(7)
    g = sim.grid
    cx = rng.integers(0, g.ncx, sim.n)
    cy = rng.integers(0, g.ncy, sim.n)
    x = np.stack([g.lo[0] + cx * g.cell, g.lo[1] + cy * g.cell], axis=1).astype(float)
    x[::3, 0] = g.lo[0]
    x[1::3, 1] = g.hi[1] - 1e-9
    x[2::5, 0] = g.hi[0] - 1e-9
    # Spread the ones that coincide, keep them on the borders in one coordinate.
    x[:, 1] += rng.choice([0.0, 0.25, 0.5], sim.n) * (x[:, 1] < g.hi[1] - 1)
    _check(sim, x)


def test_pairs_at_exactly_the_cutoff_are_excluded(sim):
    x = triangular(sim.params.slab).positions.copy()
    x[1] = x[0] + [sim.grid.cutoff, 0.0]
    sim.set_state(x)
    pairs = set(map(tuple, sim.grid.pairs().tolist()))
    assert (0, 1) not in pairs and (1, 0) not in pairs
    _check(sim, x)


def test_escape_is_an_error_naming_the_automaton(sim):
    x = triangular(sim.params.slab).positions.copy()
    x[5] = [sim.grid.hi[0] + 3.0, 2.0]
    with pytest.raises(GridEscape, match=r"automaton 5 at \("):
        sim.set_state(x)
    sim.set_state(triangular(sim.params.slab).positions)


def test_nan_during_a_run_is_caught(sim):
    x = triangular(sim.params.slab).positions.copy()
    sim.set_state(x)
    v = np.zeros_like(x)
    v[3] = [np.inf, 0.0]
    with pytest.raises(ValueError, match="non-finite"):
        sim.set_state(x, v)


def test_skin_rebuild_keeps_lists_exact(sim):
    """After moving by less than skin/2 no rebuild happens and the list still covers every
    pair within the interaction cutoff; moving further triggers a rebuild."""
    x = triangular(sim.params.slab).positions.copy()
    sim.set_state(x)
    builds = sim.grid.builds
    skin = sim.params.numerics.skin
    rng = np.random.default_rng(3)
    step = rng.normal(size=x.shape)
    step *= 0.24 * skin / np.linalg.norm(step, axis=1, keepdims=True)
    sim.state.x.from_numpy(x + step)
    assert sim.grid.update(skin) is False and sim.grid.builds == builds
    listed = set(map(tuple, sim.grid.pairs().tolist()))
    assert brute_pairs(x + step, sim.params.short_cutoff) <= listed
    sim.state.x.from_numpy(x + 3 * step)
    assert sim.grid.update(skin) is True and sim.grid.builds == builds + 1
    sim.set_state(x)


def test_neighbour_overflow_names_the_capacity_to_set():
    from taichi_adhesion import NeighbourOverflow
    params = small_params(numerics={"neighbour_capacity": 8})
    with pytest.raises(NeighbourOverflow, match=r"list holds 8; set Numerics.neighbour_capacity >= \d+"):
        Simulation(params)


def _near_part_is_exact(sim):
    """The first nbr_near[i] entries of each list are exactly i's pairs closer than ``near``."""
    g = sim.grid
    x = sim.positions
    counts, near, table = g.nbr_count.to_numpy(), g.nbr_near.to_numpy(), g.nbr.to_numpy()
    for i in range(sim.n):
        d = np.linalg.norm(x[table[i, :counts[i]]] - x[i], axis=1)
        assert np.all(d[:near[i]] < g.near) and np.all(d[near[i]:] >= g.near), i
    assert near.sum() > 0 and (counts - near).sum() > 0


@pytest.mark.parametrize("seed", range(3))
def test_near_pairs_come_first(sim, seed):
    rng = np.random.default_rng(seed)
    x = triangular(sim.params.slab).positions + rng.uniform(-0.3, 0.3, (sim.n, 2))
    sim.set_state(x)
    assert 0 < sim.grid.near < sim.grid.cutoff
    _near_part_is_exact(sim)
    _check(sim, x)


@pytest.mark.parametrize("spare", [0, 1, 5, 40])
def test_near_far_split_at_full_capacity(spare):
    """Lists filled up to (or just below) their capacity: the far part, written from the
    back, is moved down next to the near part without losing or repeating a pair."""
    probe = Simulation(small_params())
    needed = int(probe.grid.nbr_count.to_numpy().max())
    sim = Simulation(small_params(numerics={"neighbour_capacity": needed + spare}))
    _near_part_is_exact(sim)
    _check(sim, sim.positions)


def test_one_slot_less_than_needed_overflows():
    from taichi_adhesion import NeighbourOverflow

    needed = int(Simulation(small_params()).grid.nbr_count.to_numpy().max())
    with pytest.raises(NeighbourOverflow, match=f"has {needed} neighbours"):
        Simulation(small_params(numerics={"neighbour_capacity": needed - 1}))


def test_a_nan_position_during_stepping_is_an_escape_not_a_crash():
    """Two automata on one spot give NaN forces (bonds and repulsion divide by r); the next
    step's displacement check must see the NaN (fast math hides it from comparisons)."""
    sim = Simulation(small_params(pair={"attraction": "off"}))
    x = sim.positions
    x[20] = x[21]
    sim.set_state(x)
    with pytest.raises(GridEscape, match=r"automaton \d+ at \(nan, nan\)"):
        sim.step(50)


def test_cells_are_half_the_list_radius_and_the_stencil_still_finds_every_pair(sim):
    """Cells of side cutoff/2 searched two cells each way: pairs just inside the cutoff across
    two cell borders (the stencil's reach) are found."""
    g = sim.grid
    assert g.cell == pytest.approx(g.cutoff / 2)
    x = triangular(sim.params.slab).positions.copy()
    x[1] = x[0] + [g.cutoff * (1 - 1e-9), 0.0]
    x[2] = x[0] + [0.0, g.cutoff * (1 - 1e-9)]
    x[3] = x[0] + np.array([1.0, 1.0]) * g.cutoff * (1 - 1e-9) / np.sqrt(2)
    _check(sim, x)
    pairs = set(map(tuple, sim.grid.pairs().tolist()))
    assert {(0, 1), (0, 2), (0, 3)} <= pairs
