"""The soak test's page (scripts/soak.py writes it into docs/soak.md between its markers): per
window the throughput, memory, file size, far-slab drift and energy books; the friction of each
pull leg; the ledger's balance term by term (analysis/soak.py, analysis/energy.py)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.energy import Balance
from ..analysis.soak import (BEGIN, END, Leg, books_per_window, bytes_per_record, rates,
                             records_at, slope, trend)
from ..terms import KINETIC, LEDGER
from .soak import Window

IDENTITY_TOLERANCE = 1e-10
"""Issue 36's criterion for the identity in f64: |ΔKE − Σ W| within 1e-10 of Σ|W|."""
TREND_TOLERANCE = 0.05
"""Issue 36's criterion for the throughput: under 5 % from the first tenth to the last."""


@dataclass(frozen=True)
class Context:
    """What the page says of its run: its provenance line (command, machine, date, model), its
    status and the steps of the run file's records."""

    provenance: str
    status: str
    record_steps: np.ndarray


def spliced(page: str, part: str) -> str:
    """``page`` with ``part`` between its markers, the rest byte for byte; a page without
    markers gets them, with ``part``, at its top. ValueError if the markers are not one of
    each, in order."""
    marked = f"{BEGIN}\n{part.rstrip(chr(10))}\n{END}"
    counts = page.count(BEGIN), page.count(END)
    if counts == (0, 0):
        return marked + "\n" + (f"\n{page}" if page else "")
    head, sep, rest = page.partition(BEGIN)
    if counts != (1, 1) or END not in rest:
        raise ValueError(f"the page has {counts[0]} {BEGIN!r} and {counts[1]} {END!r} markers; "
                         "allowed: none, or one of each with the begin first")
    return head + marked + rest.split(END, 1)[1]


def report(ctx: Context, windows: list[Window], b: Balance, legs: list[Leg]) -> str:
    """The page's generated part, markdown."""
    steps = np.array([w.step for w in windows])
    done = int(ctx.record_steps[-1])
    lines = ["# Soak test", "", ctx.provenance, ""]
    if done < 10 ** 6:
        lines += [f"**Shortened run**: {done} steps instead of the issue's 10^6.", ""]
    lines += [f"Status: **{ctx.status}** after {done} steps (t = {b.time[-1]:.1f}).", ""]
    if len(windows) < 2:
        lines += ["Fewer than two window readings: nothing to measure per window.", ""]
    else:
        lines += _windows(ctx, windows, steps)
    lines += _friction(legs) + _books(ctx, b, steps)
    return "\n".join(lines) + "\n"


def _windows(ctx: Context, windows: list[Window], steps: np.ndarray) -> list[str]:
    """The windows' table and its trends (two windows at least)."""
    wall = np.array([w.wall for w in windows])
    span = wall[-1] - wall[0]
    rss = np.array([w.rss for w in windows])
    sizes = np.array([w.file_bytes for w in windows])
    per_record, added = bytes_per_record(sizes, records_at(ctx.record_steps, steps))
    r = rates(steps, wall)
    lines = ["## Throughput, memory, file and the far slab per window", "",
             "Current RSS: the resident pages of /proc/self/statm at the window's end; peak: "
             "getrusage's ru_maxrss. File: the run file's size then, per record written. Far "
             "slab: the mean displacement since step 0 of the free automata of the outer tenth "
             "of the columns on either side.", "",
             "| steps | steps/s | current RSS (MiB) | peak RSS (MiB) | file (MB) | bytes/record "
             "| far slab dx | dy |", "|---|---|---|---|---|---|---|---|"]
    for k, w in enumerate(windows[1:]):
        lines.append(f"| {steps[k]}–{w.step} | {r[k]:.1f} | {w.rss:.1f} | {w.peak_rss:.0f} | "
                     f"{w.file_bytes / 1e6:.2f} | {per_record[k + 1]:.0f} | "
                     f"{w.far_drift[0]:.3g} | {w.far_drift[1]:.3g} |")
    overall = (steps[-1] - steps[0]) / span
    lines += ["", f"Throughput: {overall:.1f} steps/s over the windows ({span:.0f} s; 10^6 "
                  f"steps take {1e6 / overall / 3600:.1f} h at that rate)."]
    if len(r) >= 2:
        t = trend(r)
        lines += ["", f"Throughput from the first tenth of the windows to the last: {t:+.1%} "
                      f"(criterion: under {TREND_TOLERANCE:.0%}: "
                      f"**{'holds' if abs(t) < TREND_TOLERANCE else 'fails'}**); spread "
                      f"(max/min) {r.max() / r.min():.2f}. The machine is shared with other "
                      "jobs, so part of the spread is theirs."]
    lines += ["", f"Current RSS from {rss[0]:.1f} to {rss[-1]:.1f} MiB, least-squares "
                  f"slope {slope(steps, rss) * 1e6:+.3g} MiB per 10^6 steps. The file: "
                  f"{added:.0f} bytes per added record (least squares over the windows; "
                  "snapshots included), against the bytes per record above."]
    return lines


