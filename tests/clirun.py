"""Running the `taichi-adhesion` command line in a subprocess, with its own slab cache."""
import os
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The environment of the subprocesses: a fresh equilibrium cache per test module."""
    e = dict(os.environ)
    e["TAICHI_ADHESION_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    return e


def cli(env, *args, timeout=600):
    return subprocess.run([sys.executable, "-m", "taichi_adhesion.cli", *args], env=env,
                          capture_output=True, text=True, timeout=timeout)
