"""The force kernel of an earlier commit against the working tree's, in one process.

    python benchmarks/ab_forces.py [COMMIT] [--threads 2] [--workload full|short] [--rounds 15]

Loads ``taichi_adhesion/engine/forces.py`` as it was at COMMIT (default HEAD) beside the
working tree's, builds both on one Simulation's state (the N = 8000 slab of lammps_compare.py
with random velocities of RMS 0.05, so the dissipation has work), and times
``Forces.evaluate`` (forces only, no ball Jacobian), 20 calls per round, the two alternated over
the rounds; prints the medians (ms), their ratio and the largest force difference relative to
the largest force. Only for commits whose forces.py still fits the rest of the engine.
"""
from __future__ import annotations

import argparse
import datetime
import importlib.util
import inspect
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def forces_at(commit: str):
    """The Forces class of engine/forces.py at commit, imported inside taichi_adhesion.engine."""
    src = subprocess.run(["git", "show", f"{commit}:taichi_adhesion/engine/forces.py"], cwd=ROOT,
                         check=True, capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / "forces.py"
    path.write_text(src)
    name = f"taichi_adhesion.engine._forces_{commit.replace('~', '_').replace('^', '_')}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module.Forces


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commit", nargs="?", default="HEAD")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--workload", choices=["full", "short"], default="full")
    ap.add_argument("--rounds", type=int, default=15)
    args = ap.parse_args()
    import taichi as ti
    import taichi_adhesion as ta
    from step_profile import workload  # this script's directory is on sys.path
    from lammps_compare import slab
    from taichi_adhesion.engine.arena import Arena

    ta.runtime.init(threads=args.threads)
    groups, terms = workload(args.workload)
    params = ta.ModelParams().replace(**groups)
    sim = ta.Simulation(params, lattice=slab())
    if terms:
        sim.set_terms(terms)
    rng = np.random.default_rng(0)
    sim.set_state(sim.lattice.positions, 0.05 * rng.standard_normal((sim.n, 2)))
    old_forces = forces_at(args.commit)
    arena = Arena() if "arena" in inspect.signature(old_forces).parameters else None
    extra = {"arena": arena} if arena is not None else {}
    variants = {args.commit: old_forces(params, sim.state, sim.grid, params.numerics.skin,
                                        **extra),
                "working tree": sim.forces}
    if arena is not None:
        arena.finalize()
    mask = sim._mask
    times: dict[str, list[float]] = {k: [] for k in variants}
    forces: dict[str, np.ndarray] = {}
    for f in variants.values():
        f.evaluate(mask, False)  # compile
    for _ in range(args.rounds):
        for label, f in variants.items():
            ti.sync()
            t0 = time.perf_counter()
            for _ in range(20):
                f.evaluate(mask, False)
            ti.sync()
            times[label].append(1e3 * (time.perf_counter() - t0) / 20)
            forces[label] = sim.state.f.to_numpy()
    old, new = (float(np.median(t)) for t in times.values())
    a, b = forces.values()
    diff = np.abs(b - a).max() / np.abs(a).max()
    print(f"# {datetime.date.today()}, {platform.machine()}, {args.threads} threads, f64, "
          f"N = {sim.n}, workload {args.workload}, medians of {args.rounds} rounds of 20; "
          f"command: python benchmarks/ab_forces.py {args.commit} --threads {args.threads} "
          f"--workload {args.workload}")
    print(f"| force evaluation | {args.commit} | working tree | {args.commit} / working tree "
          f"| largest force difference |")
    print("|---|---|---|---|---|")
    print(f"| ms | {old:.3f} | {new:.3f} | {old / new:.2f} | {diff:.1e} |")


if __name__ == "__main__":
    main()
