"""Figures 7–8 and docs/friction_speeds.md from the speed study (issue 23).

    taichi-adhesion study examples/speed_sweep.toml          # the runs (resumes; ~20 min on 2 cores)
    taichi-adhesion study examples/speed_sweep_checks.toml   # other radii and widths (~10 min)
    python scripts/friction_figures.py [--study ...] [--checks ...] [--out docs]

Figure 7: the friction stress τ = F/A (F the mean friction of the last pull phase from the
study's slide_skip on, A the mean contact length over the same span) against log Vx, with its
spread (standard deviation) and standard error (block averages), each point coloured by the
stick–slip regime; and the share of the friction's power in the lattice's washboard lines.
Figure 8: the attached state and the surface's velocity along the top row in the ball's frame
at three speeds (P = 25) over ten spacings of sliding, with the attached zone's edges, and at
P = −5 over the whole pull, where the contact grows. The tables of docs/friction_speeds.md
hold every point's numbers, the contact map's travelling patterns, the checks at dt/2 and with
the slab twice as wide, and the checks study's other radius and width against the sweep. Reads run files only (no Taichi).
"""
from __future__ import annotations

import argparse
import datetime
import math
import platform
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.analysis import mechanics
from taichi_adhesion.analysis.runs import phases
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.studies.study import Study, load_study, summary_rows

ROOT = Path(__file__).resolve().parent.parent
REGIME_COLOURS = {"steady": "tab:blue", "periodic": "tab:orange", "irregular": "tab:red", "": "lightgrey"}
MAP_SPEEDS = (0.1, 1.0, 5.623)
"""Figure 8's speeds (P = 25): the slowest, the paper's and the fastest."""
MAP_DISTANCE = 10.0
"""Figure 8 shows this many spacings of sliding from the analysed span's start."""
GROWTH_SPEED = 0.316
"""Figure 8's last row: P = −5 at this speed over the whole pull, the contact growing."""
GROWTH = 1.5
"""A contact length that rises to this many times its lowest value in the pull has grown from
one state to another (at P = −5: from about 20 to about 43)."""


def classify(row: dict[str, Any]) -> str:
    """'sweep', 'dt/2' or 'wide': what a point of the study is."""
    if row["slab.columns"] != 200:
        return "wide"
    if row["numerics.dt"] == 0.01 and row["scene.vx"] < 3:
        return "dt/2"
    return "sweep"


def measure(study: Study, row: dict[str, Any], shear_speed: float) -> dict[str, Any]:
    """The contact map's numbers of one point: the contact length over the analysed span, the
    attached zone's edges, and what travels through the attached and velocity maps."""
    run = open_run(study.out / row["file"])
    pull = [p for p in phases(run) if p.ball == "pull"][-1]
    v = float(row["scene.vx"])
    skip = study.slide_skip / v
    m = cm.contact_map(run, skip=skip)
    length = run.observables["contact_length"]
    start = m.t[0]
    a = float(np.mean(length.value[(length.time >= start) & (length.time <= m.t[-1])]))
    rear, front = cm.edges(m)
    out = {"A_span": a, "tau_span": row["friction"] / a, **_drift(run, v, pull.start, m.t[0], m.t[-1]),
           "rear": np.nanmean(rear),
           "rear_std": np.nanstd(rear), "front": np.nanmean(front), "front_std": np.nanstd(front),
           "map": m}
    for name, field in (("att", m.attached), ("vx", m.vx)):
        try:
            tr = cm.travel(field, m.t, m.xi)
            out.update({f"{name}_c": tr.speed / v, f"{name}_c_err": tr.speed_error / v,
                        f"{name}_c_cs": tr.speed / shear_speed, f"{name}_lags": tr.lags,
                        f"{name}_f": tr.frequency / v, f"{name}_lambda": tr.wavelength})
        except ValueError as e:  # nothing followed over MIN_LAGS lags, or a still map
            out[f"{name}_error"] = "not followed" if "followed over" in str(e) else str(e)
    return out


