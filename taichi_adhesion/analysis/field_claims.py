"""The field claims: regime 6, the fields of Figures 3–5. Each reads the run file its figure is
drawn from (``FIELD_RUNS``): the same estimators as the figures (``analysis.runs.field_frame``)
on a few snapshots of the figure's phase, put in the ball's frame (``FieldSnapshot``,
conventions in ``FIELD_CONVENTIONS``) and tested by region statistics: box means, band profiles
along x, a left/right mirror correlation, the prominence of a profile's maxima
(``FIELD_CHECKS``). Each threshold is calibrated on a null set of still runs (``NULL_RUNS``,
``null_threshold``); ``validation.evaluate_fields`` scores them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..io.h5md import Run
from . import runs as run_data
from .claims import Claim, Spec, complete_by_load

NULL_RUNS = {"hold_P+25.h5": "the ball at rest at P = 25", "still_P+0.h5": "no ball"}
"""The still runs of the field claims' null set (scene.hold at P = 25, scene.still)."""
NULL_FROM = 20.0    # their snapshots from this time on (the load held for 8 time units)
NULL_QUANTILE = 0.95  # a field threshold is raised to this quantile of its statistic on the null

# Regime 6 (Figures 3–5): lengths in units of the ball radius R, fields in units of their RMS in view.
VIEW = 3.0          # the RMS unit is taken over the automata with |u| ≤ 3R (the figures' ±3R zoom)
BAND = 0.5          # the near-surface band: depth ≤ R/2 below the contact level
SIGNIFICANT = 0.1   # a region "has" a sign when its mean is at least 0.1 RMS in size
MIRROR = 0.5        # "roughly mirror-symmetric pair": antisymmetry correlation ≥ 0.5
PROMINENCE = 0.1    # a maximum of a profile stands out by ≥ 10 % of the profile's largest value
SNAPSHOTS = 5       # each field claim is tested on 5 snapshots and must hold in most of them


