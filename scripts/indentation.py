"""Indentation without adhesion against the elastic layer (issue 22, item 2).

Writes docs/indentation.md and docs/figures/indentation.png:

    python scripts/indentation.py [--out docs/indentation.md] [--jobs 2] [--threads 1] [--no-deep]

Per distinct slab (analysis/mechanics.py's ``slabs``): the model indented quasi-statically
without adhesion (studies/indentation.py: the ball held at each depth above the slab's middle,
the slab minimised), with the preset's Eq. 6 wall (Rrep = 1) and a thin one (Rrep = 0.1); the
same layer (its thickness and width those of the minimised slab, its base bonded) by finite
elements (analysis/layer.py, scikit-fem: the ``mechanics`` extra) with the Born constants of the
lattice at zero pressure (docs/mechanics.md) and, as the other bound, those of the lattice
without the Eq. 2 attraction (the layer's loads scale with E*, every preset having λ = μ); the
half-space (Hertz). Unless --no-deep, also the sliding slab made deep (DEEP: h ≥ 10 a) under the
thin wall, the Hertz check.
"""
from __future__ import annotations

import argparse
import datetime
import math
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from taichi_adhesion.analysis import layer
from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import ModelParams

ROOT = Path(__file__).resolve().parent.parent

DEPTHS = {"sliding, kinetic": (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
          "paper, calibrated": (0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0)}
"""The ball's depths below the undeformed surface per slab: up to P ≈ 100 on `sliding` (the
paper's largest load); the soft slab of `paper` to the same half-widths."""
WALLS = (1.0, 0.1)
"""Rrep of Eq. 6: the presets' soft wall, and a thin one (its force spread √(R·Rrep) ≈ 1.7)."""
DEEP = {"columns": 300, "rows": 120}
"""The deep slab of the Hertz check: h ≈ 103, 10–20 half-widths at its depths."""
DEEP_DEPTHS = (0.25, 0.5, 1.0)
LAYER_REACH = 1.6
"""The layer's curve runs to this many times the model's deepest depth, so that it spans the
model's half-widths too (the model's run wider than the layer's at one depth: the wall's
spread)."""
FINE = 0.25
"""The layer's mesh spacing at the contact: P(δ) moves ≤ 0.3 % and a ≤ 1 % from 0.5 to 0.25."""


def slab_layer(p: ModelParams, x0: np.ndarray, constants: m.Elastic, window: float) -> layer.Layer:
    """The finite-element layer of the minimised slab ``x0``: thickness from the bottom row's
    centres to the top row's, the slab's width, Lamé constants ``constants``."""
    h = float(x0[:, 1].max() - x0[:, 1].min())
    width = float(x0[:, 0].max() - x0[:, 0].min())
    return layer.Layer(constants.lam, constants.mu, h=h, width=width, R=p.ball.R,
                       window=window, fine=FINE)


def measure(p: ModelParams, depths, walls, threads: int) -> dict:
    """The model's curves (one per wall) and its layer's (Born constants at zero pressure), and
    the constants the comparison reads the model's stiffness against."""
    import taichi_adhesion as ta
    from taichi_adhesion.simulate.equilibrium import relaxed_slab
    from taichi_adhesion.studies.indentation import indent, without_adhesion

    ta.runtime.init(threads=threads)
    x0 = relaxed_slab(p)
    model = {rrep: indent(without_adhesion(p, Rrep=rrep), depths) for rrep in walls}
    s0 = m.equilibrium_spacing(p)
    born = m.born(p, s0)
    window = 1.6 * max(float(c.half_width.max()) for c in model.values())
    slab = slab_layer(p, x0, born, window)
    spacing = m.bulk_spacing(x0, triangular(p.slab).bond_pairs())
    fe = slab.curve(np.linspace(0.05, LAYER_REACH * depths[-1], 60))
    return {"model": model, "born": born, "fe": fe, "h": slab.h, "width": slab.width, "window": window,
            "moduli": {"Born, zero pressure": born.contact_modulus,
                       "Born, the slab's spacing": m.born(p, spacing).contact_modulus,
                       "no Eq. 2 attraction": m.born(p.replace(pair={"attraction": "off"}),
                                                     s0).contact_modulus}}


def fit_modulus(fe: list[layer.Contact], depth: np.ndarray, load: np.ndarray):
    """The model's loads as the layer's at a scaled modulus and a shifted surface:
    P(δ) = c·P_layer(δ + δ0), fitted by least squares on log P (scipy). The layer's loads scale
    with E* (λ = μ), so c·E* is the contact modulus the model's depth response implies, and δ0
    where its surface sits (> 0: above the top row's centres). Returns (c, δ0, RMS of the
    relative residuals)."""
    from scipy.optimize import least_squares

    fd = np.array([c.depth for c in fe])
    fP = np.array([c.load for c in fe])

    def residual(v):
        return np.log(v[0] * np.interp(depth + v[1], fd, fP)) - np.log(load)

    fit = least_squares(residual, x0=(1.0, 0.0), bounds=((1e-3, -fd[0] - depth.min() + 1e-9),
                                                         (1e3, fd[-1] - depth.max())))
    return float(fit.x[0]), float(fit.x[1]), float(np.sqrt(np.mean(fit.fun**2)))


def rows(names: str, p: ModelParams, r: dict) -> list[str]:
    """The table's rows: per wall and depth the model's P and a against the layer's. The
    layer's constants obey λ = μ like every preset's (docs/mechanics.md), so its loads scale
    with E* at fixed geometry: E*·(model/layer) is the modulus the model behaves as."""
    out = []
    E = r["born"].contact_modulus
    depths = np.array([c.depth for c in r["fe"]])
    for rrep, ind in r["model"].items():
        at_a = layer.load_at(r["fe"], ind.half_width)
        at_d = np.interp(ind.depth, depths, [c.load for c in r["fe"]])
        a_d = np.interp(ind.depth, depths, [c.half_width for c in r["fe"]])
        for k, d in enumerate(ind.depth):
            P, a = ind.load[k], ind.half_width[k]
            by_a = "—" if math.isnan(at_a[k]) else f"{P / at_a[k]:.3f} ({E * P / at_a[k]:.3g})"
            out.append(f"| {names} | {rrep:g} | {d:g} | {P:.4g} | {a:.3g} | {a / r['h']:.3f} | "
                       f"{ind.loaded[k]} | {at_d[k]:.4g} | {a_d[k]:.3g} | {by_a} | "
                       f"{P / layer.hertz_load(a, p.ball.R, E):.3f} |")
    return out


def fit_rows(names: str, r: dict) -> list[str]:
    """Per wall: ``fit_modulus`` over all depths and over those where a ≥ 5 spacings."""
    out = []
    E = r["born"].contact_modulus
    for rrep, ind in r["model"].items():
        cells = []
        for use in (np.ones(ind.depth.size, bool), ind.half_width >= 5.0):
            if use.sum() < 3:
                cells.append("— | — | —")
                continue
            c, shift, rms = fit_modulus(r["fe"], ind.depth[use], ind.load[use])
            cells.append(f"{c * E:.3g} ({c:.3f}) | {shift:+.3f} | {100 * rms:.1f} %")
        out.append(f"| {names} | {rrep:g} | " + " | ".join(cells) + " |")
    return out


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
    left.plot(grid, layer.hertz_load(grid, R, E), "k--", lw=0.8, label=f"Hertz, E* = {E:.3g}")
    for (rrep, ind), marker in zip(model.items(), "os"):
        left.plot(ind.half_width, ind.load, marker, label=f"model, Rrep = {rrep:g}")
        right.plot(ind.depth, ind.load, marker)
    left.set(xlabel="half-width a = 2√⟨x²⟩", ylabel="load P", title=title, xscale="log",
             yscale="log")
    right.set(xlabel="depth δ below the undeformed top row", ylabel="load P", title=title)
    left.legend(fontsize=7)


def cases(deep: bool) -> dict:
    """What is indented: each distinct slab (its depths, both walls), and unless not ``deep``
    the sliding slab made deep (the thin wall)."""
    from taichi_adhesion.presets import preset

    out = {names: (p, DEPTHS[names], WALLS) for names, p in m.slabs().items()}
    if deep:
        out["sliding, deep"] = (preset("sliding").replace(slab=DEEP), DEEP_DEPTHS, WALLS[-1:])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "indentation.md")
    ap.add_argument("--jobs", type=int, default=2,
                    help="processes, one slab each (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi threads per process")
    ap.add_argument("--no-deep", action="store_true", help="skip the deep slab's Hertz check")
    args = ap.parse_args()
    t0 = time.time()
    results, table, fits = {}, [], []
    todo = cases(not args.no_deep)
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=spawn) as pool:
        futures = {names: pool.submit(measure, p, depths, walls, args.threads)
                   for names, (p, depths, walls) in todo.items()}
        for names, future in futures.items():
            p = todo[names][0]
            r = future.result()
            print(f"[indentation] {names}: done ({time.time() - t0:.0f} s)", flush=True)
            results[names] = (p, r)
            table += rows(names, p, r)
            fits += fit_rows(names, r)
    figure_path = args.out.parent / "figures" / "indentation.png"
    figure_path.parent.mkdir(parents=True, exist_ok=True)
    figure(results, figure_path)
    slabs = "\n".join(
        f"| {names} | {p.slab.columns} × {p.slab.rows} | {r['h']:.4g} | {r['width']:.4g} | "
        + " | ".join(f"{v:.4g}" for v in r["moduli"].values()) + f" | {r['window']:.3g} |"
        for names, (p, r) in results.items())
    text = TEMPLATE.format(
        command="python scripts/indentation.py" + (" --no-deep" if args.no_deep else ""),
        date=datetime.date.today(), machine=platform.machine(), cores=os.cpu_count(),
        wall=time.time() - t0, fine=FINE, slabs=slabs, table="\n".join(table), fits="\n".join(fits),
        walls=" and ".join(f"{w:g}" for w in WALLS), deep=" × ".join(map(str, DEEP.values())))
    args.out.write_text(text)
    print(text)


