"""The default suite's wall time of two trees from pytest's junit files (docs/performance.md,
"The suite before and after issue 24's reorganisation"):

    pytest -q -p no:cacheprovider --junitxml=before_1.xml      # in each tree, twice, alternated
    python benchmarks/suite_compare.py 'before_*.xml' 'after_*.xml'

Prints each tree's suite times and the sum over the test ids both trees have, and the ratio of
their medians (after / before).

    python benchmarks/suite_compare.py --longest 25 A.xml B.xml …

prints the 25 longest tests of each junit file side by side, a Markdown table (docs/performance.md,
"The default suite and the slow tier")."""
from __future__ import annotations

import glob
import statistics
import sys
import xml.etree.ElementTree as ET


def read(path: str) -> tuple[float, dict[str, float]]:
    """(the suite's time, each test id's time) of a junit file."""
    root = ET.parse(path).getroot()
    suite = root if root.tag == "testsuite" else root.find("testsuite")
    return float(suite.get("time")), {f'{c.get("classname")}::{c.get("name")}': float(c.get("time"))
                                      for c in suite.iter("testcase")}


def main(before: str, after: str) -> None:
    runs = {k: [read(p) for p in sorted(glob.glob(pattern))] for k, pattern in (("before", before), ("after", after))}
    for k, pattern in (("before", before), ("after", after)):
        if not runs[k]:
            sys.exit(f"suite_compare: no junit file matches {pattern!r} ({k})")
    common = set.intersection(*(set(cases) for rs in runs.values() for _, cases in rs))
    median = {}
    for k, rs in runs.items():
        sums = [sum(cases[n] for n in common) for _, cases in rs]
        median[k] = statistics.median(sums)
        print(f"{k}: {len(rs)} runs, suite {[round(t) for t, _ in rs]} s; the {len(common)} tests in both: "
              f"{[round(s) for s in sums]} s (median {median[k]:.0f})")
    print(f"the common tests, after / before: {median['after'] / median['before']:.3f}")


def longest(n: int, paths: list[str]) -> None:
    """The n longest tests of each junit file, one column each."""
    totals, columns = [], []
    for path in paths:
        total, cases = read(path)
        top = sorted(cases.items(), key=lambda kv: -kv[1])[:n]
        totals.append(total)
        columns.append([f"{t:.2f}s {name.removeprefix('tests.')}" for name, t in top])
    print("| # | " + " | ".join(f"{p} ({t:.0f} s)" for p, t in zip(paths, totals)) + " |")
    print("|---|" + "---|" * len(paths))
    for i in range(n):
        print(f"| {i + 1} | " + " | ".join(c[i] if i < len(c) else "" for c in columns) + " |")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "--longest" and sys.argv[2].isdigit():
        longest(int(sys.argv[2]), sys.argv[3:])
    elif len(sys.argv) == 3 and not sys.argv[1].startswith("--"):
        main(*sys.argv[1:3])
    else:
        sys.exit("usage: python benchmarks/suite_compare.py 'BEFORE_GLOB' 'AFTER_GLOB'\n"
                 "       python benchmarks/suite_compare.py --longest N A.xml [B.xml …]")
