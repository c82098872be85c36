"""Before/after timing of the engine at two (or more) commits, in one run.

    python benchmarks/ab_step.py COMMIT [COMMIT ...] [--rounds 3] [--threads 2]
    (WORKTREE stands for the working tree as it is, uncommitted changes included)

Each commit is checked out into a temporary git worktree; the rounds alternate between them
(A B A B ...) so that the machine's load drifts over all of them alike. A round is one fresh
process per commit that builds the default model (PM attraction, f64) on the cached minimised
slab, presses the ball in at P = 25 (300 steps), starts pulling at Vx = 1, and times: one
force evaluation (all terms, median of 20) and a step (median of 10 chunks of 20 steps).
Prints the medians over rounds and the ratios to the first commit.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

WORKER = r"""
import dataclasses, json, sys, time
import numpy as np
import taichi as ti
import taichi_adhesion as ta
from taichi_adhesion import terms as T
from taichi_adhesion.simulate.equilibrium import relaxed_slab
from taichi_adhesion.lattice import triangular
ta.runtime.init(threads=int(sys.argv[1]))
p = ta.ModelParams()
x0 = relaxed_slab(p, ftol=1e-3, verbose=False)
sim = ta.Simulation(p, lattice=dataclasses.replace(triangular(p.slab), positions=x0))
top = sim.lattice.top
sim.set_ball((x0[:, 0].min() + 0.25 * np.ptp(x0[:, 0]), x0[top, 1].mean() + p.ball.R + 0.5))
sim.drive(load=25.0, vertical=True)
sim.step(300)
sim.drive(load=25.0, vx=1.0, vertical=True)
sim.step(20)
mask = T.mask(sim.terms)
ev = []
for _ in range(20):
    t0 = time.perf_counter(); sim.forces.evaluate(mask); ti.sync(); ev.append(time.perf_counter() - t0)
st = []
for _ in range(10):
    t0 = time.perf_counter(); sim.step(20); ti.sync(); st.append((time.perf_counter() - t0) / 20)
print(json.dumps({"evaluate_ms": 1e3 * float(np.median(ev)), "step_ms": 1e3 * float(np.median(st))}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commits", nargs="+")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {}
        for c in args.commits:
            if c == "WORKTREE":
                trees[c] = ROOT
                continue
            path = Path(tmp) / c
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), c],
                           check=True, capture_output=True)
            trees[c] = path
        try:
            samples = {c: [] for c in args.commits}
            for r in range(args.rounds):
                for c, tree in trees.items():
                    env = dict(os.environ, PYTHONPATH=str(tree), TAICHI_ADHESION_LOG="error")
                    out = subprocess.run([sys.executable, "-c", WORKER, str(args.threads)], env=env,
                                         cwd=tmp, check=True, capture_output=True, text=True).stdout
                    samples[c].append(json.loads(out.strip().splitlines()[-1]))
                    print(f"round {r + 1} {c}: {samples[c][-1]}", file=sys.stderr, flush=True)
        finally:
            for tree in trees.values():
                if tree != ROOT:
                    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                                   capture_output=True)
    first = args.commits[0]
    med = {c: {k: float(np.median([s[k] for s in v])) for k in v[0]} for c, v in samples.items()}
    print(f"| commit | evaluate (ms) | step (ms) | step speed-up vs {first} |\n|---|---|---|---|")
    for c in args.commits:
        print(f"| {c} | {med[c]['evaluate_ms']:.2f} | {med[c]['step_ms']:.2f} | "
              f"{med[first]['step_ms'] / med[c]['step_ms']:.2f} |")


if __name__ == "__main__":
    main()
