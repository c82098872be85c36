"""The tables of docs/drive_tables.md (issue 38; scripts/drive_figures.py writes it): every
spring-driven point, the rigid pulls and the critical stiffness, from studies/drive.py's
points."""
from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from taichi_adhesion.studies import drive as sd


def _q(x: np.ndarray) -> str:
    """The median [q25–q75] ('—': no values)."""
    q = np.percentile(x, [25, 50, 75]) if len(x) else None
    return "—" if q is None else f"{q[1]:.3g} [{q[0]:.3g}–{q[2]:.3g}]"


def _pm(sd: float) -> str:
    """' ± sd' ('' where it is not finite)."""
    return f" ± {sd:.2g}" if np.isfinite(sd) else ""


def _sd(a) -> str:
    """' ± the sample standard deviation' of two values or more."""
    return _pm(np.std(a, ddof=1)) if len(a) > 1 else ""


def _mean(a, digits: int) -> str:  # of the finite values; "—" where there is none
    a = np.asarray(a, dtype=np.float64)
    return f"{a[np.isfinite(a)].mean():.{digits}g}" if np.isfinite(a).any() else "—"


def _group(items, key) -> list[tuple]:
    """(key, its items) sorted by key."""
    by = defaultdict(list)
    for item in items:
        by[key(item)].append(item)
    return sorted(by.items())


def rigid_rows(name: str, rigids: list[sd.RigidPoint]) -> list[str]:
    """The rigid pulls of preset ``name`` per speed: friction and memory (± sd over seeds)."""
    return [f"| {name} | {vx:g} | {len(rs)} | {np.mean(f := [r.friction for r in rs]):.4g}"
            f"{_sd(f)} | {np.mean(m := [r.memory for r in rs]):.3g}{_sd(m)} |"
            for vx, rs in _group(rigids, lambda r: r.vx)]


def spring_rows(name: str, springs: list[sd.SpringPoint]) -> list[str]:
    """Every spring-driven point of preset ``name``: regimes per seed, the stick and slip
    statistics, the friction and the breakaway."""
    rows = []
    for (vx, mob, k), ss in _group(springs, lambda s: (s.vx, s.mobility, s.k_drive)):
        ss.sort(key=lambda s: s.seed)
        m = [s.motion for s in ss]
        cells = [name, f"{vx:g}", f"{mob:g}", f"{k:g}", str(len(ss)),
                 ", ".join(x.regime for x in m), ", ".join(s.friction_regime for s in ss),
                 f"{np.mean([x.stick_fraction for x in m]):.2f}", _mean([x.v_sd for x in m], 2),
                 str(sum(x.slips for x in m)), _mean([x.interval_cv for x in m], 2),
                 _q(np.concatenate([x.slip_lengths for x in m])),
                 _q(np.concatenate([x.slip_peaks for x in m])), _mean([s.friction for s in ss], 4),
                 _mean([s.static_friction for s in ss], 4), _mean([s.breakaway for s in ss], 3),
                 _mean([s.start for s in ss], 3)]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def critical_rows(name: str, springs: list[sd.SpringPoint],
                  rigids: list[sd.RigidPoint]) -> list[str]:
    """The critical stiffness per (speed, mobility): Rice–Ruina's estimate from the rigid pulls
    against the one the spring-driven runs bracket."""
    rows = []
    for (vx, mob), ss in _group(springs, lambda s: (s.vx, s.mobility)):
        c = sd.measured_critical(ss)
        try:
            e = sd.estimate(rigids, vx, mob)
        except ValueError as err:  # the rigid pulls are not all run
            rows.append(f"| {name} | {vx:g} | {mob:g} | {err} | | | | | |")
            continue
        measured = ("none" if math.isnan(c.k_c) else
                    f"> {c.below:g}" if math.isinf(c.k_c) else
                    f"{c.k_c:.3g} ({c.below:g}–{c.above:g})")
        rows.append(f"| {name} | {vx:g} | {mob:g} | {e.slope:.3g} ({e.chord:.3g}) | "
                    f"{e.memory:.3g}{_pm(e.memory_sd)} | {1 / mob + e.slope:.3g} | "
                    f"{e.k_c:.3g} | {measured} | {'yes' if c.monotone else 'no'} |")
    return rows


def table(title: str, head: list[str], rows: list[str]) -> list[str]:
    """A section of the page: its heading and a markdown table."""
    return ["", f"## {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + rows
