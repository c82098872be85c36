"""Write docs/model.md's parameter table from the presets themselves (issue 21: the table true
for every preset, every value that departs from Section 3's list marked).

    python scripts/parameter_table.py            # rewrite the table in docs/model.md
    python scripts/parameter_table.py --check    # exit 1 if docs/model.md's table is stale

The table and its rows: analysis/parameter_table.py (bold: a preset's value that departs from
the paper's, with the reason in the last column).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from taichi_adhesion.analysis.parameter_table import spliced

MODEL_MD = Path(__file__).resolve().parents[1] / "docs" / "model.md"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if docs/model.md is stale")
    args = ap.parse_args(argv)
    text = MODEL_MD.read_text()
    try:
        new = spliced(text)
    except ValueError as e:
        print(f"{MODEL_MD}: {e}", file=sys.stderr)
        return 2
    if args.check:
        if new != text:
            print(f"{MODEL_MD}: the parameter table is stale: "
                  "run python scripts/parameter_table.py", file=sys.stderr)
            return 1
        return 0
    MODEL_MD.write_text(new)
    print(f"wrote the parameter table of {MODEL_MD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