FIELD_CONVENTIONS = (
    "Regime 6 reads the fields as the figures draw them (analysis.runs.field_frame: least-squares "
    "gradient over 1.6 lattice spacings, velocities in units of Vx) in the ball's frame: "
    "u = (x − X)/R along the pull (u > 0 in front of the ball, u < 0 behind it; the indent and "
    "lift scenes do not pull, there u > 0 is the right), h = (y − y_c)/R with y_c = min(Y − R, "
    "undeformed surface), the contact level; R from the run's parameters, the ball centre (X, Y) "
    "from its ball_position record at each snapshot. Vorticity ω = ∂vy/∂x − ∂vx/∂y with y up: "
    "ω > 0 counter-clockwise, ω < 0 clockwise; divergence ∇·v < 0 compression, > 0 extension. "
    f"Each field is in units of its RMS over the automata with |u| ≤ {VIEW:g} at that snapshot. "
    f"\"The band\" is the slab down to depth {BAND:g} R below y_c (h ≥ −{BAND:g}); a box or cell "
    "value is the mean over the automata in it. Each claim is tested on each of its "
    f"{SNAPSHOTS} snapshots and passes when it holds in more than half of them; its margin is "
    "the margin of the snapshot ranked just past half from the best (the weakest of a "
    "majority); the numbers listed are per snapshot, in time order. "
    f"The null set: the snapshots from t = {NULL_FROM:g} on of two still runs, the ball at rest "
    "at P = 25 (scene `hold`: the load held, no pull; it still rings, period ≈ 7, so its "
    "snapshots hold the breathing of an indentation) and no ball (scene `still`: the starting "
    "slab alone), in the same frame; each field claim's threshold (written below "
    f"as {SIGNIFICANT:g} RMS, or fig5_maxima's prominence {PROMINENCE:.0%}) is raised to the "
    f"{NULL_QUANTILE:.0%} quantile over the null set of the threshold at which the claim's test "
    "would just hold, where that is larger, before any run is scored; each claim reports its "
    "threshold and its null rate (the share of null snapshots on which its test holds at the "
    "written threshold). Without null runs the written thresholds stand and the claim says so."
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


def in_ball_frame(frame: run_data.FieldFrame, surface_y: float, direction: float = 1.0) -> FieldSnapshot:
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


def prominences(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The interior local maxima of ``p`` (indices) and their prominences: the height above the
    higher of the lowest points between it and a higher value, or the profile's end, on either
    side; NaN cells are skipped."""
    idx = np.flatnonzero(np.isfinite(p))
    q = p[idx]

    def base(side: np.ndarray, top: float) -> float:
        higher = np.flatnonzero(side > top)
        return float(side[:higher[0]].min()) if len(higher) else float(side.min())

    peaks = [i for i in range(1, len(q) - 1) if q[i] > q[i - 1] and q[i] >= q[i + 1]]
    prom = [q[i] - max(base(q[i - 1::-1], q[i]), base(q[i + 1:], q[i])) for i in peaks]
    return idx[np.array(peaks, dtype=np.int64)], np.array(prom, dtype=np.float64)


def maxima(p: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the interior local maxima of ``p`` whose prominence is at least ``prominence``."""
    idx, prom = prominences(p)
    return idx[prom >= prominence]


Measure = tuple[dict[str, float | int], float]
"""What a field statistic gives for one snapshot: named numbers (counts as int), and its margin
(> 0: the claim holds; the distance from its threshold in units of that threshold)."""


def _at_least(x: float, threshold: float) -> float:
    """x ≥ threshold > 0 as a margin in units of the threshold."""
    return (x - threshold) / threshold


def sliding_vortices(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 3: a clockwise vortex under the ball (band mean ω ≤ −SIGNIFICANT over |u| < 1/2)
    and a counter-clockwise one behind it (≥ +SIGNIFICANT over −3/2 < u < −1/2)."""
    under = box_mean(snap, "vorticity", -0.5, 0.5)
    behind = box_mean(snap, "vorticity", -1.5, -0.5)
    return ({"ω under": under, "ω behind": behind},
            min(_at_least(-under, significant), _at_least(behind, significant)))


def front_compression(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 3: compression in front of the ball (band mean ∇·v ≤ −SIGNIFICANT, 1/2 < u < 3/2)."""
    front = box_mean(snap, "divergence", 0.5, 1.5)
    return {"∇·v in front": front}, _at_least(-front, significant)


WAKE_EDGES = np.arange(-3.0, -0.5 + 1e-9, 0.25)
"""Fig. 3: cells of R/4 behind the ball, from u = −3 to −1/2."""


def wake_waves(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 3: extension and compression behind the ball: the band's ∇·v profile over
    WAKE_EDGES has a cell ≥ +SIGNIFICANT and a cell ≤ −SIGNIFICANT."""
    ext, comp = lobes(profile(snap, "divergence", WAKE_EDGES))
    return ({"strongest extension": ext, "strongest compression": -comp},
            _at_least(min(ext, comp), significant))


def indentation_pair(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 4: band mean ω left (−3/2 < u < −1/2) and right (1/2 < u < 3/2) of the ball of
    opposite signs, each at least SIGNIFICANT in size, and ``mirror_correlation`` ≥ MIRROR.
    Of the same sign, the weaker has to change sign and reach SIGNIFICANT: margin
    −(its size + SIGNIFICANT)/SIGNIFICANT."""
    left = box_mean(snap, "vorticity", -1.5, -0.5)
    right = box_mean(snap, "vorticity", 0.5, 1.5)
    corr = mirror_correlation(snap, "vorticity")
    weaker = min(abs(left), abs(right))
    pair = _at_least(weaker, significant) if left * right < 0 else -(weaker + significant) / significant
    return ({"ω left": left, "ω right": right, "antisymmetry": corr},
            min(pair, _at_least(corr, MIRROR)))


def indentation_compression(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 4: compression under the ball: mean ∇·v ≤ −SIGNIFICANT in the column |u| < 1/2
    through the slab's whole depth (its top R/2, the band, is reported too)."""
    column = box_mean(snap, "divergence", -0.5, 0.5, depth=np.inf)
    band = box_mean(snap, "divergence", -0.5, 0.5)
    return {"∇·v column": column, "∇·v top R/2": band}, _at_least(-column, significant)


SIDE_EDGES = np.arange(0.0, 2.0 + 1e-9, 0.25)
"""Fig. 5: cells of R/4 on one side of the ball, from its axis out to |u| = 2."""


def lift_pairs(snap: FieldSnapshot, significant: float = SIGNIFICANT) -> Measure:
    """Fig. 5: on each side of the ball the band's ω profile over SIDE_EDGES (mirrored for the
    left) has a cell ≥ +SIGNIFICANT and a cell ≤ −SIGNIFICANT (a vortex and an antivortex)."""
    values, margin = {}, math.inf
    for side, edges in (("left", -SIDE_EDGES[::-1]), ("right", SIDE_EDGES)):
        ccw, cw = lobes(profile(snap, "vorticity", edges))
        values.update({f"{side} ω max": ccw, f"{side} ω min": -cw})
        margin = min(margin, _at_least(min(ccw, cw), significant))
    return values, margin


SPEED_EDGES = np.arange(-2.0, 2.0 + 1e-9, 0.125)
"""Fig. 5: cells of R/8 over |u| ≤ 2 for the |v| profile."""


def lift_speed_maxima(snap: FieldSnapshot, prominence: float = PROMINENCE) -> Measure:
    """Fig. 5: the band's |v| profile over SPEED_EDGES has ``maxima`` (prominence PROMINENCE of
    its largest value) under the ball (|u| < 1/2) and on both sides (u ≤ −1/2 and u ≥ 1/2).
    Margin: the weakest region's most prominent maximum in units of that prominence (−1 where
    a region has no local maximum)."""
    p = profile(snap, "speed", SPEED_EDGES)
    centres = 0.5 * (SPEED_EDGES[1:] + SPEED_EDGES[:-1])
    threshold = prominence * float(np.nanmax(p))
    idx, prom = prominences(p)
    at = centres[idx]
    regions = {"under": np.abs(at) < 0.5, "left": at <= -0.5, "right": at >= 0.5}
    found = {f"maxima {k}": int(np.sum(inside & (prom >= threshold))) for k, inside in regions.items()}
    margin = min((_at_least(float(prom[inside].max()), threshold) if inside.any() else -1.0)
                 for inside in regions.values()) if threshold > 0 else -1.0
    return found, margin


@dataclass(frozen=True)
class FieldCheck:
    """One field claim of Figures 3–5: its spec and the statistic that tests one snapshot."""

    spec: Spec
    measure: Callable[[FieldSnapshot, float], Measure]
    default: float = SIGNIFICANT  # the written threshold (the null set may raise it)

    @property
    def figure(self) -> str:
        return self.spec.regime.removeprefix("6 (Fig. ").rstrip(")")


def sliding_snapshots(run: Run) -> np.ndarray:
    """Fig. 3: the last SNAPSHOTS snapshots of the pull (the figure shows the last)."""
    return run_data.snapshots_in(run, "pull")[-SNAPSHOTS:]


def loading_snapshots(run: Run) -> np.ndarray:
    """Fig. 4: the fastest snapshot of the load phase (the one drawn) and its neighbours,
    SNAPSHOTS in all."""
    inside = run_data.snapshots_in(run, "load")
    k = run_data.fastest_snapshot_in(run, "load")
    return inside[np.abs(inside - k) <= SNAPSHOTS // 2]


def lifting_snapshots(run: Run) -> np.ndarray:
    """Fig. 5: the snapshots of the load phase in which the ball still holds bonded automata
    (the lifting stage), the fastest of them (the one drawn) and its neighbours among them,
    SNAPSHOTS at most."""
    bonded = run_data.contact_snapshots_in(run, "load")
    k = run_data.fastest_snapshot_in(run, "load", in_contact=True)
    order = np.argsort(np.abs(bonded - k), kind="stable")
    return np.sort(bonded[order[:SNAPSHOTS]])


def field_snapshots(run: Run, ks: np.ndarray) -> list[FieldSnapshot]:
    """Snapshots ``ks`` of ``run`` in the ball's frame, a pull to −x mirrored to +x."""
    surface = float(run.parameters["reference"]["surface_y"])
    direction = next((float(np.sign(p.vx)) for p in run_data.phases(run)
                      if p.ball == "pull" and p.vx != 0.0), 1.0)
    return [in_ball_frame(run_data.field_frame(run, int(k)), surface, direction) for k in ks]


FIELD_RUNS: dict[str, tuple[str, Callable[[Run], np.ndarray]]] = {
    "3": ("paper_P+25.h5", sliding_snapshots),
    "4": ("indent_P+100_snap20.h5", loading_snapshots),
    "5": ("lift_P-40_snap20.h5", lifting_snapshots),
}
"""The run file each field figure is drawn from (scripts/make_runs.py) and its snapshots."""

_S = f"{SIGNIFICANT:g}"
_FIELD_UNIT = f"(statistic − threshold) / threshold (the threshold {_S} RMS"
_FIG3 = ("From the comparison with the subplot (a), one can see that two regions of the maximal "
         "absolute velocity correspond to the couple of the opposite vortices caused by the ball.",
         "The vortex rotates clockwise almost under its bottom, and the anti-vortex rotates "
         "counterclockwise behind it.")
_FIG3_WAVES = ("One can see that the compression mainly takes place in front of the moving ball, "
               "while successive extension and compression waves (partially caused by an effect "
               "of the adhesion) follow the ball behind it.",)
_FIG4 = ("One can see here a couple of the symmetric vortex and antivortex accompanied by the "
         "obvious compression under the ball leading to the extrusion of the material to its "
         "left and right sides.",)
FIG4_PAIR_SANITY = (
    "the indent scene is mirror-symmetric (the ball centred, pushed straight down), so ω, odd "
    "under the mirror, is antisymmetric about the ball's axis by construction and a push down "
    "gives its two opposite lobes: no parameter makes it fail (it passed at every confirmed "
    "point of both searches of docs/calibration_paper_rule*.md); it checks the simulation's "
    "and the frame's symmetry")
"""Why ``fig4_pair`` is a sanity check, not scored (docs/validation.md)."""
FIELD_CHECKS = (
    FieldCheck(Spec("fig3_vortices", "6 (Fig. 3)",
                    f"Fig. 3, P = 25 while pulling (the last {SNAPSHOTS} snapshots of the pull): "
                    "a clockwise vortex almost under the ball and a counter-clockwise one behind "
                    f"it: band mean ω ≤ −{_S} under the ball (|u| < 0.5) and ≥ +{_S} behind it "
                    "(−1.5 < u < −0.5)", f"{_FIELD_UNIT}), the weaker of the two", "model text",
                    _FIG3), sliding_vortices),
    FieldCheck(Spec("fig3_front", "6 (Fig. 3)", "Fig. 3: compression in front of the ball: band "
                    f"mean ∇·v ≤ −{_S} in front (0.5 < u < 1.5)", f"{_FIELD_UNIT})", "model text",
                    _FIG3_WAVES), front_compression),
    FieldCheck(Spec("fig3_wake", "6 (Fig. 3)", "Fig. 3: alternating extension and compression "
                    "behind the ball: the band's ∇·v profile in R/4 cells over −3 < u < −0.5 has "
                    f"a cell ≥ +{_S} and one ≤ −{_S}", f"{_FIELD_UNIT}), the weaker lobe",
                    "model text", _FIG3_WAVES), wake_waves),
    FieldCheck(Spec("fig4_pair", "6 (Fig. 4)", "Fig. 4, P = 100 during indentation (the fastest "
                    "snapshot of the load phase, the one drawn, and its neighbours, "
                    f"{SNAPSHOTS} in all): a symmetric vortex/antivortex pair: band mean ω left "
                    "(−1.5 < u < −0.5) and right (0.5 < u < 1.5) of the ball of opposite signs, "
                    f"each at least {_S} in size, and the antisymmetry correlation of ω, "
                    "Σ ω(u, h)·(−ω(−u, h)) / Σ ω² over R/8 cells with |u| ≤ 1.5 at all depths, "
                    f"≥ {MIRROR:g}", f"{_FIELD_UNIT}, the correlation's {MIRROR:g}), the weaker",
                    "model text", _FIG4, sanity=FIG4_PAIR_SANITY), indentation_pair),
    FieldCheck(Spec("fig4_compression", "6 (Fig. 4)", "Fig. 4: compression under the ball: mean "
                    f"∇·v ≤ −{_S} in the column under the ball (|u| < 0.5, the slab's whole "
                    "depth)", f"{_FIELD_UNIT})", "model text", _FIG4), indentation_compression),
    FieldCheck(Spec("fig5_pairs", "6 (Fig. 5)", "Fig. 5, P = −40 while lifting (the snapshots "
                    "of the load phase in which the ball still holds bonded automata: the "
                    f"fastest and its neighbours among them, {SNAPSHOTS} at most): a "
                    "vortex–antivortex pair on each side of the ball: on each "
                    f"side the band's ω profile in R/4 cells over 0 < |u| < 2 has a cell ≥ +{_S} "
                    f"and one ≤ −{_S}", f"{_FIELD_UNIT}), the weakest lobe", "model text",
                    ("On each side of the ball in subplot (b), one can see a couple of "
                     "vortex-antivortex pairs, caused here by a combination of compression of the "
                     "elastic foundation directly under the ball and its extension on both "
                     "sides.",)), lift_pairs),
    FieldCheck(Spec("fig5_maxima", "6 (Fig. 5)", "Fig. 5: three maxima of |v|, under the ball "
                    "and on both sides: the band's |v| profile in R/8 cells over |u| < 2 has "
                    f"interior local maxima standing out by ≥ {PROMINENCE:.0%} of its largest "
                    "value at |u| < 0.5, at u ≤ −0.5 and at u ≥ 0.5 (counts listed)",
                    f"(prominence − threshold) / threshold (the threshold {PROMINENCE:.0%} of the "
                    "profile's largest value) of the weakest region's most prominent maximum, −1 "
                    "where a region has none", "model text",
                    ("It has a maximum directly under the ball and two maximums on both its "
                     "sides.",)), lift_speed_maxima, PROMINENCE),
)


def _number(v: float | int) -> str:
    return str(v) if isinstance(v, int) else f"{v:+.2f}"


def field_claim(check: FieldCheck, snaps: Sequence[FieldSnapshot], when: str,
                threshold: float | None = None, null: str = "") -> Claim:
    """``check`` on each snapshot at ``threshold`` (default: the written one): passes when it
    holds in more than half of them; the margin is the (n//2 + 1)-th best snapshot's (> 0
    exactly when more than half hold). ``null``: what the null set said, reported."""
    at = check.default if threshold is None else threshold
    results = [check.measure(s, at) for s in snaps]
    margins = sorted((m for _, m in results), reverse=True)
    held = sum(m > 0 for m in margins)
    numbers = "; ".join(f"{name} " + ", ".join(_number(values[name]) for values, _ in results)
                        for name in results[0][0])
    return check.spec.result(f"holds in {held} of {len(snaps)} snapshots ({when}) at threshold "
                             f"{at:.3g}{null}; {numbers}", margins[len(margins) // 2])


def critical_threshold(check: FieldCheck, snap: FieldSnapshot) -> float:
    """The largest threshold at which ``check`` holds on ``snap`` (0 if it holds at none): its
    margin falls as the threshold grows, so bisection in [0, 100 × the written one]."""
    lo, hi = 0.0, 100.0 * check.default
    if check.measure(snap, hi)[1] > 0:
        return hi
    if check.measure(snap, 1e-6 * check.default)[1] <= 0:
        return 0.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if check.measure(snap, max(mid, 1e-12))[1] > 0 else (lo, mid)
    return lo


def null_threshold(check: FieldCheck, nulls: Sequence[FieldSnapshot]) -> tuple[float, float, float]:
    """(threshold, null rate at the written threshold, the null's NULL_QUANTILE quantile) over
    the null snapshots: the threshold is the larger of the written one and that quantile."""
    critical = np.array([critical_threshold(check, s) for s in nulls])
    quantile = float(np.quantile(critical, NULL_QUANTILE))
    return max(check.default, quantile), float(np.mean(critical > check.default)), quantile


def null_snapshots(directory: str | Path) -> tuple[list[FieldSnapshot], str]:
    """The null set (``FIELD_CONVENTIONS``): the snapshots from NULL_FROM on of the NULL_RUNS
    in ``directory``, and which runs gave them ('' and [] without them)."""
    snaps, used = [], []
    for name, what in NULL_RUNS.items():
        run = complete_by_load([Path(directory) / name])
        if not run:
            continue
        run = next(iter(run.values()))
        t = run.snapshots["position"].time
        snaps += field_snapshots(run, np.flatnonzero(t >= NULL_FROM - 1e-9))
        used.append(what)
    return snaps, " and ".join(used)


def snapshot_times(run: Run, ks: np.ndarray) -> str:
    t = run.snapshots["position"].time[ks]
    return f"t = {t[0]:.4g}…{t[-1]:.4g}"


