"""Figures 9–10 and docs/kinetic_speeds.md from the kinetic preset's studies (issue 35).

    taichi-adhesion study examples/kinetic_speeds.toml    # the runs (resumes; ~70 min on 2 cores)
    taichi-adhesion study examples/kinetic_regimes.toml   # the regime map (~25 min on 2 cores)
    python scripts/kinetic_figures.py [--study ...] [--regimes ...] [--out docs]

Figure 9: τ = F/A over the last pull from the study's slide_skip on (mean over the seeds, bars
their standard deviation), against log Vx at each load, each seed's regime marked; beside it the
mean field of independent Bell bonds (analysis/bond_kinetics.py) with κ the bond in series with
the slab's measured surface stiffness (studies.kinetics.surface_stiffness), per surface site of
the minimised slab's top row; and `sliding`'s τ(V) (docs/friction_speeds.md). Points whose runs
are missing are left out and counted. Figure 10: the regime map over (P, Vx) (one seed, half
the slab's width), each cell's regime and τ, with the full-width study's seed 0 beside it at
the loads both hold. Wherever a run reads periodic or irregular, what travels through its
contact map (analysis/contact_map.py): the speed in Vx and in the slab's shear-wave speed c_s
(the Born constants, analysis/mechanics.py).
"""
from __future__ import annotations

import argparse
import datetime
import platform
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from taichi_adhesion.analysis import bond_kinetics as bk
from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.analysis import mechanics, speeds
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.plot.contact_video import write_contact_video
from taichi_adhesion.simulate.equilibrium import relaxed_slab
from taichi_adhesion.studies.kinetics import surface_stiffness
from taichi_adhesion.studies.study import load_study

ROOT = Path(__file__).resolve().parent.parent
MARKERS = {"steady": "o", "periodic": "s", "irregular": "^"}
SLIDING_TAU = {25.0: ((0.1, 0.178, 0.316, 0.562, 1.0, 1.778, 3.162, 5.623),
                      (0.224, 0.227, 0.224, 0.222, 0.22, 0.222, 0.232, 0.262))}
"""`sliding`'s τ at P = 25 from docs/friction_speeds.md (its runs are not in the repository)."""


def runs(study):
    """(load, speed, seed, run file, Span) of the study's complete runs, and how many are not."""
    complete, missing = study.complete_runs()
    return [(p.scene.load, p.scene.phases[-1].vx, p.params.adhesion.seed, study.path(p),
             speeds.span(run, study.slide_skip)) for p, run in complete], missing


def fronts(found, slide_skip: float, shear_speed: float) -> list[str]:
    """What travels through the contact map of each run that reads periodic or irregular."""
    rows = ["| P | Vx | seed | regime | slip b = V·T (a) | attached: c / Vx (lags) | c / c_s | "
            "top row's velocity: c / Vx (lags) | c / c_s |", "|---|---|---|---|---|---|---|---|---|"]
    for load, v, seed, path, s in found:
        if s.stick_slip.classification == "steady":
            continue
        m = cm.contact_map(open_run(path), skip=slide_skip / v)
        cells = []
        for field in (m.attached, m.vx):
            try:
                tr = cm.travel(field, m.t, m.xi)
                cells += [f"{tr.speed / v:.3g} ± {tr.speed_error / v:.2g} ({tr.lags})",
                          f"{tr.speed / shear_speed:.3g}"]
            except ValueError:
                cells += ["not followed", "—"]
        rows.append(f"| {load:g} | {v:g} | {seed} | {s.stick_slip.classification} | "
                    f"{s.stick_slip.period * v:.3g} | " + " | ".join(cells) + " |")
    return rows if len(rows) > 2 else ["No run reads periodic or irregular: no fronts to follow."]


VIDEO_SPACINGS = 6.0
"""The video's window: this many spacings slid from the analysed span's start."""


def video(found, slide_skip: float, out: Path) -> list[str]:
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


def _regime(s: speeds.Span) -> str:
    """The stick–slip class, or 'detached' where the contact was lost (no contact length)."""
    return "detached" if not s.contact_length > 0 else s.stick_slip.classification


def regime_map(found, main, out: Path) -> list[str]:
    """Figure 10 and its table: each (P, Vx)'s regime and τ; the full-width seed 0 beside."""
    fig = Figure(figsize=(8.0, 3.6))
    ax = fig.add_subplot()
    colours = {"steady": "tab:blue", "periodic": "tab:orange", "irregular": "tab:red",
               "detached": "lightgrey"}
    loads = sorted({load for load, *_ in found})
    for load, v, _, _, s in found:
        regime = _regime(s)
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
    full = {(load, v): s for load, v, seed, _, s in main if seed == 0}
    rows = ["| P | Vx | regime (half width) | τ | full width, seed 0: regime | τ |",
            "|---|---|---|---|---|---|"]
    for load, v, _, _, s in sorted(found, key=lambda r: (r[0], r[1])):
        f = full.get((load, v))
        rows.append(f"| {load:g} | {v:g} | {_regime(s)} | {s.tau:.3g} | "
                    + (f"{_regime(f)} | {f.tau:.3g} |" if f else "— | — |"))
    return rows


