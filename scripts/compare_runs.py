"""Compare the runs of two run directories (e.g. the same preset made by two versions of the
engine, or the same inputs run twice).

    python scripts/compare_runs.py runs/v3/calibrated runs/calibrated [--tolerance 1e-12]

Two reports:

1. The paper-scene runs (``paper_P*.h5`` in both): per load, the RMS relative difference of Fx,
   D_ind and the contact length over the load and pull phases, and of their pull-phase means
   (bench.observable_errors). Without such runs it says so and goes on.

2. Every run file (``*.h5``) in both directories, dataset by dataset (analysis/run_diff.py: what
   is compared, and the provenance attributes left out): a markdown table
   ``| file | result | largest abs | largest rel | where |`` and a one-line summary
   ("N of M files bitwise equal"); files in one directory only are listed (not compared).
   ``--details`` lists every differing dataset and attribute of each file.

Exit status: 0 when every file compared is bitwise equal, or differs by at most
``--tolerance REL`` (a relative difference; default 0: bitwise) and in numbers only; 1
otherwise (or when a file cannot be read); 2 on usage errors (a directory missing, no ``*.h5``
file in both). Files in one directory only are listed but do not change the status.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from taichi_adhesion.analysis.run_diff import cell, compare_files, details, file_row
from taichi_adhesion.studies.bench import OBSERVED, observable_errors


def observable_table(runs: Path, reference: Path) -> None:
    """Report 1 (module docstring) on stdout."""
    pairs = [(p, reference / p.name) for p in sorted(runs.glob("paper_P*.h5"))
             if (reference / p.name).is_file()]
    if not pairs:
        print(f"no paper_P*.h5 run is in both {runs} and {reference}: no table of observables\n")
        return
    cols = [*OBSERVED, *(f"mean {n}" for n in OBSERVED)]
    print(f"{runs} against {reference}: relative differences\n")
    print("| run | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    worst = 0.0
    for path, ref in pairs:
        try:
            err = observable_errors(path, ref)
        except (OSError, ValueError, KeyError, IndexError) as e:
            print(f"| {path.stem} | " + " | ".join(["—"] * len(cols))
                  + f" |  ({' '.join(str(e).split())})")
            continue
        worst = max([worst, *(v for v in err.values() if not math.isnan(v))])
        print(f"| {path.stem} | " + " | ".join(f"{err[c]:.1e}" for c in cols) + " |")
    print(f"\nlargest: {worst:.1e}\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path, help="directory of the runs to compare")
    ap.add_argument("reference", type=Path, help="directory of the runs compared against")
    ap.add_argument("--tolerance", type=float, default=0.0, metavar="REL",
                    help="largest relative difference still accepted (exit 0); default 0: bitwise")
    ap.add_argument("--details", action="store_true",
                    help="list every differing dataset and attribute of each file")
    args = ap.parse_args(argv)
    if not args.tolerance >= 0:
        ap.error(f"--tolerance {args.tolerance} is invalid: must be a number >= 0")
    for d in (args.runs, args.reference):
        if not d.is_dir():
            ap.error(f"{d} is not a directory" if d.exists() else f"directory {d} does not exist")
    files_a = {p.name for p in args.runs.glob("*.h5") if p.is_file()}
    files_b = {p.name for p in args.reference.glob("*.h5") if p.is_file()}
    common = sorted(files_a & files_b)
    if not common:
        ap.error(f"nothing to compare: no paper_P*.h5 run is in both {args.runs} and "
                 f"{args.reference}, nor any other *.h5 run file")

    observable_table(args.runs, args.reference)

    how = "bitwise" if args.tolerance == 0 else f"tolerance {args.tolerance:g} relative"
    print(f"{args.runs} against {args.reference}: run files, dataset by dataset ({how})\n")
    print("| file | result | largest abs | largest rel | where |")
    print("|---|---|---|---|---|")
    results = [compare_files(args.runs / name, args.reference / name) for name in common]
    only = [(name, args.runs) for name in sorted(files_a - files_b)] + \
           [(name, args.reference) for name in sorted(files_b - files_a)]
    for r in results:
        print(file_row(r, args.tolerance))
    for name, where in only:
        print(f"| {cell(name)} | only in {cell(str(where))} | | | |")
    n_bitwise = sum(r.bitwise for r in results)
    n_within = sum(r.within(args.tolerance) and not r.bitwise for r in results)
    summary = f"\n{n_bitwise} of {len(results)} files bitwise equal"
    if args.tolerance > 0:
        summary += f", {n_within} more within tolerance {args.tolerance:g}"
    failing = len(results) - n_bitwise - n_within
    if failing:
        summary += f"; {failing} differ"
    if only:
        summary += (f"; {len(only)} file{'s' if len(only) > 1 else ''} in one directory only "
                    "(not compared)")
    print(summary)
    if args.details:
        for r in results:
            if not r.bitwise:
                print("\n" + "\n".join(details(r) if not r.error else [f"{r.name}: {r.error}"]))
    return 0 if failing == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
