"""Compare the paper-scene runs of two run directories (e.g. the same preset made by two
versions of the engine): per load, the RMS relative difference of Fx, D_ind and the contact
length over the load and pull phases, and of their pull-phase means (bench.observable_errors).

    python scripts/compare_runs.py runs/v3/calibrated runs/calibrated
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from taichi_adhesion.bench import OBSERVED, observable_errors


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path, help="directory of the runs to compare")
    ap.add_argument("reference", type=Path, help="directory of the runs compared against")
    args = ap.parse_args()
    pairs = [(p, args.reference / p.name) for p in sorted(args.runs.glob("paper_P*.h5"))
             if (args.reference / p.name).exists()]
    if not pairs:
        raise SystemExit(f"no paper_P*.h5 run is in both {args.runs} and {args.reference}")
    cols = [*OBSERVED, *(f"mean {n}" for n in OBSERVED)]
    print(f"{args.runs} against {args.reference}: relative differences\n")
    print("| run | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    worst = 0.0
    for path, ref in pairs:
        err = observable_errors(path, ref)
        worst = max([worst, *(v for v in err.values() if not math.isnan(v))])
        print(f"| {path.stem} | " + " | ".join(f"{err[c]:.1e}" for c in cols) + " |")
    print(f"\nlargest: {worst:.1e}")


if __name__ == "__main__":
    main()
