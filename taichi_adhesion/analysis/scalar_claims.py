"""The scalar claims: regimes 1–5 of Section 4 and Figure 2, the far field of Fig. 3 and the
starting slab, each a ``Spec`` and a check on the paper-scene runs of one parameter set, keyed
by load (``CHECKS``; ``validation.evaluate`` runs them).

"Keeps contact" means below: an automaton in contact (``contact_length`` A > 0) at every record
of the pull; "keeps a bonded contact" (`hold`, `small_contact`, `levitation`, `carried`): at
least one automaton bonded (``n_attached`` ≥ 1) in ≥ 95 % of the pull's records — the capture
belt holds ~16 automata with no load at all, so A > 0 cannot fail; "detaches": no contact at
any record of the final window.
"""
from __future__ import annotations

import math
from typing import Callable, Iterable, Sequence

import numpy as np

from ..io.h5md import Run, read_checkpoint
from . import runs as run_data
from .claims import CLIP, Claim, Spec
from .summary import summarise

WINDOW = 10.0       # the final window of the summaries (time units)
SETTLE_RATE = 0.05  # "settled": |dD_ind/dt| below this over the last 2 units of loading
SETTLE_DEPTH = 0.05  # … and D(12) within 5 % of D_eq, D's peak-to-peak over t = 10–12 too
HOLD_LOADS = (0.0, 25.0, 50.0, 75.0, 100.0)  # the hold runs (scene.hold) that measure D_eq
SADDLE_DEPTH = 1.0  # P = −10: |D_ind| at the end of the load below this
SADDLE = (-15.0, -5.0)  # the zero-depth load P0 lies in this interval (the paper: ≈ −10)
LEVITATION_FRICTION = 0.25  # levitation: "very small": below a quarter of P = 25's (ours)
LEVITATION_LOADS = (-30.0, -20.0)  # run between the saddle (≈ −10) and detachment (−45)
NONZERO = 0.01      # "non-zero" friction: at least 1 % of P = 25's (ours)
STEADY = 0.1        # steady: mean |Fx| over the last window within 10 % of the window before
DRIFT = 0.2         # and the fitted change of |Fx| over the last window below 20 % of its mean
TAU_SPREAD = 0.25   # one τ0: every Fx/A within ±25 % of their mean
FAR_SPEED = 0.1     # far field at rest: mean |v| below 0.1 Vx …
FAR_DISTANCE = 1.5  # … farther than 1.5 R horizontally from the ball's centre, in the upper half
FAR_WINDOW = 10.0   # … in the snapshots of the last 10 time units of the pull
FAR_RATIO = 0.1     # … and at most 0.1 × the mean |v| of the band within 0.5 R of the contact
NEAR_BAND = 0.5     # that band: automata within 0.5 R of the ball's surface
BONDED = 0.95       # contact kept: at least one automaton bonded in ≥ 95 % of the pull's records
RAISED = 3.0        # hold: the surface next to the contact raised by ≥ 3× the far top row's RMS
CARRIED = 0.5       # carried: ≥ half of the capture belt bonded, moving at ≥ 0.5 Vx, and so the
#                     top row inside the contact
SLAB_SIZE = 0.15    # the starting slab's width and thickness within 15 % of the paper's
FLAT = 2.0          # its top row's height range over the middle 80 % within 2 lattice spacings
MIDDLE = 0.8
PAPER_SLAB = (200.0, 35.0)  # Lx, Ly (Section 3, last paragraph), for the 200 × 40 slab
SQRT3_2 = math.sqrt(3.0) / 2.0


# ------------------------------------------------------------------------------- helpers

def _series(run: Run, name: str) -> tuple[np.ndarray, np.ndarray]:
    s = run.observables[name]
    return s.time, s.value


def _phase(run: Run, name: str) -> run_data.PhaseSpan:
    """The run's phase called ``name`` ("pull": its first pulling phase)."""
    for p in run_data.phases(run):
        if p.name == name or (name == "pull" and p.ball == "pull"):
            return p
    raise KeyError(f"{run.path}: the scene has no {name} phase")


def _pull(run: Run) -> run_data.PhaseSpan:
    return _phase(run, "pull")


def _pull_mask(run: Run) -> np.ndarray:
    return run.observables["contact_length"].time >= _pull(run).start


def contact_margin(A: np.ndarray) -> float:
    """Contact at every record of ``A``: min A / mean A (in (0, 1]: how close the thinnest
    moment comes to losing it); else −(the fraction of records without contact), in [−1, 0)."""
    A = np.asarray(A, dtype=np.float64)
    if len(A) == 0:
        return math.nan
    lost = A <= 0
    return float(A.min() / A.mean()) if not lost.any() else -float(lost.mean())


def keeps_contact(run: Run) -> bool:
    """A > 0 at every record of the pull."""
    return contact_margin(run.observables["contact_length"].value[_pull_mask(run)]) > 0


def bonded_fraction(run: Run) -> float:
    """The fraction of the pull's records with at least one bonded automaton."""
    n = run.observables["n_attached"].value[_pull_mask(run)]
    return float(np.mean(np.asarray(n) >= 1)) if len(n) else math.nan


def bonded_margin(run: Run) -> float:
    """A bonded contact kept through the pull as a margin: (fraction − BONDED) / (1 − BONDED),
    +1 when bonded at every record, 0 at the threshold."""
    return (bonded_fraction(run) - BONDED) / (1.0 - BONDED)


def keeps_bonded(run: Run) -> bool:
    return bonded_margin(run) > 0


def band_margin(x: float, lo: float, hi: float) -> float:
    """lo < x < hi (0 < lo < hi) as a margin: the nearer edge's distance in units of that edge."""
    return min((x - lo) / lo, (hi - x) / hi)


