"""Taichi is initialised once per test session, on the CPU in f64 (fields cannot survive a
reset), and restarted with the same settings before each test module; tests that need another
precision run in a subprocess.

Every test and test module must leave the process as it found it: ``os.environ``, the working
directory and ``sys.path`` are compared around each (``leaves_the_process_as_found``); the
slab cache and Hypothesis's files are in temporary folders of the session's, not in the user's
cache or the repository (docs/testing.md, "Isolation and order")."""
import gc
import os
import sys
import tempfile

import pytest

sys.path.insert(0, os.path.dirname(__file__))

ProcessState = tuple[dict[str, str], str, list[str]]
PYTEST_OWN = "PYTEST_CURRENT_TEST"
"""The variable pytest itself sets to the running test and stage."""
SET_BY_LIBRARIES = ("QT_PLUGIN_PATH", "QT_QPA_PLATFORM", "HDF5_PLUGIN_PATH",
                    "KMP_DUPLICATE_LIB_OK", "MALLOC_TRIM_THRESHOLD_", "MKL_NUM_THREADS",
                    "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "PYTHONHASHSEED",
                    "__DASK_PARENT_PID")
"""Variables libraries set in the process for their own later use: on their first import,
OVITO's Qt plugins and headless platform, netCDF4's HDF5 plugins (through MDAnalysis), an
OpenMP workaround (the Adhesion package, MDAnalysis); when a Dask LocalCluster starts its
workers, their thread counts, allocator and hash seed. Not the tests' doing, and kept."""
UNWATCHED = (PYTEST_OWN, *SET_BY_LIBRARIES)


def process_state() -> ProcessState:
    """What a test may change only through monkeypatch: the environment (but UNWATCHED), the
    working directory and the import path (copies: a few microseconds)."""
    env = {k: v for k, v in os.environ.items() if k not in UNWATCHED}
    return env, os.getcwd(), list(sys.path)


def state_changes(before: ProcessState, after: ProcessState) -> list[str]:
    """Each difference between two ``process_state``s, named."""
    (env0, cwd0, path0), (env1, cwd1, path1) = before, after
    changes = [f"os.environ[{k!r}] set to {env1[k]!r} (was {env0[k]!r})" if k in env0 else
               f"os.environ[{k!r}] set to {env1[k]!r} (was unset)"
               for k in sorted(env1) if env0.get(k) != env1[k]]
    changes += [f"os.environ[{k!r}] removed (was {env0[k]!r})"
                for k in sorted(env0) if k not in env1]
    if cwd1 != cwd0:
        changes.append(f"the working directory changed to {cwd1!r} (was {cwd0!r})")
    if path1 != path0:
        added, removed = [p for p in path1 if p not in path0], [p for p in path0 if p not in path1]
        changes.append(f"sys.path changed: added {added}, removed {removed}" if added or removed
                       else f"sys.path reordered to {path1} (was {path0})")
    return changes


def check_restored(before: ProcessState, what: str) -> None:
    """Fails ``what`` naming each change since ``before``, after putting ``before`` back (so that
    the tests after it run as they would without it)."""
    changes = state_changes(before, process_state())
    if not changes:
        return
    env, cwd, path = before
    unwatched = {k: os.environ[k] for k in UNWATCHED if k in os.environ}
    os.environ.clear()
    os.environ.update({**env, **unwatched})
    os.chdir(cwd)
    sys.path[:] = path
    pytest.fail(f"{what} left the process changed (use monkeypatch, which restores it): "
                + "; ".join(changes), pytrace=False)


HYPOTHESIS_HOME = "HYPOTHESIS_STORAGE_DIRECTORY"
hypothesis_home = pytest.StashKey[tempfile.TemporaryDirectory]()


def pytest_configure(config):
    """Hypothesis's own files (the constants and charmap caches it writes from the collection
    on) in a temporary folder of the run's, not in .hypothesis/ of the working directory (the
    repository's root), unless ``$HYPOTHESIS_STORAGE_DIRECTORY`` names one: set here, before
    any collection, in the environment that pytest-xdist's workers inherit."""
    if not os.environ.get(HYPOTHESIS_HOME):
        config.stash[hypothesis_home] = tempfile.TemporaryDirectory(prefix="hypothesis-")
        os.environ[HYPOTHESIS_HOME] = config.stash[hypothesis_home].name


def pytest_unconfigure(config):
    """The environment as pytest_configure found it, and Hypothesis's temporary folder gone."""
    home = config.stash.get(hypothesis_home, None)
    if home is not None:
        del os.environ[HYPOTHESIS_HOME]
        home.cleanup()


@pytest.fixture(scope="session", autouse=True)
def session_slab_cache(tmp_path_factory):
    """The slab cache (``$TAICHI_ADHESION_CACHE``, simulate.equilibrium) of this process and of
    the subprocesses it starts: a temporary folder for the session, so that no test writes into
    the user's ``~/.cache/taichi_adhesion`` or reads a slab an older version of the code left
    there."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TAICHI_ADHESION_CACHE", str(tmp_path_factory.mktemp("slab_cache")))
        yield


@pytest.fixture(scope="session", autouse=True)
def taichi_runtime(session_slab_cache):
    from taichi_adhesion import runtime

    return runtime.init(arch="cpu", precision="f64", threads=2)


@pytest.fixture(scope="module", autouse=True)
def module_leaves_the_process_as_found(taichi_runtime, request):
    """The module's own fixtures (module scope: set up before any test's state is taken) give
    back the environment, working directory and import path they found."""
    before = process_state()
    yield
    check_restored(before, f"test module {request.node.name} (a module-scoped fixture)")


@pytest.fixture(scope="module", autouse=True)
def fresh_taichi(module_leaves_the_process_as_found):
    """Each test module on a fresh Taichi program (runtime.restart): its fields are numbered from
    0 whatever ran before, so its engines' kernels are found in Taichi's disk cache on a later
    run, in the whole suite as in the module run alone (the cache key holds the numbers), and
    modules whose first engines are alike share their compiled kernels."""
    from taichi_adhesion import runtime

    gc.collect()  # Simulations left by the last module give their engines back first
    return runtime.restart()


@pytest.fixture(autouse=True)
def leaves_the_process_as_found(request):
    """Fails a test that leaves ``os.environ``, the working directory or ``sys.path`` changed
    (checked after its monkeypatch has undone its own changes)."""
    before = process_state()
    yield
    check_restored(before, request.node.nodeid)


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The environment of command-line subprocesses (clirun.cli): a fresh slab cache per test
    module."""
    e = dict(os.environ)
    e["TAICHI_ADHESION_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    return e
