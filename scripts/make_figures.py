"""Figures 2–6 of the paper from one command: runs (or reuses) every run they need, then draws.

    python scripts/make_figures.py               # the paper's protocol: runs/ -> figures/
    python scripts/make_figures.py --quick       # small slab, short phases: runs/quick ->
                                                 # figures/quick
    python scripts/make_figures.py --jobs 2 --only 2,6

Runs needed (Section 4): Figure 2 the paper scene at P = -50, -45, -10, -5, 0, 25, 50, 75, 100
(the files of ``taichi-adhesion sweep``); Figure 3 the P = 25 one of them, while pulling;
Figure 4 the indent scene at P = 100; Figure 5 the lift scene at P = -40; Figure 6 the paper
scene at P = 75 with dense snapshots (its own file). A complete run file is never simulated
again (``simulate.sweep.is_complete``); a failed one is drawn as far as it got. Each figure is
written as PNG and PDF. ``--quick`` runs go to ``<runs>/quick`` so that they never mix with full
runs. The protocol and the runs: studies/paper_figures.py; the drawing: plot/figures.py.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Sequence

from taichi_adhesion.plot.figures import draw
from taichi_adhesion.presets import DEFAULT, PRESETS
from taichi_adhesion.studies.paper_figures import (ensure_runs, figure_jobs, runs_dir,
                                                   validation_jobs)


def make_parser(what: str = "figures", doc: str | None = None) -> argparse.ArgumentParser:
    """The options shared by make_figures and make_videos."""
    ap = argparse.ArgumentParser(description=(doc or __doc__).splitlines()[0])
    ap.add_argument("--preset", default=DEFAULT, choices=PRESETS,
                    help=f"parameter set (default {DEFAULT}; paper = the published values, "
                         "docs/model.md)")
    ap.add_argument("--runs", default="runs", help="directory of the run files (default runs/; "
                                                   "runs go to <runs>/<preset>[/quick])")
    ap.add_argument("--out", default=None, help=f"output directory (default {what}/, "
                                                f"--quick: {what}/quick)")
    ap.add_argument("--quick", action="store_true",
                    help="small slab (80 x 16), R = 15, short phases: about 1.5 min on 2 cores")
    ap.add_argument("--cmap", default="jet", help="colour map (default jet, as in the paper)")
    ap.add_argument("--jobs", type=int, default=None,
                    help="runs simulated in parallel, one thread each (default: the number of "
                         "CPU cores on the CPU, 1 on a GPU)")
    ap.add_argument("--arch", default="cpu", help="cpu (default), gpu, cuda, vulkan or metal")
    ap.add_argument("--precision", default="f64", help="f64 (default) or f32")
    ap.add_argument("--threads", type=int, default=None,
                    help="CPU threads per simulation (default: all cores / --jobs)")
    return ap


def check_common(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Validate the options of make_parser (exits with a one-line usage error)."""
    import matplotlib

    try:
        matplotlib.colormaps[args.cmap]
    except KeyError:
        ap.error(f"--cmap {args.cmap!r} is not a matplotlib colour map")
    if args.jobs is None:  # processes of one thread keep both cores busy through serial parts
        args.jobs = (os.cpu_count() or 1) if args.arch == "cpu" else 1
    if args.jobs < 1:
        ap.error(f"--jobs = {args.jobs} is invalid: must be >= 1")


def main(argv: Sequence[str] | None = None) -> int:
    ap = make_parser("figures")
    ap.add_argument("--only", default=None, help="comma-separated figure numbers, e.g. 2,6")
    args = ap.parse_args(argv)
    check_common(ap, args)
    runs = runs_dir(args.runs, args.quick, args.preset)
    out = Path(args.out) if args.out else Path("figures") / ("quick" if args.quick else "")
    jobs = figure_jobs(runs, args.quick, args.preset)
    names = list(jobs)
    if args.only:
        wanted = {f"fig{n.strip()}" for n in args.only.split(",") if n.strip()}
        unknown = wanted - set(jobs)
        if unknown:
            ap.error(f"--only: no figure(s) {', '.join(sorted(unknown))}; figures are 2-6")
        names = [n for n in names if n in wanted]
    t0 = time.monotonic()
    print(f"[figures] {'quick' if args.quick else 'full'} protocol, preset {args.preset}: "
          f"runs in {runs}, figures into {out}", flush=True)
    extra = validation_jobs(runs, args.quick, args.preset) if "fig2" in names else []
    ensure_runs([j for n in names for j in jobs[n]] + extra, n_jobs=args.jobs, arch=args.arch,
                precision=args.precision, threads=args.threads)
    failed = []
    for name in names:
        t = time.monotonic()
        try:
            paths = draw(name, [j.path for j in jobs[name]], out, args.cmap)
        except (ValueError, KeyError, OSError) as e:  # e.g. a failed run with no usable snapshot
            failed.append(name)
            print(f"[figures] {name}: NOT drawn: {e}", file=sys.stderr, flush=True)
            continue
        print(f"[figures] {', '.join(map(str, paths))} ({time.monotonic() - t:.1f} s)", flush=True)
    print(f"[figures] done in {time.monotonic() - t0:.0f} s"
          + (f"; not drawn: {', '.join(failed)}" if failed else ""), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
