"""docs/adhesive_contact.md and its figures (issue 22 items 3–4): per preset the flat's law on
each branch, the ball's runs against JKR and Maugis–Dugdale (analysis/pulloff.py's readings,
analysis/pulloff_tables.py's rows and words), its figure (plot/adhesive_contact.py); the page's
text. The runs: studies/adhesive_contact.py; run by scripts/adhesive_contact.py.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis import adhesive_contact as ac
from ..analysis import mechanics as m
from ..analysis.pulloff import (BRANCHES, Theory, adhesive, exponent, pulloff, quasi_static,
                                unreached)
from ..analysis.pulloff_tables import agreement_rows, dep_row, pulloff_row, rule_words, summary
from ..params import ModelParams
from ..plot.adhesive_contact import figure
from ..presets import preset
from .adhesive_contact import (CASES, DEEP, DEEP_ROWS, DEPTH, FLAT_RISE, FLAT_VY, RISE, Trace,
                               as_trace, read_law, slab, thickness)


EFFECTIVE = {"sliding": 44.2, "paper": 4.41, "calibrated": 4.41}
"""The contact modulus the finite slab's indentation implies (docs/indentation.md: the fit of
the depth response to the finite layer's, all depths, thin wall Rrep = 0.1)."""


def born_modulus(p: ModelParams) -> float:
    """E* of the lattice's Born constants at zero pressure (docs/mechanics.md)."""
    return m.born(p, m.equilibrium_spacing(p)).contact_modulus


def flat_laws(flat: Trace, band: np.ndarray, spacing: float) -> dict:
    """The flat's law on each branch (``read_law`` per unit length of a surface of ``spacing``
    per automaton, the contact's slab), with 'spacing' and 'w_sep' (its work of separation)."""
    laws: dict = {b: read_law(flat, band, spacing, b == "unloading") for b in BRANCHES}
    laws["spacing"] = spacing
    ret = flat.retreating
    laws["w_sep"] = ac.separation_work(flat.height[ret], flat.load[ret],
                                       np.count_nonzero(flat.surface) * flat.spacing)
    return laws


def law_rows(name: str, laws: dict, E: float, radii: list[float]) -> list[str]:
    """The interface law's table: per branch w, W_sep (unloading), σ_max, Δ0, the range, the two
    Dugdale laws and their Maugis parameters at each radius (where the law is adhesive)."""
    out = []
    for branch in BRANCHES:
        L = laws[branch]
        sep = f"{laws['w_sep']:.3f}" if branch == "unloading" else "—"
        if adhesive(L):
            lams = " / ".join(f"{ac.maugis_parameter(R, E, L.w, L.peak):.2f}" for R in radii)
            lams_mean = " / ".join(f"{ac.maugis_parameter(R, E, L.w, L.dugdale_stress):.2f}"
                                   for R in radii)
            derived = (f"{L.range:.3f} | {L.dugdale_range:.3f} | {L.dugdale_stress:.3f} | "
                       f"{lams} | {lams_mean}")
        else:
            derived = (f"{L.range:.3f} | — | — | — | — (no adhesive law)" if math.isfinite(L.range)
                       else "— | — | — | — | — (never pulls)")
        out.append(f"| {name} | {branch} | {L.w:.3f} ± {L.w_bound:.3f} | {sep} | "
                   f"{L.peak:.3f} | {L.opening0:+.3f} | {derived} |")
    return out


def quasi_static_rows(name: str, cases: dict) -> list[str]:
    """Per radius of ``cases`` ((R, vy) → trace), its slowest run against each faster one."""
    out = []
    for R in sorted({R for R, _ in cases}):
        speeds = sorted(vy for r, vy in cases if r == R)
        for vy in speeds[1:]:
            q = quasi_static(cases[(R, speeds[0])], cases[(R, vy)])
            out.append(f"| {name} | {R:g} | {speeds[0]:g} / {vy:g} | {q['pulloff'][0]:.2f} / "
                       f"{q['pulloff'][1]:.2f} ({q['pulloff'][1] / q['pulloff'][0] - 1:+.2%}) | "
                       f"{q['loading']:.3f} | {q['unloading']:.3f} |")
    return out


