"""Figures 7–8 of the speed study (issue 23; scripts/friction_figures.py): the friction stress
against log Vx with the regimes, the contact length's drift and the washboard's share; the
attached and velocity maps of the top row in the ball's frame."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.analysis.friction_speeds import contact_changed
from taichi_adhesion.io.h5md import open_run

REGIME_COLOURS = {"steady": "tab:blue", "periodic": "tab:orange", "irregular": "tab:red",
                  "": "lightgrey"}
MAP_SPEEDS = (0.1, 1.0, 5.623)
"""Figure 8's speeds (P = 25): the slowest, the paper's and the fastest."""
MAP_DISTANCE = 10.0
"""Figure 8 shows this many spacings of sliding from the analysed span's start."""
GROWTH_SPEED = 0.316
"""Figure 8's last row: P = −5 at this speed over the whole pull, the contact growing."""


def fig7(rows: list[dict[str, Any]], path: Path) -> None:
    """τ = F/A against log Vx (spread, standard error, regime), the contact length over the
    span's first and last fifth, and the washboard lines' share of the friction's power."""
    fig = Figure(figsize=(14, 4.2), layout="constrained")
    ax_tau, ax_a, ax_wash = fig.subplots(1, 3, sharex=True)
    for load, marker in ((25.0, "o"), (-5.0, "s")):
        sel = sorted((r for r in rows if r["scene.load"] == load), key=lambda r: r["scene.vx"])
        v = np.array([r["scene.vx"] for r in sel])
        tau = np.array([r["tau_span"] for r in sel])
        spread = np.array([r["friction_std"] / r["A_span"] for r in sel])
        sem = np.array([r["friction_sem"] / r["A_span"] for r in sel])
        ax_tau.fill_between(v, tau - spread, tau + spread, alpha=0.15, color="grey")
        ax_tau.plot(v, tau, color="grey", lw=0.8)
        ax_tau.errorbar(v, tau, yerr=np.nan_to_num(sem), fmt="none", ecolor="k", capsize=2)
        for r, t in zip(sel, tau):
            colour = REGIME_COLOURS.get(r["regime"], "lightgrey")
            changed = contact_changed(r)
            ax_tau.scatter(r["scene.vx"], t, marker=marker, s=45, zorder=3,
                           edgecolor=colour if changed else "k", color="w" if changed else colour,
                           linewidths=1.5)
        ax_a.vlines(v, [r["A_first"] for r in sel], [r["A_last"] for r in sel], color="grey")
        ax_a.plot(v, [r["A_first"] for r in sel], marker=marker, ls="", color="w",
                  markeredgecolor="k", label=f"first fifth, P = {load:g}")
        ax_a.plot(v, [r["A_last"] for r in sel], marker=marker, ls="", color="k",
                  label=f"last fifth, P = {load:g}")
        ax_wash.plot(v, [r["washboard_fraction"] for r in sel], marker=marker, color="k",
                     label=f"washboard share, P = {load:g}")
        ax_wash.plot(v, [r["peak_fraction"] for r in sel], marker=marker, color="tab:green",
                     ls="--", label=f"strongest line's share, P = {load:g}")
        ax_tau.plot([], [], marker=marker, ls="", color="w", markeredgecolor="k",
                    label=f"P = {load:g}")
    for regime, colour in REGIME_COLOURS.items():
        if regime and any(r["regime"] == regime for r in rows):
            ax_tau.scatter([], [], color=colour, edgecolor="k", label=regime)
    ax_tau.scatter([], [], color="w", edgecolor="grey", label="contact changed in the span")
    ax_tau.set(xscale="log", xlabel="$V_x$", ylabel=r"$\tau = F/A$",
               title="(a) friction stress: mean, spread (band), standard error")
    ax_tau.legend(fontsize="x-small")
    ax_a.set(xscale="log", xlabel="$V_x$", ylabel="contact length A",
             title="(b) contact length over the span's first and last fifth")
    ax_a.legend(fontsize="x-small")
    ax_wash.set(xscale="log", xlabel="$V_x$", ylabel="share of the friction's power",
                ylim=(0, 1.05), title="(c) the lattice's washboard lines $f = kV/a$")
    ax_wash.legend(fontsize="x-small")
    fig.savefig(path, dpi=130)


def fig8(runs: Path, rows: list[dict[str, Any]], path: Path) -> None:
    """The attached map and the top row's velocity map: P = 25 at MAP_SPEEDS over MAP_DISTANCE
    spacings from the analysed span's start, and P = −5 at GROWTH_SPEED over the whole pull
    (its run file read from the directory ``runs``)."""
    def nearest(load: float, v: float) -> dict[str, Any]:
        return min((r for r in rows if r["scene.load"] == load),
                   key=lambda r: abs(r["scene.vx"] - v))

    panels = [(nearest(25.0, v), None, MAP_DISTANCE) for v in MAP_SPEEDS]
    grow = nearest(-5.0, GROWTH_SPEED)
    panels.append((grow, cm.contact_map(open_run(runs / grow["file"])), math.inf))
    fig = Figure(figsize=(11, 10.5), layout="constrained")
    axes = fig.subplots(len(panels), 2)
    for (ax_att, ax_vx), (r, m, distance) in zip(axes, panels):
        m, v = m or r["map"], r["scene.vx"]
        s = (m.t - m.t[0]) * v  # sliding distance in spacings (a = 1)
        keep = s <= distance
        extent = (m.xi[0], m.xi[-1], s[keep][-1], 0.0)
        ax_att.imshow(m.attached[keep], aspect="auto", extent=extent, cmap="Greys", vmin=0, vmax=1,
                      interpolation="nearest")
        rear, front = cm.edges(m)
        ax_att.plot(rear[keep], s[keep], color="tab:red", lw=0.7, label="rear edge")
        ax_att.plot(front[keep], s[keep], color="tab:blue", lw=0.7, label="front edge")
        since = "the pull's start" if math.isinf(distance) else "the span's start"
        ax_att.set(ylabel=f"sliding distance / a\nfrom {since}",
                   title=f"attached, $V_x$ = {v:g}, P = {r['scene.load']:g}")
        ax_att.legend(fontsize="x-small", loc="lower right")
        image = ax_vx.imshow(m.vx[keep] / v, aspect="auto", extent=extent, cmap="coolwarm",
                             vmin=-2, vmax=2, interpolation="nearest")
        fig.colorbar(image, ax=ax_vx, label="$v_x / V_x$")
        c = r.get("vx_c")
        ax_vx.set(title="top row's $v_x$"
                  + (f"; a pattern at {c:+.2g} $V_x$" if c is not None else ""))
    for ax in axes[-1]:
        ax.set_xlabel(r"$\xi = x - X_{ball}$")
    fig.savefig(path, dpi=110)