def mean_abs_fx(run: Run, mask: np.ndarray | None = None) -> float:
    """Mean |Fx| over the records in ``mask`` (default: the pull)."""
    _, fx = _series(run, "Fx")
    return float(np.abs(fx[_pull_mask(run) if mask is None else mask]).mean())


def _loads(runs: dict[float, Run], wanted: Iterable[float]) -> tuple[list[float], list[float]]:
    """(present, missing) among ``wanted``."""
    wanted = list(wanted)
    return [p for p in wanted if p in runs], [p for p in wanted if p not in runs]


def _listed(loads: Iterable[float]) -> str:
    return ", ".join(f"{p:g}" for p in loads)


def _missing(missing: Sequence[float]) -> str:
    return f"; not run: P = {_listed(missing)}" if missing else ""


def _r(values: Iterable[float], digits: int = 2) -> list[float]:
    return [round(float(v), digits) for v in values]


# ------------------------------------------------------------------- regimes 1–5: specs

_FIG2_POSITIVE = ("The family of other curves represents ordinary friction regimes at a "
                  "monotonously growing normal load.")
_AREAS = ("The corresponding contact areas were equal to $A=6.1,17.1,33.66,51.71,70.85$ and "
          "$88.72 \\mathrm{~mm}^{2}$, respectively.")
_TAU0 = ("In this regime, the friction coefficient becomes meaningless, since the friction force "
         "$F_{x}$ is proportional to the contact area $F_{x}=\\tau_{0} A$, where the stress "
         "$\\tau_{0}$ is kept constant for all the indentation depths and contact areas.")
_STATIONARY = ("It was shown that, regardless of the indentation depth, in a stationary sliding "
               "mode, a regime is established in which constant tangential stresses are "
               "distributed throughout the entire contact area, which is a characteristic of the "
               "contact, and does not depend on external pressure.")
_SADDLE = ("As was expected, the value corresponding to this \"saddle point\" $P_{\\text {crit }} "
           "\\approx-10$ indentation depth is close to zero.")
_SADDLE_AREA = ("It is seen from the subplot (a) that it corresponds to a relatively small but "
                "nonzero contact area.")
_VIDEO_S3 = ("(c) Intermediate \"negative load\" $P=-5$ at which, despite the vertically pulling "
             "force, the ball and adhesive substrate attract one another and, as result, move "
             "along the deformed surface with some nonzero indentation.")
_NEGATIVE_FZ = ("Cian and light blue curves depict the regime wherein, due to the adhesion, the "
                "normal force must be negative to support static equilibrium indentation.")
_SMALL_AREA = ("It corresponds to a relatively small but nonzero asymptotic contact area at "
               "$t \\rightarrow \\infty$, shown by the curves of the same color in the subplot (a).")
_LEVITATION = ("It is interesting to note that, despite the levitation, up to this threshold "
               "$P \\leq\\left|P_{\\text {crit }}\\right|$, nonzero friction caused by the "
               "adhesion is conserved.", "It is very small, but it still exists.")

GROW = Spec(
    "grow", "1", "P ≥ 0: D_ind at the end of the load, and A and |Fx| (means over the last "
    f"{WINDOW:g} time units) grow with P", "the smallest step between neighbouring loads (of the "
    "three series) in units of that series' mean |step|: +1 even growth, 0 a flat step, −1 even "
    "decrease", "experiment", (_AREAS, _TAU0))
SETTLED = Spec(
    "settled", "1", f"P ≥ 0: the ball has settled before the pull starts: |dD_ind/dt| < "
    f"{SETTLE_RATE:g} over the last 2 time units of the load, and at the equilibrium "
    f"indentation: with D_eq the mean D_ind over the last 10 time units of a run that holds the "
    f"load to t = 40 with no pull (scene `hold`), |D(12) − D_eq| and D's peak-to-peak over the "
    f"last 2 time units of the load each ≤ {SETTLE_DEPTH:.0%} of |D_eq|",
    f"the smallest over the loads of 1 − max |dD/dt| / {SETTLE_RATE:g}, 1 − |D(12) − D_eq| / "
    f"({SETTLE_DEPTH:g}·|D_eq|) and 1 − peak-to-peak / ({SETTLE_DEPTH:g}·|D_eq|)",
    "model text", ("During this time, as was found in the previous numerical experiments, the "
                   "system practically stabilizes at the equilibrium indentation.",))
SADDLE_DEPTH_SPEC = Spec(
    "saddle_depth", "2", f"P = −10: D_ind at the end of the load close to zero (|D| < "
    f"{SADDLE_DEPTH:g}), contact non-zero at every record of the last 2 time units of the load",
    f"the smaller of 1 − |D|/{SADDLE_DEPTH:g} and the contact margin (min A / mean A when kept, "
    "−(fraction of records without contact) when not)", "model text", (_SADDLE, _SADDLE_AREA))
SADDLE_SPEC = Spec(
    "saddle", "2", f"the zero-depth load P0 (D_ind at the end of the load = 0, linearly "
    f"interpolated between the loads run) lies in [{SADDLE[0]:g}, {SADDLE[1]:g}]",
    f"1 − |P0 − {0.5 * sum(SADDLE):g}| / {0.5 * (SADDLE[1] - SADDLE[0]):g} (the interval's "
    "half-width)", "model text",
    ("In addition, one can notice a qualitative change in the behavior in the vicinity of a "
     "\"saddle point\" $P_{\\text {crit }} \\approx-10$ in the parametric space where the standard "
     "friction regime with a relatively deep indentation under a sufficiently strong positive "
     "normal load changes into \"levitation\" or even to detachment regimes.", _SADDLE))
