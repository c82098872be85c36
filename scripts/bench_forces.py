"""Time one force evaluation per term and measure the attraction's error, at N = 8000.

    python scripts/bench_forces.py [--threads 2] [--repeats 20] [--precision f64]

Reference for the attraction: the engine's direct sum with no effective cutoff (rc = 1e4; the
direct kernel itself is held against the NumPy oracle in the tests). Errors are
‖F − F_ref‖ / ‖F_ref‖ over automata: RMS, and the worst automaton relative to the RMS force.
Configuration: the default slab minimised (PM, K0 = 1; cached), perturbed by 0.05.
All variants are timed in this one process, after a warm-up (compilation excluded).
"""
from __future__ import annotations

import argparse
import datetime
import platform
import time

import numpy as np
import taichi as ti

import taichi_adhesion as ta
from taichi_adhesion import terms as ta_terms
from taichi_adhesion.simulate.equilibrium import relaxed_slab


def timed(fn, repeats: int) -> float:
    """Median wall time of fn() in ms."""
    fn()
    ti.sync()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ti.sync()
        samples.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(samples))


def errors(f: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    e = np.linalg.norm(f - ref, axis=1)
    rms = np.sqrt((np.linalg.norm(ref, axis=1) ** 2).mean())
    return float(np.sqrt((e ** 2).mean()) / rms), float(e.max() / rms)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--precision", default="f64")
    args = ap.parse_args()
    rt = ta.runtime.init(threads=args.threads, precision=args.precision)
    base = ta.ModelParams()
    x = relaxed_slab(base)
    x = x + np.random.default_rng(0).uniform(-0.05, 0.05, x.shape)
    v = np.random.default_rng(1).normal(0, 0.1, x.shape)

    def sim_for(params):
        sim = ta.Simulation(params)
        sim.set_state(x, v)
        return sim

    print(f"# {datetime.date.today()}, {platform.machine()}, arch {rt.backend}, {args.precision}, "
          f"{args.threads} threads, N = {len(x)}, median of {args.repeats}")
    ref_sim = sim_for(base.replace(pair={"attraction": "direct", "attraction_cutoff": 1e4}))
    t_ref = timed(lambda: ref_sim.forces.evaluate(ta_terms.ATT), 2)
    f_ref = ref_sim.compute_forces(["attraction"])
    print("| attraction method | ms per evaluation (attraction only) | RMS error | max error |")
    print("|---|---|---|---|")
    print(f"| direct, uncut (reference) | {t_ref:.1f} | 0 | 0 |")
    variants = [("direct, rc = 20", {"attraction": "direct", "attraction_cutoff": 20.0}),
                ("direct, rc = 25", {"attraction": "direct", "attraction_cutoff": 25.0}),
                ("direct, rc = 30", {"attraction": "direct", "attraction_cutoff": 30.0}),
                ("PM, h = 2 (default)", {"attraction": "pm", "pm_spacing": 2.0}),
                ("PM, h = 1", {"attraction": "pm", "pm_spacing": 1.0})]
    for label, pair in variants:
        sim = sim_for(base.replace(pair=pair))
        t = timed(lambda: sim.forces.evaluate(ta_terms.ATT), args.repeats)
        rms, worst = errors(sim.compute_forces(["attraction"]), f_ref)
        print(f"| {label} | {t:.2f} | {rms:.2g} | {worst:.2g} |", flush=True)
    sim = sim_for(base)
    print()
    print("| terms (default model) | ms per evaluation |")
    print("|---|---|")
    T = ta_terms
    for label, mask in [("repulsion (rc = 3.5)", T.REP), ("dissipation (rc = 6)", T.DISS),
                        ("repulsion + dissipation (one neighbour loop)", T.REP | T.DISS),
                        ("bonds", T.BONDS), ("plate", T.PLATE),
                        ("ball (Eqs. 6, 7, tether)", T.BALL_REP | T.BALL_ADH | T.TETHER),
                        ("all (PM attraction)", T.mask(sim.terms))]:
        print(f"| {label} | {timed(lambda: sim.forces.evaluate(mask), args.repeats):.2f} |", flush=True)
    sim.step(5)
    n = 100
    t0 = time.perf_counter()
    sim.step(n)
    ti.sync()
    print(f"\nfull step (all terms, dt = {sim.dt:g}, {sim.grid.builds} list builds so far): "
          f"{1e3 * (time.perf_counter() - t0) / n:.2f} ms/step")


if __name__ == "__main__":
    main()