def exponent_line(name: str, slowest: dict, laws: dict, E: float) -> str:
    """The pull-off's exponent in R (``slowest``: R → trace), the model's (a fit to bounds where
    a run reached no pull-off) and Maugis–Dugdale's at the unloading law where adhesive."""
    radii = sorted(slowest)
    pulls = [float(slowest[R].load[pulloff(slowest[R])]) for R in radii]
    md = (f", {exponent(radii, [Theory(E, laws['unloading'], R).md_pulloff for R in radii]):.3f} "
          "(Maugis–Dugdale at the unloading law, σ0 = σ_max)" if adhesive(laws["unloading"])
          else "")
    bounds = unreached(slowest)
    bound = (" — a fit to bounds: no pull-off reached at R = "
             + " / ".join(f"{R:g}" for R in bounds) if bounds else "")
    return f"- {name}: n = {exponent(radii, pulls):.3f} (model{bound}){md}, 1/3 (JKR)"


def rule_line(name: str, p: ModelParams, laws: dict, E: float, radii: list[float]) -> str:
    """The rule in words, its two branches' w and where its contact lies between JKR and DMT."""
    usable = [b for b in BRANCHES if adhesive(laws[b])]
    lams = [ac.maugis_parameter(R, E, laws[b].w, s0) for R in radii for b in usable
            for s0 in (laws[b].peak, laws[b].dugdale_stress)]
    ratio = (f"w on unloading is {laws['unloading'].w / laws['loading'].w:.2f} × w on loading"
             if len(usable) == 2 else
             f"w on loading {laws['loading'].w:.3f}, on unloading {laws['unloading'].w:.3f}")
    where = (f"λ from {min(lams):.2f} to {max(lams):.2f} over the radii, the adhesive branches "
             "and the readings of σ0" if lams else "no adhesive branch, no λ")
    return f"- **{name}**: an automaton {rule_words(p)}. {ratio}; {where}."


def preset_report(name: str, done: dict, figures: Path) -> dict:
    """One preset's rows of each table, its sentences, its figure (written to ``figures``) and
    the agreement rows' best scores; ``done``: ``traced``'s samples per job (``jobs``)."""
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
    laws = flat_laws(flat, band, spacing)
    moduli = {"Born": born_modulus(p), "effective": EFFECTIVE[name]}
    E = moduli["Born"]
    radii = sorted({R for R, _ in CASES[name]})
    out["laws"] = law_rows(name, laws, E, radii)
    for slab_label, runs in ((label, cases), (deep_label, deeps)):
        for (R, vy), trace in runs.items():
            out["fits"] += agreement_rows(slab_label, R, vy, trace, laws, moduli, out["best"])
            out["pulls"].append(pulloff_row(slab_label, R, vy, trace, laws, moduli))
    slowest = {R: cases[(R, min(vy for r, vy in CASES[name] if r == R))] for R in radii}
    out["qs"] = quasi_static_rows(name, cases)
    out["deps"] = ([dep_row(label, R, t, laws, E, spacing, h) for R, t in slowest.items()]
                   + [dep_row(deep_label, R, t, laws, E, spacing, h_deep)
                      for (R, _), t in deeps.items()])
    out["exponents"].append(exponent_line(name, slowest, laws, E))
    out["rules"].append(rule_line(name, p, laws, E, radii))
    out["moduli"].append(f"  - {name}: the Born modulus {E:.4g} (docs/mechanics.md) and, as a "
                         f"second reading, {EFFECTIVE[name]:g}; the top row's spacing "
                         f"{spacing:.4f}.")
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
        them = "it" if len(skipped) == 1 else "them"
        lines.append(f"The slab twice as thick for {', '.join(skipped)} (DEEP holds none for "
                     f"{them}), cut for time: on `sliding` its runs cost 1.4–3.7 times the "
                     "preset's slab's.")
    if missing:
        lines.append(f"{', '.join(missing)}: not asked for in this run (`--presets`).")
    return "\n".join(lines) or "Nothing: every preset and case above was run."


def closest(best: list[float]) -> str:
    """The agreement table's conclusion from each row's best score (``agreement_rows``), or,
    where no branch had an adhesive law (no theory to score), that."""
    if not best:
        return ("No row has a branch with an adhesive law (w, σ_max and range > 0): there is no "
                "Maugis–Dugdale or\nJKR curve to score the model's load against.")
    return (f"In every row the closest of these curves misses the model's load by {min(best):.2f} "
            f"to\n{max(best):.2f} of the pull-off (RMS): on both branches, at every radius, on "
            "both slabs and at\nboth moduli the model's P against half-width departs from "
            "Maugis–Dugdale and from JKR.")


