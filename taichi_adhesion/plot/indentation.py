"""docs/indentation.md's figure (issue 22 item 2): per slab the model's load against its
half-width and against its depth at each wall, beside its layer's (analysis/layer.py) at each
modulus and Hertz's half-space; the curves from studies/indentation.py's ``measure``."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.layer import hertz_load


def figure(results: dict, path: Path) -> None:
    """P against a (left) and against δ (right) per slab: the model per wall, its layer at each
    modulus of the slab's table (the loads scale with E*), Hertz."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 2, figsize=(10, 4.2 * len(results)), squeeze=False)
    for (names, (p, r)), (left, right) in zip(results.items(), axes):
        curves(left, right, r["fe"], r["born"].contact_modulus, r["moduli"], r["model"],
               p.ball.R, names)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def curves(left, right, fe, E, moduli, model, R, title) -> None:
    """One slab's two panels (see ``figure``)."""
    a = np.array([c.half_width for c in fe])
    d = np.array([c.depth for c in fe])
    P = np.array([c.load for c in fe])
    for (label, modulus), style in zip(moduli.items(), ("k-", "k-.", "k:")):
        scale = modulus / E
        left.plot(a, scale * P, style, lw=1, label=f"layer, E* = {modulus:.3g} ({label})")
        right.plot(d, scale * P, style, lw=1)
    grid = np.linspace(max(a[a > 0].min(), 1.0), a.max(), 50)
    left.plot(grid, hertz_load(grid, R, E), "k--", lw=0.8, label=f"Hertz, E* = {E:.3g}")
    for (rrep, ind), marker in zip(model.items(), "os"):
        left.plot(ind.half_width, ind.load, marker, label=f"model, Rrep = {rrep:g}")
        right.plot(ind.depth, ind.load, marker)
    left.set(xlabel="half-width a = 2√⟨x²⟩", ylabel="load P", title=title, xscale="log",
             yscale="log")
    right.set(xlabel="depth δ below the undeformed top row", ylabel="load P", title=title)
    left.legend(fontsize=7)
