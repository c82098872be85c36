"""Videos S1–S3 of the paper (Supplementary Materials) from run files.

Every snapshot of a run becomes one frame holding the three panels of Figures 3–5 (drawn by
:class:`taichi_adhesion.plot.figures.FieldPanels`, side by side), with the time and the phase
printed on it. Colour limits and the zoom height are fixed over the whole video so that colours
mean the same throughout; the view is fixed and spans the ball's whole travel, so the axes are
drawn once and each frame redraws only the automata, arrows, ball and header (blitting). Frames
are rendered offscreen (Agg) and encoded by imageio-ffmpeg as H.264, yuv420p, with an even frame
size. Reads files only; nothing imports Taichi.
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..analysis import runs
from ..io.h5md import Run
from . import figures

__all__ = ["VideoInfo", "write_video", "frame_header", "MIN_FRAMES"]

MIN_FRAMES = 100
"""Fewer snapshots than this make a run too coarse for a video (the paper's videos are smooth)."""

_BALL_MODES = {"rest": "ball held at rest", "load": "ball under the load P, Eq. 13",
               "pull": "ball pulled at $V_x$ under the load P", "lift": "ball lifted"}


@dataclass(frozen=True)
class VideoInfo:
    """What :func:`write_video` wrote."""

    path: Path
    frames: int
    width: int
    height: int
    fps: float
    wall_s: float


def frame_header(run: Run, frame: runs.FieldFrame, title: str) -> str:
    """The line printed on every frame: title, load, time, phase (number, name, ball mode)."""
    spans = runs.phases(run)
    span = runs.phase_at(run, frame.time)
    n = spans.index(span) + 1 if span in spans else 0
    mode = _BALL_MODES.get(span.ball, span.ball) if span else "?"
    return (f"{title}   P = {figures.number_label(frame.load)}   t = {frame.time:6.2f}   "
            f"phase {n}/{len(spans)}: {frame.phase} ({mode})")


def _even(n: float) -> int:
    return max(2, 2 * int(round(n / 2.0)))


def write_video(run: Run | str | os.PathLike, out: str | os.PathLike, *, title: str = "",
                cmap: str = figures.DEFAULT_CMAP, fps: float = 15.0, width_px: int = 1920,
                dpi: int = 150, crf: int = 20, min_frames: int = MIN_FRAMES,
                progress: bool = True) -> VideoInfo:
    """Write the MP4 of Videos S1–S3 for ``run``: one frame per snapshot (at least
    ``min_frames``), the three panels of Figures 3–5 side by side, time and phase on each frame.
    ``crf``: H.264 constant rate factor (lower is better; 18–23 is visually lossless to good)."""
    import imageio_ffmpeg

    t0 = time.monotonic()
    run = runs.as_run(run)
    n = len(run.snapshots.get("position", ()))
    if n < min_frames:
        raise ValueError(f"{run.path} has {n} snapshots; a video needs at least {min_frames} "
                         f"(run the scene with a smaller snapshot_every)")
    spacing = runs.lattice_spacing(run)
    radius = runs.GRADIENT_RADIUS_FACTOR * spacing
    frames = [runs.field_frame(run, k, radius) for k in range(n)]
    first = frames[0]
    # One window for the whole video, covering the ball's travel: fixed axes, so that only the
    # automata, arrows and ball are redrawn per frame (blitting) and the slab stays in place.
    y_top = float(first.ball[1]) + first.R + 2.0  # the ball may leave the view upwards
    per_frame = [figures.field_window(f, y_top=y_top) for f in frames]
    window = figures.Window(min(w.x0 for w in per_frame), max(w.x1 for w in per_frame),
                            per_frame[0].y0, per_frame[0].y1)
    limits = figures.field_limits(frames, [window] * n)
    aspect = (window.y1 - window.y0) / (window.x1 - window.x0)
    width_in = width_px / dpi
    height_px = _even((width_in / 3.0 * 0.72 * aspect + 1.1) * dpi)
    fig = Figure(figsize=(_even(width_px) / dpi, height_px / dpi), dpi=dpi, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    panels = figures.FieldPanels(fig, limits, cmap=cmap, layout="row", spacing=spacing)
    header = fig.suptitle(frame_header(run, first, title), family="monospace")
    # The same automata throughout:
    arrows = figures.arrow_sites(first.positions, (window.x1 - window.x0) / 40.0)
    panels.freeze(window)  # one layout for every frame: no jitter
    header.set_animated(True)  # not part of the background
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    w, h = canvas.get_width_height()
    size = (w - w % 2, h - h % 2)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        str(out), size, fps=fps, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
        quality=None, macro_block_size=2, ffmpeg_log_level="error",
        output_params=["-crf", str(int(crf)), "-preset", "medium", "-movflags", "+faststart"])
    writer.send(None)
    try:
        for k, frame in enumerate(frames):
            canvas.restore_region(background)
            panels.draw(frame, window, arrows)
            panels.render()
            header.set_text(frame_header(run, frame, title))
            fig.draw_artist(header)
            rgb = np.asarray(canvas.buffer_rgba())[: size[1], : size[0], :3]
            writer.send(np.ascontiguousarray(rgb).tobytes())
            if progress and (k % 25 == 0 or k == n - 1):
                print(f"[video] {out.name}: frame {k + 1}/{n}", file=sys.stderr, flush=True)
    finally:
        writer.close()
    return VideoInfo(out, n, size[0], size[1], float(fps), time.monotonic() - t0)
