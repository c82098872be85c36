"""Time per automaton-step and memory per automaton against N (the slab made wider and thicker).

    python scripts/bench_scaling.py [--sizes 8000 32000 128000 512000] [--steps 20] [--threads 2]

Each size runs in a fresh process: the default model (all terms, PM attraction, f64) on the
triangular slab as built, 200 × 40 automata scaled by the same factor in both directions,
the ball resting on the surface. Time: median over chunks of 5 steps after a warm-up of 10 steps
(compilation and the first list build excluded). Memory per automaton: the growth of the
process's peak RSS from the previous size to this one, divided by the growth of N (the fixed
part, Python, Taichi and the compiler's peak, cancels).
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import resource
import sys
import time

import numpy as np

from taichi_adhesion.studies.worker import answer, launch as launch_worker


def worker(columns: int, rows: int, steps: int, threads: int | None, arch: str = "cpu") -> dict:
    import taichi as ti
    import taichi_adhesion as ta
    ta.runtime.init(arch=arch, threads=threads)
    p = ta.ModelParams().replace(slab={"columns": columns, "rows": rows})
    sim = ta.Simulation(p)
    x = sim.positions
    sim.set_ball((x[:, 0].mean(), x[:, 1].max() + p.ball.R + 0.5))
    sim.drive(load=25.0, vertical=True)
    sim.step(10)
    samples = []
    for _ in range(max(1, steps // 5)):
        t0 = time.perf_counter()
        sim.step(5)
        ti.sync()
        samples.append((time.perf_counter() - t0) / 5)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"n": sim.n, "ms_per_step": 1e3 * float(np.median(samples)), "rss": rss,
            "neighbours": float(sim.grid.nbr_count.to_numpy().mean())}


def launch(columns: int, rows: int, steps: int, threads: int) -> dict:
    return launch_worker([sys.executable, __file__], [columns, rows, steps, threads])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[8000, 32000, 128000, 512000])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        answer(worker, args.worker)
        return
    print(f"# {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores, arch x64, f64, "
          f"{args.threads} threads, default model (PM h = 2, dissipation cut 6), dt = 0.02; "
          f"command: python scripts/bench_scaling.py {' '.join(sys.argv[1:])}\n")
    print("| N | columns × rows | neighbours per automaton | ms/step | ns per automaton-step | "
          "relative to the smallest | memory per automaton [kB] |")
    print("|---|---|---|---|---|---|---|")
    first, previous = None, None
    for n in args.sizes:
        k = (n / 8000) ** 0.5
        columns, rows = int(round(200 * k)), int(round(40 * k))
        r = launch(columns, rows, args.steps, args.threads)
        per = 1e6 * r["ms_per_step"] / r["n"]
        first = first or per
        mem = f"{(r['rss'] - previous['rss']) / (r['n'] - previous['n']) / 1024:.2f}" \
            if previous else "—"
        previous = r
        print(f"| {r['n']} | {columns} × {rows} | {r['neighbours']:.0f} | {r['ms_per_step']:.1f} | "
              f"{per:.0f} | {per / first:.2f} | {mem} |", flush=True)


if __name__ == "__main__":
    main()