def _friction(legs: list[Leg]) -> list[str]:
    lines = ["", "## Friction per pull leg", "",
             "Mean Fx (the slab's force on the ball) over each leg's records; the legs "
             "alternate direction.", "", "| leg | Vx | records | mean Fx |", "|---|---|---|---|"]
    lines += [f"| {g.name} | {g.vx:+g} | {g.records} | {g.mean_fx:.4g} |" for g in legs]
    for vx in (1.0, -1.0):
        mine = [g.mean_fx for g in legs if g.vx == vx]
        if mine:
            lines.append(f"\nLegs at Vx = {vx:+g} ({len(mine)}): mean Fx {np.mean(mine):.4g}, "
                         f"spread (max − min) {np.ptp(mine):.3g}.")
    return lines


def _books(ctx: Context, b: Balance, steps: np.ndarray) -> list[str]:
    relative = b.relative_residual
    worst = float(relative.max())
    lines = ["", "## Energy books (the ledger)", "",
             "From the run's `energy_ledger` observable (analysis/energy.py; docs/model.md, \"The "
             "energy ledger\"), every quantity a change since the first record. Identity: "
             "|ΔKE − Σ W| over the kinetic columns against Σ|W|, round-off only; ε = ΔU + "
             "Σ W (conservative) − W_drive − W_events, the integration error; D: the energy "
             "dissipated (Eqs. 9–10).", "",
             f"Identity over all {len(relative)} records: largest {worst:.2e} of Σ|W| "
             f"(criterion {IDENTITY_TOLERANCE:g}: "
             f"**{'holds' if worst <= IDENTITY_TOLERANCE else 'fails'}**).", "",
             "| steps | identity: max \\|ΔKE − ΣW\\| / Σ\\|W\\| | ε at the end | Δε | D in the "
             "window | Δε / D |", "|---|---|---|---|---|---|"]
    for w in books_per_window(b, ctx.record_steps, steps):
        share = f"{w.mismatch_change / w.dissipated:.3g}" if w.dissipated else "—"
        lines.append(f"| {w.start}–{w.end} | {w.identity:.2e} | {w.mismatch:.5g} | "
                     f"{w.mismatch_change:.4g} | {w.dissipated:.5g} | {share} |")
    lines += ["", "At the end, term by term:", "", "| term | change |", "|---|---|"]
    lines += [f"| W_{name} | {b.columns[name][-1]:.10g} |" for name in LEDGER]
    lines += [f"| Σ W (kinetic columns) | {b.summed(KINETIC)[-1]:.10g} |",
              f"| ΔKE | {b.kinetic[-1]:.10g} |", f"| ΔU | {b.potential[-1]:.10g} |",
              f"| ΔKE − Σ W | {b.residual[-1]:.3e} |", f"| Σ\\|W\\| | {b.scale[-1]:.10g} |",
              f"| ε | {b.mismatch[-1]:.10g} |"]
    return lines
