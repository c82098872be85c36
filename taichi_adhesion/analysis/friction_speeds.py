"""The speed study's points measured (issue 23; scripts/friction_figures.py reports them in
docs/friction_speeds.md): the friction stress τ = F/A over the analysed span, whether the span is
one state, the contact map's edges and what travels through it, and the checks at dt/2, twice
the width and the checks study's other radius and width against the sweep."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.analysis.runs import phases
from taichi_adhesion.io.h5md import open_run

GROWTH = 1.5
"""A contact length that rises to this many times its lowest value in the pull has grown from
one state to another (at P = −5: from about 20 to about 43)."""
KIND_LABELS = {"sweep": "the sweep point", "dt/2": "dt = 0.01", "wide": "400 columns"}
"""The checks table's name of each kind of point (``classify``)."""


def classify(row: dict[str, Any]) -> str:
    """'sweep', 'dt/2' or 'wide': what a point of the study is."""
    if row["slab.columns"] != 200:
        return "wide"
    if row["numerics.dt"] == 0.01 and row["scene.vx"] < 3:
        return "dt/2"
    return "sweep"


def measure(path: Path, row: dict[str, Any], slide_skip: float,
            shear_speed: float) -> dict[str, Any]:
    """The contact map's numbers of one point (its run file ``path``, its summary ``row``): the
    contact length over the analysed span from ``slide_skip`` spacings of sliding on, the
    attached zone's edges, and what travels through the attached and velocity maps."""
    run = open_run(path)
    pull = [p for p in phases(run) if p.ball == "pull"][-1]
    v = float(row["scene.vx"])
    skip = slide_skip / v
    m = cm.contact_map(run, skip=skip)
    length = run.observables["contact_length"]
    start = m.t[0]
    a = float(np.mean(length.value[(length.time >= start) & (length.time <= m.t[-1])]))
    rear, front = cm.edges(m)
    out = {"A_span": a, "tau_span": row["friction"] / a,
           **drift(run, v, pull.start, m.t[0], m.t[-1]), "rear": np.nanmean(rear),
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


def drift(run, v: float, pull_start: float, start: float, end: float) -> dict[str, float]:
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
            "F_first": float(-np.sign(v) * fx[first].mean()),
            "F_last": float(-np.sign(v) * fx[last].mean()),
            "growth": float((t[crossed[0]] - pull_start) * abs(v)) if grew else math.nan}


def contact_changed(r: dict[str, Any]) -> bool:
    """The contact length changed by more than a tenth over the analysed span."""
    return abs(r["A_last"] - r["A_first"]) > 0.1 * r["A_first"]


def fmt(x: Any, digits: int = 3) -> str:
    """A number to ``digits`` significant digits for a table ('—': none or NaN; text as is)."""
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    return f"{x:.{digits}g}"


def checks(rows: list[dict[str, Any]]) -> list[str]:
    """The result at Vx = 1, P = 25 against dt/2 and the slab twice as wide."""
    base = next(r for r in rows if r["kind"] == "sweep" and r["scene.vx"] == 1.0
                and r["scene.load"] == 25.0)
    lines = ["| run | friction F | its standard error | A | τ | ΔF / √(se² + se₀²) | within 2 se |",
             "|---|---|---|---|---|---|---|"]
    for r in [base] + [r for r in rows if r["kind"] != "sweep"]:
        z = math.nan if r is base else \
            (r["friction"] - base["friction"]) / math.hypot(r["friction_sem"], base["friction_sem"])
        verdict = "—" if r is base else ("yes" if abs(z) < 2 else
                                         ("no" if math.isfinite(z) else "no estimate"))
        lines.append(f"| {KIND_LABELS[r['kind']]} "
                     f"| {fmt(r['friction'], 4)} | {fmt(r['friction_sem'])} | "
                     f"{fmt(r['A_span'], 4)} | {fmt(r['tau_span'])} | {fmt(z)} | {verdict} |")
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
        z = (r["friction"] - base["friction"]) / math.hypot(r["friction_sem"],
                                                            base["friction_sem"])
        for row, label in ((base, "the sweep's"), (r, "")):
            lines.append(f"| {row['scene.vx']:g} | {row.get('ball.R', 30.0):g} | "
                         f"{row.get('slab.columns', 200):g} | {fmt(row['friction'], 4)} | "
                         f"{fmt(row['friction_sem'])} | {fmt(row['A_span'], 4)} | "
                         f"{fmt(row['tau_span'])} | {fmt(z) if row is r else label} | "
                         f"{row['regime']} "
                         f"({row['regime_x0.5']}, {row['regime_x2']}) | {fmt(row['ss_events'])} / "
                         f"{fmt(row['lattice_events'])} | {fmt(row['washboard_fraction'])} | "
                         f"{fmt(row['peak_frequency'] / row['scene.vx'])} |")
    return lines