HOLD = Spec(
    "hold", "3", f"P = −10, −5: a bonded contact kept through the whole pull (≥ 1 automaton "
    f"bonded in ≥ {BONDED:.0%} of its records), and the ball moving along a deformed surface: "
    f"in each snapshot of the last {FAR_WINDOW:g} time units of the pull the top row within R of "
    f"the ball's centre raised above the undeformed level by ≥ {RAISED:g}× the RMS of the top "
    "row's height beyond 2 R; mean Fz over the pull reported (it equals P once the ball rests, "
    "Eq. 13: an identity, not scored)",
    f"the smallest over the loads of the bonded margin ((fraction of records bonded − "
    f"{BONDED:g}) / {1 - BONDED:g}) and (raise − {RAISED:g}·RMS) / ({RAISED:g}·RMS) of the "
    "lowest snapshot", "model text", (_VIDEO_S3, _NEGATIVE_FZ))
SMALL_CONTACT = Spec(
    "small_contact", "3", f"P = −10, −5: the contact is small but non-zero: mean A over the pull "
    f"below P = 25's, with a bonded contact kept (≥ 1 automaton bonded in ≥ {BONDED:.0%} of the "
    "pull's records)", "the smallest over the loads of 1 − A / A(P = 25) and the bonded margin",
    "model text", (_SADDLE_AREA, _SMALL_AREA))
CARRIED_SPEC = Spec(
    "carried", "3 (contact)", f"while the ball slides the slab at the contact moves with it: at "
    f"every load that keeps a bonded contact, in each snapshot of the last {FAR_WINDOW:g} time "
    f"units of the pull, at least {CARRIED:.0%} of the automata in the capture belt "
    f"(|r − R| ≤ δR_crit) bonded, their mean x-velocity ≥ {CARRIED:g} Vx, and the mean "
    f"x-velocity of the top-row automata inside the contact (|x − X| < half the bonded "
    f"automata's x-extent) ≥ {CARRIED:g} Vx",
    f"the smallest over loads and snapshots of (value − {CARRIED:g}) / {CARRIED:g} of the three",
    "model text",
    ("The corresponding numerical procedure either solves a set of the dynamic equations for the "
     "particular segment, if these threshold conditions are not satisfied, or shifts this "
     "elastic segment together with the contacting ball surface, moving according to its own "
     "motion.",))
LEVITATION = Spec(
    "levitation", "3", "levitation between the saddle and the detachment threshold (P = "
    f"{_listed(LEVITATION_LOADS)} run, and any other negative load): a load "
    "levitates when D_ind < 0 at every record of the pull with a bonded contact kept; at each "
    f"such load friction very small but non-zero: mean |Fx| over the pull between {NONZERO:.0%} "
    f"and {LEVITATION_FRICTION:.0%} of P = 25's; no load levitating fails",
    f"the smallest over the levitating loads of min((f − {NONZERO:g}·f25)/({NONZERO:g}·f25), "
    f"1 − f/({LEVITATION_FRICTION:g}·f25)); −1 if none levitates", "model text", _LEVITATION)
DETACH = Spec(
    "detach", "4", "P = −45, −50: the ball detaches quickly, under the load alone: its last "
    "contact (A > 0) before the pull starts — \"quickly … after a short transient\", during the "
    "load phase, not when the ball is dragged sideways (Video S2: \"after an initial "
    "(preparation) stage, the ball detaches\"); the rate of D_ind and Fz at the end reported (a "
    "free ball rises at −γ|P| with Fz = 0, Eq. 13: identities, not scored)",
    "the smallest over the loads of (start of the pull − last time with contact) / (length of "
    "the load phase), within ±1 (0: the contact lost as the pull starts)", "model text",
    ("This fact is especially clear from the subplot (d), where red and yellow curves, after a "
     "short transient process, diverge to infinity.",
     "Simultaneously with the deviation of the ball from the surface, the contact area quickly "
     "falls down to zero after a short transient process.",
     "In both cases, when the ball is completely detached from the substrate at the end of the "
     "process (red and yellow curves), the asymptotic vertical force monotonously tends toward "
     "zero after the moment of detaching.",
     "It can be seen that after an initial (preparation) stage, the ball detaches from the "
     "surface, being pulled by the external force, and moves further in a vertical direction."))
STEADY_SPEC = Spec(
    "steady", "5", f"steady friction at every load that keeps contact and every P ≥ 0: the mean "
    f"|Fx| over the last {WINDOW:g} time units within {STEADY:.0%} of the {WINDOW:g} before, and "
    f"the fitted change of |Fx| over the last {WINDOW:g} below {DRIFT:.0%} of its mean",
    f"the smallest over the loads of 1 − |ratio − 1| / {STEADY:g} and 1 − change / {DRIFT:g}",
    "experiment", (_STATIONARY,))
TAU = Spec(
    "tau", "5", f"one shear stress: Fx/A (means over the last {WINDOW:g} time units) at every "
    f"P ≥ 0 with contact there within ±{TAU_SPREAD:.0%} of their mean",
    f"1 − (largest |τ/mean − 1|) / {TAU_SPREAD:g}", "experiment", (_TAU0,))
FAR_FIELD = Spec(
    "far_field", "6 (Fig. 3)", f"the slab away from the contact at rest while the ball slides: "
    f"in the upper half of the slab (above the automata's median height), farther than "
    f"{FAR_DISTANCE:g} R horizontally from the ball's centre, behind it and ahead of it "
    f"separately, mean |v| < {FAR_SPEED:g} Vx in every snapshot of the last {FAR_WINDOW:g} time "
    "units of the pull, at P = 25 and every other load that keeps contact",
    f"1 − (largest mean |v|/Vx) / {FAR_SPEED:g}", "model text",
    ("It can be seen directly that the elastic substrate is involved in the motion of the ball "
     "mainly near a region of the contact.",))
