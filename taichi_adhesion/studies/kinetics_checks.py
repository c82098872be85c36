"""The checks of docs/kinetics_checks.md (scripts/kinetics_report.py writes it): Bell kinetics in
the engine (studies/kinetics.py's independent heavy tethers) against the closed forms of
analysis/bond_kinetics.py, each check a markdown table of its numbers."""
from __future__ import annotations

import math

import numpy as np

from taichi_adhesion.analysis import bond_kinetics as bk
from taichi_adhesion.studies.kinetics import (EVERYWHERE, censored_mean_lifetime,
                                              dragged_friction, independent_bonds, lifetimes)

K, K_OFF, F_BETA, DT = 3.0, 0.05, 0.5, 0.02
"""The tether's stiffness, the unbinding rate at rest, Bell's force scale and the step."""
SEEDS = (1, 2, 3)
RATES = (0.25, 0.79, 2.5, 7.9, 25.0)
"""The force ramps' rates r (force per unit time)."""
SPEEDS = (0.05, 0.1, 0.2, 0.45, 0.72, 1.4, 2.68, 5.0, 10.0)
"""The dragged bonds' speeds V."""
K_ON = 2.0
"""The binding rate of the dragged bonds."""


def pooled(make, steps: int) -> np.ndarray:
    """The lifetimes of the seeds' bonds, made by ``make(seed)``, pooled."""
    out = []
    for seed in SEEDS:
        with make(seed) as sim:
            out.append(lifetimes(sim, steps))
    return np.concatenate(out)


def constant_force() -> list[str]:
    """Survival at constant force: the lifetimes against the discrete law, two twins that must
    be rejected, and the mean lifetime against the discrete and continuum laws."""
    rows = ["| f | bonds | KS: law (f_β) | f_β × 1.2 | force ignored | limit (0.1 %) | mean "
            "lifetime | discrete law | continuum e^(−f/f_β)/k_off |",
            "|---|---|---|---|---|---|---|---|---|"]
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
                    f"{1.95 / math.sqrt(len(life)):.4f} | {mean:.3f} ± "
                    f"{1 / (k * math.sqrt(len(life))):.3f} | "
                    f"{bk.mean_lifetime(f, K_OFF, F_BETA, DT):.3f} | "
                    f"{bk.mean_lifetime(f, K_OFF, F_BETA):.3f} |")
    return rows


def bound_fraction() -> list[str]:
    """The bound fraction at rest against p_on/(p_on + p_off) and k_on/(k_on + k_off)."""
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
                    f"{bk.bound_fraction(k_on, k_off, DT):.4f} | "
                    f"{bk.bound_fraction(k_on, k_off):.4f} |")
    return rows


def ramps() -> tuple[list[str], float, float]:
    """Rupture under force ramps: the table, and the slopes of the kernel modes and of the
    mean forces against ln r."""
    rows = ["| r | r/(k_off·f_β) | KS: law | f_β × 1.2 | limit | mode (kernel 0.4 f_β) | "
            "the law's, "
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
    """The discrete law's CDF against the continuous one as the step shrinks (r = 2.5)."""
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
    """Dragged bonds: the engine's friction per site against the discrete mean field, a NumPy
    Monte Carlo and the continuum."""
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
                    f"{(got - mf.friction) / se:+.1f} | {mc.friction:.4f} ± "
                    f"{mc.friction_error:.4f} | "
                    f"{bk.mean_field(v, K, K_ON, K_OFF, F_BETA).friction:.4f} |")
    return rows
