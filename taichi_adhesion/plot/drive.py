"""Figure 11 (docs/drive.md): the spring drive's ball against its stage, for a few runs side by
side: the ball's and the stage's advance X(t), S(t), the ball's speed over the stage's, and the
friction −Fx, over each run's last pull."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..analysis import runs, stickslip


def drive_figure(columns: list[tuple[str, str | os.PathLike]], out: Path,
                 title: str = "") -> list[Path]:
    """Draw ``columns`` (label, run file) as one column each into ``out``.png and .pdf."""
    fig = Figure(figsize=(3.2 * len(columns), 6.4), layout="constrained")
    axes = fig.subplots(3, len(columns), squeeze=False, sharex="col")
    for c, (label, path) in enumerate(columns):
        run = runs.as_run(path)
        span = stickslip.last_pull(run)
        obs = run.observables
        t = obs["Fx"].time
        pull = span.covers(t)
        tp = t[pull] - span.start
        x = obs["ball_position"].value[pull, 0]
        stage = obs["drive_stage"].value[pull] if "drive_stage" in obs else x
        sign = np.sign(span.vx)
        top, mid, low = axes[:, c]
        top.plot(tp, sign * (stage - x[0]), color="0.6", lw=1.0, label="stage S")
        top.plot(tp, sign * (x - x[0]), color="tab:blue", lw=1.0, label="ball X")
        top.set(title=label, ylabel="advance")
        mid.plot(tp, sign * obs["ball_velocity"].value[pull, 0] / abs(span.vx), color="tab:blue",
                 lw=0.7)
        mid.axhline(1.0, color="0.6", lw=0.8)
        mid.set(ylabel="V_ball / Vx")
        low.plot(tp, -sign * obs["Fx"].value[pull], color="tab:red", lw=0.7)
        low.set(xlabel="t − t_pull", ylabel="friction −Fx")
        if c == 0:
            top.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    written = []
    for ext in ("png", "pdf"):
        written.append(out.with_suffix(f".{ext}"))
        fig.savefig(written[-1], dpi=150)
    return written
