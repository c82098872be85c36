"""Reading and plotting runs never loads Taichi (architecture: plotting code never imports it)."""
import subprocess
import sys


def test_reading_modules_do_not_import_taichi():
    code = ("import sys\n"
            "import taichi_adhesion, taichi_adhesion.h5md, taichi_adhesion.fields, "
            "taichi_adhesion.scene, taichi_adhesion.params, taichi_adhesion.observables\n"
            "from taichi_adhesion import open_run, ModelParams\n"
            "print('taichi' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
