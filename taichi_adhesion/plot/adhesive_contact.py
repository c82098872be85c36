"""docs/adhesive_contact.md's figure per preset (issue 22 items 3–4): the flat's interface law
on each branch with its two Dugdale laws, and per radius the ball's load against its bonded and
compressed half-widths beside Maugis–Dugdale and JKR (analysis/pulloff.py's ``Theory``)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis.pulloff import BRANCHES, Theory, adhesive, branches, half_widths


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
            law_ax.plot([L.opening0, L.opening0, L.opening0 + h0, L.opening0 + h0],
                        [0, sigma, sigma, 0],
                        style, color=colours[branch], lw=0.8)
    law_ax.axhline(0, color="k", lw=0.5)
    law_ax.set(xlabel="surface opening Δ (top row, middle half)",
               ylabel="traction σ per unit length (> 0 adhesive)",
               title=f"{name}: the interface law (flat)\n"
                     "dashed: Dugdale (w, σ_max); dotted: (w, range)",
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
            ax.plot(c[c > 0], trace.load[c > 0], ".", ms=1, color="0.6",
                    label=f"model c, vy = {vy:g}")
        if deep and R in deep:
            what, other = deep[R]
            c, _ = half_widths(other, laws)
            ax.plot(c[c > 0], other.load[c > 0], ".", ms=1, color="tab:green",
                    label=f"model c, {what}")
        trace = cases[(R, speeds[0])]
        c, a = half_widths(trace, laws)
        top = max(top, float(c.max()))
        for branch, sel in branches(trace).items():
            ax.plot(c[sel], trace.load[sel], ".", ms=2, color=colours[branch],
                    label=f"model c, {branch}")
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
