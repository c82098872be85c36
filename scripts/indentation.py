"""Indentation without adhesion against the elastic layer (issue 22, item 2).

Writes docs/indentation.md and docs/figures/indentation.png:

    python scripts/indentation.py [--out docs/indentation.md] [--jobs 2] [--threads 1] [--no-deep]

Per distinct slab (analysis/mechanics.py's ``slabs``): the model indented quasi-statically
without adhesion (studies/indentation.py: the ball held at each depth above the slab's middle,
the slab minimised), with the preset's Eq. 6 wall (Rrep = 1) and a thin one (Rrep = 0.1); the
same layer (its thickness and width those of the minimised slab, its base bonded) by finite
elements (analysis/layer.py, scikit-fem: the ``mechanics`` extra) with the Born constants of the
lattice at zero pressure (docs/mechanics.md) and, as the other bound, those of the lattice
without the Eq. 2 attraction (the layer's loads scale with E*, every preset having λ = μ); the
half-space (Hertz). Unless --no-deep, also the sliding slab made deep (DEEP: h ≥ 10 a) under the
thin wall, the Hertz check. The tables and the page: studies/indentation_report.py; the figure:
plot/indentation.py.
"""
from __future__ import annotations

import argparse
import datetime
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from taichi_adhesion.plot.indentation import figure
from taichi_adhesion.studies import indentation_report as report
from taichi_adhesion.studies.indentation import cases, measure

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "indentation.md")
    ap.add_argument("--jobs", type=int, default=2,
                    help="processes, one slab each (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi threads per process")
    ap.add_argument("--no-deep", action="store_true", help="skip the deep slab's Hertz check")
    args = ap.parse_args()
    t0 = time.time()
    results = {}
    todo = cases(not args.no_deep)
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=spawn) as pool:
        futures = {names: pool.submit(measure, p, depths, walls, args.threads)
                   for names, (p, depths, walls) in todo.items()}
        for names, future in futures.items():
            results[names] = (todo[names][0], future.result())
            print(f"[indentation] {names}: done ({time.time() - t0:.0f} s)", flush=True)
    figure_path = args.out.parent / "figures" / "indentation.png"
    figure_path.parent.mkdir(parents=True, exist_ok=True)
    figure(results, figure_path)
    text = report.text(
        results, command="python scripts/indentation.py" + (" --no-deep" if args.no_deep else ""),
        date=datetime.date.today(), machine=platform.machine(), cores=os.cpu_count(),
        wall=time.time() - t0)
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
