"""Figures 9–10 and video K1 of the kinetic preset's speed studies (issue 35;
scripts/kinetic_figures.py): τ against log Vx beside the mean field and `sliding`'s τ(V), the
regime map over (P, Vx), and the contact of the run whose falls are the largest in bonds."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from taichi_adhesion.analysis import speeds
from taichi_adhesion.analysis.kinetic_speeds import Found, regime_of
from taichi_adhesion.plot.contact_video import write_contact_video

MARKERS = {"steady": "o", "periodic": "s", "irregular": "^"}
SLIDING_TAU = {25.0: ((0.1, 0.178, 0.316, 0.562, 1.0, 1.778, 3.162, 5.623),
                      (0.224, 0.227, 0.224, 0.222, 0.22, 0.222, 0.232, 0.262))}
"""`sliding`'s τ at P = 25 from docs/friction_speeds.md (its runs are not in the repository)."""


def fig9(pts: list[speeds.SpeedPoint], grid: np.ndarray, tau_mf: np.ndarray, out: Path) -> None:
    """Figure 9: τ over the seeds against log Vx per load, each seed's regime marked, the mean
    field's τ over ``grid`` and `sliding`'s; fig9.png and fig9.pdf in ``out``."""
    fig = Figure(figsize=(7.0, 4.5))
    ax = fig.add_subplot()
    for k, load in enumerate(sorted({p.load for p in pts}, reverse=True)):
        row = [p for p in pts if p.load == load]
        v = np.array([p.speed for p in row])
        colour = f"C{k}"
        ax.errorbar(v, [p.tau for p in row], yerr=[p.tau_sd for p in row], color=colour,
                    capsize=3, lw=1, label=f"kinetic, P = {load:g}")
        for p in row:
            for regime in set(p.regimes):
                ax.plot(p.speed, p.tau, MARKERS.get(regime, "x"), color=colour, mfc="none", ms=8)
    ax.plot(grid, tau_mf, "k--", lw=1, label="mean field (independent bonds)")
    for load, (v, tau) in SLIDING_TAU.items():
        ax.plot(v, tau, ":", color="grey", marker=".", label=f"sliding, P = {load:g}")
    ax.plot([], [], "ko", mfc="none", label="steady")
    ax.plot([], [], "ks", mfc="none", label="periodic")
    ax.plot([], [], "k^", mfc="none", label="irregular")
    ax.set(xscale="log", xlabel="Vx", ylabel="τ = F / A", title="Figure 9: friction stress "
           "against speed")
    ax.legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(out / f"fig9.{ext}", dpi=150)


def fig10(found: list[Found], out: Path) -> None:
    """Figure 10: each (P, Vx)'s regime and τ (``found``: analysis.kinetic_speeds.Found), as
    fig10.png and fig10.pdf in ``out``."""
    fig = Figure(figsize=(8.0, 3.6))
    ax = fig.add_subplot()
    colours = {"steady": "tab:blue", "periodic": "tab:orange", "irregular": "tab:red",
               "detached": "lightgrey"}
    loads = sorted({load for load, *_ in found})
    for load, v, _, _, s in found:
        regime = regime_of(s)
        ax.scatter(v, loads.index(load), s=260, marker="s", color=colours[regime])
        ax.annotate("—" if regime == "detached" else f"{s.tau:.2f}", (v, loads.index(load)),
                    ha="center", va="center", fontsize=6)
    for regime, colour in colours.items():
        ax.scatter([], [], marker="s", color=colour, label=regime)
    ax.set_yticks(range(len(loads)), [f"{p:g}" for p in loads])
    ax.set(xscale="log", xlabel="Vx", ylabel="P", ylim=(-0.6, len(loads) - 0.4),
           title="Figure 10: regimes of the kinetic preset (half width; τ in each cell)")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(out / f"fig10.{ext}", dpi=150)


VIDEO_SPACINGS = 6.0
"""The video's window: this many spacings slid from the analysed span's start."""


def video(found: list[Found], slide_skip: float, out: Path) -> list[str]:
    """videos/K1_kinetic.mp4: the contact of the run whose falls are the largest in bonds (the
    median drop over the force per bond) among those that read periodic or irregular."""
    ranked = [(speeds.drop_bonds(s), load, v, seed, path) for load, v, seed, path, s in found
              if s.stick_slip.classification != "steady" and s.bonded > 0]
    if not ranked:
        return ["No run reads periodic or irregular: no video."]
    bonds, load, v, seed, path = max(ranked)
    name = out / "K1_kinetic.mp4"
    info = write_contact_video(path, name, skip=slide_skip / v, duration=VIDEO_SPACINGS / v,
                               title=f"kinetic, P = {load:g}, Vx = {v:g}, seed {seed}")
    return [f"`videos/{name.name}` ({info.frames} frames, {info.width}×{info.height}): the run "
            f"at P = {load:g}, Vx = {v:g}, seed {seed}, whose median fall is the largest in "
            f"bonds ({bonds:.3g}), over {VIDEO_SPACINGS:g} spacings from the analysed span's "
            "start: the top row's tangential velocity (in Vx) and its bonded automata against "
            "ξ = x − X_ball, above the friction with the frame's time marked."]
