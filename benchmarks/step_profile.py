"""Where a step's time goes, and the pair-Gaussian table against the exponential, in one process.

    python benchmarks/step_profile.py [--threads 2] [--workload full|short] [--steps 300]

Workloads as in lammps_compare.py (N = 8000 slab as built, dt = 0.005, f64): ``full`` = the
default model (all terms, PM attraction), ``short`` = the rc = 3 conservative workload (repulsion,
bonds, plate). Two Simulations are built in this process, one with ``Numerics.gaussian_table``
at its default and one with 0 (the exponential); each measurement alternates them over
``--rounds`` rounds and reports medians (µs). Rows: a whole step (with its share of neighbour
list rebuilds, each round from the slab as built), the ``advance`` kernel, the force kernel for all terms and for each term alone,
and one list rebuild; then rebuilds per step.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import time

import numpy as np


def workload(name: str) -> tuple[dict, tuple[str, ...] | None]:
    """(ModelParams groups, terms) of a workload, as lammps_compare.py defines it."""
    from lammps_compare import engine_variants  # this script's directory is on sys.path

    if name == "short":
        return next(iter(engine_variants("short").values()))
    return engine_variants("long")["full default model (all terms, PM)"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--workload", choices=["full", "short"], default="full")
    ap.add_argument("--steps", type=int, default=300, help="steps per round of the step timing")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    import taichi as ti
    import taichi_adhesion as ta
    from taichi_adhesion import terms as T

    ta.runtime.init(threads=args.threads)
    groups, terms = workload(args.workload)
    sims = {}
    for label, table in (("table", ta.Numerics().gaussian_table), ("exp", 0)):
        g = {**groups, "numerics": {**groups["numerics"], "gaussian_table": table}}
        sim = ta.Simulation(ta.ModelParams().replace(**g))
        if terms:
            sim.set_terms(terms)
        sim.step(5)  # compile
        sims[label] = sim

    def timed(fn, repeats: int) -> float:
        fn()
        ti.sync()
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        ti.sync()
        return 1e6 * (time.perf_counter() - t0) / repeats

    rows: dict[str, dict[str, list[float]]] = {}

    def add(row: str, label: str, value: float) -> None:
        rows.setdefault(row, {}).setdefault(label, []).append(value)

    builds = {label: [0, 0] for label in sims}
    for _ in range(args.rounds):
        for label, sim in sims.items():
            sim.set_state(sim.lattice.positions)  # each round from the slab as built (the
            b0 = sim.grid.builds                 # short workload has no cohesion: it spreads)
            add("step (with its rebuilds)", label, timed(lambda: sim.step(1), args.steps))
            builds[label][0] += sim.grid.builds - b0
            builds[label][1] += args.steps + 1
            add("advance kernel", label,
                timed(lambda: sim.integrator.advance(0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0.0, 0.0, 0.0), 100))
            mask = sim._mask
            add("force kernel, all terms", label, timed(lambda: sim.forces.evaluate(mask, False), 50))
            for name in sim.terms:
                bit = T.mask([name])
                add(f"force kernel, {name} only", label,
                    timed(lambda: sim.forces.evaluate(bit, False), 30))
            add("force kernel, no term", label, timed(lambda: sim.forces.evaluate(0, False), 50))
            add("one list rebuild", label, timed(sim.grid.build, 10))
            sim.forces.evaluate(mask)
    print(f"# {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores, "
          f"{args.threads} threads, f64, N = {sims['table'].n}, dt = 0.005, workload "
          f"{args.workload}; medians of {args.rounds} rounds (µs); command: python "
          f"benchmarks/step_profile.py --threads {args.threads} --workload {args.workload}\n")
    print("| | gaussian_table = 16384 | gaussian_table = 0 (exp) | exp / table |")
    print("|---|---|---|---|")
    for row, by in rows.items():
        a, b = np.median(by["table"]), np.median(by["exp"])
        print(f"| {row} | {a:.0f} | {b:.0f} | {b / a:.2f} |")
    per = {k: v[0] / v[1] for k, v in builds.items()}
    print(f"| rebuilds per step | {per['table']:.3f} | {per['exp']:.3f} | |")


if __name__ == "__main__":
    main()
