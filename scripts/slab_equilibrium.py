"""Minimise the default slab (no ball) for several bond stiffnesses and print a table.

    python scripts/slab_equilibrium.py [--k0 1,10,100] [--ftol 1e-3] [--max-steps 40000]

Prints, per K0, the FIRE steps, the residual max force, and the thickness and width of the
minimised slab against the lattice as built (docs/model.md quotes this table).
"""
from __future__ import annotations

import argparse
import datetime
import platform
import time

import numpy as np

import taichi_adhesion as ta
from taichi_adhesion.simulate.equilibrium import SLAB_TERMS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--k0", default="1,10,100", help="comma-separated bond stiffnesses")
    ap.add_argument("--ftol", type=float, default=1e-3, help="target max residual force")
    ap.add_argument("--max-steps", type=int, default=40000, help="FIRE step limit")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    ta.runtime.init(threads=args.threads)
    print(f"# {datetime.date.today()}, {platform.machine()} ({platform.processor() or 'cpu'}), "
          f"{args.threads} threads, f64, attraction = PM h = 2, ftol = {args.ftol:g}")
    print("| K0 | FIRE steps | converged | max force | thickness built → minimised | "
          "width built → minimised | wall s |")
    print("|---|---|---|---|---|---|---|")
    for k0 in (float(k) for k in args.k0.split(",")):
        params = ta.ModelParams().replace(bonds={"K0": k0})
        sim = ta.Simulation(params)
        sim.set_terms(SLAB_TERMS)
        x0 = sim.positions
        t0 = time.time()
        res = sim.minimise(ftol=args.ftol, max_steps=args.max_steps)
        x = sim.positions
        th0, th = np.ptp(x0[:, 1]), np.ptp(x[:, 1])
        w0, w = np.ptp(x0[:, 0]), np.ptp(x[:, 0])
        print(f"| {k0:g} | {res.steps} | {'yes' if res.converged else 'no'} | {res.max_force:.2g} | "
              f"{th0:.1f} → {th:.1f} ({100 * (th / th0 - 1):+.0f} %) | "
              f"{w0:.1f} → {w:.1f} ({100 * (w / w0 - 1):+.0f} %) | {time.time() - t0:.0f} |", flush=True)


if __name__ == "__main__":
    main()
