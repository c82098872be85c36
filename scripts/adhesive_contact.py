"""Adhesive normal contact and pull-off against JKR and Maugis–Dugdale (issue 22, items 3–4).

Writes docs/adhesive_contact.md and docs/figures/adhesive_contact_<preset>.png:

    python scripts/adhesive_contact.py [--out docs/adhesive_contact.md] [--jobs 2]
                                       [--presets sliding,paper,calibrated] [--reuse] [--runs DIR]

Per preset: the interface law by a flat (studies/adhesive_contact.py's ``flat``: a ball of
radius 1e6 approached to and retreated from the preset's slab) read on each branch (w, peak
traction, range: analysis/adhesive_contact.py's ``law``); then the ball (CASES: R = 30, 60, 120)
lowered into the slab's middle and raised through pull-off at constant speed (``run``, the
scene ``protocol``; examples/adhesive_contact.toml is the default's at R = 30), its load P
against the bonded half-width c and the compressed one a on both branches, and its pull-off,
against JKR and the Maugis–Dugdale cylinder (Baney & Hui, ContactEngineering's ``Adhesion``:
the ``mechanics`` extra) at the measured w and σ0 of each branch and at two moduli (Born, and
the finite slab's effective one of docs/indentation.md). Runs and samples go to
runs/adhesive_contact/ (``--reuse``: read the samples there instead of running again).
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import math
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from taichi_adhesion.analysis import adhesive_contact as ac
from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.params import ModelParams

ROOT = Path(__file__).resolve().parent.parent
RUNS = ROOT / "runs" / "adhesive_contact"

FLAT_VY = 0.05
"""The flat's speed. Its w does not depend on it: each automaton's traction is a function of its
own opening while its state holds (tests/test_adhesive_contact.py), so its work runs between its
end states and the rule's thresholds whatever the path; its peak is where the free sides' peel
reaches the middle."""
RADII_SPEEDS = ((30.0, 0.02), (30.0, 0.01), (60.0, 0.02), (120.0, 0.02))
CASES = {"sliding": RADII_SPEEDS, "paper": RADII_SPEEDS, "calibrated": RADII_SPEEDS}
"""(R, vy) per preset: each at three radii (the pull-off ∝ R^(1/3)), and at R = 30 at half
the speed (the quasi-static check)."""
DEPTH = 2.0
"""The ball's deepest point below the undeformed surface."""
RISE = {"sliding": {30.0: 4.0, 60.0: 5.0, 120.0: 5.0},
        "paper": {30.0: 10.0, 60.0: 10.0, 120.0: 10.0},
        "calibrated": {30.0: 30.0, 60.0: 30.0, 120.0: 30.0}}
"""How far above the undeformed surface the retreat ends, per preset and R: past full
separation (the K0 = 1 slab, 30 times softer, stretches farther before its bonds break;
calibrated's glue, re-glued at once, still holds the ball at 10 and lets go near 17 at R = 30)."""
FLAT_RISE = {"sliding": 10.0, "paper": 30.0, "calibrated": 30.0}
"""How far above the undeformed surface the flat's retreat ends, per preset."""
DEEP = {"sliding": ((30.0, 0.02), (120.0, 0.02)), "paper": ((30.0, 0.02),), "calibrated": ()}
"""(R, vy) per preset on its slab made DEEP_ROWS thick (the finite-thickness check: at R = 120
the contact's c/h as at R = 30 on the preset's slab); paper's at R = 30 only, calibrated's
not run (time: its retreat to 30 on a slab twice as thick is the longest run of all)."""
DEEP_ROWS = {"sliding": 80, "paper": 80}
EFFECTIVE = {"sliding": 44.2, "paper": 4.41, "calibrated": 4.41}
"""The contact modulus the finite slab's indentation implies (docs/indentation.md: the fit of
the depth response to the finite layer's, all depths, thin wall Rrep = 0.1)."""


def born_modulus(p: ModelParams) -> float:
    """E* of the lattice's Born constants at zero pressure (docs/mechanics.md)."""
    return m.born(p, m.equilibrium_spacing(p)).contact_modulus


def traced(kind: str, name: str, R: float, vy: float, runs: Path, reuse: bool,
           threads: int) -> dict:
    """The samples of one run (``flat`` when kind is 'flat', else ``run``), from ``runs`` when
    ``reuse`` and there (refused when their retreat ends elsewhere than RISE or FLAT_RISE now
    asks: the file's name holds no rise), with the run's wall time."""
    from taichi_adhesion.presets import preset

    stem = runs / {"flat": f"flat_{name}", "ball": f"{name}_R{R:g}_vy{vy:g}",
                   "deep": f"{name}_R{R:g}_vy{vy:g}_rows{DEEP_ROWS.get(name)}"}[kind]
    samples, run_file = Path(f"{stem}.npz"), Path(f"{stem}.h5")
    rise = FLAT_RISE[name] if kind == "flat" else RISE[name][R]
    if reuse and samples.exists():
        out = dict(np.load(samples))
        end = float(out["height"][-1])
        if abs(end - rise) > 1e-3:
            raise ValueError(f"{samples}: its retreat ends at {end:+.3f} above the surface, not at the "
                             f"{rise:g} this script asks (RISE, FLAT_RISE): run it again without --reuse")
        return out
    import taichi_adhesion as ta
    from taichi_adhesion.studies import adhesive_contact as s

    ta.runtime.init(threads=threads)
    runs.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if kind == "flat":
        trace, band = s.flat(preset(name), FLAT_VY, run_file, rise=rise)
        extra = {"band": band}
    else:
        trace = s.run(slab(name, kind).replace(ball={"R": R}), DEPTH, rise, vy, run_file)
        extra = {}
    out = {**dataclasses.asdict(trace), **extra, "wall": time.time() - t0}
    np.savez(samples, **out)
    return out


def slab(name: str, kind: str) -> ModelParams:
    """The preset, its slab made DEEP_ROWS thick for kind 'deep'."""
    from taichi_adhesion.presets import preset

    p = preset(name)
    return p.replace(slab={"rows": DEEP_ROWS[name]}) if kind == "deep" else p