def text(names: list[str], parts: list[dict], done: dict, **stamp) -> str:
    """The page of the presets ``names``: their ``preset_report`` ``parts`` and the runs'
    samples ``done`` (their wall times); ``stamp``: its command, date, cpu, cores, wall time,
    how the runs were had (jobs) and whether read back (reused)."""
    joined = {key: "\n".join(row for part in parts for row in part[key])
              for key in ("laws", "fits", "pulls", "qs", "deps", "rules", "exponents", "moduli")}
    best = [v for part in parts for v in part["best"]]
    timing = [f"{job[0]} {job[1]}" + (f" R = {job[2]:g}, vy = {job[3]:g}" if job[0] != "flat"
                                      else "") + f": {float(d['wall']):.0f} s"
              for job, d in done.items()]
    return TEMPLATE.format(
        **stamp, runs_wall=sum(float(d["wall"]) for d in done.values()),
        **joined, closest=closest(best), timing="; ".join(timing),
        flat_vy=FLAT_VY, depth=DEPTH,
        flat_rise=", ".join(f"{FLAT_RISE[n]:g} ({n})" for n in names),
        rise="; ".join(f"{n} " + " / ".join(f"{RISE[n][R]:g}" for R in sorted(RISE[n])) + " at R = "
                       + " / ".join(f"{R:g}" for R in sorted(RISE[n])) for n in names),
        summary="\n\n".join(part["summary"] for part in parts),
        not_run=not_run(names),
        figures="\n".join(f"![{n}](figures/adhesive_contact_{n}.png)" for n in names))


TEMPLATE = """\
# Adhesive normal contact and pull-off against JKR and Maugis–Dugdale

Issue 22, items 3–4. Generated by `{command}` on {date}, {cpu}, {cores} cores, in {wall:.0f} \
s{reused}
(the runs: {runs_wall:.0f} s of one core each, {jobs} — {timing}): edit the script,
not this file. The slab's elastic constants: docs/mechanics.md; its indentation without
adhesion: docs/indentation.md. Model units throughout; loads per unit length (plane strain).

## Method

- **The interface law, by a flat** (`studies/adhesive_contact.py` `flat`, read by
  `analysis/adhesive_contact.py` `law`). A ball of radius 1e6 (flat to 5e-4 over the slab)
  over the preset's slab cut to 60 columns (its own rows, so its surface as the contact's),
  every term and the adhesion rule on, lowered at speed {flat_vy:g} from 4 above the undeformed
  surface to 1 below it and raised to {flat_rise} above it. Every step, for each automaton of the \
top 6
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
  1e-5 of the closed form), so w does not depend on the flat's speed or path, only on Δ0 and the \
rule's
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
  {depth:g} below it and raised through pull-off to a height above it ({rise}) (displacement \
control: the retreat is stable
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

| preset | branch | w | W_sep | σ_max | Δ0 | range | w/σ_max | w/range | λ (σ_max) at R = 30 / 60 \
/ 120 | λ (w/range) at R = 30 / 60 / 120 |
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

| slab | R | vy | branch | E* | λ (σ_max / w/range) | samples | MD P(c), σ_max | MD P(c), w/range \
| MD P(c), w/range, receding | MD P(a), σ_max | JKR P(c) | JKR P(a) |
|---|---|---|---|---|---|---|---|---|---|---|---|---|
{fits}

{closest}

## Pull-off

The retreat's least load against JKR / Maugis–Dugdale (σ_max) / Maugis–Dugdale (w/range) at
the unloading law, the model over each in brackets (— where the law is no adhesive one); then
JKR at the flat's whole work of separation W_sep, the bound the slab's lost energy sets;
"held": automata held at the pull-off, and at the retreat's end (0: separated).

| slab | R | vy | P model | height | c | a | JKR a_c (Born) | Born: JKR / MD / MD (model / each) \
| effective: JKR / MD / MD (model / each) | JKR at W_sep, Born (model / it) | held |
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

| slab | R | h | c / spacing | a_c / spacing | top row held | c / h | step | hysteresis | c_max | \
P: start → recedes | MD / JKR at c_max |
|---|---|---|---|---|---|---|---|---|---|---|---|
{deps}

{summary}

## Not run

{not_run}
"""
