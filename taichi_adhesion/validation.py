"""The paper's claims (Section 4, Figures 2–5, Videos S1–S3) as checks on run files.

Regimes 1–5 take the paper-scene runs of one preset, keyed by load (``evaluate``). Regime 6, the
fields of Figures 3–5, reads the run file each figure is drawn from in the preset's directory
(``FIELD_RUNS``; ``evaluate_fields``): the same estimators as the figures
(``figures.field_frame``) on a few snapshots of the figure's phase, put in the ball's frame
(``FieldSnapshot``, conventions in ``FIELD_CONVENTIONS``) and tested by region statistics: box
means, band profiles along x, a left/right mirror correlation, the maxima of a profile. Every check
returns a ``Claim`` with the measured numbers and pass/fail; tolerances are stated in each claim's
text.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from . import figures
from .h5md import Run, open_run
from .summary import summarise

GAMMA_TOL = 0.1   # detaching ball: dD/dt within 10 % of −γ·|P|
SETTLE_RATE = 0.05  # "settled": |dD_ind/dt| below this over the last 2 units of loading
TAU_SPREAD = 0.25   # one τ0: every Fx/A within ±25 % of their mean
STEADY = 0.2        # steady: |Fx| changes by less than 20 % over the final window

# Regime 6 (Figures 3–5): lengths in units of the ball radius R, fields in units of their RMS in view.
VIEW = 3.0          # the RMS unit is taken over the automata with |u| ≤ 3R (the figures' ±3R zoom)
BAND = 0.5          # the near-surface band: depth ≤ R/2 below the contact level
SIGNIFICANT = 0.1   # a region "has" a sign when its mean is at least 0.1 RMS in size
MIRROR = 0.5        # "roughly mirror-symmetric pair": antisymmetry correlation ≥ 0.5
PROMINENCE = 0.1    # a maximum of a profile stands out by ≥ 10 % of the profile's largest value
SNAPSHOTS = 5       # each field claim is tested on 5 snapshots and must hold in most of them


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
    """Every automated claim of regimes 1–5 on one preset's paper-scene runs."""
    return [check(runs) for check in CHECKS]


# ---------------------------------------------------------------- regime 6: Figures 3–5

FIELD_CONVENTIONS = (
    "Regime 6 reads the fields as the figures draw them (figures.field_frame: least-squares "
    "gradient over 1.6 lattice spacings, velocities in units of Vx) in the ball's frame: "
    "u = (x − X)/R along the pull (u > 0 in front of the ball, u < 0 behind it; the indent and "
    "lift scenes do not pull, there u > 0 is the right), h = (y − y_c)/R with y_c = min(Y − R, "
    "undeformed surface), the contact level; R from the run's parameters, the ball centre (X, Y) "
    "from its ball_position record at each snapshot. Vorticity ω = ∂vy/∂x − ∂vx/∂y with y up: "
    "ω > 0 counter-clockwise, ω < 0 clockwise; divergence ∇·v < 0 compression, > 0 extension. "
    f"Each field is in units of its RMS over the automata with |u| ≤ {VIEW:g} at that snapshot. "
    f"\"The band\" is the slab down to depth {BAND:g} R below y_c (h ≥ −{BAND:g}); a box or cell "
    "value is the mean over the automata in it. Each claim is tested on each of its "
    f"{SNAPSHOTS} snapshots and passes when it holds in more than half of them; the numbers "
    "listed are per snapshot, in time order."
)


@dataclass(frozen=True)
class FieldSnapshot:
    """One snapshot's fields in the ball's frame (``FIELD_CONVENTIONS``), each shape [N]: u, h in
    units of R, speed |v|/Vx, vorticity and divergence in units of Vx per length. A pull to −x
    is mirrored to +x: u = −(x − X)/R and ω changes sign (a mirror turns a clockwise vortex
    into a counter-clockwise one)."""

    u: np.ndarray
    h: np.ndarray
    speed: np.ndarray
    vorticity: np.ndarray
    divergence: np.ndarray


def in_ball_frame(frame: figures.FieldFrame, surface_y: float, direction: float = 1.0) -> FieldSnapshot:
    """``frame`` in the ball's frame; ``direction`` the sign of the pull (+1 without one)."""
    s = 1.0 if direction >= 0 else -1.0
    X, Y = frame.ball
    level = min(Y - frame.R, surface_y)
    return FieldSnapshot(u=s * (frame.positions[:, 0] - X) / frame.R,
                         h=(frame.positions[:, 1] - level) / frame.R, speed=frame.speed,
                         vorticity=s * frame.vorticity, divergence=frame.divergence)


