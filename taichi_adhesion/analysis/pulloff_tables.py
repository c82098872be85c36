"""docs/adhesive_contact.md's table rows and its departures in words (issue 22 items 3–4), from
analysis/pulloff.py's readings of a ball's runs and a flat's laws: per run the agreement with
Maugis–Dugdale and JKR (``agreement_rows``), the pull-off (``pulloff_row``) and where the model
departs (``dep_row``); per preset the summary (``summary``) and the rule in words
(``rule_words``).
"""
from __future__ import annotations

import math

import numpy as np

from ..params import ModelParams
from . import adhesive_contact as ac
from .pulloff import (Theory, adhesive, branches, fall, half_widths, hysteresis, pinned, pulloff,
                      reached, receding, score, steps, unreached)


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


def dep_row(label: str, R: float, t, laws: dict, E: float, spacing: float, h: float) -> str:
    """At the pull-off: c and JKR's a_c in spacings, the top-row automata held, c/h; the load's
    steps (``steps``); the hysteresis on the ball (``hysteresis``, ``pinned``: the load from the
    retreat's start to where the edge recedes, against where the theory would have it
    recede)."""
    c, _ = half_widths(t, laws)
    k = pulloff(t)
    cmax, P, md, jkr = pinned(t, laws, E, R)
    usable = adhesive(laws["unloading"])
    a_c = (f"{ac.jkr_critical_half_width(R, E, laws['unloading'].w) / spacing:.1f}" if usable
           else "—")
    theory = f"{md:.1f} / {jkr:.1f}" if usable else "—"
    return (f"| {label} | {R:g} | {h:.1f} | {c[k] / spacing:.1f} | {a_c} | "
            f"{int(np.count_nonzero(t.attached[k] & t.surface))} | {c[k] / h:.3f} | "
            f"{steps(t, laws):.3f} | {hysteresis(t, laws):+.3f} | {cmax:.2f} | "
            f"{float(t.load[t.retreating][0]):.1f} → {P:.1f} | {theory} |")


def summary(name: str, laws: dict, slowest: dict, deep: dict, h: tuple, moduli: dict) -> str:
    """The departures in words, from the numbers above; ``deep``: R → (the preset's slab's
    run, the deep slab's; may be empty), ``h`` the two thicknesses; ``laws['w_sep']`` the
    flat's work of separation."""
    E, E_eff = moduli["Born"], moduli["effective"]
    L, w_sep = laws["unloading"], laws["w_sep"]
    radii = sorted(slowest)
    po = lambda t: float(t.load[pulloff(t)])  # noqa: E731
    bounds = unreached(slowest)
    beyond_end = ("" if not bounds else
                  " At R = " + " / ".join(f"{R:g}" for R in bounds) + " the retreat ends (at "
                  + " / ".join(f"{slowest[R].height[-1]:+.1f}" for R in bounds) + " above the "
                  "surface) with the load still falling, at " + " / ".join(
                      f"{slowest[R].load[-1]:.1f} with {int(slowest[R].n_attached[-1])} "
                      "automata held" for R in bounds)
                  + ": no pull-off was reached there, and its figures "
                  "below are the retreat's end, a bound (|P| larger still).")
    if not adhesive(L):
        lets_go = ("." + beyond_end if bounds else
                   ", at " + " / ".join(f"{slowest[R].height[pulloff(slowest[R])]:+.1f}"
                                        for R in radii)
                   + " above the surface with " + " / ".join(
                       f"{int(slowest[R].n_attached[pulloff(slowest[R])])}" for R in radii)
                   + " automata glued: the ball draws the slab's surface up with it before it "
                   "lets go.")
        return (f"**{name}.** The flat's unloading law is no adhesive one (w = {L.w:.3f}, σ_max = "
                f"{L.peak:.3f}, range {L.range:.3f}): no JKR or Maugis–Dugdale curve exists at "
                f"its w. Its whole work of separation is W_sep = {w_sep:.3f} per unit length. "
                "The ball's least load on its retreat is "
                + " / ".join(f"{po(slowest[R]):.2f}" for R in radii)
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
        f"{jkr(thin, R):.2f} → {jkr(deep_, R):.2f} × JKR; "
        f"c/h {thin.bonded()[pulloff(thin)] / h[0]:.3f} → "
        f"{deep_.bonded()[pulloff(deep_)] / h[1]:.3f})"
        for R, (thin, deep_) in sorted(deep.items()))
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
            + (f"At about the same c/h, R = {r0:g} on the preset's slab and R = {r1:g} on the deep "
               f"one pull off at {jkr(slowest[r0], r0):.2f} and {jkr(deep[r1][1], r1):.2f} × "
               f"JKR's: the excess grows with R beyond what the thickness explains, and no "
               f"departure measured here accounts for the rest. " if deep and r1 != r0 else "")
            + "On unloading the bonded zone stays pinned at its largest half-width while the load "
            "falls by " + " / ".join(f"{fall(slowest[R], laws):.2f}" for R in radii) + " of |the "
            "pull-off| (table above), past where Maugis–Dugdale and JKR at the unloading law "
            "would have it recede: the rule's hysteresis is not only the two branches' w. The load "
            "against c moves in steps of one automaton (figure): the bonded zone's half-width at "
            "pull-off is "
            + " / ".join(f"{slowest[r].bonded()[pulloff(slowest[r])] / laws['spacing']:.0f}"
                         for r in radii)
            + " spacings." + beyond_end)


def rule_words(p: ModelParams) -> str:
    """The rule's capture and release thresholds in words (Eqs. 11–12 as the preset reads
    them)."""
    a = p.adhesion
    spread = f" (each drawn within ±{a.spread:.0%})" if a.spread else ""
    spread += ("; released, it may be captured again from the next step (rearm 'immediate')"
               if a.rearm == "immediate" else "; released, it is disarmed until it has left the "
               "capture belt (rearm 'leave')")
    if a.rule == "glue":
        return (f"glued (moving with the ball) when captured within δR_crit = {a.dR_crit:g}, "
                f"released at the displacement f_crit/k = {a.f_crit / a.k:g} from its place at "
                f"capture{spread}")
    anchor = {"surface": f"on the ball's surface, rest {a.rest:g}",
              "attach": "at its place at capture"}
    opening = (f" (the opening rest + f_crit/k = {a.rest + a.f_crit / a.k:.4g})"
               if a.anchor == "surface" else "")
    return (f"captured within δR_crit = {a.dR_crit:g}, its tether (k = {a.k:g}, anchored "
            f"{anchor.get(a.anchor, a.anchor)}) broken at the stretch f_crit/k = "
            f"{a.f_crit / a.k:.4g}{opening}{spread}")