FAR_RATIO_SPEC = Spec(
    "far_field_ratio", "6 (Fig. 3)", f"the far field at rest relative to the contact: the far "
    f"upper slab's mean |v| (as in `far_field`, behind and ahead) at most {FAR_RATIO:g} × the "
    f"mean |v| of the automata within {NEAR_BAND:g} R of the ball's surface, in every snapshot "
    f"of the last {FAR_WINDOW:g} time units of the pull, at P = 25 and every other load that "
    f"keeps contact; a slab that barely moves anywhere does not pass: that band's mean |v| at "
    f"least {FAR_SPEED:g} Vx (the speed below which `far_field` calls the slab at rest)",
    f"the smaller of 1 − (largest far/near ratio) / {FAR_RATIO:g} and (slowest band's mean "
    f"|v|/Vx) / {FAR_SPEED:g} − 1", "model text",
    ("It can be seen directly that the elastic substrate is involved in the motion of the ball "
     "mainly near a region of the contact.",))
SLAB_SIZE_SPEC = Spec(
    "slab_size", "7 (slab)", f"the starting (t = 0, minimised) slab's width and thickness (x and "
    f"y extent of the automata) within {SLAB_SIZE:.0%} of Lx = 200, Ly = 35 for the paper's "
    "200 × 40 slab (of the lattice as built, columns·spacing × rows·√3/2·spacing, for others)",
    f"1 − (larger relative deviation) / {SLAB_SIZE:g}", "model text",
    ("Results, which are shown in the next section of the article, were obtained with fixed "
     "parameters of the model: \"length\" of the elastomer $L_{x}=200$; \"thickness\" of the "
     "elastomer $L_{y}=35$; number of automata $N=8000$",))
SLAB_FLAT = Spec(
    "slab_flat", "7 (slab)", f"the starting slab's top surface is flat: the top row's height "
    f"range over the middle {MIDDLE:.0%} of the slab's width within {FLAT:g} lattice spacings",
    f"1 − range / ({FLAT:g}·spacing)", "model text",
    ("In our case, one of these surfaces is a rigid spherical ball and another one is the planar "
     "substrate.",))


# ------------------------------------------------------------------- regimes 1–5: checks

def _monotone_margin(v: Sequence[float]) -> float:
    """Growth of ``v`` as a margin: the smallest step in units of the mean |step|."""
    steps = np.diff(np.asarray(v, dtype=np.float64))
    scale = float(np.mean(np.abs(steps)))
    return float(steps.min() / scale) if scale > 0 else 0.0


def positive_loads(runs: dict[float, Run]) -> Claim:
    loads = sorted(p for p in runs if p >= 0)
    if len(loads) < 2:
        return GROW.not_evaluated("needs at least two loads P ≥ 0")
    s = [summarise(runs[p], WINDOW) for p in loads]
    series = {"D(t=12)": [x.D_load for x in s], "A": [x.A_slide for x in s],
              "|Fx|": [abs(x.Fx_slide) for x in s]}
    margins = {k: _monotone_margin(v) for k, v in series.items()}
    return GROW.result(f"P = {_r(loads, 1)}: " + "; ".join(
        f"{k} = {_r(v, 2)} (margin {margins[k]:+.2f})" for k, v in series.items()),
        min(margins.values()))


def settled(runs: dict[float, Run], holds: dict[float, Run] | None = None) -> Claim:
    loads = sorted(p for p in runs if p >= 0)
    if not loads:
        return SETTLED.not_evaluated("needs a load P ≥ 0")
    rates = [summarise(runs[p], WINDOW).D_rate_load for p in loads]
    margins = [1.0 - max(abs(r) for r in rates) / SETTLE_RATE]
    parts = [f"dD/dt at the end of the load: {_r(rates, 3)} at P = {_r(loads, 1)}"]
    held = [p for p in loads if p in (holds or {})]
    for p in held:
        d_eq, d12, ptp = equilibrium_depth(holds[p]), *load_end_depth(runs[p])
        scale = SETTLE_DEPTH * abs(d_eq)
        margins += [1.0 - abs(d12 - d_eq) / scale, 1.0 - ptp / scale] if scale > 0 else [-math.inf]
        parts.append(f"P = {p:g}: D(12) = {d12:.3f}, D_eq = {d_eq:.3f} ({(d12 - d_eq) / d_eq:+.1%}), "
                     f"peak-to-peak {ptp:.3f} ({ptp / abs(d_eq):.1%})" if d_eq else
                     f"P = {p:g}: D_eq = 0")
    missing = [p for p in loads if p not in held]
    if missing:
        parts.append(f"the equilibrium part not evaluated at P = {_listed(missing)} (no hold run)")
    return SETTLED.result("; ".join(parts), min(margins))


def equilibrium_depth(hold: Run) -> float:
    """D_eq: the mean D_ind over the last WINDOW time units of a hold run (scene.hold)."""
    t, D = _series(hold, "indentation")
    return float(D[t >= t[-1] - WINDOW - 1e-9].mean())


def load_end_depth(run: Run) -> tuple[float, float]:
    """D_ind at the end of the load phase and its peak-to-peak over the last 2 time units of
    the load."""
    t, D = _series(run, "indentation")
    end = _phase(run, "load").end
    k = int(np.argmin(np.abs(t - end)))
    last = (t >= end - 2.0 - 1e-9) & (t <= end + 1e-9)
    return float(D[k]), float(np.ptp(D[last]))


def saddle_depth(runs: dict[float, Run], load: float = -10.0) -> Claim:
    if load not in runs:
        return SADDLE_DEPTH_SPEC.not_evaluated(f"needs P = {load:g}")
    run = runs[load]
    s = summarise(run, WINDOW)
    t, A = _series(run, "contact_length")
    t_load = _phase(run, "load").end
    last = (t >= t_load - 2.0) & (t <= t_load + 1e-9)
    contact = contact_margin(A[last])
    return SADDLE_DEPTH_SPEC.result(
        f"D(t=12) = {s.D_load:.2f}, A = {s.A_load:.0f}, contact margin over the last 2 units of "
        f"the load {contact:+.2f}", min(1.0 - abs(s.D_load) / SADDLE_DEPTH, contact))