def _normalised(snap: FieldSnapshot, name: str) -> np.ndarray:
    """The field in units of its RMS over |u| ≤ VIEW (NaN where the gradient is undefined)."""
    v = getattr(snap, name)
    inside = (np.abs(snap.u) <= VIEW) & np.isfinite(v)
    rms = float(np.sqrt(np.mean(v[inside] ** 2))) if np.any(inside) else 0.0
    return v / max(rms, 1e-300)


def _cell_means(points: np.ndarray, values: np.ndarray, edges: list[np.ndarray]) -> np.ndarray:
    """Mean of ``values`` over the points [n, d] in each cell of ``edges``; NaN in empty cells."""
    total, _ = np.histogramdd(points, edges, weights=values)
    count, _ = np.histogramdd(points, edges)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def profile(snap: FieldSnapshot, name: str, edges: np.ndarray, depth: float = BAND) -> np.ndarray:
    """Band profile along u: the field's mean (units of its RMS) over the automata with
    h ≥ −depth in each cell between ``edges`` (units of R); NaN in empty cells."""
    v = _normalised(snap, name)
    ok = (snap.h >= -depth) & np.isfinite(v)
    return _cell_means(snap.u[ok, None], v[ok], [np.asarray(edges, dtype=np.float64)])


def box_mean(snap: FieldSnapshot, name: str, u0: float, u1: float, depth: float = BAND) -> float:
    """The field's mean (units of its RMS) over the automata in u0 ≤ u < u1, h ≥ −depth."""
    return float(profile(snap, name, np.array([u0, u1]), depth)[0])


def mirror_correlation(snap: FieldSnapshot, name: str, half_width: float = 1.5,
                       cell: float = 0.125) -> float:
    """Antisymmetry of the field about the ball's axis: the field averaged in square cells of
    side ``cell`` over |u| ≤ half_width (all depths), correlated with its negated mirror image
    f̃(u, h) = −f(−u, h): Σ f·f̃ / Σ f² over the cells filled on both sides. +1: a vortex on one
    side and its mirror-image antivortex on the other (Fig. 4); −1: a mirror-symmetric field."""
    n = int(round(2 * half_width / cell))
    v = getattr(snap, name)
    ok = (np.abs(snap.u) <= half_width) & np.isfinite(v)
    h_edges = np.arange(snap.h[ok].min(), snap.h[ok].max() + cell, cell)
    m = _cell_means(np.stack([snap.u[ok], snap.h[ok]], axis=1), v[ok],
                    [np.linspace(-half_width, half_width, n + 1), h_edges])
    mirrored = -m[::-1]
    both = np.isfinite(m) & np.isfinite(mirrored)
    return float(np.sum(m[both] * mirrored[both]) / np.sum(m[both] ** 2))


def lobes(p: np.ndarray) -> tuple[float, float]:
    """The sizes of the strongest positive and of the strongest negative value of a profile
    (0 where it has none)."""
    return max(float(np.nanmax(p)), 0.0), max(-float(np.nanmin(p)), 0.0)


