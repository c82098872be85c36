"""A video of the contact from a run's contact map (docs/kinetics.md): per contact-map record,
the top row's tangential velocity in units of Vx and its bonded automata against ξ = x − X_ball,
above the friction Fx(t) with the record's time marked. Offscreen (Agg), H.264 (yuv420p) via
imageio-ffmpeg, as plot/video.py. Reads files only; nothing imports Taichi.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..analysis import contact_map as cm
from ..analysis import runs, stickslip
from ..io.h5md import Run
from .video import VideoInfo


def write_contact_video(run: Run | str | os.PathLike, out: str | os.PathLike, skip: float = 0.0,
                        duration: float | None = None, title: str = "", fps: float = 25.0,
                        dpi: int = 120) -> VideoInfo:
    """Write the MP4 of ``run``'s contact map over its last pull from ``skip`` after the pull's
    start, for ``duration`` (default: to the end): one frame per contact-map record."""
    import time

    import imageio_ffmpeg

    t0 = time.monotonic()
    run = runs.as_run(run)
    m = cm.contact_map(run, skip=skip)
    keep = m.t <= m.t[0] + duration + 1e-9 if duration is not None else np.ones(len(m.t), bool)
    if keep.sum() < 2:
        raise ValueError(f"{run.path}: {keep.sum()} contact-map records in the window; a video "
                         f"needs at least 2")
    t_f, friction, v, _ = stickslip.friction_signal(run, skip)
    inside = t_f <= m.t[keep][-1] + 1e-9
    fig = Figure(figsize=(8.0, 5.0), dpi=dpi, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, height_ratios=(2, 1))
    velocity, = top.plot(m.xi, m.vx[0] / v, color="tab:blue", lw=1.0)
    bonded, = top.plot([], [], "o", color="tab:red", ms=3, label="bonded")
    top.set(xlim=(m.xi[0], m.xi[-1]), ylim=(-0.5, 2.5), xlabel="ξ = x − X_ball",
            ylabel="top row's vx / Vx")
    top.axhline(1.0, color="grey", lw=0.5, ls=":")
    top.legend(loc="upper right", fontsize=8)
    bottom.plot(t_f[inside], friction[inside], color="k", lw=0.7)
    cursor = bottom.axvline(m.t[0], color="tab:red", lw=1.0)
    bottom.set(xlabel="t", ylabel="friction −Fx")
    header = fig.suptitle(title, family="monospace")
    canvas.draw()
    w, h = canvas.get_width_height()
    size = (w - w % 2, h - h % 2)  # yuv420p needs even sides
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        str(out), size, fps=fps, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
        quality=None, macro_block_size=2, ffmpeg_log_level="error",
        output_params=["-crf", "20", "-preset", "medium", "-movflags", "+faststart"])
    writer.send(None)
    frames = np.flatnonzero(keep)
    try:
        for k in frames:
            velocity.set_ydata(m.vx[k] / v)
            held = m.attached[k] > 0.5
            bonded.set_data(m.xi[held], np.full(held.sum(), -0.25))
            cursor.set_xdata([m.t[k], m.t[k]])
            header.set_text(f"{title}  t = {m.t[k]:8.2f}")
            canvas.draw()
            rgb = np.asarray(canvas.buffer_rgba())[: size[1], : size[0], :3]
            writer.send(np.ascontiguousarray(rgb).tobytes())
    finally:
        writer.close()
    return VideoInfo(out, len(frames), size[0], size[1], float(fps), time.monotonic() - t0)