def thickness(p: ModelParams) -> float:
    """The minimised slab's thickness, bottom row's centres to the top row's (its cache)."""
    import taichi_adhesion as ta
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    ta.runtime.init(threads=1)
    x0 = relaxed_slab(p)
    return float(x0[:, 1].max() - x0[:, 1].min())


def as_trace(d: dict):
    from taichi_adhesion.studies.adhesive_contact import Trace

    fields = {f.name for f in dataclasses.fields(Trace)}
    return Trace(**{k: (float(v) if k == "spacing" else v) for k, v in d.items() if k in fields})


@dataclasses.dataclass(frozen=True)
class Theory:
    """The references of one branch: modulus E*, the branch's law (w, and σ0 its peak or, with
    ``mean``, w/range), R."""

    E: float
    law: ac.Law
    R: float
    mean: bool = False

    @property
    def sigma0(self) -> float:
        return self.law.dugdale_stress if self.mean else self.law.peak

    @property
    def lam(self) -> float:
        return ac.maugis_parameter(self.R, self.E, self.law.w, self.sigma0)

    def md(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return ac.maugis_dugdale(a, self.R, self.E, self.law.w, self.sigma0)

    def md_of_c(self, c: np.ndarray) -> np.ndarray:
        """Maugis–Dugdale's P at the cohesive zone's edge c (its (P, c) curve interpolated; NaN
        below its smallest c, that of a → 0)."""
        P, cc = self.md(np.geomspace(1e-3, 100.0, 600))
        return np.interp(c, cc, P, left=np.nan, right=np.nan)

    def jkr(self, a: np.ndarray) -> np.ndarray:
        return ac.jkr_load(a, self.R, self.E, self.law.w)

    @property
    def jkr_pulloff(self) -> float:
        return ac.jkr_pulloff(self.R, self.E, self.law.w)

    @property
    def md_pulloff(self) -> float:
        return ac.md_pulloff(self.R, self.E, self.law.w, self.sigma0)[0]


BRANCHES = ("loading", "unloading")


def adhesive(law: ac.Law) -> bool:
    """Whether a branch's law is an adhesive one the theories take: w, peak and range > 0 (a
    branch that never pulls has w = 0; a glued flat's may have w < 0, its work in the slab)."""
    return law.w > 0 and law.peak > 0 and law.range > 0


def branches(trace) -> dict[str, np.ndarray]:
    """The samples in contact (c > 0) of each pass: 'loading' (approach), 'unloading'."""
    c = trace.bonded()
    return {"loading": (~trace.retreating) & (c > 0), "unloading": trace.retreating & (c > 0)}


def half_widths(trace, laws: dict) -> tuple[np.ndarray, np.ndarray]:
    """(c, a) per sample: the bonded zone's half-width, and the compressed one (the surface
    automata at most at the zero-traction opening Δ0 of the sample's branch)."""
    a = np.where(trace.retreating, trace.closed(laws["unloading"].opening0),
                 trace.closed(laws["loading"].opening0))
    return trace.bonded(), a


def score(x: np.ndarray, P: np.ndarray, theory, scale: float) -> float:
    """``ac.agreement`` over the samples where the theory has a value (Maugis–Dugdale's P(c)
    starts at the c of a → 0)."""
    y = theory(x)
    ok = np.isfinite(y)
    return ac.agreement(x[ok], P[ok], lambda _x, y=y[ok]: y, scale) if ok.any() else math.nan


def pulloff(trace) -> int:
    """The sample of the retreat's least load (the pull-off under fixed load: the retreat is
    displacement-controlled, stable past it)."""
    return int(np.argmin(np.where(trace.retreating, trace.load, np.inf)))


def reached(trace) -> bool:
    """Whether the retreat passed its least load: else the load was still falling at its end
    and the pull-off lies beyond it."""
    return pulloff(trace) < np.flatnonzero(trace.retreating)[-1]


def agreement_rows(name: str, R: float, vy: float, trace, laws: dict, moduli: dict,
                   best: list | None = None) -> list[str]:
    """Per branch × modulus: λ and the RMS of P against MD(c), MD(a), JKR(c), JKR(a); ``name``
    the preset and its slab. ``best`` gets each row's smallest."""
    c, a = half_widths(trace, laws)
    rows = []
    for branch, sel in branches(trace).items():
        for label, E in moduli.items():
            if not adhesive(laws[branch]):
                rows.append(f"| {name} | {R:g} | {vy:g} | {branch} | {label} {E:.4g} | — | "
                            f"{np.count_nonzero(sel)} | " + " | ".join(["—"] * 6) + " |")
                continue
            th, mean = Theory(E, laws[branch], R), Theory(E, laws[branch], R, mean=True)
            scale = abs(th.md_pulloff)
            on = sel & (a > 0)
            rec = sel & receding(trace, laws)
            cells = [score(c[sel], trace.load[sel], th.md_of_c, scale),
                     score(c[sel], trace.load[sel], mean.md_of_c, scale),
                     score(c[rec], trace.load[rec], mean.md_of_c, scale) if rec.any() else math.nan,
                     score(a[on], trace.load[on], lambda x, th=th: th.md(x)[0], scale),
                     score(c[sel], trace.load[sel], th.jkr, scale),
                     score(a[on], trace.load[on], th.jkr, scale)]
            if best is not None:
                best.append(float(np.nanmin(cells)))
            rows.append(f"| {name} | {R:g} | {vy:g} | {branch} | {label} {E:.4g} | {th.lam:.2f} / "
                        f"{mean.lam:.2f} | {np.count_nonzero(sel)} | "
                        + " | ".join("—" if math.isnan(v) else f"{v:.3f}" for v in cells) + " |")
    return rows


def pulloff_row(name: str, R: float, vy: float, trace, laws: dict, moduli: dict) -> str:
    """The model's pull-off, where (height, c, a) and with how many automata held, against JKR
    and Maugis–Dugdale at each modulus (at the unloading law, where it is adhesive), and JKR at
    the Born modulus and the flat's work of separation ``laws['w_sep']``."""
    c, a = half_widths(trace, laws)
    k = pulloff(trace)
    P = float(trace.load[k])
    cells, L = [], laws["unloading"]
    for E in moduli.values():
        if not adhesive(L):
            cells.append("—")
            continue
        th, mean = Theory(E, L, R), Theory(E, L, R, mean=True)
        cells.append(f"{th.jkr_pulloff:.1f} / {th.md_pulloff:.1f} / {mean.md_pulloff:.1f} "
                     f"({P / th.jkr_pulloff:.2f} / {P / th.md_pulloff:.2f} / "
                     f"{P / mean.md_pulloff:.2f})")
    E = moduli["Born"]
    a_c = f"{ac.jkr_critical_half_width(R, E, L.w):.2f}" if adhesive(L) else "—"
    sep = ac.jkr_pulloff(R, E, laws["w_sep"])
    return (f"| {name} | {R:g} | {vy:g} | {P:.1f} | {trace.height[k]:+.2f} | {c[k]:.2f} | "
            f"{a[k]:.2f} | {a_c} | " + " | ".join(cells) + f" | {sep:.1f} ({P / sep:.2f}) | "
            f"{int(trace.n_attached[k])}; {int(trace.n_attached[-1])} at the end"
            + ("" if reached(trace) else " (the least load is the retreat's last: no pull-off "
               "reached)") + " |")


def quasi_static(slow, fast) -> dict:
    """The same R at two speeds: the pull-offs, and per branch the RMS over the ball's height of
    P_fast − P_slow (each interpolated on the slow run's heights), over |the slow pull-off|."""
    out = {"pulloff": (float(slow.load[pulloff(slow)]), float(fast.load[pulloff(fast)]))}
    scale = abs(out["pulloff"][0])
    for branch, ret in (("loading", False), ("unloading", True)):
        s, f = slow.retreating == ret, fast.retreating == ret
        hs, hf = slow.height[s], fast.height[f]
        order = np.argsort(hf)
        Pf = np.interp(hs, hf[order], fast.load[f][order], left=np.nan, right=np.nan)
        ok = np.isfinite(Pf)
        out[branch] = float(np.sqrt(np.mean(((Pf[ok] - slow.load[s][ok]) / scale) ** 2)))
    return out


def hysteresis(trace, laws: dict) -> float:
    """The mean of P_unloading − P_loading at the same bonded half-width c, over the c both
    branches cover, over |the pull-off|."""
    c, _ = half_widths(trace, laws)
    sel = branches(trace)
    cl, Pl = c[sel["loading"]], trace.load[sel["loading"]]
    cu, Pu = c[sel["unloading"]], trace.load[sel["unloading"]]
    grid = np.linspace(max(cl.min(), cu.min()), min(cl.max(), cu.max()), 50)
    mean = lambda x, y: np.array([y[np.abs(x - g) <= 0.5].mean() if np.any(np.abs(x - g) <= 0.5)  # noqa: E731
                                  else np.nan for g in grid])
    d = mean(cu, Pu) - mean(cl, Pl)
    return float(np.nanmean(d) / abs(trace.load[pulloff(trace)]))


def receding(trace, laws: dict) -> np.ndarray:
    """The retreat's samples from where the bonded zone recedes (c below its largest by half a
    spacing) on: before, its edge is pinned while the load falls (the rule's hysteresis)."""
    c, _ = half_widths(trace, laws)
    ret = np.flatnonzero(trace.retreating)
    out = np.zeros(trace.load.size, bool)
    out[ret[np.argmax(c[ret] < c[ret].max() - 0.5 * trace.spacing):]] = True
    return out


def pinned(trace, laws: dict, E: float, R: float) -> tuple[float, float, float, float]:
    """The pinned edge: the bonded half-width c_max the retreat starts from, the load at which
    it recedes, and where Maugis–Dugdale (σ0 = w/range) and JKR at the unloading law put the
    load at c_max (a contact of that c on the unloading branch)."""
    c, _ = half_widths(trace, laws)
    k = int(np.argmax(receding(trace, laws)))
    cmax = float(c[trace.retreating].max())
    if not adhesive(laws["unloading"]):
        return cmax, float(trace.load[k]), math.nan, math.nan
    th = Theory(E, laws["unloading"], R, mean=True)
    return cmax, float(trace.load[k]), float(th.md_of_c(np.array([cmax]))[0]), float(th.jkr(cmax))


def dep_row(label: str, R: float, t, laws: dict, E: float, spacing: float, h: float) -> str:
    """At the pull-off: c and JKR's a_c in spacings, the top-row automata held, c/h; the load's
    steps (``steps``); the hysteresis on the ball (``hysteresis``, ``pinned``: the load from the retreat's start to
    where the edge recedes, against where the theory would have it recede)."""
    c, _ = half_widths(t, laws)
    k = pulloff(t)
    cmax, P, md, jkr = pinned(t, laws, E, R)
    usable = adhesive(laws["unloading"])
    a_c = f"{ac.jkr_critical_half_width(R, E, laws['unloading'].w) / spacing:.1f}" if usable else "—"
    theory = f"{md:.1f} / {jkr:.1f}" if usable else "—"
    return (f"| {label} | {R:g} | {h:.1f} | {c[k] / spacing:.1f} | {a_c} | "
            f"{int(np.count_nonzero(t.attached[k] & t.surface))} | {c[k] / h:.3f} | "
            f"{steps(t, laws):.3f} | {hysteresis(t, laws):+.3f} | {cmax:.2f} | "
            f"{float(t.load[t.retreating][0]):.1f} → {P:.1f} | {theory} |")


def steps(trace, laws: dict) -> float:
    """The lattice's discreteness on the receding retreat: the median, over the numbers of
    automata held it passes through (one break after another), of how far the load moves while
    that number holds, over |the pull-off|."""
    rec = receding(trace, laws) & (trace.n_attached > 0)
    spans = [np.ptp(trace.load[rec & (trace.n_attached == v)]) for v in np.unique(trace.n_attached[rec])]
    return float(np.median(spans) / abs(trace.load[pulloff(trace)]))


def exponent(R: list[float], P: list[float]) -> float:
    """The slope of log|P| against log R (least squares)."""
    return float(np.polyfit(np.log(R), np.log(np.abs(P)), 1)[0])


def figure(name: str, flat, band, laws: dict, cases: dict, moduli: dict, path: Path,
           deep: dict | None = None) -> None:
    """Left: the interface law of each branch (the flat), with the two Dugdale laws of its w.
    Right, one panel per radius (its slowest run; its faster ones in grey, ``deep``'s, R →
    (label, trace), in green): P against c and a on both branches, with Maugis–Dugdale (P(c)
    thick, P(a) thin) and JKR at each branch's law and the Born modulus."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    radii = sorted({R for R, _ in cases})
    rows = math.ceil((1 + len(radii)) / 2)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 4.6 * rows), squeeze=False)
    axes = axes.ravel()
    for ax in axes[1 + len(radii):]:
        ax.set_visible(False)
    law_ax = axes[0]
    colours = {"loading": "tab:blue", "unloading": "tab:red"}
    length = np.count_nonzero(band & flat.surface) * laws["spacing"]
    for branch in BRANCHES:
        L = laws[branch]
        sel = flat.retreating == (branch == "unloading")
        front = flat.opening[sel][:, band & flat.surface].mean(axis=1)
        law_ax.plot(front, flat.traction[sel][:, band].sum(axis=1) / length, color=colours[branch],
                    lw=0.8, label=f"{branch}: w = {L.w:.3g}, σ_max = {L.peak:.3g}")
        if not adhesive(L):
            continue
        for sigma, h0, style in ((L.peak, L.dugdale_range, "--"), (L.dugdale_stress, L.range, ":")):
            law_ax.plot([L.opening0, L.opening0, L.opening0 + h0, L.opening0 + h0], [0, sigma, sigma, 0],
                        style, color=colours[branch], lw=0.8)
    law_ax.axhline(0, color="k", lw=0.5)
    law_ax.set(xlabel="surface opening Δ (top row, middle half)",
               ylabel="traction σ per unit length (> 0 adhesive)",
               title=f"{name}: the interface law (flat)\ndashed: Dugdale (w, σ_max); dotted: (w, range)",
               xlim=(min(laws[b].opening0 for b in BRANCHES) - 0.3,
                     max(laws[b].opening0 + np.nan_to_num(laws[b].range) for b in BRANCHES) + 1.3))
    law_ax.legend(fontsize=7)
    E = moduli["Born"]
    for ax, R in zip(axes[1:], radii):
        speeds = sorted(vy for r, vy in cases if r == R)
        top = 1.0
        for vy in speeds[1:]:
            trace = cases[(R, vy)]
            c, _ = half_widths(trace, laws)
            ax.plot(c[c > 0], trace.load[c > 0], ".", ms=1, color="0.6", label=f"model c, vy = {vy:g}")
        if deep and R in deep:
            what, other = deep[R]
            c, _ = half_widths(other, laws)
            ax.plot(c[c > 0], other.load[c > 0], ".", ms=1, color="tab:green", label=f"model c, {what}")
        trace = cases[(R, speeds[0])]
        c, a = half_widths(trace, laws)
        top = max(top, float(c.max()))
        for branch, sel in branches(trace).items():
            ax.plot(c[sel], trace.load[sel], ".", ms=2, color=colours[branch], label=f"model c, {branch}")
            on = sel & (a > 0)
            ax.plot(a[on], trace.load[on], "x", ms=2, color=colours[branch], alpha=0.4,
                    label=f"model a, {branch}")
            if not adhesive(laws[branch]):
                continue
            th = Theory(E, laws[branch], R)
            grid = np.geomspace(0.05, 1.2 * top, 300)
            P, cc = th.md(grid)
            ax.plot(cc, P, "-", color=colours[branch], lw=1.4, label=f"MD P(c), {branch}")
            ax.plot(grid, P, "-", color=colours[branch], lw=0.6, alpha=0.7)
            ax.plot(grid, th.jkr(grid), "--", color=colours[branch], lw=0.8, label=f"JKR, {branch}")
        ax.axhline(0, color="k", lw=0.5)
        ax.set(xlabel="half-width (c: bonded, a: compressed)", ylabel="load P per unit length",
               title=f"{name}, R = {R:g}, vy = {speeds[0]:g}, E* = {E:.3g}", xlim=(0, 1.15 * top),
               ylim=(1.5 * trace.load.min(), max(1.2 * trace.load.max(), 10)))
        ax.legend(fontsize=6, loc="upper left", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fall(trace, laws: dict) -> float:
    """How far the load falls on the retreat before the bonded zone recedes, over |the
    pull-off|."""
    k = int(np.argmax(receding(trace, laws)))
    return float((trace.load[trace.retreating][0] - trace.load[k]) / abs(trace.load[pulloff(trace)]))


def summary(name: str, laws: dict, slowest: dict, deep: dict, h: tuple, moduli: dict) -> str:
    """The departures in words, from the numbers above; ``deep``: R → (the preset's slab's
    run, the deep slab's; may be empty), ``h`` the two thicknesses; ``laws['w_sep']`` the
    flat's work of separation."""
    E, E_eff = moduli["Born"], moduli["effective"]
    L, w_sep = laws["unloading"], laws["w_sep"]
    radii = sorted(slowest)
    po = lambda t: float(t.load[pulloff(t)])  # noqa: E731
    unreached = [R for R in radii if not reached(slowest[R])]
    beyond_end = ("" if not unreached else
                  " At R = " + " / ".join(f"{R:g}" for R in unreached) + " the retreat ends (at "
                  + " / ".join(f"{slowest[R].height[-1]:+.1f}" for R in unreached) + " above the "
                  "surface) with the load still falling, at " + " / ".join(
                      f"{slowest[R].load[-1]:.1f} with {int(slowest[R].n_attached[-1])} automata held"
                      for R in unreached) + ": no pull-off was reached there, and its figures "
                  "below are the retreat's end, a bound (|P| larger still).")
    if not adhesive(L):
        lets_go = ("." + beyond_end if unreached else
                   ", at " + " / ".join(f"{slowest[R].height[pulloff(slowest[R])]:+.1f}" for R in radii)
                   + " above the surface with " + " / ".join(
                       f"{int(slowest[R].n_attached[pulloff(slowest[R])])}" for R in radii)
                   + " automata glued: the ball draws the slab's surface up with it before it lets go.")
        return (f"**{name}.** The flat's unloading law is no adhesive one (w = {L.w:.3f}, σ_max = "
                f"{L.peak:.3f}, range {L.range:.3f}): no JKR or Maugis–Dugdale curve exists at its w. "
                f"Its whole work of separation is W_sep = {w_sep:.3f} per unit length. The ball's "
                f"least load on its retreat is " + " / ".join(f"{po(slowest[R]):.2f}" for R in radii)
                + " at R = " + " / ".join(f"{r:g}" for r in radii) + ", "
                + " / ".join(f"{po(slowest[R]) / ac.jkr_pulloff(R, E, w_sep):.2f}" for R in radii)
                + " × JKR's pull-off at W_sep and the Born modulus" + lets_go)
    jkr = lambda t, R, E=E: po(t) / ac.jkr_pulloff(R, E, L.w)  # noqa: E731
    born = " / ".join(f"{jkr(slowest[R], R):.2f}" for R in radii)
    eff = " / ".join(f"{jkr(slowest[R], R, E_eff):.2f}" for R in radii)
    need = " / ".join(f"{jkr(slowest[R], R) ** 1.5 * L.w:.2f}" for R in radii)
    beyond = all(jkr(slowest[R], R) > 1 for R in radii)
    r0, r1 = min(radii), max(deep, default=None)
    thick = "; ".join(
        f"at R = {R:g} from {po(thin):.1f} to {po(deep_):.1f} ({po(deep_) / po(thin) - 1:+.1%}; "
        f"{jkr(thin, R):.2f} → {jkr(deep_, R):.2f} × JKR; c/h {thin.bonded()[pulloff(thin)] / h[0]:.3f} → "
        f"{deep_.bonded()[pulloff(deep_)] / h[1]:.3f})" for R, (thin, deep_) in sorted(deep.items()))
    return (f"**{name}.** The model pulls off at {born} × JKR's pull-off at R = "
            + " / ".join(f"{r:g}" for r in radii) + f" (Born modulus; {eff} at E* = {E_eff:g})"
            + (", beyond the largest pull-off Maugis–Dugdale allows for the measured w at any σ0 "
               "(JKR's, its λ → ∞ limit): no Dugdale law of this w and this modulus gives the "
               "model's pull-off. " if beyond else ". ")
            + f"JKR at the Born modulus would need w = {need} to match it (the flat measures "
            f"{L.w:.2f} ± {L.w_bound:.2f} for the interface, and {w_sep:.2f} for its whole work of "
            f"separation, the slab's energy lost at the breaks included). "
            + (f"The slab twice as thick (h {h[0]:.1f} → {h[1]:.1f}) moves the pull-off {thick}: "
               "the finite thickness's share of the excess. " if deep else "")
            + (f"At about the same c/h, R = {r0:g} on the preset's slab and R = {r1:g} on the deep one "
               f"pull off at {jkr(slowest[r0], r0):.2f} and {jkr(deep[r1][1], r1):.2f} × JKR's: the "
               f"excess grows with R beyond what the thickness explains, and no departure measured "
               f"here accounts for the rest. " if deep and r1 != r0 else "")
            + "On unloading the bonded zone stays pinned at its largest half-width while the load "
            "falls by " + " / ".join(f"{fall(slowest[R], laws):.2f}" for R in radii) + " of |the "
            "pull-off| (table above), past where Maugis–Dugdale and JKR at the unloading law "
            "would have it recede: the rule's hysteresis is not only the two branches' w. The load "
            "against c moves in steps of one automaton (figure): the bonded zone's half-width at "
            "pull-off is "
            + " / ".join(f"{slowest[r].bonded()[pulloff(slowest[r])] / laws['spacing']:.0f}" for r in radii)
            + " spacings." + beyond_end)


def rule_words(p: ModelParams) -> str:
    """The rule's capture and release thresholds in words (Eqs. 11–12 as the preset reads them)."""
    a = p.adhesion
    spread = f" (each drawn within ±{a.spread:.0%})" if a.spread else ""
    spread += ("; released, it may be captured again from the next step (rearm 'immediate')"
               if a.rearm == "immediate" else "; released, it is disarmed until it has left the "
               "capture belt (rearm 'leave')")
    if a.rule == "glue":
        return (f"glued (moving with the ball) when captured within δR_crit = {a.dR_crit:g}, released "
                f"at the displacement f_crit/k = {a.f_crit / a.k:g} from its place at capture{spread}")
    anchor = {"surface": f"on the ball's surface, rest {a.rest:g}", "attach": "at its place at capture"}
    opening = f" (the opening rest + f_crit/k = {a.rest + a.f_crit / a.k:.4g})" if a.anchor == "surface" else ""
    return (f"captured within δR_crit = {a.dR_crit:g}, its tether (k = {a.k:g}, anchored "
            f"{anchor.get(a.anchor, a.anchor)}) broken at the stretch f_crit/k = {a.f_crit / a.k:.4g}"
            f"{opening}{spread}")


def preset_report(name: str, done: dict, figures: Path) -> dict:
    """One preset's rows of each table, its sentences, its figure (written to ``figures``) and
    the agreement rows' best scores."""
    from taichi_adhesion.presets import preset

    p = preset(name)
    out: dict = {k: [] for k in ("laws", "fits", "pulls", "qs", "deps", "rules", "exponents",
                                  "moduli", "best")}
    flat = as_trace(done[("flat", name, 0.0, 0.0)])
    band = done[("flat", name, 0.0, 0.0)]["band"].astype(bool)
    cases = {(R, vy): as_trace(done[("ball", name, R, vy)]) for R, vy in CASES[name]}
    h = thickness(p)
    deeps = {(R, vy): as_trace(done[("deep", name, R, vy)]) for R, vy in DEEP[name]}
    h_deep = thickness(slab(name, "deep")) if deeps else math.nan
    label = f"{name}, {p.slab.columns} × {p.slab.rows}"
    deep_label = f"{name}, {p.slab.columns} × {DEEP_ROWS.get(name)}"
    spacing = next(iter(cases.values())).spacing
    laws: dict = {b: ac_law(flat, band, spacing, b == "unloading") for b in BRANCHES}
    laws["spacing"] = spacing
    ret = flat.retreating
    w_sep = ac.separation_work(flat.height[ret], flat.load[ret],
                               np.count_nonzero(flat.surface) * flat.spacing)
    moduli = {"Born": born_modulus(p), "effective": EFFECTIVE[name]}
    radii = sorted({R for R, _ in CASES[name]})
    laws["w_sep"] = w_sep
    for branch in BRANCHES:
        L = laws[branch]
        sep = f"{w_sep:.3f}" if branch == "unloading" else "—"
        if adhesive(L):
            lams = " / ".join(f"{ac.maugis_parameter(R, moduli['Born'], L.w, L.peak):.2f}" for R in radii)
            lams_mean = " / ".join(f"{ac.maugis_parameter(R, moduli['Born'], L.w, L.dugdale_stress):.2f}"
                                   for R in radii)
            derived = f"{L.range:.3f} | {L.dugdale_range:.3f} | {L.dugdale_stress:.3f} | {lams} | {lams_mean}"
        else:
            derived = (f"{L.range:.3f} | — | — | — | — (no adhesive law)" if math.isfinite(L.range)
                       else "— | — | — | — | — (never pulls)")
        out["laws"].append(f"| {name} | {branch} | {L.w:.3f} ± {L.w_bound:.3f} | {sep} | {L.peak:.3f} | "
                           f"{L.opening0:+.3f} | {derived} |")
    for (R, vy), trace in cases.items():
        out["fits"] += agreement_rows(label, R, vy, trace, laws, moduli, out["best"])
        out["pulls"].append(pulloff_row(label, R, vy, trace, laws, moduli))
    for (R, vy), trace in deeps.items():
        out["fits"] += agreement_rows(deep_label, R, vy, trace, laws, moduli, out["best"])
        out["pulls"].append(pulloff_row(deep_label, R, vy, trace, laws, moduli))
    slowest = {R: cases[(R, min(vy for r, vy in CASES[name] if r == R))] for R in radii}
    for R in radii:
        speeds = sorted(vy for r, vy in CASES[name] if r == R)
        for vy in speeds[1:]:
            q = quasi_static(cases[(R, speeds[0])], cases[(R, vy)])
            out["qs"].append(f"| {name} | {R:g} | {speeds[0]:g} / {vy:g} | {q['pulloff'][0]:.2f} / "
                             f"{q['pulloff'][1]:.2f} ({q['pulloff'][1] / q['pulloff'][0] - 1:+.2%}) | "
                             f"{q['loading']:.3f} | {q['unloading']:.3f} |")
    E = moduli["Born"]
    for R, t in slowest.items():
        out["deps"].append(dep_row(label, R, t, laws, E, spacing, h))
    for (R, _), trace in deeps.items():
        out["deps"].append(dep_row(deep_label, R, trace, laws, E, spacing, h_deep))
    pulls = [float(t.load[pulloff(t)]) for t in slowest.values()]
    usable = [b for b in BRANCHES if adhesive(laws[b])]
    md = (f", {exponent(radii, [Theory(E, laws['unloading'], R).md_pulloff for R in radii]):.3f} "
          "(Maugis–Dugdale at the unloading law, σ0 = σ_max)" if "unloading" in usable else "")
    bounds = [R for R in radii if not reached(slowest[R])]
    bound = (" — a fit to bounds: no pull-off reached at R = " + " / ".join(f"{R:g}" for R in bounds)
             if bounds else "")
    out["exponents"].append(f"- {name}: n = {exponent(radii, pulls):.3f} (model{bound}){md}, 1/3 (JKR)")
    lams = [ac.maugis_parameter(R, E, laws[b].w, s0) for R in radii for b in usable
            for s0 in (laws[b].peak, laws[b].dugdale_stress)]
    ratio = (f"w on unloading is {laws['unloading'].w / laws['loading'].w:.2f} × w on loading"
             if len(usable) == 2 else
             f"w on loading {laws['loading'].w:.3f}, on unloading {laws['unloading'].w:.3f}")
    where = (f"λ from {min(lams):.2f} to {max(lams):.2f} over the radii, the adhesive branches "
             "and the readings of σ0" if lams else "no adhesive branch, no λ")
    out["rules"].append(f"- **{name}**: an automaton {rule_words(p)}. {ratio}; {where}.")
    out["moduli"].append(f"  - {name}: the Born modulus {E:.4g} (docs/mechanics.md) and, as a "
                         f"second reading, {EFFECTIVE[name]:g}; the top row's spacing {spacing:.4f}.")
    out["summary"] = summary(name, laws, slowest, {R: (cases[(R, vy)], t) for (R, vy), t
                                                   in deeps.items()}, (h, h_deep), moduli)
    figures.mkdir(parents=True, exist_ok=True)
    figure(name, flat, band, laws, cases, moduli, figures / f"adhesive_contact_{name}.png",
           deep={R: (f"{DEEP_ROWS[name]} rows, vy = {vy:g}", t) for (R, vy), t in deeps.items()})
    return out


def not_run(names: list[str]) -> str:
    """What the report leaves out, in words."""
    skipped = [n for n in names if not DEEP[n]]
    missing = [n for n in CASES if n not in names]
    lines = []
    if skipped:
        lines.append(f"The slab twice as thick for {', '.join(skipped)} (DEEP holds none for {'it' if len(skipped) == 1 else 'them'}), cut "
                     "for time: on `sliding` its runs cost 1.4–3.7 times the preset's slab's.")
    if missing:
        lines.append(f"{', '.join(missing)}: not asked for in this run (`--presets`).")
    return "\n".join(lines) or "Nothing: every preset and case above was run."


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")),
                        platform.machine())
    except OSError:
        return platform.machine()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "adhesive_contact.md")
    ap.add_argument("--jobs", type=int, default=2, help="processes, one run each (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi threads per process")
    ap.add_argument("--presets", default="sliding,paper,calibrated",
                    help="comma-separated presets (default: all three)")
    ap.add_argument("--runs", type=Path, default=RUNS, help="where the runs and samples go")
    ap.add_argument("--reuse", action="store_true",
                    help="read the samples of --runs where present instead of running again")
    args = ap.parse_args()
    t0 = time.time()
    names = args.presets.split(",")
    todo = [("flat", n, 0.0, 0.0) for n in names] + [("ball", n, R, vy) for n in names
                                                     for R, vy in CASES[n]] \
        + [("deep", n, R, vy) for n in names for R, vy in DEEP[n]]
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=spawn) as pool:
        futures = {job: pool.submit(traced, *job, args.runs, args.reuse, args.threads) for job in todo}
        done = {}
        for job, future in futures.items():
            done[job] = future.result()
            print(f"[adhesive_contact] {job}: {float(done[job]['wall']):.0f} s "
                  f"({time.time() - t0:.0f} s)", flush=True)
    runs_wall = sum(float(d["wall"]) for d in done.values())
    parts = [preset_report(name, done, args.out.parent / "figures") for name in names]
    joined = {key: "\n".join(row for part in parts for row in part[key])
              for key in ("laws", "fits", "pulls", "qs", "deps", "rules", "exponents", "moduli")}
    best = [v for part in parts for v in part["best"]]
    timing = [f"{job[0]} {job[1]}" + (f" R = {job[2]:g}, vy = {job[3]:g}" if job[0] != "flat" else "")
              + f": {float(done[job]['wall']):.0f} s" for job in todo]
    command = "python scripts/adhesive_contact.py" + (
        "" if args.presets == ap.get_default("presets") else f" --presets {args.presets}") + (
        " --reuse" if args.reuse else "")
    text = TEMPLATE.format(
        command=command, date=datetime.date.today(), cpu=cpu_model(), cores=os.cpu_count(),
        wall=time.time() - t0, runs_wall=runs_wall,
        jobs="read back" if args.reuse else f"{args.jobs} at a time",
        reused=" (the runs' samples read back from runs/adhesive_contact/)" if args.reuse else "",
        **joined, best_lo=min(best), best_hi=max(best), timing="; ".join(timing),
        flat_vy=FLAT_VY, depth=DEPTH,
        flat_rise=", ".join(f"{FLAT_RISE[n]:g} ({n})" for n in names),
        rise="; ".join(f"{n} " + " / ".join(f"{RISE[n][R]:g}" for R in sorted(RISE[n])) + " at R = "
                       + " / ".join(f"{R:g}" for R in sorted(RISE[n])) for n in names),
        summary="\n\n".join(part["summary"] for part in parts),
        not_run=not_run(names),
        figures="\n".join(f"![{n}](figures/adhesive_contact_{n}.png)" for n in names))
    args.out.write_text(text)
    print(text)


