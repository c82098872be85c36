"""Running the `taichi-adhesion` command line in a subprocess (its environment: the `env` fixture of
conftest.py, with its own slab cache)."""
import subprocess
import sys


def cli(env, *args, timeout=600):
    return subprocess.run([sys.executable, "-m", "taichi_adhesion.cli", *args], env=env,
                          capture_output=True, text=True, timeout=timeout)
