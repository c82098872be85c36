"""docs/kinetics_checks.md: Bell kinetics in the engine against its closed forms, with numbers.

    python scripts/kinetics_report.py [--out docs/kinetics_checks.md]

The protocols are studies/kinetics.py's (independent heavy tethers), the laws
analysis/bond_kinetics.py's; tests/test_kinetics.py asserts the same checks at fewer points.
About 1 min on one core.
"""
from __future__ import annotations

import argparse
import datetime
import math
import platform
from pathlib import Path

import numpy as np

from taichi_adhesion.analysis import bond_kinetics as bk
from taichi_adhesion.studies.kinetics import (EVERYWHERE, censored_mean_lifetime,
                                              dragged_friction, independent_bonds, lifetimes)

K, K_OFF, F_BETA, DT = 3.0, 0.05, 0.5, 0.02
SEEDS = (1, 2, 3)
RATES = (0.25, 0.79, 2.5, 7.9, 25.0)
SPEEDS = (0.05, 0.1, 0.2, 0.45, 0.72, 1.4, 2.68, 5.0, 10.0)
K_ON = 2.0


def pooled(make, steps: int) -> np.ndarray:
    """The lifetimes of the seeds' bonds, made by ``make(seed)``, pooled."""
    out = []
    for seed in SEEDS:
        with make(seed) as sim:
            out.append(lifetimes(sim, steps))
    return np.concatenate(out)


def constant_force() -> list[str]:
    rows = ["| f | bonds | KS: law (f_β) | f_β × 1.2 | force ignored | limit (0.1 %) | mean "
            "lifetime | discrete law | continuum e^(−f/f_β)/k_off |", "|---|---|---|---|---|---|---|---|---|"]
    for f in (0.0, 0.5, 1.0):
        k = K_OFF * math.exp(f / F_BETA)
        steps = int(math.ceil(4.6 / (k * DT)))   # survival 1 % at the end

        def make(seed, f=f):
            return independent_bonds(seed, DT, force=f, k_off=K_OFF, f_beta=F_BETA, k=K)
        life = pooled(make, steps)
        forces = np.full(steps, f)
        mean = censored_mean_lifetime(life, steps, k, DT)
        ks = [bk.lifetime_ks(life, forces, K_OFF, b, DT) for b in (F_BETA, 1.2 * F_BETA, 1e9)]
        rows.append(f"| {f:g} | {len(life)} | {ks[0]:.4f} | {ks[1]:.4f} | {ks[2]:.4f} | "
                    f"{1.95 / math.sqrt(len(life)):.4f} | {mean:.3f} ± {1 / (k * math.sqrt(len(life))):.3f} | "
                    f"{bk.mean_lifetime(f, K_OFF, F_BETA, DT):.3f} | {bk.mean_lifetime(f, K_OFF, F_BETA):.3f} |")
    return rows


def bound_fraction() -> list[str]:
    rows = ["| k_on | k_off | bound fraction (3 seeds) | discrete p_on/(p_on + p_off) | "
            "k_on/(k_on + k_off) |", "|---|---|---|---|---|"]
    for k_on, k_off in ((1.0, 0.5), (2.0, 0.05), (0.2, 0.2)):
        got = []
        for seed in SEEDS:
            with independent_bonds(seed, DT, k_on=k_on, k_off=k_off, f_beta=F_BETA,
                                   dR_crit=EVERYWHERE) as sim:
                sim.step(int(5 / ((k_on + k_off) * DT)))
                samples = []
                for _ in range(50):
                    sim.step(10)
                    samples.append(sim.n_attached / sim.n)
                got.append(np.mean(samples))
        rows.append(f"| {k_on:g} | {k_off:g} | {np.mean(got):.4f} ± {np.std(got, ddof=1):.4f} | "
                    f"{bk.bound_fraction(k_on, k_off, DT):.4f} | {bk.bound_fraction(k_on, k_off):.4f} |")
    return rows


