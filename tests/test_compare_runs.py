"""scripts/compare_runs.py (analysis/run_diff.py): per-load differences between two run directories, and every run
file's data compared dataset by dataset (bitwise, or the largest difference and where)."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cases import small_params
from taichi_adhesion.analysis.run_diff import compare_files
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.simulate.provenance import git_tree
from taichi_adhesion.scene import paper

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_runs.py"
RUN = "paper_P+25.h5"


def compare(a: Path, b: Path, *options: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), str(a), str(b), *options], capture_output=True,
                          text=True, timeout=300)


def row(out: str, name: str) -> list[str]:
    """The cells of the bitwise table's row for file ``name``."""
    lines = [line for line in out.splitlines() if line.startswith(f"| {name} |")]
    assert len(lines) == 1, out
    return [cell.strip() for cell in re.split(r"(?<!\\)\|", lines[0].strip()[1:-1])]


def _params():
    return small_params(slab={"columns": 20, "rows": 6}, ball={"R": 6.0})


SCENE = paper(25.0).truncated(12.4)

# Run b in another process (another writer_pid) as another user (another author).
_OTHER_PROCESS = f"""
import sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from pathlib import Path
from cases import small_params
from taichi_adhesion.analysis.run_diff import compare_files
from taichi_adhesion import runtime
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.scene import paper
runtime.init(arch="cpu", precision="f64", threads=2)  # as conftest: the settings are compared
run(Path(sys.argv[1]), small_params(slab={{"columns": 20, "rows": 6}}, ball={{"R": 6.0}}),
    paper(25.0).truncated(12.4), progress=False)
"""

# The provenance compare_runs ignores that one machine and one checkout cannot vary: b's file
# gets it as another host, commit and version would have written it.
OTHER_TREE = "modified" if git_tree() != "modified" else "clean"
ELSEWHERE = {("taichi_adhesion", "writer_host"): "elsewhere",
             ("taichi_adhesion/metadata", "git_commit"): "0123456789abcdef0123456789abcdef01234567",
             ("taichi_adhesion/metadata", "git_tree"): OTHER_TREE,
             ("taichi_adhesion/metadata", "creator_version"): "9.9.9",
             ("h5md/creator", "version"): "9.9.9"}
