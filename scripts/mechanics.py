"""Measure each preset's slab elastic constants and write docs/mechanics.md (issue 22, item 1).

    python scripts/mechanics.py [--out docs/mechanics.md] [--no-slab] [--threads 2]

Per distinct slab (presets sharing slab, Eq. 2 and bonds share a row): the zero-pressure spacing
s0 of the infinite triangular lattice, λ, μ by the Born sum and by the strained patch
(taichi_adhesion/analysis/mechanics.py), their relative difference, and the derived E*, ν, ν_2D,
ρ, c_s, c_l. Unless --no-slab, also the bulk spacing of the minimised slab (the engine's FIRE,
cached by simulate/equilibrium.py) and the lattice's pressure at that spacing, and the wave
speeds of a central-spring lattice measured from a pulse in the engine (studies/pulse.py). The
tables and the page: studies/mechanics_report.py.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.params import ModelParams
from taichi_adhesion.studies import mechanics_report as report

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "mechanics.md")
    ap.add_argument("--no-slab", action="store_true",
                    help="skip what needs Taichi: the minimised slabs and the pulse")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    t0 = time.time()
    rows = [report.preset_rows(names, p, not args.no_slab, args.threads)
            for names, p in m.slabs().items()]
    waves = (["| (not measured: --no-slab) | | |"] if args.no_slab
             else report.wave_rows(ModelParams(), args.threads))
    text = report.text(
        rows, waves, command="python scripts/mechanics.py" + (" --no-slab" if args.no_slab else ""),
        date=datetime.date.today(), machine=platform.machine(), cores=os.cpu_count(),
        wall=time.time() - t0)
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
