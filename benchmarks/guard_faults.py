"""How many steps after an injected fault the run's stability guard (simulate/stability.py)
trips (issue 36 item 5), for the guard of the tree it imports: run it in this tree and, with
PYTHONPATH pointing at a worktree of an older commit, in that one (docs/soak.md, "The guard
and the books").

    python benchmarks/guard_faults.py [--preset sliding] [--steps 2000] [--every 10]

A slab of 60 x 16 (the preset's other values), the ball pressed in at P = 25 and pulled at
Vx = 1; at step 400 one fault: ``force``, the total force on the free automaton with the largest
one scaled by 10 for the next step's opening half kick (a force no term booked); ``force100``,
the same by 100; ``nan``, a NaN in that automaton's velocity. The guard checks every
``--every`` steps, as a run's driver does (DEFAULT_GUARD_EVERY); printed: the steps from the
fault to the guard's first failure (or the engine's, for a position gone non-finite), and its
message, or "none" within ``--steps``.
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from taichi_adhesion import Simulation
from taichi_adhesion.engine.grid import GridEscape
from taichi_adhesion.presets import preset
from taichi_adhesion.simulate.observables import Reference, measure_members
from taichi_adhesion.simulate.stability import Guard, Unstable, dt_limit

FAULTS = {"force": 10.0, "force100": 100.0, "nan": np.nan}


def trial(name: str, fault: str, steps: int, every: int, at: int = 400) -> str:
    p = preset(name)
    p = dataclasses.replace(p, slab=dataclasses.replace(p.slab, columns=60, rows=16))
    with Simulation(p) as sim:
        x = sim.positions
        ref = Reference(float(x[sim.lattice.top, 1].mean()), p.slab.spacing, p.ball.R,
                        p.adhesion.dR_crit)
        sim.set_ball((x[:, 0].mean() - 15.0, x[:, 1].max() + p.ball.R - 0.5))
        sim.drive(load=25.0, vx=1.0, vertical=True)
        guard = Guard(sim.per, p.slab.mass, sim.dt, dt_limit(p))
        try:
            while sim.steps < at + steps:
                if sim.steps == at:
                    state = sim.state
                    f = state.f.to_numpy()
                    free = state.fixed.to_numpy() == 0
                    i = int(np.argmax(np.where(free, np.linalg.norm(f, axis=1), -1.0)))
                    if fault == "nan":
                        v = state.v.to_numpy()
                        v[i, 0] = np.nan
                        state.v.from_numpy(v)
                    else:
                        f[i] *= FAULTS[fault]
                        state.f.from_numpy(f)
                sim.step(every)
                guard.check(sim.steps, sim.time, measure_members(sim, ref, 1)[0], sim.terms, 1.0)
        except Unstable as e:
            return f"{sim.steps - at} steps: {e.diagnosis.detail}"
        except GridEscape as e:  # the engine's own check, at the neighbour list's update
            return (f"{sim.steps + 1 - at} steps, the engine's grid check: "
                    f"{str(e).split(' (increase')[0]}")
    return f"none within {steps} steps"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="sliding")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--every", type=int, default=10)
    args = ap.parse_args()
    for fault in FAULTS:
        print(f"| {args.preset} | {fault} | {trial(args.preset, fault, args.steps, args.every)} |",
              flush=True)


if __name__ == "__main__":
    main()