PROVENANCE = [("taichi_adhesion", "writer_host"), ("taichi_adhesion", "writer_pid"),
              ("taichi_adhesion/metadata", "git_commit"), ("taichi_adhesion/metadata", "git_tree"),
              ("taichi_adhesion/metadata", "creator_version"),
              ("h5md/creator", "version"), ("taichi_adhesion/metadata", "author"), ("h5md/author", "name")]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """a and b: the same inputs (b by another process, user, host, commit and version);
    c: one parameter changed (the ball's gamma)."""
    root = tmp_path_factory.mktemp("runs")
    for name in "abc":
        (root / name).mkdir()
    run(root / "a" / RUN, _params(), SCENE, progress=False)
    run(root / "c" / RUN, _params().replace(ball={"R": 6.0, "gamma": 0.2}), SCENE, progress=False)
    env = dict(os.environ, USER="someone-else")
    done = subprocess.run([sys.executable, "-c", _OTHER_PROCESS, str(root / "b" / RUN)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with h5py.File(root / "b" / RUN, "r+") as f:
        for (group, key), value in ELSEWHERE.items():
            f[group].attrs[key] = type(f[group].attrs[key])(value.encode() if isinstance(
                f[group].attrs[key], bytes) else value)
    return root


@pytest.mark.slow
def test_same_inputs_give_zero_and_a_change_shows(runs):
    same = compare(runs / "a", runs / "b")
    assert same.returncode == 0, same.stderr
    assert "| paper_P+25 |" in same.stdout and "largest: 0.0e+00" in same.stdout
    assert row(same.stdout, RUN) == [RUN, "bitwise", "0", "0", ""]
    assert "1 of 1 files bitwise equal" in same.stdout
    other = compare(runs / "c", runs / "a")
    largest = float(re.search(r"^largest: (\S+)$", other.stdout, re.M).group(1))
    assert largest > 1e-3


@pytest.mark.slow
def test_provenance_differs_yet_bitwise(runs):
    with h5py.File(runs / "a" / RUN, "r") as fa, h5py.File(runs / "b" / RUN, "r") as fb:
        for group, key in PROVENANCE:
            assert fa[group].attrs[key] != fb[group].attrs[key], (group, key)
        assert fb["taichi_adhesion/metadata"].attrs["author"] == "someone-else"
    res = compare(runs / "b", runs / "a")
    assert res.returncode == 0, res.stdout + res.stderr
    assert row(res.stdout, RUN)[1] == "bitwise"
    # a file of a writer before writer_host/writer_pid existed (0e392d3): still bitwise
    old = runs / "old"
    old.mkdir()
    shutil.copy(runs / "a" / RUN, old / RUN)
    with h5py.File(old / RUN, "r+") as f:
        del f["taichi_adhesion"].attrs["writer_host"], f["taichi_adhesion"].attrs["writer_pid"]
    res = compare(old, runs / "b")
    assert res.returncode == 0 and row(res.stdout, RUN)[1] == "bitwise", res.stdout


@pytest.mark.slow
def test_changed_parameter_is_not_bitwise(runs):
    res = compare(runs / "c", runs / "a", "--details")
    assert res.returncode == 1, res.stdout + res.stderr
    name, result, big, rel, where = row(res.stdout, RUN)
    assert result == "differs" and float(big) > 0 and float(rel) > 0
    paths = re.findall(r"(/[\w/+.-]+)(?:\[[\d, ]+\]|@\w+)?", where)
    assert paths
    with h5py.File(runs / "c" / RUN, "r") as f:
        assert all(p in f for p in paths), where
    assert "0 of 1 files bitwise equal; 1 differ" in res.stdout
    assert ("/parameters/model/ball@gamma: abs 0.1 at /parameters/model/ball@gamma, rel 0.5 at "
            "/parameters/model/ball@gamma") in res.stdout
    assert "/observables/Fx/value: abs " in res.stdout
    # a tolerance does not accept what is larger
    assert compare(runs / "c", runs / "a", "--tolerance", "1e-3").returncode == 1


@pytest.mark.slow
def test_a_file_in_one_directory_only_is_listed(runs, tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    shutil.copy(runs / "a" / RUN, d / RUN)
    shutil.copy(runs / "a" / RUN, d / "extra.h5")
    res = compare(d, runs / "b")
    assert res.returncode == 0, res.stdout + res.stderr
    assert row(res.stdout, "extra.h5") == ["extra.h5", f"only in {d}", "", "", ""]
    assert "1 of 1 files bitwise equal; 1 file in one directory only (not compared)" in res.stdout
    res = compare(runs / "b", d)
    assert row(res.stdout, "extra.h5")[1] == f"only in {d}"


def _pair(tmp_path: Path, name: str, build) -> tuple[Path, Path]:
    dirs = tmp_path / "one", tmp_path / "two"
    for k, d in enumerate(dirs):
        d.mkdir(exist_ok=True)
        with h5py.File(d / name, "w") as f:
            build(f, k)
    return dirs


def _numbers_only(f: h5py.File, k: int) -> None:
    f["x"] = [1.0, 2.0, 4.0] if k == 0 else [1.0, 2.5, 4.0]  # abs 0.5, rel 0.5 / 2.5 = 0.2
    f["g/y"] = [100.0] if k == 0 else [101.0]  # abs 1, rel 1 / 101
    f["g"].attrs["k"] = 3
    f["nan"] = [np.nan, 1.0]  # NaN = NaN
    f["ints"] = np.arange(5, dtype=np.int64)
    f["text"] = np.bytes_(b"complete")
    app = f.create_group("taichi_adhesion")  # provenance: ignored
    app.attrs["writer_pid"] = np.int64(100 + k)
    app.attrs["writer_host"] = np.bytes_(b"host%d" % k)


def test_hand_made_pair_gives_the_exact_largest_differences(tmp_path):
    one, two = _pair(tmp_path, "pair.h5", _numbers_only)
    res = compare(one, two)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "no paper_P*.h5 run is in both" in res.stdout  # and the comparison still comes
    assert row(res.stdout, "pair.h5") == ["pair.h5", "differs", "1", "0.2", "abs: /g/y[0]; rel: /x[1]"]
    within = compare(one, two, "--tolerance", "0.2")
    assert within.returncode == 0, within.stdout
    assert row(within.stdout, "pair.h5")[1] == "within tolerance"
    assert "0 of 1 files bitwise equal, 1 more within tolerance 0.2" in within.stdout
    assert compare(one, two, "--tolerance", "0.1").returncode == 1


def _shapes_and_text(f: h5py.File, k: int) -> None:
    f["x"] = np.zeros(3 + k)
    f["status"] = np.bytes_(b"complete" if k == 0 else b"finished")
    f["ints"] = np.array([7], dtype=np.int64 if k == 0 else np.int32)
    f["same"] = np.ones(2)
    f.attrs["label"] = "one" if k == 0 else "two"
    if k == 0:
        f["only_here"] = [1.0]
    f["v"] = [0.0, 5.0] if k == 0 else [0.0, -5.0]  # abs 10, rel 10 / 5 = 2


def test_differences_without_a_size_are_named(tmp_path):
    one, two = _pair(tmp_path, "pair.h5", _shapes_and_text)
    res = compare(one, two, "--tolerance", "100", "--details")
    assert res.returncode == 1, res.stdout  # no tolerance covers a shape, dtype or text
    name, result, big, rel, where = row(res.stdout, "pair.h5")
    assert (result, big, rel) == ("differs", "10", "2")
    assert where.startswith("/v[1]; ") and "more)" in where
    for line in ("/@label: differs", "/ints: dtype int64 vs int32", f"/only_here: only in {one}",
                 "/status: differs", "/x: shape (3,) vs (4,)", "/v: abs 10 at /v[1], rel 2 at /v[1]"):
        assert line in res.stdout, line
    assert "/same" not in res.stdout


def test_large_datasets_are_read_in_blocks_alike(tmp_path):
    def build(f, k):
        x = np.arange(10 * 3 * 2, dtype=np.float64).reshape(10, 3, 2) + 1.0
        if k:
            x[0, 0, 0] = 2.0  # 1 against 2: abs 1, rel 0.5
            x[2, 1, 0] = 0.0  # 15 against 0: abs 15, rel 1 (the largest)
            x[8, 0, 1] += 20.0  # 50 against 70: abs 20 (the largest), rel 20 / 70
        f.create_dataset("p", data=x, chunks=(2, 3, 2))
        f["s"] = np.arange(4) + k
    one, two = _pair(tmp_path, "big.h5", build)
    whole = compare_files(one / "big.h5", two / "big.h5")
    for block in (1, 6, 7, 13, 30):
        blocked = compare_files(one / "big.h5", two / "big.h5", block=block)
        assert blocked.differences == whole.differences, block
    p = whole.differences[0]
    assert (p.where, p.abs, p.abs_at, p.rel, p.rel_at) == ("/p", 20.0, "/p[8, 0, 1]", 1.0, "/p[2, 1, 0]")
    s = whole.differences[1]
    assert (s.where, s.abs, s.abs_at, s.rel, s.rel_at) == ("/s", 1.0, "/s[0]", 1.0, "/s[0]")


def test_no_common_run_is_an_error(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    res = compare(tmp_path / "a", tmp_path / "b")
    assert res.returncode == 2 and "no paper_P*.h5 run is in both" in res.stderr
    (tmp_path / "a" / "x.h5").write_bytes(b"")
    res = compare(tmp_path / "a", tmp_path / "b")
    assert res.returncode == 2 and "nor any other *.h5 run file" in res.stderr
    res = compare(tmp_path / "a", tmp_path / "missing")
    assert res.returncode == 2 and f"directory {tmp_path / 'missing'} does not exist" in res.stderr


def test_an_unreadable_file_fails(tmp_path):
    for d in "ab":
        (tmp_path / d).mkdir()
        (tmp_path / d / "x.h5").write_bytes(b"not hdf5")
    res = compare(tmp_path / "a", tmp_path / "b")
    assert res.returncode == 1 and row(res.stdout, "x.h5")[1] == "unreadable", res.stdout
