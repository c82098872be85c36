"""Before/after timing of the engine at two (or more) commits, or of two (or more) parameter
sets in one process, in one run.

    python benchmarks/ab_step.py COMMIT [COMMIT ...] [--rounds 3] [--threads 2]
    (WORKTREE stands for the working tree as it is, uncommitted changes included)
    python benchmarks/ab_step.py --settings none: bell:adhesion.kinetics=bell [--preset sliding]

``--settings LABEL:KEY=VALUE,...``: each a parameter set (the preset's, with GROUP.FIELD
settings), all simulated in this one process (one engine each), pressed in as below and timed
in turn, chunk by chunk (A B A B ...: 2·rounds chunks of 20 steps each), so that the machine's
drift falls on every set alike; prints each set's median step, the ratio to the first set with
the spread of the per-round ratios, and the bonded automata.

``--in-process``: the commits' packages imported side by side into this one process (each
copied under a name of its own; the Taichi runtime initialised once and shared), each building
the default model as below, timed in turn chunk by chunk like ``--settings``: the fairest
comparison on a machine shared with other jobs.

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


def parameter_set(text: str, preset_name: str):
    """``LABEL:KEY=VALUE,...`` as (label, ModelParams)."""
    from taichi_adhesion.params import read_value
    from taichi_adhesion.presets import preset

    label, _, settings = text.partition(":")
    pairs = dict(item.split("=", 1) for item in settings.split(",") if item)
    return label, preset(preset_name).with_settings({k: read_value(v) for k, v in pairs.items()})


def pressed(package, p):
    """A Simulation of ``p`` from ``package`` (a taichi_adhesion, by any name) on its minimised
    slab, the ball pressed at P = 25 for 300 steps, then pulled at Vx = 1 for 20 (the worker's
    protocol)."""
    import dataclasses
    import importlib

    relaxed_slab = importlib.import_module(f"{package.__name__}.simulate.equilibrium").relaxed_slab
    triangular = importlib.import_module(f"{package.__name__}.lattice").triangular
    x0 = relaxed_slab(p, ftol=1e-3, verbose=False)
    sim = package.Simulation(p, lattice=dataclasses.replace(triangular(p.slab), positions=x0))
    sim.set_ball((x0[:, 0].min() + 0.25 * np.ptp(x0[:, 0]),
                  x0[sim.lattice.top, 1].mean() + p.ball.R + 0.5))
    sim.drive(load=25.0, vertical=True)
    sim.step(300)
    sim.drive(load=25.0, vx=1.0, vertical=True)
    sim.step(20)
    return sim


def in_turn(sims: dict, rounds: int, what: str) -> None:
    """Time 20-step chunks of each Simulation in turn, ``rounds`` times; print each one's median
    step, its ratio to the first with the spread of the rounds' ratios, and the bonded count."""
    import time

    import taichi as ti

    times = {label: [] for label in sims}
    bonded = {label: [] for label in sims}
    for _ in range(rounds):
        for label, sim in sims.items():
            t0 = time.perf_counter()
            sim.step(20)
            ti.sync()
            times[label].append((time.perf_counter() - t0) / 20)
            bonded[label].append(sim.n_attached)
    first = next(iter(sims))
    print(f"| {what} | step (ms) | ratio to {first} (± sd of the rounds' ratios) | bonded |\n"
          "|---|---|---|---|")
    for label in sims:
        ratio = np.array(times[label]) / np.array(times[first])
        print(f"| {label} | {1e3 * np.median(times[label]):.2f} | {np.median(ratio):.3f} ± "
              f"{np.std(ratio, ddof=1):.3f} | {np.mean(bonded[label]):.1f} |")


def compare_settings(sets: list[str], preset_name: str, rounds: int, threads: int) -> None:
    import taichi_adhesion as ta

    ta.runtime.init(threads=threads)
    sims = {}
    for text in sets:
        label, p = parameter_set(text, preset_name)
        sims[label] = pressed(ta, p)
    in_turn(sims, rounds, "set")


def compare_in_process(trees: dict[str, Path], tmp: str, rounds: int, threads: int) -> None:
    """The commits' packages side by side in this process (module docstring, --in-process)."""
    import dataclasses
    import importlib
    import shutil

    sims = {}
    shared = None
    for k, (commit, tree) in enumerate(trees.items()):
        name = f"ta_{k}"
        shutil.copytree(tree / "taichi_adhesion", Path(tmp) / "packages" / name)
        sys.path.insert(0, str(Path(tmp) / "packages"))
        ta = importlib.import_module(name)
        runtime = importlib.import_module(f"{name}.runtime")
        if shared is None:
            shared = runtime.init(threads=threads)
        else:  # one ti.init for all: the others' runtimes take the first's settings
            runtime._current = runtime.Runtime(**dataclasses.asdict(shared))
        sims[commit] = pressed(ta, ta.ModelParams())
    in_turn(sims, rounds, "commit")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commits", nargs="*")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--settings", nargs="+", metavar="LABEL:KEY=VALUE,...",
                    help="parameter sets timed in turn in this process (instead of commits)")
    ap.add_argument("--preset", default="sliding", help="the --settings' base preset")
    ap.add_argument("--in-process", action="store_true",
                    help="the commits side by side in this process, chunk by chunk")
    args = ap.parse_args()
    if args.settings:
        compare_settings(args.settings, args.preset, args.rounds, args.threads)
        return
    if not args.commits:
        ap.error("give COMMITs or --settings")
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
            if args.in_process:
                compare_in_process(trees, tmp, args.rounds, args.threads)
                return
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
