"""How long a Simulation takes to build and take its first step (``ti.init`` excluded).

    python benchmarks/construction.py [--threads 2] [--columns 200 --rows 40] [--processes 2]
                                      [--cold]

Each of ``--processes`` fresh processes (run one after the other, so that from the second on
Taichi's disk cache is warm; ``--cold``: the first one starts on an empty cache folder, which
the later ones share) builds, in order: a Simulation of the default model (the first of
the process: it compiles, or loads from the disk cache), a second one of the same structure
while the first is alive (its own engine: compiled again), a third after the first is
closed (the pool lends it the first's engine, engine/pool.py), and two after the third is
closed with other parameter values: a calibration trial's (the adhesion rule's k, f_crit,
f_shear, rest and the bonds' K0) and a study point's (the ball's radius and mobility, the
dissipation). Each build is timed through its first step and ``ti.sync()``. Prints one table
row per process, then where the last process's first build spent its time: per kernel,
Taichi's Python frontend (the AST transform, run in every process) and the first launch (LLVM
compilation, or the load from the disk cache).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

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
n = third.n
third.close()
base = p
p = base.replace(adhesion={"k": 2.5, "f_crit": 4.0, "f_shear": 0.2, "rest": -0.3},
                 bonds={"K0": 12.0})
trial, t_trial = build()
trial.close()
p = base.replace(ball={"R": 25.0, "gamma": 0.12}, dissipation={"eta": 0.3})
point, t_point = build()
print(json.dumps({"n": n, "first": t_first, "alive": t_alive, "reused": t_reused,
                  "trial": t_trial, "point": t_point, "spent": spent.most_common()}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--columns", type=int, default=200)
    ap.add_argument("--rows", type=int, default=40)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--cold", action="store_true",
                    help="start the first process on an empty Taichi cache folder")
    args = ap.parse_args()
    env = dict(os.environ)
    if args.cold:
        env["TI_OFFLINE_CACHE_FILE_PATH"] = tempfile.mkdtemp(prefix="ticache-")
    print("| process | N | first (compiles or loads the disk cache) | second, first alive | "
          "third, first closed (pooled engine) | other values: a calibration trial | "
          "other values: a study point |")
    print("|---|---|---|---|---|---|---|")
    for k in range(args.processes):
        out = subprocess.run([sys.executable, "-c", WORKER, str(args.threads), str(args.columns),
                              str(args.rows)], capture_output=True, text=True, check=True,
                             env=env)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"| {k + 1}{' (cold)' if args.cold and k == 0 else ''} | {r['n']} | "
              f"{r['first']:.3f} s | {r['alive']:.3f} s | {r['reused']:.3f} s | "
              f"{r['trial']:.3f} s | {r['point']:.3f} s |")
    frontend = sum(t for name, t in r["spent"] if name.startswith("frontend"))
    launch = sum(t for name, t in r["spent"] if name.startswith("launch"))
    print(f"\nprocess {args.processes}, first build: frontend {frontend:.3f} s, first launches "
          f"{launch:.3f} s; the largest:")
    for name, t in r["spent"][:8]:
        print(f"  {name:36s} {1e3 * t:7.1f} ms")


if __name__ == "__main__":
    main()
