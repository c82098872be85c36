"""docs/drive.md, Figure 11 and videos/K2_drive.mp4 from the spring drive's stiffness study
(issue 38; the computations: studies/drive.py and analysis/drive.py).

    taichi-adhesion study examples/drive_stiffness.toml            # ~45 min on 2 cores
    taichi-adhesion study examples/drive_stiffness_sliding.toml    # ~3 min
    python scripts/drive_figures.py [--out docs]
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
from collections import defaultdict
from pathlib import Path

import numpy as np

from taichi_adhesion.plot.contact_video import write_contact_video
from taichi_adhesion.plot.drive import drive_figure
from taichi_adhesion.studies import drive as sd
from taichi_adhesion.studies.study import load_study

ROOT = Path(__file__).resolve().parent.parent
STUDIES = {"kinetic": "examples/drive_stiffness.toml",
           "sliding": "examples/drive_stiffness_sliding.toml"}
MAIN = ("kinetic", 5.3367, 1.0)
"""The set of Figure 11 and the video: `kinetic` where its friction falls, mobility 1."""


def _q(x: np.ndarray) -> str:
    q = np.percentile(x, [25, 50, 75]) if len(x) else None
    return "—" if q is None else f"{q[1]:.3g} [{q[0]:.3g}–{q[2]:.3g}]"


def _pm(sd: float) -> str:
    return f" ± {sd:.2g}" if np.isfinite(sd) else ""


def _sd(a) -> str:
    return _pm(np.std(a, ddof=1)) if len(a) > 1 else ""


def _mean(a, digits: int) -> str:  # of the finite values; "—" where there is none
    a = np.asarray(a, dtype=np.float64)
    return f"{a[np.isfinite(a)].mean():.{digits}g}" if np.isfinite(a).any() else "—"


def _group(items, key) -> list[tuple]:
    by = defaultdict(list)
    for item in items:
        by[key(item)].append(item)
    return sorted(by.items())


def rigid_rows(name: str, rigids: list[sd.RigidPoint]) -> list[str]:
    return [f"| {name} | {vx:g} | {len(rs)} | {np.mean(f := [r.friction for r in rs]):.4g}"
            f"{_sd(f)} | {np.mean(m := [r.memory for r in rs]):.3g}{_sd(m)} |"
            for vx, rs in _group(rigids, lambda r: r.vx)]


def spring_rows(name: str, springs: list[sd.SpringPoint]) -> list[str]:
    rows = []
    for (vx, mob, k), ss in _group(springs, lambda s: (s.vx, s.mobility, s.k_drive)):
        ss.sort(key=lambda s: s.seed)
        m = [s.motion for s in ss]
        cells = [name, f"{vx:g}", f"{mob:g}", f"{k:g}", str(len(ss)),
                 ", ".join(x.regime for x in m), ", ".join(s.friction_regime for s in ss),
                 f"{np.mean([x.stick_fraction for x in m]):.2f}", _mean([x.v_sd for x in m], 2),
                 str(sum(x.slips for x in m)), _mean([x.interval_cv for x in m], 2), _q(np.concatenate([x.slip_lengths for x in m])),
                 _q(np.concatenate([x.slip_peaks for x in m])), _mean([s.friction for s in ss], 4),
                 _mean([s.static_friction for s in ss], 4), _mean([s.breakaway for s in ss], 3),
                 _mean([s.start for s in ss], 3)]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def critical_rows(name: str, springs, rigids) -> list[str]:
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


def figure_and_video(springs: list[sd.SpringPoint], out: Path, videos: Path) -> list[str]:
    """Figure 11 (softest, nearest the measured k_c, stiffest; seed 0) and the video of 1.5
    stick–slip cycles of the run (3 slips or more) whose slips come the most regularly."""
    main = [s for s in springs if (s.vx, s.mobility) == MAIN[1:]]
    picks = sd.figure_stiffnesses(main)
    seed0 = {s.k_drive: s for s in main if s.seed == 0}
    drive_figure([(f"k_drive = {k:g}", seed0[k].path) for k in picks], out / "fig11",
                 title=f"Figure 11: kinetic, P = 25, Vx = {MAIN[1]:g}, mobility {MAIN[2]:g}")
    best = sd.most_regular(main)
    times = best.motion.slip_times - best.pull_start
    cycle = float(np.diff(times).mean())
    info = write_contact_video(best.path, videos / "K2_drive.mp4",
                               skip=float(times[0] - 0.25 * cycle), duration=1.5 * cycle,
                               title=f"spring drive k = {best.k_drive:g}, Vx = {best.vx:g}, "
                                     f"seed {best.seed}")
    return [f"Figure 11 (`docs/figures/fig11.png`): k_drive = {', '.join(f'{k:g}' for k in picks)}"
            f" (the softest, the nearest the measured k_c, the stiffest), seed 0.",
            f"`videos/K2_drive.mp4` ({info.frames} frames, {info.width}×{info.height}): k_drive ="
            f" {best.k_drive:g}, seed {best.seed}, the run of 3 slips or more whose slips are the"
            f" most regular, over 1.5 cycles (cycle {cycle:.3g}) from a quarter cycle before a "
            f"slip: the top row's tangential velocity and its bonded automata, above Fx."]


def table(title: str, head: list[str], rows: list[str]) -> list[str]:
    return ["", f"## {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs")
    args = ap.parse_args()
    found = {}
    for name, path in STUDIES.items():
        springs, rigids, missing = sd.points(load_study(ROOT / path))
        found[name] = (springs, rigids)
        print(f"{path}: {len(springs)} spring and {len(rigids)} rigid runs, {missing} missing")
    lines = table("Every spring-driven point", [
        "preset", "Vx", "mobility", "k_drive", "seeds", "ball: regime per seed",
        "Fx: regime per seed", "stuck share", "speed sd / Vx", "slips", "slip interval CV",
        "slip length, median [q25–q75]", "slip peak V/Vx", "friction",
        "breakaway: peak friction", "its slip", "window from"],
        [r for name, (springs, _) in found.items() for r in spring_rows(name, springs)])
    lines += table("The rigid pulls", ["preset", "Vx", "seeds", "friction F (± sd)",
                                       "memory θ (± sd)"],
                   [r for name, (_, rigids) in found.items() for r in rigid_rows(name, rigids)])
    lines += table("Critical stiffness", [
        "preset", "Vx", "mobility γ", "dF/dV (chord)", "θ (± sd)", "1/γ + dF/dV",
        "k_c, Rice–Ruina",
        "k_c, measured (between)", "stick–slip below only"],
        [r for name, (s, g) in found.items() for r in critical_rows(name, s, g)])
    lines += ["", "## Figure and video", ""] + figure_and_video(
        found[MAIN[0]][0], args.out / "figures", ROOT / "videos")
    stamp = (f"Generated by `python scripts/drive_figures.py` on {datetime.date.today()} "
             f"({platform.machine()}, {os.cpu_count()} cores, {platform.system()}).")
    (args.out / "drive_tables.md").write_text(
        "# The spring drive's stiffness study: tables\n\n" + stamp + "\n" + "\n".join(lines) + "\n")
    print(f"wrote {args.out / 'drive_tables.md'}")


if __name__ == "__main__":
    main()
