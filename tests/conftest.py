"""Taichi is initialised once per test session, on the CPU in f64 (fields cannot survive a
reset); tests that need another precision run in a subprocess."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session", autouse=True)
def taichi_runtime():
    from taichi_adhesion import runtime

    return runtime.init(arch="cpu", precision="f64", threads=2)
