"""Taichi is initialised once per test session, on the CPU in f64 (fields cannot survive a
reset), and restarted with the same settings before each test module; tests that need another
precision run in a subprocess."""
import gc
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session", autouse=True)
def taichi_runtime():
    from taichi_adhesion import runtime

    return runtime.init(arch="cpu", precision="f64", threads=2)


@pytest.fixture(scope="module", autouse=True)
def fresh_taichi(taichi_runtime):
    """Each test module on a fresh Taichi program (runtime.restart): its fields are numbered from
    0 whatever ran before, so its engines' kernels are found in Taichi's disk cache on a later
    run, in the whole suite as in the module run alone (the cache key holds the numbers), and
    modules whose first engines are alike share their compiled kernels."""
    from taichi_adhesion import runtime

    gc.collect()  # Simulations left by the last module give their engines back first
    return runtime.restart()


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The environment of command-line subprocesses (clirun.cli): a fresh slab cache per test
    module."""
    e = dict(os.environ)
    e["TAICHI_ADHESION_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    return e