TEMPLATE = """\
# Indentation without adhesion against the elastic layer

Issue 22, item 2. Generated by `{command}` on {date}, {machine}, {cores} cores, in {wall:.0f} s:
edit the script, not this file. The slab's elastic constants: docs/mechanics.md; the
contact with adhesion, on both branches and through pull-off (items 3–4): docs/adhesive_contact.md.

## Method

- **Model** (`studies/indentation.py`): the preset's minimised slab, no adhesion (rule off,
  U0adh = 0, no dissipation), the ball held at each depth δ of its bottom below the undeformed
  surface (the mean height of the top row's centres within R of the middle) and the slab
  minimised there (FIRE to a residual force of 1e-4). The load P is the slab's vertical force
  on the ball; the half-width a = 2√⟨x²⟩ of the automata's Eq. 6 forces (exact for Hertz's
  pressure, `analysis/layer.py`), never `contact_length` (the δR_crit belt). The wall Rrep =
  {walls}: at Rrep = 1 an automaton feels the wall ~exp(−x²/(2R·Rrep)) along the surface even
  where nothing presses, a force spread of ⟨x²⟩ ≈ R·Rrep, i.e. a ≈ 2√(R·Rrep) ≈ 11 at no load.
- **Layer** (`analysis/layer.py`): the same layer in plane strain by finite elements
  (scikit-fem, linear triangles, {fine:g} per node at the contact), thickness h from the bottom
  row's centres to the top row's, width that of the slab, base bonded, top and sides free; the
  frictionless contact of the rigid circle (R as the ball's) solved exactly on the top nodes
  (non-negative least squares on the layer's influence matrix); a = 2√⟨x²⟩ of its nodal forces,
  as for the model. Its constants: the lattice's Born constants at zero pressure
  (docs/mechanics.md, the long-wave limit, the Eq. 2 attraction of range d = 10 included).
  Every preset has λ = μ (the Cauchy relation), so at fixed geometry the layer's load scales
  with E*: P_model / P_layer × E* is the contact modulus the model behaves as, to be read
  against the moduli of the table below — Born at zero pressure, Born at the minimised slab's
  own bulk spacing, and Born without the attraction (the short-wave bound: docs/mechanics.md,
  a deformation on scales below d meets the lattice without it).
- **Hertz**: P = πE*a²/(4R), the half-space (a ≪ h), E* the Born modulus at zero pressure.
- The deep slab ({deep}, h ≥ 10 a at its depths) is the Hertz check.

| slab | columns × rows | h | width | E* Born, zero pressure | E* Born, slab spacing | E* without attraction | FE window |
|---|---|---|---|---|---|---|---|
{slabs}

## The slab against its layer

"layer P(δ), a(δ)": the layer at the model's depth. "P / layer(a)": the model's load over the
layer's at the model's half-width (log–log interpolation), with the modulus it implies in
brackets. "P / Hertz(a)": against the half-space. "loaded": automata feeling more than 1 % of
the largest wall force.

| slab | Rrep | δ | P | a | a/h | loaded | layer P(δ) | layer a(δ) | P / layer(a) (E*) | P / Hertz(a) |
|---|---|---|---|---|---|---|---|---|---|---|
{table}

The depth response as the layer's at another modulus and another surface: P(δ) = c·P_layer(δ +
δ0) fitted by least squares on log P (`fit_modulus`), over every depth and over those where
a ≥ 5 spacings: c·E* (c) the modulus, δ0 where the surface sits relative to the top row's
centres (> 0: above them; a continuum's surface would sit about half a row, 0.43, above), and
the fit's RMS relative residual — small when a modulus and an offset explain the curve.

| slab | Rrep | E* (c), all depths | δ0 | RMS | E* (c), a ≥ 5 | δ0 | RMS |
|---|---|---|---|---|---|---|---|
{fits}

![P against a and against δ](figures/indentation.png)
"""


if __name__ == "__main__":
    main()
