"""Adhesive normal contact and pull-off against JKR and Maugis–Dugdale (issue 22, items 3–4).

Writes docs/adhesive_contact.md and docs/figures/adhesive_contact_<preset>.png:

    python scripts/adhesive_contact.py [--out docs/adhesive_contact.md] [--jobs 2]
                                       [--presets sliding,paper,calibrated] [--reuse] [--runs DIR]

Per preset: the interface law by a flat (studies/adhesive_contact.py's ``flat``: a ball of
radius 1e6 approached to and retreated from the preset's slab) read on each branch (w, peak
traction, range: analysis/adhesive_contact.py's ``law``); then the ball (CASES: R = 30, 60, 120)
lowered into the slab's middle and raised through pull-off at constant speed (``run``, the
scene ``protocol``; examples/adhesive_contact.toml is the default's at R = 30), its load P
against the bonded half-width c and the compressed one a on both branches, and its pull-off,
against JKR and the Maugis–Dugdale cylinder (Baney & Hui, ContactEngineering's ``Adhesion``:
the ``mechanics`` extra) at the measured w and σ0 of each branch and at two moduli (Born, and
the finite slab's effective one of docs/indentation.md). Runs and samples go to
runs/adhesive_contact/ (``--reuse``: read the samples there instead of running again). The
runs: studies/adhesive_contact.py (``jobs``, ``traced``); the tables, words and page:
studies/adhesive_contact_report.py; the readings: analysis/pulloff.py.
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

from taichi_adhesion.studies import adhesive_contact_report as report
from taichi_adhesion.studies.adhesive_contact import jobs, traced

ROOT = Path(__file__).resolve().parent.parent
RUNS = ROOT / "runs" / "adhesive_contact"


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo), else the machine's architecture."""
    try:
        with open("/proc/cpuinfo") as f:
            return next((line.split(":", 1)[1].strip() for line in f
                         if line.startswith("model name")), platform.machine())
    except OSError:
        return platform.machine()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "adhesive_contact.md")
    ap.add_argument("--jobs", type=int, default=2, help="processes, one run each (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi threads per process")
    ap.add_argument("--presets", default="sliding,paper,calibrated",
                    help="comma-separated presets (default: all three)")
    ap.add_argument("--runs", type=Path, default=RUNS, help="where the runs and samples go")
    ap.add_argument("--reuse", action="store_true",
                    help="read the samples of --runs where present instead of running again")
    args = ap.parse_args()
    t0 = time.time()
    names = args.presets.split(",")
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=spawn) as pool:
        futures = {job: pool.submit(traced, *job, args.runs, args.reuse, args.threads)
                   for job in jobs(names)}
        done = {}
        for job, future in futures.items():
            done[job] = future.result()
            print(f"[adhesive_contact] {job}: {float(done[job]['wall']):.0f} s "
                  f"({time.time() - t0:.0f} s)", flush=True)
    parts = [report.preset_report(name, done, args.out.parent / "figures") for name in names]
    command = "python scripts/adhesive_contact.py" + (
        "" if args.presets == ap.get_default("presets") else f" --presets {args.presets}") + (
        " --reuse" if args.reuse else "")
    text = report.text(
        names, parts, done, command=command, date=datetime.date.today(), cpu=cpu_model(),
        cores=os.cpu_count(), wall=time.time() - t0,
        jobs="read back" if args.reuse else f"{args.jobs} at a time",
        reused=" (the runs' samples read back from runs/adhesive_contact/)" if args.reuse else "")
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