def zero_depth_load(runs: dict[float, Run]) -> tuple[float | None, str]:
    """P0, where D_ind at the end of the load crosses zero (linear between neighbouring loads;
    the crossing at the largest load where D turns from < 0 to ≥ 0), and how it was found. None
    with the bound it obeys when the loads do not bracket a crossing."""
    loads = sorted(runs)
    D = [summarise(runs[p], WINDOW).D_load for p in loads]
    ups = [i for i in range(len(loads) - 1) if D[i] < 0 <= D[i + 1]]
    if ups:
        i = ups[-1]
        p0 = loads[i] + (loads[i + 1] - loads[i]) * (-D[i]) / (D[i + 1] - D[i])
        return p0, (f"P0 = {p0:.1f} (D = {D[i]:.2f} at P = {loads[i]:g}, {D[i + 1]:.2f} at "
                    f"P = {loads[i + 1]:g})")
    side = "≥ 0" if all(d >= 0 for d in D) else ("< 0" if all(d < 0 for d in D) else "mixed")
    return None, f"no crossing: D(t=12) = {_r(D)} at P = {_r(loads, 1)} ({side})"


def saddle(runs: dict[float, Run]) -> Claim:
    if len(runs) < 2:
        return SADDLE_SPEC.not_evaluated("needs at least two loads")
    p0, text = zero_depth_load(runs)
    mid, half = 0.5 * sum(SADDLE), 0.5 * (SADDLE[1] - SADDLE[0])
    if p0 is not None:
        return SADDLE_SPEC.result(text, 1.0 - abs(p0 - mid) / half)
    loads = sorted(runs)
    D = [summarise(runs[p], WINDOW).D_load for p in loads]
    # P0 below the lowest load when D ≥ 0 at all of them, above the highest when D < 0 at all:
    # outside the interval if that load is; the margin is then at most the bound's.
    if all(d >= 0 for d in D) and loads[0] <= SADDLE[0]:
        return SADDLE_SPEC.result(f"{text}: P0 < {loads[0]:g}", 1.0 - abs(loads[0] - mid) / half)
    if all(d < 0 for d in D) and loads[-1] >= SADDLE[1]:
        return SADDLE_SPEC.result(f"{text}: P0 > {loads[-1]:g}", 1.0 - abs(loads[-1] - mid) / half)
    return SADDLE_SPEC.not_evaluated(f"{text}: the loads run do not locate P0")


def detachment_bracket(runs: dict[float, Run]) -> tuple[float | None, float | None]:
    """(the least negative load that detaches below every load that keeps contact, the most
    negative load that keeps contact); None where no such load was run."""
    keep = [p for p in runs if keeps_contact(runs[p])]
    hi = min(keep) if keep else None
    detach = [p for p in runs if summarise(runs[p], WINDOW).detached and (hi is None or p < hi)]
    return (max(detach) if detach else None), hi


def thresholds(runs: dict[float, Run]) -> str:
    """The saddle P0 and the detachment threshold, reported separately (the paper: P_crit ≈ −10
    is the zero-depth saddle; it ran −45, which detaches, and −10, which does not)."""
    saddle_text = zero_depth_load(runs)[1] if len(runs) >= 2 else "P0 needs two loads"
    try:
        lo, hi = detachment_bracket(runs)
    except KeyError as e:  # a scene cut before the pull
        reason = str(e).strip("'\"")
        return f"saddle: {saddle_text}; detachment threshold not measured ({reason})"
    if lo is not None and hi is not None:
        bracket = f"between {lo:g} (detaches) and {hi:g} (keeps contact)"
    else:
        bracket = (f"not bracketed by the loads run (detaches: {'none' if lo is None else f'{lo:g}'}"
                   f", keeps contact: {'none' if hi is None else f'from {hi:g}'})")
    return f"saddle: {saddle_text}; detachment threshold {bracket}"


def sliding_under_negative_load(runs: dict[float, Run], loads=(-10.0, -5.0)) -> Claim:
    present, missing = _loads(runs, loads)
    if not present:
        return HOLD.not_evaluated(f"needs P = {_listed(loads)}")
    parts, margins = [], []
    for p in present:
        run = runs[p]
        pull = _pull_mask(run)
        _, Fz = _series(run, "Fz")
        bonded = bonded_margin(run)
        fz = float(Fz[pull].mean())
        raised = surface_raise(run)
        lifted = min((r - RAISED * q) / (RAISED * q) for r, q in raised) if raised else -math.inf
        margins.append(min(bonded, lifted))
        parts.append(f"P = {p:g}: bonded in {bonded_fraction(run):.0%} of the pull's records "
                     f"(margin {bonded:+.2f}), surface raised {_r(r for r, _ in raised)} against "
                     f"the far RMS {_r(q for _, q in raised)} (margin {lifted:+.2f}), mean Fz = "
                     f"{fz:.1f}")
    return HOLD.result("; ".join(parts) + _missing(missing), min(margins))


def surface_raise(run: Run) -> list[tuple[float, float]]:
    """Per snapshot of the last FAR_WINDOW time units of the pull: (the largest height above the
    undeformed level, ``reference.surface_y``, of the top row within R of the ball's centre; the
    RMS about its mean of the top row's height beyond 2 R)."""
    top = np.asarray(run.parameters["reference"]["top"], dtype=np.int64)
    level = float(run.parameters["reference"]["surface_y"])
    R = run_data.ball_radius(run)
    out = []
    for k in _last_pull_snapshots(run):
        x = run.snapshots["position"].value[k][top]
        u = np.abs(x[:, 0] - run_data.ball_centre(run, int(k))[0])
        h = x[:, 1] - level
        near, far = h[u <= R], h[u > 2.0 * R]
        if len(near) and len(far):
            out.append((float(near.max()), float(np.sqrt(np.mean((far - far.mean()) ** 2)))))
    return out


