"""The scripts in examples/ run as a newcomer would run them (shortened by
TAICHI_ADHESION_EXAMPLE_QUICK=1), each in its own process."""
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from taichi_adhesion.io.h5md import open_run

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("examples")


def example(workdir, *args, code=None):
    env = {**os.environ, "TAICHI_ADHESION_EXAMPLE_QUICK": "1",
           "TAICHI_ADHESION_CACHE": str(workdir / "cache")}
    cmd = [sys.executable, *(["-c", code] if code else []), *map(str, args)]
    res = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    return res.stdout


@pytest.fixture(scope="module")
def custom_load_run(workdir):
    out = example(workdir, EXAMPLES / "custom_load_and_speed.py")
    return workdir / "custom_load.h5", out


@pytest.mark.slow
def test_custom_load_and_speed(custom_load_run):
    path, out = custom_load_run
    m = re.search(r"P = 40, Vx = 0.5: steady Fx = (\S+), contact length A = (\S+),", out)
    assert m, out
    assert math.isfinite(float(m.group(1))) and float(m.group(2)) > 0
    run = open_run(path)
    assert run.complete and run.parameters["scene"]["load"] == 40.0
    assert run.parameters["scene"]["phases"]["02"]["vx"] == 0.5


@pytest.mark.slow
def test_custom_scene_from_toml(workdir):
    out = example(workdir, EXAMPLES / "custom_scene.py")
    assert "custom_scene.h5: complete" in out and ("contact lost" in out or "still in contact" in out)
    run = open_run(workdir / "custom_scene.h5")
    assert run.parameters["scene"]["name"] == "press_slide_lift"
    assert run.parameters["scene"]["phases"]["03"]["load"] == -60.0  # the phase's own load
    assert run.parameters["model"]["ball"]["U0adh"] == -0.2           # the file's [params.ball]


@pytest.mark.slow
def test_plot_run_needs_only_h5py_numpy_matplotlib(custom_load_run, workdir):
    path, _ = custom_load_run
    png = workdir / "run.png"
    block = ("import runpy, sys; sys.modules['taichi'] = sys.modules['taichi_adhesion'] = None; "
             "sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')")
    assert example(workdir, EXAMPLES / "plot_run.py", path, png, code=block).strip() == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
