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


def _loaded_after(imports: str) -> set[str]:
    """The top-level packages loaded by a fresh interpreter after ``imports``."""
    code = (f"import sys\n{imports}\n"
            "print(' '.join(sorted({k.split('.')[0] for k in sys.modules})))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return set(out.stdout.split())


def _modules(package: str) -> list[str]:
    from pathlib import Path
    import taichi_adhesion
    root = Path(taichi_adhesion.__file__).parent / package
    return [f"taichi_adhesion.{package}.{p.stem}" for p in sorted(root.glob("*.py"))
            if p.stem != "__init__"]


def test_io_analysis_and_plot_never_load_taichi():
    """Every module of io/, analysis/ and plot/ (they read and draw files only)."""
    names = _modules("io") + _modules("analysis") + _modules("plot")
    assert len(names) >= 10
    assert "taichi" not in _loaded_after("\n".join(f"import {n}" for n in names))


def test_io_and_analysis_never_load_matplotlib():
    """Checking the paper's claims (analysis.validation) needs no plotting library."""
    names = _modules("io") + _modules("analysis")
    loaded = _loaded_after("\n".join(f"import {n}" for n in names))
    assert "taichi" not in loaded and "matplotlib" not in loaded


def test_the_old_module_names_are_the_new_modules():
    """Imports written before the layout keep working, as the same module objects."""
    import importlib
    moved = {"h5md": "io.h5md", "fields": "analysis.fields", "summary": "analysis.summary",
             "validation": "analysis.validation", "figures": "plot.figures", "video": "plot.video",
             "study": "studies.study", "pcrit": "studies.pcrit", "bench": "studies.bench",
             "calibrate": "studies.calibrate", "observables": "simulate.observables",
             "stability": "simulate.stability", "equilibrium": "simulate.equilibrium"}
    for old, new in moved.items():
        assert importlib.import_module(f"taichi_adhesion.{old}") is \
            importlib.import_module(f"taichi_adhesion.{new}"), old
    from taichi_adhesion.export_formats import export_h5md3d, export_xyz  # noqa: F401
    from taichi_adhesion.runner import (  # noqa: F401
        RunFailed, first_difference, is_complete, recorded, resume, reusable, run, run_ensemble,
        run_or_resume, run_path, sweep)
    from taichi_adhesion.cli import main  # noqa: F401
