"""The default suite's wall time of two trees from pytest's junit files (docs/performance.md,
"The suite before and after issue 24's reorganisation"):

    pytest -q -p no:cacheprovider --junitxml=before_1.xml      # in each tree, twice, alternated
    python benchmarks/suite_compare.py 'before_*.xml' 'after_*.xml'

Prints each tree's suite times and the sum over the test ids both trees have, and the ratio of
their medians (after / before)."""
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


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python benchmarks/suite_compare.py 'BEFORE_GLOB' 'AFTER_GLOB'")
    main(*sys.argv[1:3])
