"""benchmarks/suite_compare.py on hand-made junit files: the common tests' sums and their ratio,
the longest tests per file, and clear errors for a glob that matches nothing or bad arguments."""
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "suite_compare.py"


def junit(path: Path, total: float, cases: dict[str, float]) -> None:
    rows = "".join(f'<testcase classname="tests.{name.split("::")[0]}" name="{name.split("::")[1]}" '
                   f'time="{t}"/>' for name, t in cases.items())
    path.write_text(f'<testsuites><testsuite name="pytest" time="{total}">{rows}</testsuite></testsuites>')


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_ratio_of_the_medians_over_the_common_tests(tmp_path):
    for i, (a, b) in enumerate(((1.0, 3.0), (2.0, 4.0), (9.0, 9.0))):  # before: sums 4, 6 and 18
        junit(tmp_path / f"before_{i}.xml", 30.0, {"test_x::test_a": a, "test_x::test_b": b})
    for i, (a, b, c) in enumerate(((2.0, 3.0, 50.0), (3.0, 4.0, 50.0))):  # after: 5 and 7 (+ c)
        junit(tmp_path / f"after_{i}.xml", 60.0, {"test_x::test_a": a, "test_x::test_b": b,
                                                  "test_y::test_new": c})
    res = run(str(tmp_path / "before_*.xml"), str(tmp_path / "after_*.xml"))
    assert res.returncode == 0, res.stderr
    assert "the 2 tests in both: [4, 6, 18] s (median 6)" in res.stdout
    assert "[5, 7] s (median 6)" in res.stdout  # the new test is not common: left out
    assert "after / before: 1.000" in res.stdout


def test_longest_lists_each_file_in_order(tmp_path):
    junit(tmp_path / "a.xml", 10.0, {"test_x::test_a": 1.0, "test_x::test_b": 5.0, "test_y::test_c": 3.0})
    junit(tmp_path / "b.xml", 20.0, {"test_x::test_a": 7.0})
    res = run("--longest", "2", str(tmp_path / "a.xml"), str(tmp_path / "b.xml"))
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].endswith("a.xml (10 s) | " + str(tmp_path / "b.xml") + " (20 s) |")
    assert lines[2] == "| 1 | 5.00s test_x::test_b | 7.00s test_x::test_a |"
    assert lines[3] == "| 2 | 3.00s test_y::test_c |  |"


def test_a_glob_matching_nothing_and_bad_arguments_are_named(tmp_path):
    junit(tmp_path / "a.xml", 1.0, {"test_x::test_a": 1.0})
    res = run(str(tmp_path / "a.xml"), str(tmp_path / "none_*.xml"))
    assert res.returncode != 0 and "no junit file matches" in res.stderr and "none_*.xml" in res.stderr
    res = run("--longest", "many", str(tmp_path / "a.xml"))
    assert res.returncode != 0 and "usage:" in res.stderr