def small_contact(runs: dict[float, Run], loads=(-10.0, -5.0), reference: float = 25.0) -> Claim:
    present, missing = _loads(runs, loads)
    if not present or reference not in runs:
        return SMALL_CONTACT.not_evaluated(f"needs P = {reference:g} and one of "
                                           f"{_listed(loads)}")
    a_ref = float(runs[reference].observables["contact_length"].value[_pull_mask(runs[reference])].mean())
    a = {p: float(runs[p].observables["contact_length"].value[_pull_mask(runs[p])].mean())
         for p in present}
    bonded = {p: bonded_margin(runs[p]) for p in present}
    margin = min(min(1.0 - v / a_ref, bonded[p]) for p, v in a.items()) if a_ref > 0 \
        else -math.inf
    return SMALL_CONTACT.result("; ".join(f"P = {p:g}: mean A = {v:.1f}, bonded in "
                                          f"{bonded_fraction(runs[p]):.0%} of the records"
                                          for p, v in a.items())
                                + f"; P = {reference:g}: {a_ref:.1f}" + _missing(missing), margin)


def _friction_band(spec: Spec, runs: dict[float, Run], loads: Sequence[float], hi: float,
                   reference: float, why: str) -> Claim:
    """Mean |Fx| over the pull at ``loads`` between NONZERO and ``hi`` times P = reference's."""
    f_ref = mean_abs_fx(runs[reference])
    f = {p: mean_abs_fx(runs[p]) for p in loads}
    margin = min(band_margin(v, NONZERO * f_ref, hi * f_ref) for v in f.values()) \
        if f_ref > 0 else -math.inf
    return spec.result("; ".join(f"P = {p:g}: mean |Fx| = {v:.2f} ({v / f_ref:.0%} of P = "
                                 f"{reference:g}'s {f_ref:.1f})" if f_ref > 0 else
                                 f"P = {p:g}: mean |Fx| = {v:.2f}" for p, v in f.items()) + why,
                       margin)


def levitates(run: Run) -> bool:
    """D_ind < 0 at every record of the pull, with a bonded contact kept."""
    _, D = _series(run, "indentation")
    pull = _pull_mask(run)
    return bool(pull.any() and D[pull].max() < 0 and keeps_bonded(run))


def levitation_friction(runs: dict[float, Run], reference: float = 25.0) -> Claim:
    if reference not in runs:
        return LEVITATION.not_evaluated(f"needs P = {reference:g}")
    present, missing = _loads(runs, LEVITATION_LOADS)
    if not present:
        return LEVITATION.not_evaluated(f"needs P = {_listed(LEVITATION_LOADS)}")
    tried = sorted(set(present) | {p for p in runs if p < 0})
    levitating = [p for p in tried if levitates(runs[p])]
    if not levitating:
        parts = []
        for p in tried:
            _, D = _series(runs[p], "indentation")
            pull = _pull_mask(runs[p])
            parts.append(f"P = {p:g}: max D over the pull {D[pull].max():.2f}, bonded in "
                         f"{bonded_fraction(runs[p]):.0%} of the records")
        return LEVITATION.result("no load levitates: " + "; ".join(parts) + _missing(missing),
                                 -CLIP)
    return _friction_band(LEVITATION, runs, levitating, LEVITATION_FRICTION, reference,
                          _missing(missing))


def detachment(runs: dict[float, Run], loads=(-45.0, -50.0)) -> Claim:
    present, missing = _loads(runs, loads)
    if not present:
        return DETACH.not_evaluated(f"needs P = {_listed(loads)}")
    parts, margins = [], []
    for p in present:
        run = runs[p]
        s = summarise(run, WINDOW)
        gamma = float(run.parameters["model"]["ball"]["gamma"])
        expected = -gamma * abs(p)
        t, A = _series(run, "contact_length")
        load, pull = _phase(run, "load"), _pull(run)
        with_contact = t[A > 0]
        last = float(with_contact[-1]) if len(with_contact) else -math.inf
        margins.append(float(np.clip((pull.start - last) / (pull.start - load.start), -1.0, 1.0)))
        parts.append(f"P = {p:g}: last contact at t = {last:.1f} (pull from t = {pull.start:g}), "
                     f"dD/dt = {s.D_rate_slide:.3f} (−γ|P| = {expected:g}), final Fz = "
                     f"{s.Fz_slide:.2g}")
    return DETACH.result("; ".join(parts) + _missing(missing), min(margins))


def steady_friction(runs: dict[float, Run]) -> Claim:
    loads = sorted(p for p in runs if p >= 0 or keeps_contact(runs[p]))
    if not loads:
        return STEADY_SPEC.not_evaluated("needs a load that keeps contact or one P ≥ 0")
    parts, margins, short = [], [], []
    for p in loads:
        run = runs[p]
        t, fx = _series(run, "Fx")
        end = t[-1]
        if end - 2 * WINDOW < _pull(run).start - 1e-9:
            short.append(p)
            continue
        last = t > end - WINDOW
        before = (t > end - 2 * WINDOW) & ~last
        now, then = float(np.abs(fx[last]).mean()), float(np.abs(fx[before]).mean())
        ratio = now / then if then > 0 else (1.0 if now == 0 else math.inf)
        drift = abs(np.polyfit(t[last], np.abs(fx[last]), 1)[0]) * WINDOW / max(now, 1e-12)
        margins.append(min(1.0 - abs(ratio - 1.0) / STEADY, 1.0 - drift / DRIFT))
        parts.append(f"P = {p:g}: {then:.1f} → {now:.1f} ({ratio - 1:+.0%}), change {drift:.0%}")
    if not margins:
        return STEADY_SPEC.not_evaluated(f"the pull is shorter than {2 * WINDOW:g} time units")
    why = f"; pull too short at P = {_listed(short)}" if short else ""
    return STEADY_SPEC.result("; ".join(parts) + why, min(margins))