def _drift(run, v: float, pull_start: float, start: float, end: float) -> dict[str, float]:
    """Whether the span [start, end] is one state: the contact length and the friction over its
    first and last fifth, and the sliding distance from the pull's start at which the contact
    length first passed half-way from its lowest to its highest value in the pull (NaN unless
    the highest is GROWTH times the lowest: the contact grew from one state to another)."""
    series = run.observables["contact_length"]
    t, length, fx = series.time, series.value, run.observables["Fx"].value
    fifth = (end - start) / 5
    first, last = (t >= start) & (t < start + fifth), (t > end - fifth) & (t <= end)
    pull = t >= pull_start
    lo, hi = length[pull].min(), length[pull].max()
    crossed = np.flatnonzero(pull & (length > 0.5 * (lo + hi)))
    grew = hi > GROWTH * lo and len(crossed) > 0
    return {"A_first": float(length[first].mean()), "A_last": float(length[last].mean()),
            "F_first": float(-np.sign(v) * fx[first].mean()), "F_last": float(-np.sign(v) * fx[last].mean()),
            "growth": float((t[crossed[0]] - pull_start) * abs(v)) if grew else math.nan}


def _changed(r: dict[str, Any]) -> bool:
    """The contact length changed by more than a tenth over the analysed span."""
    return abs(r["A_last"] - r["A_first"]) > 0.1 * r["A_first"]


def fig7(rows: list[dict[str, Any]], path: Path) -> None:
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
            ax_tau.scatter(r["scene.vx"], t, marker=marker, s=45, zorder=3, edgecolor=colour if _changed(r) else "k",
                           color="w" if _changed(r) else colour, linewidths=1.5)
        ax_a.vlines(v, [r["A_first"] for r in sel], [r["A_last"] for r in sel], color="grey")
        ax_a.plot(v, [r["A_first"] for r in sel], marker=marker, ls="", color="w", markeredgecolor="k",
                  label=f"first fifth, P = {load:g}")
        ax_a.plot(v, [r["A_last"] for r in sel], marker=marker, ls="", color="k", label=f"last fifth, P = {load:g}")
        ax_wash.plot(v, [r["washboard_fraction"] for r in sel], marker=marker, color="k",
                     label=f"washboard share, P = {load:g}")
        ax_wash.plot(v, [r["peak_fraction"] for r in sel], marker=marker, color="tab:green",
                     ls="--", label=f"strongest line's share, P = {load:g}")
        ax_tau.plot([], [], marker=marker, ls="", color="w", markeredgecolor="k", label=f"P = {load:g}")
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
    ax_wash.set(xscale="log", xlabel="$V_x$", ylabel="share of the friction's power", ylim=(0, 1.05),
                title="(c) the lattice's washboard lines $f = kV/a$")
    ax_wash.legend(fontsize="x-small")
    fig.savefig(path, dpi=130)


def fig8(study: Study, rows: list[dict[str, Any]], path: Path) -> None:
    """The attached map and the top row's velocity map: P = 25 at MAP_SPEEDS over MAP_DISTANCE
    spacings from the analysed span's start, and P = −5 at GROWTH_SPEED over the whole pull."""
    def nearest(load: float, v: float) -> dict[str, Any]:
        return min((r for r in rows if r["scene.load"] == load), key=lambda r: abs(r["scene.vx"] - v))

    panels = [(nearest(25.0, v), None, MAP_DISTANCE) for v in MAP_SPEEDS]
    grow = nearest(-5.0, GROWTH_SPEED)
    panels.append((grow, cm.contact_map(open_run(study.out / grow["file"])), math.inf))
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
        ax_vx.set(title="top row's $v_x$" + (f"; a pattern at {c:+.2g} $V_x$" if c is not None else ""))
    for ax in axes[-1]:
        ax.set_xlabel(r"$\xi = x - X_{ball}$")
    fig.savefig(path, dpi=110)


def fmt(x: Any, digits: int = 3) -> str:
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    return f"{x:.{digits}g}"


def checks(rows: list[dict[str, Any]]) -> list[str]:
    """The result at Vx = 1, P = 25 against dt/2 and the slab twice as wide."""
    base = next(r for r in rows if r["kind"] == "sweep" and r["scene.vx"] == 1.0 and r["scene.load"] == 25.0)
    lines = ["| run | friction F | its standard error | A | τ | ΔF / √(se² + se₀²) | within 2 se |",
             "|---|---|---|---|---|---|---|"]
    for r in [base] + [r for r in rows if r["kind"] != "sweep"]:
        z = (r["friction"] - base["friction"]) / math.hypot(r["friction_sem"], base["friction_sem"]) \
            if r is not base else math.nan
        verdict = "—" if r is base else ("yes" if abs(z) < 2 else ("no" if math.isfinite(z) else "no estimate"))
        lines.append(f"| {dict(sweep='the sweep point', **{'dt/2': 'dt = 0.01', 'wide': '400 columns'})[r['kind']]} "
                     f"| {fmt(r['friction'], 4)} | {fmt(r['friction_sem'])} | {fmt(r['A_span'], 4)} | "
                     f"{fmt(r['tau_span'])} | {fmt(z)} | {verdict} |")
    return lines