def ramps() -> tuple[list[str], float, float]:
    rows = ["| r | r/(k_off·f_β) | KS: law | f_β × 1.2 | limit | mode (kernel 0.4 f_β) | the law's, "
            "same kernel | continuum f_β·ln(r/(k_off·f_β)) | mean force | the law's mean |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    modes, means = [], []
    for r in RATES:
        dt, steps = 0.01 / r, 560
        forces = 0.01 * np.arange(1, steps + 1)

        def make(seed, dt=dt, r=r):
            sim = independent_bonds(seed, dt, k_off=K_OFF, f_beta=F_BETA, k=K)
            sim.drive(vx=r / K)
            return sim
        life = pooled(make, steps)
        pmf, _ = bk.discrete_rupture(forces, K_OFF, F_BETA, dt)
        ks = [bk.lifetime_ks(life, forces, K_OFF, b, dt) for b in (F_BETA, 1.2 * F_BETA)]
        modes.append(bk.kernel_mode(0.01 * life, 0.4 * F_BETA))
        means.append(float(np.mean(0.01 * life)))
        rows.append(f"| {r:g} | {r / (K_OFF * F_BETA):g} | {ks[0]:.4f} | {ks[1]:.4f} | "
                    f"{1.95 / math.sqrt(len(life)):.4f} | {modes[-1]:.3f} | "
                    f"{bk.kernel_mode(forces, 0.4 * F_BETA, pmf):.3f} | "
                    f"{bk.rupture_mode(K_OFF, F_BETA, r):.3f} | {means[-1]:.4f} | "
                    f"{float(forces @ pmf):.4f} |")
    logs = np.log(RATES)
    return rows, float(np.polyfit(logs, modes, 1)[0]), float(np.polyfit(logs, means, 1)[0])


def continuum_gap() -> list[str]:
    rows = ["| r·dt / f_β | sup |CDF_discrete − CDF_continuum| (r = 2.5) |", "|---|---|"]
    r = 2.5
    for step in (0.08, 0.04, 0.02, 0.01, 0.005):
        dt = step * F_BETA / r
        forces = r * dt * np.arange(1, int(6.0 / (r * dt)) + 1)
        gap = np.max(np.abs(bk.rupture_cdf(forces, K_OFF, F_BETA, dt)
                            - bk.rupture_probability(forces, K_OFF, F_BETA, r)))
        rows.append(f"| {step:g} | {gap:.2e} |")
    return rows


def dragged() -> list[str]:
    rows = ["| V | engine: friction per site | bound fraction | discrete mean field | "
            "(engine − mean field)/se | Monte Carlo (NumPy) | continuum mean field |",
            "|---|---|---|---|---|---|---|"]
    for v in SPEEDS:
        mf = bk.mean_field(v, K, K_ON, K_OFF, F_BETA, dt=DT)
        skip = int(5 * (mf.lifetime + 1 / K_ON) / DT)
        got, se, bound = dragged_friction(v, SEEDS[0], DT, skip=skip, steps=700, k_on=K_ON,
                                          k_off=K_OFF, f_beta=F_BETA, k=K)
        mc = bk.monte_carlo(v, K, K_ON, K_OFF, F_BETA, DT, sites=4000, steps=skip + 2000,
                            seed=11, skip=skip)
        rows.append(f"| {v:g} | {got:.4f} ± {se:.4f} | {bound:.4f} | {mf.friction:.4f} | "
                    f"{(got - mf.friction) / se:+.1f} | {mc.friction:.4f} ± {mc.friction_error:.4f} | "
                    f"{bk.mean_field(v, K, K_ON, K_OFF, F_BETA).friction:.4f} |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("docs/kinetics_checks.md"))
    args = ap.parse_args()
    ramp_rows, mode_slope, mean_slope = ramps()
    v_star, f_star = bk.friction_maximum(K, K_ON, K_OFF, F_BETA, dt=DT)
    text = [
        "# Bell kinetics against its closed forms", "",
        f"Generated by `python scripts/kinetics_report.py` on {datetime.date.today()}, "
        f"{platform.machine()}, f64, one thread: edit the script, not this file. The engine's rule "
        "(engine/adhesion.py) on independent tethers of a slab of 3400 heavy automata per seed "
        f"(studies/kinetics.py), seeds {', '.join(map(str, SEEDS))}; k = {K:g}, k_off = {K_OFF:g}, "
        f"f_β = {F_BETA:g}; the laws are analysis/bond_kinetics.py's. A KS distance below the "
        "limit 1.95/√N accepts the law at the 0.1 % level (conservative for a discrete law).", "",
        f"## Survival at constant force (dt = {DT:g}, k_on = 0)", "",
        "The lifetime in steps against the discrete law P(lifetime > n) = exp(−n·k·dt), "
        "k = k_off·e^(f/f_β), exact at any dt, and two twins that must be rejected; the mean "
        "lifetime (± its standard error) against the discrete law's dt/(1 − e^(−k·dt)) and the "
        "continuum's 1/k.", "", *constant_force(), "",
        f"## The bound fraction at rest (dt = {DT:g}, every automaton in the belt)", "",
        "The mean over 500 steps after 5 relaxation times, ± the spread over the seeds.", "",
        *bound_fraction(), "",
        "## Rupture under a force ramp (k_on = 0; r·dt = 0.01 = 0.02 f_β)", "",
        "Each bond's force grows by r·dt per step (the ball pulled at r/k). Over the two decades "
        f"from r = 10 to 1000 k_off·f_β the kernel modes grow by {mode_slope:.4f} per unit of "
        f"ln r and the mean forces by {mean_slope:.4f} (Bell–Evans: f_β = {F_BETA:g}; the mean "
        "is f_β·(ln(r/(k_off·f_β)) − γ) for r ≫ k_off·f_β, so its slope tends to f_β too, but "
        "at r = 10 k_off·f_β it still lies below that asymptote). At f = 0 the twins are the "
        "law itself: no force to get wrong.", "",
        *ramp_rows, "",
        "## The continuous law as dt shrinks", "",
        "The discrete law's CDF at its checks against the continuous 1 − exp[a(1 − e^(f/f_β))], "
        "a = k_off·f_β/r: the gap halves with the step.", "", *continuum_gap(), "",
        f"## Dragged bonds: the engine against the mean field (k_on = {K_ON:g}, dt = {DT:g})", "",
        "Bonds captured from a belt holding every automaton, the ball pulled at V over them: "
        "the friction per site (± its standard error over the 3400 independent sites, seed 1) "
        "against the discrete mean field (the same renewal process, exact in the step), a "
        "NumPy Monte Carlo of 4000 sites (seed 11, ± its standard error) and the continuum. "
        f"The discrete mean field's maximum: V* = {v_star:.3f}, F* = {f_star:.4f}.", "",
        *dragged(), ""]
    args.out.write_text("\n".join(text))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
