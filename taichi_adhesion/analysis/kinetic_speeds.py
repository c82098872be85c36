"""The kinetic preset's speed studies read (issue 35; scripts/kinetic_figures.py reports them in
docs/kinetic_speeds.md): each run's regime, what travels through the contact map of those that
stick and slip, and the tables of τ per speed and of the regime map."""
from __future__ import annotations

from pathlib import Path

from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.analysis import speeds
from taichi_adhesion.io.h5md import open_run

Found = tuple[float, float, int, Path, speeds.Span]
"""One complete run of a study: (load, speed, seed, run file, its Span)."""


def fronts(found: list[Found], slide_skip: float,
           shear_speed: float) -> list[str]:
    """What travels through the contact map of each run that reads periodic or irregular."""
    rows = ["| P | Vx | seed | regime | slip b = V·T (a) | attached: c / Vx (lags) | c / c_s | "
            "top row's velocity: c / Vx (lags) | c / c_s |",
            "|---|---|---|---|---|---|---|---|---|"]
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


def regime_of(s: speeds.Span) -> str:
    """The stick–slip class, or 'detached' where the contact was lost (no contact length)."""
    return "detached" if not s.contact_length > 0 else s.stick_slip.classification


def regime_table(found: list[Found], main: list[Found]) -> list[str]:
    """Figure 10's table: each (P, Vx)'s regime and τ; the full-width study's seed 0 beside
    (``main``) at the loads both hold."""
    full = {(load, v): s for load, v, seed, _, s in main if seed == 0}
    rows = ["| P | Vx | regime (half width) | τ | full width, seed 0: regime | τ |",
            "|---|---|---|---|---|---|"]
    for load, v, _, _, s in sorted(found, key=lambda r: (r[0], r[1])):
        f = full.get((load, v))
        rows.append(f"| {load:g} | {v:g} | {regime_of(s)} | {s.tau:.3g} | "
                    + (f"{regime_of(f)} | {f.tau:.3g} |" if f else "— | — |"))
    return rows


def tau_table(pts: list[speeds.SpeedPoint], tau_mf: dict[float, float]) -> list[str]:
    """τ per (P, Vx) over the seeds beside the mean field's τ at that speed (``tau_mf``)."""
    rows = ["| P | Vx | seeds | τ (± sd over seeds) | mean field τ | F (± sd) | A | bonded | "
            "regimes | median drop (bonds) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for p in pts:
        rows.append(f"| {p.load:g} | {p.speed:g} | {len(p.seeds)} | {p.tau:.4g} ± {p.tau_sd:.2g} | "
                    f"{tau_mf[p.speed]:.4g} | {p.friction:.4g} ± {p.friction_sd:.2g} | "
                    f"{p.contact_length:.4g} | {p.bonded:.3g} | {', '.join(p.regimes)} | "
                    f"{p.drop_bonds:.2g} |")
    return rows
