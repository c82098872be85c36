"""How long a Simulation takes to build and take its first step (``ti.init`` excluded).

    python benchmarks/construction.py [--threads 2] [--columns 200 --rows 40] [--processes 2]

Each of ``--processes`` fresh processes (run one after the other, so that from the second on
Taichi's disk cache is warm) builds, in order: a Simulation of the default model (the first of
the process: it compiles, or loads from the disk cache), a second one of the same structure
while the first is alive (its own engine: compiled again), and a third after the first is
closed (the pool lends it the first's engine, engine/pool.py). Each build is timed through its
first step and ``ti.sync()``. Prints one table row per process, then where the last process's
first build spent its time: per kernel, Taichi's Python frontend (the AST transform, run in
every process) and the first launch (LLVM compilation, or the load from the disk cache).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys

WORKER = r"""
import collections, json, sys, time
import taichi as ti
from taichi.lang import kernel_impl
import taichi_adhesion as ta
threads, columns, rows = (int(v) for v in sys.argv[1:4])
ta.runtime.init(threads=threads)
p = ta.ModelParams().replace(slab={"columns": columns, "rows": rows})
spent = collections.Counter()

def timed(stage, method):
    def wrapper(self, *a, **k):
        t0 = time.perf_counter()
        try:
            return method(self, *a, **k)
        finally:
            spent[stage + " " + self.func.__name__] += time.perf_counter() - t0
    return wrapper

originals = kernel_impl.Kernel.materialize, kernel_impl.Kernel.launch_kernel
kernel_impl.Kernel.materialize = timed("frontend", originals[0])
kernel_impl.Kernel.launch_kernel = timed("launch", originals[1])

def build():
    t0 = time.perf_counter()
    sim = ta.Simulation(p)
    sim.step(1)
    ti.sync()
    return sim, time.perf_counter() - t0

first, t_first = build()
kernel_impl.Kernel.materialize, kernel_impl.Kernel.launch_kernel = originals
alive, t_alive = build()
first.close()
third, t_reused = build()
print(json.dumps({"n": third.n, "first": t_first, "alive": t_alive, "reused": t_reused,
                  "spent": spent.most_common()}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--columns", type=int, default=200)
    ap.add_argument("--rows", type=int, default=40)
    ap.add_argument("--processes", type=int, default=2)
    args = ap.parse_args()
    print("| process | N | first (compiles or loads the disk cache) | second, first alive | "
          "third, first closed (pooled engine) |")
    print("|---|---|---|---|---|")
    for k in range(args.processes):
        out = subprocess.run([sys.executable, "-c", WORKER, str(args.threads), str(args.columns),
                              str(args.rows)], capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"| {k + 1} | {r['n']} | {r['first']:.3f} s | {r['alive']:.3f} s | "
              f"{r['reused']:.3f} s |")
    frontend = sum(t for name, t in r["spent"] if name.startswith("frontend"))
    launch = sum(t for name, t in r["spent"] if name.startswith("launch"))
    print(f"\nprocess {args.processes}, first build: frontend {frontend:.3f} s, first launches "
          f"{launch:.3f} s; the largest:")
    for name, t in r["spent"][:8]:
        print(f"  {name:36s} {1e3 * t:7.1f} ms")


if __name__ == "__main__":
    main()