def ac_law(flat, band, spacing: float, unloading: bool) -> ac.Law:
    from taichi_adhesion.studies.adhesive_contact import read_law

    return read_law(flat, band, spacing, unloading)


TEMPLATE = """\
# Adhesive normal contact and pull-off against JKR and Maugis–Dugdale

Issue 22, items 3–4. Generated by `{command}` on {date}, {cpu}, {cores} cores, in {wall:.0f} s{reused}
(the runs: {runs_wall:.0f} s of one core each, {jobs} — {timing}): edit the script,
not this file. The slab's elastic constants: docs/mechanics.md; its indentation without
adhesion: docs/indentation.md. Model units throughout; loads per unit length (plane strain).

## Method

- **The interface law, by a flat** (`studies/adhesive_contact.py` `flat`, read by
  `analysis/adhesive_contact.py` `law`). A ball of radius 1e6 (flat to 5e-4 over the slab)
  over the preset's slab cut to 60 columns (its own rows, so its surface as the contact's),
  every term and the adhesion rule on, lowered at speed {flat_vy:g} from 4 above the undeformed
  surface to 1 below it and raised to {flat_rise} above it. Every step, for each automaton of the top 6
  rows: its opening Δ (distance to the flat's surface), its traction t on the flat along the
  normal (> 0 pulling: the tether and Eqs. 6–7 together; for a glued automaton the slab's
  force on it, carried to the ball whole) and whether the rule holds it; read
  on the middle half of the width, away from the free sides. **w** per branch is the work per
  unit length of surface, Σ_i ∫ t_i dΔ_i over the automata / length (the trapezoid rule where
  an automaton's state holds; where it changes, the new state's traction over the interval),
  from the opening Δ0 where the total traction vanishes in contact outwards: on **unloading**
  from the retreat's last compressive sample to the end (what separating costs; a tether's
  energy at its break is lost), on **loading** from the start down to the first compressive
  sample, sign reversed (what closing releases, the capture's jump included: a captured
  automaton's tether pulls at once with k·(δR_crit − rest)). "±" is how far w could move with
  each capture or break anywhere in its sampling step. Each automaton's traction is a function
  of its own opening while its state holds under a tether (tests/test_adhesive_contact.py: to
  1e-5 of the closed form), so w does not depend on the flat's speed or path, only on Δ0 and the rule's
  thresholds; it is measured on each branch separately, never fitted to a curve below.
  **Range**: the top row's mean opening where its bonds break (unloading) or are captured
  (loading), less Δ0 — the rule's thresholds (below). **σ_max**:
  the largest mean traction of the middle half. On unloading it is where the peel from the
  flat's free sides reaches the middle (the rows there still rising when it arrives: figure,
  left), so it is a lower bound of the law's strength, not the law's own; hence two Dugdale
  laws of the measured w, σ0 = σ_max (h0 = w/σ_max) and σ0 = w/range (h0 = the range), and
  Maugis parameters λ = 4σ0/(π²E*²w/R)^(1/3) for both. **W_sep**, the flat's work of
  separation: −∫P dh per unit length of its surface over the retreat from zero load to its end
  (`separation_work`): the interface's w plus what the slab stored and lost when its bonds
  broke; with the glue reading (a glued automaton keeps its opening while held, so its ∫t dΔ
  is zero) the only measure of the work the pull does.
- **The ball** (`studies/adhesive_contact.py` `run`, the scene of
  `examples/adhesive_contact.toml`): the preset's minimised slab, the ball's bottom lowered at
  constant speed vy from 1.5 above the undeformed surface (the top row's mean height) to
  {depth:g} below it and raised through pull-off to a height above it ({rise}) (displacement control: the retreat is stable
  past the least load, which is the pull-off at fixed load), observables every 20 steps: the
  load P (the slab's vertical force on the ball, > 0 compressive); **c**, the half-width of
  the zone the rule holds (the cohesive zone's outer edge, Maugis–Dugdale's c: its automata
  open to the range before they break), each automaton counting one spacing (the top row's,
  below); **a**, the half-width of the top-row automata at most at the branch's Δ0
  (the compressed zone).
- **Theory**: JKR's cylinder P = πE*a²/(4R) − √(2πE*w·a) (pull-off at fixed load
  −¾(4πE*w²R)^(1/3) at a_c = (2wR²/(πE*))^(1/3)); the Maugis–Dugdale cylinder of Baney & Hui
  (ContactEngineering's Adhesion, `Adhesion.ReferenceSolutions.BaneyHui`: its load and cohesive
  zone, checked in the tests against the half-plane's elasticity — the load is the pressure's
  integral and the surface opens by w/σ0 at c; the library's `_pressure`, π/2 too large for
  its own load, is not used). Each branch against the theory at its own law's w (and σ0). E*
  per preset, the second reading the contact modulus the finite slab's depth response implies
  under a thin wall (docs/indentation.md):
{moduli}
- **Agreement**: the RMS over a branch's samples in contact of (P − P_theory(x))/|P_pull-off|
  (Maugis–Dugdale's at that branch's law and σ0 = σ_max), x = c or a as the column says: 0 is
  the theory; 0.1 is a curve a tenth of the pull-off off on average.

## The interface law

| preset | branch | w | W_sep | σ_max | Δ0 | range | w/σ_max | w/range | λ (σ_max) at R = 30 / 60 / 120 | λ (w/range) at R = 30 / 60 / 120 |
|---|---|---|---|---|---|---|---|---|---|---|
{laws}

The rules and their hysteresis (a tether captured at one opening and broken at a larger one
stores more energy at its break than it released at its capture), and where each preset's
contact lies between the JKR (λ → ∞) and DMT (λ → 0) limits:

{rules}

## Load against half-width

{figures}

Left: the flat's law on each branch (traction against the top row's mean opening, middle
half) with its two Dugdale laws. Right: P against c (dots) and a (crosses) on loading (blue)
and unloading (red), Maugis–Dugdale at each branch's law (σ0 = σ_max; thick: P(c), thin: P(a))
and JKR (dashed), Born modulus; grey: the same radius at twice the speed; green: the slab twice
as thick.

Agreement (RMS over |the Maugis–Dugdale pull-off|; "receding": the retreat from where c first
falls half a spacing below its largest, the edge no longer pinned):

| slab | R | vy | branch | E* | λ (σ_max / w/range) | samples | MD P(c), σ_max | MD P(c), w/range | MD P(c), w/range, receding | MD P(a), σ_max | JKR P(c) | JKR P(a) |
|---|---|---|---|---|---|---|---|---|---|---|---|---|
{fits}

In every row the closest of these curves misses the model's load by {best_lo:.2f} to
{best_hi:.2f} of the pull-off (RMS): on both branches, at every radius, on both slabs and at
both moduli the model's P against half-width departs from Maugis–Dugdale and from JKR.

## Pull-off

The retreat's least load against JKR / Maugis–Dugdale (σ_max) / Maugis–Dugdale (w/range) at
the unloading law, the model over each in brackets (— where the law is no adhesive one); then
JKR at the flat's whole work of separation W_sep, the bound the slab's lost energy sets;
"held": automata held at the pull-off, and at the retreat's end (0: separated).

| slab | R | vy | P model | height | c | a | JKR a_c (Born) | Born: JKR / MD / MD (model / each) | effective: JKR / MD / MD (model / each) | JKR at W_sep, Born (model / it) | held |
|---|---|---|---|---|---|---|---|---|---|---|---|
{pulls}

Against the radius (the preset's slab, slowest run per R): |P| ∝ R^n with

{exponents}

## Quasi-static

The same radius at two speeds: the pull-offs, and the RMS over the ball's height of the
faster run's P less the slower's, over |the slower's pull-off|, per branch.

| preset | R | vy | pull-off | loading | unloading |
|---|---|---|---|---|---|
{qs}

## Where the model departs, measured

At the pull-off: c and JKR's critical half-width a_c (Born modulus, unloading w) in spacings,
the top-row automata held, c over the slab's thickness h; "step": the lattice's discreteness,
the median over the numbers of automata held that the receding retreat passes through (one
break after another) of how far the load moves while that number holds, over |the pull-off|;
"hysteresis": the mean of
P_unloading − P_loading at the same c over the c both branches cover, over |the pull-off|;
the pinned edge: the bonded half-width c_max the retreat starts from, the load from the
retreat's start to where the edge recedes, and the load Maugis–Dugdale (w/range) / JKR at the
unloading law give at c_max.

| slab | R | h | c / spacing | a_c / spacing | top row held | c / h | step | hysteresis | c_max | P: start → recedes | MD / JKR at c_max |
|---|---|---|---|---|---|---|---|---|---|---|---|
{deps}

{summary}

## Not run

{not_run}
"""


if __name__ == "__main__":
    main()
