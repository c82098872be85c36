"""benchmarks/suite_ab.py: the A B B A schedule, the summary's sums, ratios and paired error on
hand-made runs, and one comparison of two small trees end to end (only the shared test runs, a
second call goes on where the first stopped, and bad trees are named)."""
import csv
import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "suite_ab.py"
spec = importlib.util.spec_from_file_location("suite_ab", SCRIPT)
suite_ab = importlib.util.module_from_spec(spec)
spec.loader.exec_module(suite_ab)


def test_the_schedule_alternates_the_trees_module_by_module():
    order = suite_ab.schedule(["m0", "m1", "m2"], "a", "b")
    assert [(t, r) for m, t, r in order if m == "m0"] == [("a", 1), ("b", 1), ("b", 2), ("a", 2)]
    assert [(t, r) for m, t, r in order if m == "m1"] == [("b", 1), ("a", 1), ("a", 2), ("b", 2)]
    assert [m for m, _, _ in order] == ["m0"] * 4 + ["m1"] * 4 + ["m2"] * 4


def rows(times: dict[tuple[str, str, int], float], cpu_scale: float = 1.0) -> list[dict[str, str]]:
    return [dict(module=m, tree=t, path=f"/{t}", rep=str(r), wall_s=str(w), cpu_s=str(w * cpu_scale),
                 rc="0", tests="1", result="1 passed", end="") for (m, t, r), w in times.items()]


def test_the_summary_sums_modules_and_pairs_their_runs():
    times = {("m0", "a", 1): 10.0, ("m0", "b", 1): 12.0, ("m0", "b", 2): 14.0, ("m0", "a", 2): 10.0,
             ("m1", "b", 1): 5.0, ("m1", "a", 1): 4.0, ("m1", "a", 2): 6.0, ("m1", "b", 2): 5.0,
             ("m2", "a", 1): 99.0}  # m2 lacks runs: left out
    text = suite_ab.summary(rows(times, cpu_scale=0.5))
    assert text.splitlines()[0] == "2 modules with two runs of each tree (b against a)"
    # Suites: a 14 and 16 s (median 15), b 17 and 19 s (median 18).  Differences of means: m0 +3,
    # m1 0; variances (0 + 4) / 4 and (4 + 0) / 4, so the standard error is √2 s, over a mean of 15 s.
    assert "wall: a 14.0 and 16.0 s, b 17.0 and 19.0 s; b / a = 1.200 (paired: 1.200 ± 0.094)" in text
    assert "m0 +3.0 s, m1 +0.0 s" in text
    assert "cpu: a 7.0 and 8.0 s, b 8.5 and 9.5 s; b / a = 1.200" in text
    assert "did not pass" not in text


def test_the_summary_names_failed_runs_and_refuses_one_tree():
    times = {(m, t, r): 1.0 for m in ("m0",) for t in ("a", "b") for r in (1, 2)}
    runs = rows(times)
    runs[0]["rc"] = "1"
    assert "runs that did not pass (timed all the same): a m0" in suite_ab.summary(runs)
    with pytest.raises(SystemExit, match="1 trees"):
        suite_ab.summary([r for r in runs if r["tree"] == "a"])


def tree(root: Path, tests: dict[str, str]) -> Path:
    (root / "taichi_adhesion").mkdir(parents=True)
    (root / "taichi_adhesion" / "__init__.py").write_text("")
    (root / "tests").mkdir()
    for name, body in tests.items():
        (root / "tests" / name).write_text(body)
    return root


def test_two_trees_compared_end_to_end(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")  # the small trees need no plugin: a faster start
    a = tree(tmp_path / "a", {"test_m.py": "def test_shared():\n    pass\n\ndef test_only_a():\n    pass\n",
                              "test_a.py": "def test_x():\n    pass\n"})
    b = tree(tmp_path / "b", {"test_m.py": "def test_shared():\n    pass\n"})
    out = tmp_path / "ab.csv"
    suite_ab.main([f"old={a}", f"new={b}", "--out", str(out)])
    text = capsys.readouterr().out
    assert f"old ({a}): 3 tests, 2 not in both (left out)" in text
    assert f"new ({b}): 1 tests, 0 not in both (left out)" in text
    assert "1 modules, 1 common tests; 4 runs to go" in text
    runs = list(csv.DictReader(out.open()))
    assert [(r["tree"], r["rep"]) for r in runs] == [("old", "1"), ("new", "1"), ("new", "2"), ("old", "2")]
    assert {r["result"].split(" in ")[0] for r in runs} == {"1 passed"}  # test_only_a was left out
    assert "1 modules with two runs of each tree (new against old)" in text
    suite_ab.main([f"old={a}", f"new={b}", "--out", str(out)])
    assert "0 runs to go (4 in" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="holds runs of other trees"):
        suite_ab.main([f"old={b}", f"new={a}", "--out", str(out)])
    (b / "taichi_adhesion" / "__init__.py").unlink()
    (b / "taichi_adhesion").rmdir()
    with pytest.raises(SystemExit):
        suite_ab.main([f"old={a}", f"new={b}", "--out", str(tmp_path / "other.csv")])
    assert f"new={b}: not a taichi_adhesion tree" in capsys.readouterr().err