def beside(rows: list[dict[str, Any]], others: list[dict[str, Any]]) -> list[str]:
    """The checks study's points (another R or width, P = 25) against the sweep's point at
    their speed: is the washboard still all the falls, and does the friction move?"""
    lines = ["| Vx | R | columns | F | F se | A | τ | ΔF / √(se² + se₀²) | regime (×0.5, ×2) | "
             "stick–slip / lattice intervals | washboard share | strongest line / (V/a) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(others, key=lambda r: (r["slab.columns"], r["ball.R"], r["scene.vx"])):
        base = next(b for b in rows if b["kind"] == "sweep" and b["scene.load"] == 25.0
                    and b["scene.vx"] == r["scene.vx"])
        z = (r["friction"] - base["friction"]) / math.hypot(r["friction_sem"], base["friction_sem"])
        for row, label in ((base, "the sweep's"), (r, "")):
            lines.append(f"| {row['scene.vx']:g} | {row.get('ball.R', 30.0):g} | {row.get('slab.columns', 200):g} | "
                         f"{fmt(row['friction'], 4)} | {fmt(row['friction_sem'])} | {fmt(row['A_span'], 4)} | "
                         f"{fmt(row['tau_span'])} | {fmt(z) if row is r else label} | {row['regime']} "
                         f"({row['regime_x0.5']}, {row['regime_x2']}) | {fmt(row['ss_events'])} / "
                         f"{fmt(row['lattice_events'])} | {fmt(row['washboard_fraction'])} | "
                         f"{fmt(row['peak_frequency'] / row['scene.vx'])} |")
    return lines


def document(study: Study, rows: list[dict[str, Any]], shear_speed: float, out: Path,
             others: list[dict[str, Any]] = ()) -> str:
    sweep = sorted((r for r in rows if r["kind"] == "sweep"), key=lambda r: (-r["scene.load"], r["scene.vx"]))
    now = datetime.date.today().isoformat()
    text = [
        "# Friction across speeds: the speed study",
        "",
        f"Issue 23. Generated by `python scripts/friction_figures.py` on {now}, {platform.machine()}, "
        f"from the runs of `taichi-adhesion study {study.source.relative_to(ROOT)}` (the default preset; "
        "its protocol in the study file's header): edit the script, not this file. Method of the "
        "columns: docs/friction.md.",
        "",
        "![Figure 7](figures/fig7.png)",
        "",
        "![Figure 8](figures/fig8.png)",
        "",
        "## Friction and regime per speed",
        "",
        f"Over the last pull phase from {study.slide_skip:g} spacings of sliding on: F the mean friction "
        "(its standard deviation, and the standard error of the mean from block averages), A the mean "
        "contact length, τ = F/A; the regime at ×1 (×0.5, ×2) the detector's thresholds; the stick–slip "
        "and the lattice's intervals; the share of the friction's power in the washboard lines "
        "f = kV/a and the strongest line's frequency in units of V/a. \"A first → last fifth\": the "
        "contact length over the span's first and last fifth; \"contact grew at\": the sliding distance "
        f"(in spacings, from the pull's start) at which the contact length first passed half-way from "
        f"its lowest to its highest value in the pull, where the highest is {GROWTH:g}× the lowest.",
        "",
        "| P | Vx | F | F std | F se | A | A first → last fifth | contact grew at | τ | regime (×0.5, ×2) | stick–slip / lattice intervals | washboard share | strongest line / (V/a) | resolved |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sweep:
        text.append(f"| {r['scene.load']:g} | {r['scene.vx']:g} | {fmt(r['friction'], 4)} | "
                    f"{fmt(r['friction_std'])} | {fmt(r['friction_sem'])} | {fmt(r['A_span'], 4)} | "
                    f"{fmt(r['A_first'])} → {fmt(r['A_last'])} | {fmt(r['growth'])} | "
                    f"{fmt(r['tau_span'])} | {r['regime']} ({r['regime_x0.5']}, {r['regime_x2']}) | "
                    f"{fmt(r['ss_events'])} / {fmt(r['lattice_events'])} | {fmt(r['washboard_fraction'])} | "
                    f"{fmt(r['peak_frequency'] / r['scene.vx'])} | {r['resolved']} |")
    text += [
        "",
        "## The contact map",
        "",
        "The attached zone's rear and front edges (mean ± standard deviation, in ξ = x − X_ball), and "
        "what travels through the attached map and the top row's velocity map (analysis/contact_map.py): "
        "its speed c in the ball's frame in units of Vx (−1: fixed in the slab) and of the slab's shear-wave "
        f"speed c_s = {shear_speed:.4g} (the Born constants, docs/mechanics.md), the lags it was followed "
        f"over, the strongest temporal line f in units of V/a and the strongest spatial line's wavelength λ; "
        f"\"not followed\": the correlation peak kept half its height over fewer than {cm.MIN_LAGS} lags "
        "(no speed).",
        "",
        "| P | Vx | rear edge | front edge | attached: c / Vx (lags) | f / (V/a) | λ | velocity: c / Vx | c / c_s (lags) | f / (V/a) | λ |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sweep:
        att = f"{fmt(r.get('att_c'))} ± {fmt(r.get('att_c_err'), 2)} ({r.get('att_lags', '—')})" \
            if "att_c" in r else r.get("att_error", "—")
        vel = f"{fmt(r.get('vx_c'))} ± {fmt(r.get('vx_c_err'), 2)}" if "vx_c" in r else r.get("vx_error", "—")
        text.append(f"| {r['scene.load']:g} | {r['scene.vx']:g} | {fmt(r['rear'])} ± {fmt(r['rear_std'], 2)} | "
                    f"{fmt(r['front'])} ± {fmt(r['front_std'], 2)} | {att} | {fmt(r.get('att_f'))} | "
                    f"{fmt(r.get('att_lambda'))} | {vel} | {fmt(r.get('vx_c_cs'))} ({r.get('vx_lags', '—')}) | "
                    f"{fmt(r.get('vx_f'))} | {fmt(r.get('vx_lambda'))} |")
    text += ["", "## Checks at Vx = 1, P = 25", ""] + checks(rows)
    if others:
        text += ["", "## Against the ball's radius and the slab's width (P = 25)", "",
                 "The points of examples/speed_sweep_checks.toml, each below the sweep's point at its "
                 "speed (R = 30, 200 columns); the difference of the friction in combined standard "
                 "errors.", ""] + beside(rows, list(others))
    text += [""]
    out.write_text("\n".join(text))
    return "\n".join(text)


def measured(study: Study, shear_speed: float) -> list[dict[str, Any]]:
    """The summary rows of a complete study with the contact map's numbers (SystemExit naming
    the first point that is not complete)."""
    rows = summary_rows(study)
    missing = [r["file"] for r in rows if r["status"] != "complete"]
    if missing:
        raise SystemExit(f"{len(missing)} points of {study.source} are not complete (first: {missing[0]}): "
                         f"run `taichi-adhesion study {study.source}` first")
    for r in rows:
        r.update(measure(study, r, shear_speed))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--study", default=str(ROOT / "examples" / "speed_sweep.toml"))
    ap.add_argument("--checks", default=str(ROOT / "examples" / "speed_sweep_checks.toml"),
                    help="the study of other radii and widths ('' : none)")
    ap.add_argument("--out", default=str(ROOT / "docs"), help="directory of the page; figures/ in it")
    args = ap.parse_args(argv)
    study = load_study(args.study)
    params = study.points[0].params
    shear_speed = mechanics.born(params, mechanics.equilibrium_spacing(params)).shear_speed
    rows = measured(study, shear_speed)
    for r in rows:
        r["kind"] = classify(r)
    checked = load_study(args.checks) if args.checks else None
    others = measured(checked, shear_speed) if checked else []
    out = Path(args.out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    sweep = [r for r in rows if r["kind"] == "sweep"]
    fig7(sweep, out / "figures" / "fig7.png")
    fig8(study, sweep, out / "figures" / "fig8.png")
    print(document(study, rows, shear_speed, out / "friction_speeds.md", others))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
