"""A speed study's points over seeds (docs/kinetics.md): each run's friction, contact length,
bonded automata and stick–slip regime over its last pull from ``slide_skip`` slid on, and
their mean and spread over the seeds of each (load, speed).
"""
from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from ..io.h5md import Run
from . import stickslip


@dataclass(frozen=True)
class Span:
    """One run's last pull from ``slide_skip`` slid on: the mean friction −sign(V)·Fx and its
    standard error (blocked), the mean contact length A and bonded automata, τ = F/A, the
    stick–slip analysis."""

    friction: float
    friction_se: float
    contact_length: float
    bonded: float
    tau: float
    stick_slip: stickslip.StickSlip


def _mean_over(series, t0: float, t1: float) -> float:
    inside = (series.time >= t0 - 1e-9) & (series.time <= t1 + 1e-9)
    return float(np.mean(series.value[inside])) if inside.any() else math.nan


def span(run: Run, slide_skip: float) -> Span:
    """The :class:`Span` of ``run`` (ValueError without a pull phase or enough records)."""
    span_ = stickslip.last_pull(run)
    if span_ is None:
        raise ValueError(f"{run.path}: the scene has no pull phase")
    t, friction, v, a = stickslip.friction_signal(run, slide_skip / abs(span_.vx))
    analysis = stickslip.analyse(t, friction, v, a)
    length = _mean_over(run.observables["contact_length"], t[0], t[-1])
    bonded = _mean_over(run.observables["n_attached"], t[0], t[-1])
    return Span(float(np.mean(friction)), stickslip.standard_error(friction), length, bonded,
                float(np.mean(friction)) / length if length > 0 else math.nan, analysis)


@dataclass(frozen=True)
class SpeedPoint:
    """A (load, speed) over its seeds: τ and the friction's mean and standard deviation over the
    seeds, the mean contact length and bonded automata, every seed's regime (in seed order),
    and the median stick–slip drop in bonds: over the seeds, the median drop over the mean
    force per bond F/bonded (≈ 1: single bonds letting go; ≫ 1: many at once; NaN: no drop)."""

    load: float
    speed: float
    seeds: tuple[int, ...]
    tau: float
    tau_sd: float
    friction: float
    friction_sd: float
    contact_length: float
    bonded: float
    regimes: tuple[str, ...]
    drop_bonds: float


def drop_bonds(s: Span) -> float:
    """The median stick–slip drop over the mean force per bond F/bonded (NaN: no drop or no
    bond)."""
    per_bond = s.friction / s.bonded if s.bonded > 0 else math.nan
    return s.stick_slip.drop_median / per_bond


def over_seeds(points: list[tuple[float, float, int, Span]]) -> list[SpeedPoint]:
    """(load, speed, seed, Span) tuples grouped by (load, speed), sorted by load then speed."""
    groups: dict[tuple[float, float], list[tuple[int, Span]]] = defaultdict(list)
    for load, speed, seed, s in points:
        groups[(load, speed)].append((seed, s))
    out = []
    for (load, speed), members in sorted(groups.items()):
        members.sort(key=lambda m: m[0])
        taus = np.array([s.tau for _, s in members])
        frictions = np.array([s.friction for _, s in members])
        sd = (lambda x: float(np.std(x, ddof=1)) if len(x) > 1 else math.nan)
        drops = np.array([drop_bonds(s) for _, s in members])
        out.append(SpeedPoint(load, speed, tuple(seed for seed, _ in members),
                              float(np.mean(taus)), sd(taus), float(np.mean(frictions)),
                              sd(frictions),
                              float(np.mean([s.contact_length for _, s in members])),
                              float(np.mean([s.bonded for _, s in members])),
                              tuple(s.stick_slip.classification for _, s in members),
                              float(np.nanmedian(drops)) if np.isfinite(drops).any()
                              else math.nan))
    return out


def shape(points: list[SpeedPoint]) -> tuple[float, float]:
    """(largest τ over the smallest, their difference over the largest spread over seeds of the
    two): the τ(V) shape of issue 35's preset (a ratio ≥ 1.2 and a difference ≥ 5 spreads)."""
    best = max(points, key=lambda p: p.tau)
    least = min(points, key=lambda p: p.tau)
    spread = max(best.tau_sd, least.tau_sd)
    return best.tau / least.tau, (best.tau - least.tau) / spread if spread > 0 else math.inf