def shear_stress(runs: dict[float, Run]) -> Claim:
    loads = sorted(p for p in runs if p >= 0)
    s = {p: summarise(runs[p], WINDOW) for p in loads}
    tau = {p: abs(x.Fx_slide) / x.A_slide for p, x in s.items() if x.A_slide > 0}
    if len(tau) < 2:
        return TAU.not_evaluated("needs two loads P ≥ 0 with contact over the final window")
    mean = float(np.mean(list(tau.values())))
    spread = max(abs(v / mean - 1.0) for v in tau.values())
    return TAU.result(f"Fx/A = {_r(tau.values())} at P = {_r(tau, 1)}: τ0 = {mean:.2f}, spread "
                      f"±{spread:.0%}", 1.0 - spread / TAU_SPREAD)


def far_field(runs: dict[float, Run], reference: float = 25.0) -> Claim:
    loads = sorted(p for p in runs if p == reference or keeps_contact(runs[p]))
    if not loads:
        return FAR_FIELD.not_evaluated(f"needs P = {reference:g} or a load that keeps contact")
    parts, worst, missing = [], [], []
    for p in loads:
        speeds = far_speeds(runs[p])
        if speeds is None:
            missing.append(p)
            continue
        behind, ahead = speeds
        worst.append(max(behind.max(), ahead.max()))
        parts.append(f"P = {p:g}: behind {_r(behind)}, ahead {_r(ahead)}")
    if not worst:
        return FAR_FIELD.not_evaluated(f"no snapshot in the last {FAR_WINDOW:g} time units of the "
                                       "pull")
    why = f"; no snapshots at P = {_listed(missing)}" if missing else ""
    return FAR_FIELD.result("mean |v|/Vx per snapshot: " + "; ".join(parts) + why,
                            1.0 - max(worst) / FAR_SPEED)


def far_speeds(run: Run) -> tuple[np.ndarray, np.ndarray] | None:
    """Mean |v|/Vx behind and ahead of the ball (farther than FAR_DISTANCE·R horizontally from
    its centre, above the automata's median height) in each snapshot of the last FAR_WINDOW
    time units of the pull; None without such snapshots. "Behind" is against the pull."""
    ks = _last_pull_snapshots(run)
    if not len(ks):
        return None
    R, vx = run_data.ball_radius(run), _pull(run).vx
    behind, ahead = [], []
    for k in ks:
        x = run.snapshots["position"].value[k]
        speed = np.linalg.norm(run.snapshots["velocity"].value[k], axis=1) / abs(vx)
        u = np.sign(vx) * (x[:, 0] - run_data.ball_centre(run, int(k))[0])
        upper = x[:, 1] > np.median(x[:, 1])
        for side, out in ((u < -FAR_DISTANCE * R, behind), (u > FAR_DISTANCE * R, ahead)):
            sel = upper & side
            out.append(float(speed[sel].mean()) if sel.any() else 0.0)
    return np.array(behind), np.array(ahead)


def _last_pull_snapshots(run: Run) -> np.ndarray:
    """The snapshots of the last FAR_WINDOW time units of the pull (empty without any)."""
    try:
        ks = run_data.snapshots_in(run, "pull")
    except (ValueError, KeyError):
        return np.zeros(0, dtype=int)
    t = run.snapshots["position"].time
    return ks[t[ks] >= _pull(run).end - FAR_WINDOW - 1e-9]


def near_speeds(run: Run) -> np.ndarray:
    """Mean |v|/Vx of the automata within NEAR_BAND·R of the ball's surface (|r − R| ≤ 0.5 R)
    in each snapshot of ``_last_pull_snapshots``."""
    R, vx = run_data.ball_radius(run), _pull(run).vx
    out = []
    for k in _last_pull_snapshots(run):
        x = run.snapshots["position"].value[k]
        speed = np.linalg.norm(run.snapshots["velocity"].value[k], axis=1) / abs(vx)
        near = np.abs(np.linalg.norm(x - run_data.ball_centre(run, int(k)), axis=1) - R) \
            <= NEAR_BAND * R
        out.append(float(speed[near].mean()) if near.any() else 0.0)
    return np.array(out)


def far_field_ratio(runs: dict[float, Run], reference: float = 25.0) -> Claim:
    loads = sorted(p for p in runs if p == reference or keeps_contact(runs[p]))
    parts, worst, slowest = [], [], []
    for p in loads:
        far, near = far_speeds(runs[p]), near_speeds(runs[p])
        if far is None or not len(near):
            continue
        ratio = np.maximum(far[0], far[1]) / np.maximum(near, 1e-300)
        worst.append(float(ratio.max()))
        slowest.append(float(near.min()))
        parts.append(f"P = {p:g}: near {_r(near)}, far/near {_r(ratio, 3)}")
    if not worst:
        return FAR_RATIO_SPEC.not_evaluated(f"no snapshot in the last {FAR_WINDOW:g} time units "
                                            "of the pull at a load that keeps contact")
    return FAR_RATIO_SPEC.result("; ".join(parts), min(1.0 - max(worst) / FAR_RATIO,
                                                       min(slowest) / FAR_SPEED - 1.0))