def maxima(p: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the interior local maxima of ``p`` whose prominence (height above the higher
    of the lowest points between it and a higher value, or the profile's end, on either side)
    is at least ``prominence``; NaN cells are skipped."""
    idx = np.flatnonzero(np.isfinite(p))
    q = p[idx]

    def base(side: np.ndarray, top: float) -> float:
        higher = np.flatnonzero(side > top)
        return float(side[:higher[0]].min()) if len(higher) else float(side.min())

    out = [i for i in range(1, len(q) - 1) if q[i] > q[i - 1] and q[i] >= q[i + 1]
           and q[i] - max(base(q[i - 1::-1], q[i]), base(q[i + 1:], q[i])) >= prominence]
    return idx[np.array(out, dtype=np.int64)]


Measure = tuple[dict[str, float | int], bool]
"""What a field statistic gives for one snapshot: named numbers (counts as int), and whether the
claim holds."""


def sliding_vortices(snap: FieldSnapshot) -> Measure:
    """Fig. 3: a clockwise vortex under the ball (band mean ω ≤ −SIGNIFICANT over |u| < 1/2)
    and a counter-clockwise one behind it (≥ +SIGNIFICANT over −3/2 < u < −1/2)."""
    under = box_mean(snap, "vorticity", -0.5, 0.5)
    behind = box_mean(snap, "vorticity", -1.5, -0.5)
    return {"ω under": under, "ω behind": behind}, under <= -SIGNIFICANT and behind >= SIGNIFICANT


def front_compression(snap: FieldSnapshot) -> Measure:
    """Fig. 3: compression in front of the ball (band mean ∇·v ≤ −SIGNIFICANT, 1/2 < u < 3/2)."""
    front = box_mean(snap, "divergence", 0.5, 1.5)
    return {"∇·v in front": front}, front <= -SIGNIFICANT


WAKE_EDGES = np.arange(-3.0, -0.5 + 1e-9, 0.25)
"""Fig. 3: cells of R/4 behind the ball, from u = −3 to −1/2."""


def wake_waves(snap: FieldSnapshot) -> Measure:
    """Fig. 3: extension and compression behind the ball: the band's ∇·v profile over
    WAKE_EDGES has a cell ≥ +SIGNIFICANT and a cell ≤ −SIGNIFICANT."""
    ext, comp = lobes(profile(snap, "divergence", WAKE_EDGES))
    return ({"strongest extension": ext, "strongest compression": -comp},
            min(ext, comp) >= SIGNIFICANT)


def indentation_pair(snap: FieldSnapshot) -> Measure:
    """Fig. 4: band mean ω left (−3/2 < u < −1/2) and right (1/2 < u < 3/2) of the ball of
    opposite signs, each at least SIGNIFICANT in size, and ``mirror_correlation`` ≥ MIRROR."""
    left = box_mean(snap, "vorticity", -1.5, -0.5)
    right = box_mean(snap, "vorticity", 0.5, 1.5)
    corr = mirror_correlation(snap, "vorticity")
    pair = left * right < 0 and min(abs(left), abs(right)) >= SIGNIFICANT
    return {"ω left": left, "ω right": right, "antisymmetry": corr}, pair and corr >= MIRROR


def indentation_compression(snap: FieldSnapshot) -> Measure:
    """Fig. 4: compression under the ball: mean ∇·v ≤ −SIGNIFICANT in the column |u| < 1/2
    through the slab's whole depth (its top R/2, the band, is reported too)."""
    column = box_mean(snap, "divergence", -0.5, 0.5, depth=np.inf)
    band = box_mean(snap, "divergence", -0.5, 0.5)
    return {"∇·v column": column, "∇·v top R/2": band}, column <= -SIGNIFICANT


SIDE_EDGES = np.arange(0.0, 2.0 + 1e-9, 0.25)
"""Fig. 5: cells of R/4 on one side of the ball, from its axis out to |u| = 2."""


def lift_pairs(snap: FieldSnapshot) -> Measure:
    """Fig. 5: on each side of the ball the band's ω profile over SIDE_EDGES (mirrored for the
    left) has a cell ≥ +SIGNIFICANT and a cell ≤ −SIGNIFICANT (a vortex and an antivortex)."""
    values, ok = {}, True
    for side, edges in (("left", -SIDE_EDGES[::-1]), ("right", SIDE_EDGES)):
        ccw, cw = lobes(profile(snap, "vorticity", edges))
        values.update({f"{side} ω max": ccw, f"{side} ω min": -cw})
        ok &= min(ccw, cw) >= SIGNIFICANT
    return values, ok


SPEED_EDGES = np.arange(-2.0, 2.0 + 1e-9, 0.125)
"""Fig. 5: cells of R/8 over |u| ≤ 2 for the |v| profile."""


def lift_speed_maxima(snap: FieldSnapshot) -> Measure:
    """Fig. 5: the band's |v| profile over SPEED_EDGES has ``maxima`` (prominence PROMINENCE of
    its largest value) under the ball (|u| < 1/2) and on both sides (u ≤ −1/2 and u ≥ 1/2)."""
    p = profile(snap, "speed", SPEED_EDGES)
    centres = 0.5 * (SPEED_EDGES[1:] + SPEED_EDGES[:-1])
    peaks = centres[maxima(p, PROMINENCE * float(np.nanmax(p)))]
    found = {"maxima under": int(np.sum(np.abs(peaks) < 0.5)),
             "maxima left": int(np.sum(peaks <= -0.5)), "maxima right": int(np.sum(peaks >= 0.5))}
    return found, all(n > 0 for n in found.values())


@dataclass(frozen=True)
class FieldCheck:
    """One field claim of Figures 3–5: its text and the statistic that tests one snapshot."""

    figure: str
    claim: str
    measure: Callable[[FieldSnapshot], Measure]


def sliding_snapshots(run: Run) -> np.ndarray:
    """Fig. 3: the last SNAPSHOTS snapshots of the pull (the figure shows the last)."""
    return figures.snapshots_in(run, "pull")[-SNAPSHOTS:]


def loading_snapshots(run: Run) -> np.ndarray:
    """Figs. 4, 5: the fastest snapshot of the load phase (the one drawn) and its neighbours,
    SNAPSHOTS in all."""
    inside = figures.snapshots_in(run, "load")
    k = figures.fastest_snapshot_in(run, "load")
    return inside[np.abs(inside - k) <= SNAPSHOTS // 2]


def field_snapshots(run: Run, ks: np.ndarray) -> list[FieldSnapshot]:
    """Snapshots ``ks`` of ``run`` in the ball's frame, a pull to −x mirrored to +x."""
    surface = float(run.parameters["reference"]["surface_y"])
    direction = next((float(np.sign(p.vx)) for p in figures.phases(run)
                      if p.ball == "pull" and p.vx != 0.0), 1.0)
    return [in_ball_frame(figures.field_frame(run, int(k)), surface, direction) for k in ks]


FIELD_RUNS: dict[str, tuple[str, Callable[[Run], np.ndarray]]] = {
    "3": ("paper_P+25.h5", sliding_snapshots),
    "4": ("indent_P+100_snap20.h5", loading_snapshots),
    "5": ("lift_P-40_snap20.h5", loading_snapshots),
}
"""The run file each field figure is drawn from (scripts/make_figures.py) and its snapshots."""

_S = f"{SIGNIFICANT:g}"
FIELD_CHECKS = (
    FieldCheck("3", f"Fig. 3, P = 25 while pulling (the last {SNAPSHOTS} snapshots of the pull): "
               "a clockwise vortex almost under the ball and a counter-clockwise one behind it: "
               f"band mean ω ≤ −{_S} under the ball (|u| < 0.5) and ≥ +{_S} behind it "
               "(−1.5 < u < −0.5)", sliding_vortices),
    FieldCheck("3", f"Fig. 3: compression in front of the ball: band mean ∇·v ≤ −{_S} in front "
               "(0.5 < u < 1.5)", front_compression),
    FieldCheck("3", "Fig. 3: alternating extension and compression behind the ball: the band's "
               f"∇·v profile in R/4 cells over −3 < u < −0.5 has a cell ≥ +{_S} and one ≤ −{_S}",
               wake_waves),
    FieldCheck("4", "Fig. 4, P = 100 during indentation (the fastest snapshot of the load phase, "
               f"the one drawn, and its neighbours, {SNAPSHOTS} in all): a symmetric "
               "vortex/antivortex pair: band mean ω left (−1.5 < u < −0.5) and right "
               f"(0.5 < u < 1.5) of the ball of opposite signs, each at least {_S} in size, and "
               "the antisymmetry correlation of ω, Σ ω(u, h)·(−ω(−u, h)) / Σ ω² over R/8 cells "
               f"with |u| ≤ 1.5 at all depths, ≥ {MIRROR:g}", indentation_pair),
    FieldCheck("4", f"Fig. 4: compression under the ball: mean ∇·v ≤ −{_S} in the column under "
               "the ball (|u| < 0.5, the slab's whole depth)", indentation_compression),
    FieldCheck("5", "Fig. 5, P = −40 while lifting (snapshots chosen as for Fig. 4): a "
               "vortex–antivortex pair on each side of the ball: on each side the band's ω "
               f"profile in R/4 cells over 0 < |u| < 2 has a cell ≥ +{_S} and one ≤ −{_S}",
               lift_pairs),
    FieldCheck("5", "Fig. 5: three maxima of |v|, under the ball and on both sides: the band's "
               "|v| profile in R/8 cells over |u| < 2 has interior local maxima standing out by "
               f"≥ {PROMINENCE:.0%} of its largest value at |u| < 0.5, at u ≤ −0.5 and at "
               "u ≥ 0.5 (counts listed)", lift_speed_maxima),
)


def _number(v: float | int) -> str:
    return str(v) if isinstance(v, int) else f"{v:+.2f}"


def field_claim(check: FieldCheck, snaps: Sequence[FieldSnapshot], when: str) -> Claim:
    """``check`` on each snapshot: passes when it holds in more than half of them."""
    results = [check.measure(s) for s in snaps]
    held = sum(ok for _, ok in results)
    numbers = "; ".join(f"{name} " + ", ".join(_number(values[name]) for values, _ in results)
                        for name in results[0][0])
    return Claim(f"6 (Fig. {check.figure})", check.claim,
                 f"holds in {held} of {len(snaps)} snapshots ({when}); {numbers}",
                 2 * held > len(snaps))


def _times(run: Run, ks: np.ndarray) -> str:
    t = run.snapshots["position"].time[ks]
    return f"t = {t[0]:.4g}…{t[-1]:.4g}"


def evaluate_fields(directory: str | Path) -> list[Claim]:
    """Every regime-6 claim (Figures 3–5) on the run files in a preset's directory; a claim
    whose run file is missing or unusable says so and fails."""
    claims = []
    for fig, (name, select) in FIELD_RUNS.items():
        checks = [c for c in FIELD_CHECKS if c.figure == fig]
        try:
            run = open_run(Path(directory) / name)
            ks = select(run)
            snaps = field_snapshots(run, ks)
        except (OSError, ValueError, KeyError) as e:
            claims += [Claim(f"6 (Fig. {fig})", c.claim, f"not checked: {e}", False) for c in checks]
            continue
        claims += [field_claim(c, snaps, _times(run, ks)) for c in checks]
    return claims
