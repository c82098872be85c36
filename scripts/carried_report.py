"""What carries the contact, point by point (issue 21): for every screened point of calibration
searches, the measures behind `carried`, `far_field` and `far_field_ratio` at P = 25, written
to docs/carried.md (the table: ``taichi_adhesion.studies.calibrate.carried``).

    python scripts/carried_report.py examples/calibrate_paper_rule.toml \
        examples/calibrate_paper_rule_carried.toml [--out docs/carried.md]

Needs the searches' run directories (runs/calibrate/<space>/screen/…, not committed: a fresh
clone re-runs the search to have them).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from taichi_adhesion.studies.calibrate import carried


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("spaces", nargs="+", help="space files of searches already run")
    ap.add_argument("--out", default="docs/carried.md")
    args = ap.parse_args(argv)
    command = f"python scripts/carried_report.py {' '.join(args.spaces)}"
    Path(args.out).write_text(carried.report(args.spaces, command))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