def carried_measures(run: Run) -> list[tuple[float, float, float]]:
    """Per snapshot of ``_last_pull_snapshots``: (fraction of the capture belt bonded, mean
    x-velocity/Vx of the bonded belt automata, mean x-velocity/Vx of the top-row automata within
    half the bonded automata's x-extent of the ball's centre), velocities along the pull."""
    R, vx = run_data.ball_radius(run), _pull(run).vx
    belt_width = float(run.parameters["model"]["adhesion"]["dR_crit"])
    top = np.asarray(run.parameters["reference"]["top"], dtype=np.int64)
    out = []
    for k in _last_pull_snapshots(run):
        x = run.snapshots["position"].value[k]
        u = run.snapshots["velocity"].value[k][:, 0] * np.sign(vx) / abs(vx)
        bonded = np.asarray(run.snapshots["attached"].value[k]) != 0
        centre = run_data.ball_centre(run, int(k))
        belt = np.abs(np.linalg.norm(x - centre, axis=1) - R) <= belt_width
        held = belt & bonded
        fraction = float(held.sum() / belt.sum()) if belt.any() else 0.0
        u_held = float(u[held].mean()) if held.any() else 0.0
        u_top = 0.0
        if bonded.any():
            half = 0.5 * float(np.ptp(x[bonded, 0]))
            inside = top[np.abs(x[top, 0] - centre[0]) < half]
            u_top = float(u[inside].mean()) if len(inside) else 0.0
        out.append((fraction, u_held, u_top))
    return out


def carried(runs: dict[float, Run]) -> Claim:
    loads = sorted(p for p in runs if keeps_bonded(runs[p]))
    if not loads:
        return CARRIED_SPEC.not_evaluated("no load keeps a bonded contact through the pull")
    parts, margins = [], []
    for p in loads:
        m = carried_measures(runs[p])
        if not m:
            continue
        f, a, b = (np.array(v) for v in zip(*m))
        margins.append(float(min(f.min(), a.min(), b.min()) - CARRIED) / CARRIED)
        parts.append(f"P = {p:g}: belt bonded {_r(f)}, its u/Vx {_r(a)}, top row's u/Vx {_r(b)}")
    if not margins:
        return CARRIED_SPEC.not_evaluated(f"no snapshot in the last {FAR_WINDOW:g} time units of "
                                          "the pull")
    return CARRIED_SPEC.result("; ".join(parts), min(margins))


def starting_slab(run: Run) -> np.ndarray | None:
    """The slab at t = 0 (the minimised one every run starts from): the snapshot at step 0, or
    the checkpoint's copy of it; None if the file holds neither."""
    snaps = run.snapshots.get("position")
    if snaps is not None and len(snaps) and snaps.step[0] == 0:
        return np.asarray(snaps.value[0], dtype=np.float64)
    try:
        checkpoint = read_checkpoint(run.path)
    except (OSError, ValueError, KeyError):
        return None
    if checkpoint is None or "lattice_positions" not in checkpoint[1]:
        return None
    return np.asarray(checkpoint[1]["lattice_positions"], dtype=np.float64)


def _slab_reference(slab: dict) -> tuple[float, float, str]:
    columns, rows, spacing = int(slab["columns"]), int(slab["rows"]), float(slab["spacing"])
    if (columns, rows, spacing) == (200, 40, 1.0):
        return (*PAPER_SLAB, "the paper's Lx, Ly")
    return columns * spacing, rows * SQRT3_2 * spacing, "the lattice as built"


def _first_slab(runs: dict[float, Run]) -> tuple[Run, np.ndarray] | None:
    for p in sorted(runs):
        x = starting_slab(runs[p])
        if x is not None:
            return runs[p], x
    return None


def slab_size(runs: dict[float, Run]) -> Claim:
    found = _first_slab(runs)
    if found is None:
        return SLAB_SIZE_SPEC.not_evaluated("no run holds its starting slab (snapshot or checkpoint)")
    run, x = found
    width, thickness = float(np.ptp(x[:, 0])), float(np.ptp(x[:, 1]))
    w_ref, t_ref, what = _slab_reference(run.parameters["model"]["slab"])
    dev = max(abs(width / w_ref - 1.0), abs(thickness / t_ref - 1.0))
    return SLAB_SIZE_SPEC.result(
        f"{width:.1f} wide (x {x[:, 0].min():.1f}…{x[:, 0].max():.1f}) and {thickness:.1f} thick "
        f"(y {x[:, 1].min():.1f}…{x[:, 1].max():.1f}), against {what} {w_ref:g} × {t_ref:.3g}: "
        f"deviation {dev:.0%}", 1.0 - dev / SLAB_SIZE)


def slab_flat(runs: dict[float, Run]) -> Claim:
    found = _first_slab(runs)
    if found is None:
        return SLAB_FLAT.not_evaluated("no run holds its starting slab (snapshot or checkpoint)")
    run, x = found
    spacing = float(run.parameters["model"]["slab"]["spacing"])
    top = x[np.asarray(run.parameters["reference"]["top"], dtype=np.int64)]
    lo, hi = x[:, 0].min(), x[:, 0].max()
    cut = 0.5 * (1.0 - MIDDLE) * (hi - lo)
    middle = top[(top[:, 0] >= lo + cut) & (top[:, 0] <= hi - cut), 1]
    span = float(np.ptp(middle)) if len(middle) else math.nan
    return SLAB_FLAT.result(f"top row's height range over x {lo + cut:.1f}…{hi - cut:.1f}: "
                            f"{span:.2f} (spacing {spacing:g})", 1.0 - span / (FLAT * spacing))


CHECKS: tuple[tuple[Spec, Callable[[dict[float, Run]], Claim]], ...] = (
    (GROW, positive_loads), (SETTLED, settled), (SADDLE_DEPTH_SPEC, saddle_depth),
    (SADDLE_SPEC, saddle), (HOLD, sliding_under_negative_load), (SMALL_CONTACT, small_contact),
    (LEVITATION, levitation_friction),
    (DETACH, detachment), (STEADY_SPEC, steady_friction), (TAU, shear_stress),
    (CARRIED_SPEC, carried), (FAR_FIELD, far_field), (FAR_RATIO_SPEC, far_field_ratio),
    (SLAB_SIZE_SPEC, slab_size), (SLAB_FLAT, slab_flat))

