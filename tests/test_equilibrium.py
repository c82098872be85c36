"""The cached minimised slab."""
import numpy as np
import pytest

from taichi_adhesion import Simulation
from taichi_adhesion.simulate import equilibrium
from taichi_adhesion.simulate.equilibrium import cache_key, relaxed_slab, source_digest
from cases import small_params


@pytest.mark.slow
def test_relaxed_slab_is_force_free_and_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("TAICHI_ADHESION_CACHE", str(tmp_path))
    params = small_params(slab={"columns": 16, "rows": 6}, bonds={"K0": 10.0})
    x = relaxed_slab(params, ftol=1e-6)
    files = list(tmp_path.glob("slab-*.npy"))
    assert len(files) == 1
    sim = Simulation(params)
    sim.set_state(x)
    f = sim.compute_forces(("repulsion", "attraction", "plate", "bonds"))
    assert np.abs(f[~sim.lattice.fixed]).max() < 1e-6
    # A second call reads the file (same array) instead of minimising again.
    np.save(files[0], x + 1.0)
    assert np.array_equal(relaxed_slab(params, ftol=1e-6), x + 1.0)


def test_cache_key_depends_on_what_shapes_the_slab():
    p = small_params()
    k = cache_key(p, 1e-3, "f64")
    assert cache_key(p.replace(bonds={"K0": 2.0}), 1e-3, "f64") != k
    assert cache_key(p, 1e-3, "f32") != k
    assert cache_key(p.replace(ball={"R": 10.0}), 1e-3, "f64") == k  # the ball plays no part


def test_cache_key_depends_on_the_code(tmp_path, monkeypatch):
    """A slab minimised by other engine code gets another key (the paper preset's cached slab
    once came from older code); the digest reads the lattice and every engine module."""
    (tmp_path / "engine").mkdir()
    (tmp_path / "lattice.py").write_text("rows = 1\n")
    (tmp_path / "engine" / "forces.py").write_text("k = 1\n")
    (tmp_path / "engine" / "notes.txt").write_text("not code\n")
    first = source_digest(tmp_path)
    (tmp_path / "engine" / "notes.txt").write_text("changed\n")
    assert source_digest(tmp_path) == first
    for name, text in (("engine/forces.py", "k = 2\n"), ("lattice.py", "rows = 2\n"),
                       ("engine/minimise.py", "")):
        (tmp_path / name).write_text(text)
        assert source_digest(tmp_path) != first, name
        first = source_digest(tmp_path)
    p = small_params()
    k = cache_key(p, 1e-3, "f64")
    monkeypatch.setattr(equilibrium, "code_digest", lambda: "other code")
    assert cache_key(p, 1e-3, "f64") != k


def test_non_convergence_is_an_error(tmp_path, monkeypatch):
    monkeypatch.setenv("TAICHI_ADHESION_CACHE", str(tmp_path))
    with pytest.raises(RuntimeError, match="did not converge.*max_steps"):
        relaxed_slab(small_params(), ftol=1e-12, max_steps=3)
    assert not list(tmp_path.glob("*.npy"))
