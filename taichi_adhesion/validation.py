"""The paper's claims (Section 4, Figure 2, Videos S1–S3) as checks on run files.

Each check takes the paper-scene runs of one preset, keyed by load, and returns a ``Claim``
with the measured numbers and pass/fail. Tolerances are stated in each claim's text. Figure 3–5
field claims (regime 6) are judged by eye on the figures and are not automated here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .h5md import Run
from .summary import summarise

GAMMA_TOL = 0.1   # detaching ball: dD/dt within 10 % of −γ·|P|
SETTLE_RATE = 0.05  # "settled": |dD_ind/dt| below this over the last 2 units of loading
TAU_SPREAD = 0.25   # one τ0: every Fx/A within ±25 % of their mean
STEADY = 0.2        # steady: |Fx| changes by less than 20 % over the final window


@dataclass(frozen=True)
class Claim:
    regime: str
    claim: str
    measured: str
    passed: bool


def _series(run: Run, name: str) -> tuple[np.ndarray, np.ndarray]:
    s = run.observables[name]
    return s.time, s.value


def _pull_start(run: Run) -> float:
    phases = run.parameters["scene"]["phases"]
    t = 0.0
    for key in sorted(phases):
        if phases[key]["name"] == "pull":
            return t
        t += float(phases[key]["duration"])
    raise KeyError("run has no pull phase")


def positive_loads(runs: dict[float, Run]) -> Claim:
    loads = sorted(p for p in runs if p >= 0)
    s = [summarise(runs[p]) for p in loads]
    D, A, F = [x.D_load for x in s], [x.A_slide for x in s], [abs(x.Fx_slide) for x in s]
    mono = all(np.all(np.diff(v) > 0) for v in (D, A, F))
    rates = [x.D_rate_load for x in s]
    settled = all(abs(r) < SETTLE_RATE for r in rates)
    return Claim("1", "P = 0…100: D_ind, A and |Fx| grow monotonically with P; the ball has settled "
                 f"(|dD/dt| < {SETTLE_RATE}) before the pull starts",
                 f"P = {loads}: D(t=12) = {np.round(D, 2).tolist()}, A = {np.round(A, 1).tolist()}, "
                 f"|Fx| = {np.round(F, 1).tolist()}; dD/dt at t = 12: {np.round(rates, 3).tolist()}",
                 mono and settled)


def saddle(runs: dict[float, Run], load: float = -10.0) -> Claim:
    s = summarise(runs[load])
    ok = abs(s.D_load) < 1.0 and s.A_load > 0
    return Claim("2", f"P = {load:g}: equilibrium indentation close to zero (|D| < 1), contact small "
                 "but non-zero", f"D(t=12) = {s.D_load:.2f}, A = {s.A_load:.0f}", ok)


def sliding_under_negative_load(runs: dict[float, Run], loads=(-10.0, -5.0),
                                reference: float = 25.0) -> Claim:
    parts, ok = [], True
    fx_ref = abs(summarise(runs[reference]).Fx_slide) if reference in runs else float("nan")
    for p in loads:
        t, A = _series(runs[p], "contact_length")
        _, Fz = _series(runs[p], "Fz")
        _, Fx = _series(runs[p], "Fx")
        pull = t >= _pull_start(runs[p])
        kept = bool(np.all(A[pull] > 0))
        fz = float(Fz[pull].mean())
        fx = float(np.abs(Fx[pull]).mean())
        small = 0 < fx < 0.5 * fx_ref
        ok &= kept and fz < 0 and small
        parts.append(f"P = {p:g}: contact kept through the pull: {'yes' if kept else 'no'}"
                     f" (min A = {A[pull].min():.0f}), mean Fz = {fz:.1f}, mean |Fx| = {fx:.1f}")
    return Claim("3", "P = −10, −5: contact kept while sliding, Fz < 0, friction small but non-zero "
                 f"(mean |Fx| < half of P = {reference:g}'s, {0.5 * fx_ref:.1f})", "; ".join(parts), ok)


def detachment(runs: dict[float, Run], loads=(-45.0, -50.0), gamma: float = 0.1) -> Claim:
    parts, ok = [], True
    for p in loads:
        s = summarise(runs[p])
        expected = -gamma * abs(p)
        rate_ok = abs(s.D_rate_slide - expected) < GAMMA_TOL * abs(expected)
        ok &= s.detached and rate_ok and abs(s.Fz_slide) < 1e-6
        parts.append(f"P = {p:g}: contact lost at t = {s.contact_lost_at:.1f}, dD/dt = "
                     f"{s.D_rate_slide:.3f} (−γ|P| = {expected:g}), final Fz = {s.Fz_slide:.2g}")
    return Claim("4", "P = −45, −50: the ball detaches, D_ind → −∞ linearly (rate within "
                 f"{GAMMA_TOL:.0%} of −γ|P|), A → 0, Fz → 0", "; ".join(parts), ok)


def shear_stress(runs: dict[float, Run], window: float = 10.0) -> Claim:
    loads = sorted(p for p in runs if p >= 0)
    tau, drift = [], []
    for p in loads:
        s = summarise(runs[p], window)
        tau.append(abs(s.Fx_slide) / s.A_slide if s.A_slide > 0 else float("nan"))
        t, fx = _series(runs[p], "Fx")
        last = t >= t[-1] - window
        slope = np.polyfit(t[last], np.abs(fx[last]), 1)[0]
        drift.append(abs(slope) * window / max(np.abs(fx[last]).mean(), 1e-12))
    tau = np.array(tau)
    mean = float(np.nanmean(tau))
    spread = float(np.nanmax(np.abs(tau / mean - 1)))
    steady = bool(np.all(np.array(drift) < STEADY))
    return Claim("5", f"steady sliding at P ≥ 0 (|Fx| changes < {STEADY:.0%} over the last "
                 f"{window:g} time units): Fx = τ0·A with one τ0 (every Fx/A within "
                 f"±{TAU_SPREAD:.0%} of the mean)",
                 f"Fx/A = {np.round(tau, 2).tolist()} at P = {loads}: τ0 = {mean:.2f}, spread "
                 f"±{spread:.0%}; change of |Fx| over the window: {np.round(drift, 2).tolist()}",
                 bool(spread <= TAU_SPREAD) and steady)


CHECKS = (positive_loads, saddle, sliding_under_negative_load, detachment, shear_stress)


def evaluate(runs: dict[float, Run]) -> list[Claim]:
    """Every automated claim on one preset's paper-scene runs."""
    return [check(runs) for check in CHECKS]