def mean_field(params, grid: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """τ of the mean field per top-row site over the speeds ``grid``, with κ, k_s and the site
    spacing."""
    a = params.adhesion
    k_s = surface_stiffness(params)
    kappa = 1.0 / (1.0 / a.k + 1.0 / k_s)
    top = np.sort(relaxed_slab(params)[-params.slab.columns:, 0])   # the top row, row-major
    spacing = float(np.median(np.diff(top)))
    tau = np.array([bk.mean_field(v, kappa, a.k_on, a.k_off, a.f_beta, f_crit=a.f_crit).friction
                    for v in grid]) / spacing
    return tau, kappa, k_s, spacing


def figure(pts, grid, tau_mf, out: Path) -> None:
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


def table(pts, tau_mf: dict[float, float]) -> list[str]:
    rows = ["| P | Vx | seeds | τ (± sd over seeds) | mean field τ | F (± sd) | A | bonded | "
            "regimes | median drop (bonds) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for p in pts:
        rows.append(f"| {p.load:g} | {p.speed:g} | {len(p.seeds)} | {p.tau:.4g} ± {p.tau_sd:.2g} | "
                    f"{tau_mf[p.speed]:.4g} | {p.friction:.4g} ± {p.friction_sd:.2g} | "
                    f"{p.contact_length:.4g} | {p.bonded:.3g} | {', '.join(p.regimes)} | "
                    f"{p.drop_bonds:.2g} |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", type=Path, default=ROOT / "examples" / "kinetic_speeds.toml")
    ap.add_argument("--regimes", type=Path, default=ROOT / "examples" / "kinetic_regimes.toml")
    ap.add_argument("--out", type=Path, default=ROOT / "docs")
    ap.add_argument("--videos", type=Path, default=ROOT / "videos")
    args = ap.parse_args()
    study = load_study(args.study)
    found, missing = runs(study)
    pts = speeds.over_seeds([(load, v, seed, s) for load, v, seed, _, s in found])
    params = study.points[0].params
    shear_speed = mechanics.born(params, mechanics.equilibrium_spacing(params)).shear_speed
    measured = sorted({p.speed for p in pts})
    grid = np.geomspace(measured[0], measured[-1], 60)
    tau_mf, kappa, k_s, spacing = mean_field(params, np.concatenate([grid, measured]))
    at_speed = dict(zip(measured, tau_mf[len(grid):]))
    tau_mf = tau_mf[:len(grid)]
    (args.out / "figures").mkdir(parents=True, exist_ok=True)
    figure(pts, grid, tau_mf, args.out / "figures")
    a = params.adhesion
    v_star, _ = bk.friction_maximum(kappa, a.k_on, a.k_off, a.f_beta, f_crit=a.f_crit)
    lines = ["# The kinetic preset across speeds", "",
             f"Generated by `python scripts/kinetic_figures.py` on {datetime.date.today()}, "
             f"{platform.machine()}, from the runs of `taichi-adhesion study {args.study.name}` "
             f"({len(study.points) - missing} of {len(study.points)} runs complete): edit the "
             "script, not this file. Method: docs/kinetics.md.", "",
             "![Figure 9](figures/fig9.png)", "",
             f"Rates k_on = {a.k_on:g}, k_off = {a.k_off:g}, f_β = {a.f_beta:g}, f_crit = "
             f"{a.f_crit:g}; the mean field's κ = 1/(1/k + 1/k_s) = {kappa:.3g} (k = {a.k:g}, "
             f"the surface's k_s = {k_s:.3g}), per top-row site of spacing {spacing:.4g}; its "
             f"maximum at V* = {v_star:.3g}.", ""]
    for load in sorted({p.load for p in pts}, reverse=True):
        row = [p for p in pts if p.load == load]
        ratio, spreads = speeds.shape(row)
        lines.append(f"- P = {load:g}: the largest τ over the smallest {ratio:.3g}, their "
                     f"difference {spreads:.3g} times the larger spread over seeds.")
    lines += ["", "## τ per speed", "", *table(pts, at_speed), "",
              f"## Fronts where it sticks and slips (c_s = {shear_speed:.4g})", "",
              *fronts(found, study.slide_skip, shear_speed), "", "## The video", "",
              *video(found, study.slide_skip, args.videos), ""]
    regimes = load_study(args.regimes)
    mapped, unmapped = runs(regimes)
    if mapped:
        lines += ["## The regime map", "", "![Figure 10](figures/fig10.png)", "",
                  f"{len(mapped)} of {len(regimes.points)} runs of `taichi-adhesion study "
                  f"{args.regimes.name}` complete.", "",
                  *regime_map(mapped, found, args.out / "figures"), ""]
    else:
        lines += ["## The regime map", "", f"Not run: none of the {unmapped} runs of "
                  f"`taichi-adhesion study {args.regimes.name}` is complete.", ""]
    (args.out / "kinetic_speeds.md").write_text("\n".join(lines))
    print(f"wrote {args.out / 'kinetic_speeds.md'} and figures/fig9.png")


if __name__ == "__main__":
    main()
