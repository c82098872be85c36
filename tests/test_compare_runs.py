"""scripts/compare_runs.py: per-load differences between two run directories."""
import subprocess
import sys
from pathlib import Path

from cases import small_params
from taichi_adhesion.runner import run
from taichi_adhesion.scene import paper

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_runs.py"


def compare(a: Path, b: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), str(a), str(b)], capture_output=True,
                          text=True, timeout=300)


def test_same_inputs_give_zero_and_a_change_shows(tmp_path):
    params = small_params(slab={"columns": 20, "rows": 6}, ball={"R": 6.0})
    scene = paper(25.0).truncated(12.4)
    for name, p in (("a", params), ("b", params), ("c", params.replace(ball={"R": 6.0, "gamma": 0.2}))):
        (tmp_path / name).mkdir()
        run(tmp_path / name / "paper_P+25.h5", p, scene, progress=False)
    same = compare(tmp_path / "a", tmp_path / "b")
    assert same.returncode == 0, same.stderr
    assert "| paper_P+25 |" in same.stdout and "largest: 0.0e+00" in same.stdout
    other = compare(tmp_path / "c", tmp_path / "a")
    largest = float(other.stdout.rsplit("largest:", 1)[1])
    assert largest > 1e-3


def test_no_common_run_is_an_error(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    res = compare(tmp_path / "a", tmp_path / "b")
    assert res.returncode != 0 and "no paper_P*.h5 run is in both" in res.stderr
