"""runtime.init: once per process, clear errors for bad or conflicting requests."""
import subprocess
import sys

import pytest

from taichi_adhesion import runtime


def test_same_init_again_is_a_no_op(taichi_runtime):
    same = runtime.init(arch="cpu", precision="f64", threads=2)
    assert same is runtime.current() and same == taichi_runtime  # (restarted per module)


def test_restart_keeps_the_settings_and_counts():
    before, generation = runtime.current(), runtime.generation()
    again = runtime.restart()
    assert again == before and runtime.generation() == generation + 1


def test_different_init_raises(taichi_runtime):
    with pytest.raises(RuntimeError, match="already initialised.*precision=f32"):
        runtime.init(arch="cpu", precision="f32", threads=2)


@pytest.mark.parametrize("kw,match", [
    ({"arch": "tpu"}, "arch = 'tpu' is invalid"),
    ({"precision": "f16"}, "precision = 'f16' is invalid"),
    ({"threads": 0}, "threads = 0 is invalid"),
])
def test_bad_arguments_raise(kw, match):
    with pytest.raises(ValueError, match=match):
        runtime.init(**kw)


def test_missing_gpu_is_an_error_not_a_silent_cpu_fallback():
    code = ("from taichi_adhesion import runtime\n"
            "try:\n    runtime.init(arch='cuda')\n"
            "except RuntimeError as e:\n    print('ERR', e)\n"
            "else:\n    print('OK', runtime.current().backend)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300).stdout
    # On a machine with CUDA this reports the backend; without one it must say so clearly.
    assert out.startswith("OK cuda") or "no such device" in out, out


def test_the_disk_cache_holds_the_suite_and_the_environment_overrides_it(taichi_runtime):
    """Taichi's disk cache may grow to runtime.CACHE_LIMIT (its 100 MiB default is less than
    the suite's kernels: past it every reset drops a quarter of them); the environment's
    TI_OFFLINE_CACHE_MAX_SIZE_OF_FILES, where set, is Taichi's own to apply."""
    import os

    import taichi as ti

    if "TI_OFFLINE_CACHE_MAX_SIZE_OF_FILES" not in os.environ:
        assert ti.lang.impl.current_cfg().offline_cache_max_size_of_files == runtime.CACHE_LIMIT
    assert runtime.CACHE_LIMIT > 100 * 2**20
    env = dict(os.environ, TI_OFFLINE_CACHE_MAX_SIZE_OF_FILES="12345678")
    out = subprocess.run([sys.executable, "-c", "from taichi_adhesion import runtime; runtime.init(); "
                          "import taichi as ti; print(ti.lang.impl.current_cfg().offline_cache_max_size_of_files)"],
                         env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[-1] == "12345678"
