"""Figures 2–6 of the paper (Computation 12, 107, 2024, Section 4) from run files.

Everything here reads runs through :mod:`taichi_adhesion.analysis.runs` (and takes paths or the
:class:`~taichi_adhesion.io.h5md.Run` that ``open_run`` returns) and draws with matplotlib's object-oriented API
(``Figure`` objects: no pyplot state, no backend switch, offscreen by construction); nothing
imports Taichi or the engine. The three-panel field view of Figures 3–5 is
:class:`FieldPanels`; the videos (``taichi_adhesion.plot.video``) draw every frame with it.

- Figure 2: :func:`figure2` — A, Fx, Fz, D_ind against t for a sweep of loads.
- Figures 3–5: :func:`figure_fields` — |v|/Vx, vorticity and divergence at one snapshot.
- Figure 6: :func:`figure6` — space–time maps of the top layer's vx and of the inverse gap.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import matplotlib
import numpy as np
from matplotlib import colors as mcolors
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ..analysis import fields
from ..analysis.runs import (FieldFrame, PhaseSpan, as_run, ball_centre, ball_radius,
                             fastest_snapshot_in, field_frame, last_snapshot_in, lattice_spacing,
                             load_of, phases, pull_speed)
from ..io.h5md import Run, open_run

__all__ = ["FieldLimits", "Window", "FieldPanels", "field_window", "field_limits", "arrow_sites",
           "figure2", "figure_fields", "figure6", "load_colour", "save", "draw", "number_label",
           "DEFAULT_CMAP"]

DEFAULT_CMAP = "jet"
"""The paper draws every density in MATLAB's "jet" (Section 4)."""

PERCENTILE = 99.0
"""Colour limits are this percentile of the values in view (a few edge automata with extreme
gradients would otherwise wash out the maps)."""

PHASE_LINE_COLOURS = ("k", "m", "tab:green", "tab:orange")
"""Figure 6 caption: the end of the relaxation black, the end of the indentation magenta."""

MINUS = "\u2212"


def number_label(x: float) -> str:
    """A number for labels, with a true minus sign."""
    return f"{x:g}".replace("-", MINUS)


@dataclass(frozen=True)
class Window:
    """The region drawn: x0 ≤ x ≤ x1, y0 ≤ y ≤ y1."""

    x0: float
    x1: float
    y0: float
    y1: float

    def contains(self, p: np.ndarray) -> np.ndarray:
        return (p[:, 0] >= self.x0) & (p[:, 0] <= self.x1) & (p[:, 1] >= self.y0) & (p[:, 1] <= self.y1)


def field_window(frame: FieldFrame, half_width: float = 3.0, y_top: float | None = None,
                 margin: float = 2.0) -> Window:
    """The zoom of Figures 3–5: ±half_width·R around the ball in x (shifted, not shrunk, to stay
    on the slab, so that the width is the same for every frame of a video), from the slab's bottom
    to the ball's top (or ``y_top``) in y."""
    x = frame.positions
    lo, hi = float(x[:, 0].min()) - margin, float(x[:, 0].max()) + margin
    width = min(2.0 * half_width * frame.R, hi - lo)
    x0 = min(max(float(frame.ball[0]) - 0.5 * width, lo), hi - width)
    top = float(frame.ball[1]) + frame.R + margin if y_top is None else float(y_top)
    return Window(x0, x0 + width, float(x[:, 1].min()) - margin, max(top, float(x[:, 1].max()) + margin))


@dataclass(frozen=True)
class FieldLimits:
    """Colour ranges of the three panels and the reference arrow speed (all in units of Vx)."""

    speed: float
    vorticity: float
    divergence: float

    @property
    def arrow(self) -> float:
        """A round speed near the largest ones in view: the quiver key."""
        return _round_number(self.speed)


def _round_number(x: float) -> float:
    """1, 2 or 5 × 10^k at or below x."""
    if not x > 0 or not math.isfinite(x):
        return 1.0
    e = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0 ** e <= x:
            return m * 10.0 ** e
    return 10.0 ** e


def field_limits(frames: Iterable[FieldFrame], windows: Iterable[Window],
                 percentile: float = PERCENTILE) -> FieldLimits:
    """Colour limits from the automata in view over all the frames (one frame for a figure,
    every frame of a video so its colours mean the same throughout): |v|/Vx from 0, the signed
    fields symmetric about 0."""
    s, w, d = [], [], []
    for f, win in zip(frames, windows):
        inside = win.contains(f.positions)
        s.append(f.speed[inside])
        w.append(np.abs(f.vorticity[inside]))
        d.append(np.abs(f.divergence[inside]))

    def level(parts: list[np.ndarray]) -> float:
        a = np.concatenate(parts) if parts else np.zeros(0)
        a = a[np.isfinite(a)]
        value = float(np.percentile(a, percentile)) if len(a) else 0.0
        return value if value > 1e-12 else 1e-12

    return FieldLimits(level(s), level(w), level(d))


def arrow_sites(positions: np.ndarray, cell: float) -> np.ndarray:
    """Indices of the automata nearest to the centres of square cells of side ``cell`` (one per
    occupied cell): the decimated quiver of Figures 3–5. Chosen once per video, so the arrows
    ride on the same automata in every frame."""
    x = np.asarray(positions, dtype=np.float64)
    c = np.floor((x - x.min(axis=0)) / cell)
    centre = (c + 0.5) * cell + x.min(axis=0)
    dist = np.hypot(*(x - centre).T)
    key = c[:, 0] * (c[:, 1].max() + 1) + c[:, 1]
    order = np.lexsort((dist, key))
    first = np.ones(len(order), bool)
    first[1:] = key[order][1:] != key[order][:-1]
    return np.sort(order[first])


# --------------------------------------------------------------- the three-panel view


_PANELS = (  # key, long title (figures), short title (videos), colour-bar label
    ("speed", r"(a) speed $|\mathbf{v}|/V_x$", r"(a) speed $|\mathbf{v}|/V_x$", r"$|\mathbf{v}|/V_x$"),
    ("vorticity", r"(b) velocity over the circulation density "
                  r"$\omega=\partial v_y/\partial x-\partial v_x/\partial y$",
     r"(b) velocity, vorticity $\omega$", r"$\omega\;/\;V_x$ (dimensionless)"),
    ("divergence", r"(c) velocity over the divergence $\nabla\cdot\mathbf{v}$ "
                   r"($<0$ compression)", r"(c) velocity, divergence $\nabla\cdot\mathbf{v}$",
     r"$\nabla\cdot\mathbf{v}\;/\;V_x$ (dimensionless)"),
)


class FieldPanels:
    """The three panels of Figures 3–5 and of every frame of Videos S1–S3.

    (a) the automata as a scatter coloured by |v|/Vx; (b) decimated velocity vectors over the
    vorticity (circulation density); (c) the vectors over the divergence; the ball as a grey
    disc. ``layout`` "column" stacks the panels (figures), "row" puts them side by side (videos).
    The colour limits are fixed at construction; :meth:`draw` may be called again for the next
    frame.
    """

    def __init__(self, fig: Figure, limits: FieldLimits, *, cmap: str = DEFAULT_CMAP,
                 layout: str = "column", spacing: float = 1.0) -> None:
        if layout not in ("column", "row"):
            raise ValueError(f"layout = {layout!r} is invalid: allowed are 'column', 'row'")
        self.fig, self.limits, self.spacing = fig, limits, float(spacing)
        self.cmap = matplotlib.colormaps[cmap]
        shape = (3, 1) if layout == "column" else (1, 3)
        self.axes = list(np.ravel(fig.subplots(*shape, sharex=layout == "column",
                                              sharey=layout == "row")))
        self.norms = (mcolors.Normalize(0.0, limits.speed),
                      mcolors.Normalize(-limits.vorticity, limits.vorticity),
                      mcolors.Normalize(-limits.divergence, limits.divergence))
        self._artists: list = []
        self.colorbars = []
        for ax, norm, (_, long, short, label) in zip(self.axes, self.norms, _PANELS):
            ax.set_aspect("equal", adjustable="box")
            ax.set_title(long if layout == "column" else short, loc="left", fontsize="medium")
            cb = fig.colorbar(ScalarMappable(norm=norm, cmap=self.cmap), ax=ax, pad=0.015,
                              fraction=0.05)
            cb.set_label(label)
            self.colorbars.append(cb)
        for ax in self.axes:
            if layout == "row" or ax is self.axes[-1]:
                ax.set_xlabel("x (dimensionless)")
            if layout == "column" or ax is self.axes[0]:
                ax.set_ylabel("y (dimensionless)")

    def freeze(self, window: Window) -> None:
        """Lay the figure out once for ``window``'s shape and keep that layout for every later
        :meth:`draw` (no jitter between video frames); colour bars get the height of their
        panel."""
        for ax in self.axes:
            ax.set_xlim(window.x0, window.x1)
            ax.set_ylim(window.y0, window.y1)
        engine = self.fig.get_layout_engine()
        engine.set(w_pad=8 / 72, h_pad=6 / 72)
        engine.execute(self.fig)
        boxes = {ax: ax.get_position(original=True) for ax in self.fig.axes}
        self.fig.set_layout_engine("none")
        for ax, box in boxes.items():
            ax.set_position(box)
        for ax, cb in zip(self.axes, self.colorbars):
            ax.apply_aspect()
            a, c = ax.get_position(), cb.ax.get_position()
            cb.ax.set_position([c.x0, a.y0, c.width, a.height])

    def _marker_size(self, ax, window: Window) -> float:
        """Marker area (points²) making neighbouring automata just touch."""
        ax.set_xlim(window.x0, window.x1)
        ax.set_ylim(window.y0, window.y1)
        ax.apply_aspect()
        box = ax.get_position()
        points_per_unit = box.width * self.fig.get_figwidth() * 72.0 / (window.x1 - window.x0)
        return float((0.95 * self.spacing * points_per_unit) ** 2)

    def draw(self, frame: FieldFrame, window: Window, arrows: np.ndarray | None = None) -> None:
        """Draw (or redraw) the three panels for ``frame`` in ``window``; ``arrows`` are the
        automata carrying velocity vectors (default: :func:`arrow_sites` at 1/40 of the width)."""
        for a in self._artists:
            a.remove()
        self._artists = []
        x = frame.positions
        inside = window.contains(x)
        if arrows is None:
            arrows = arrow_sites(x[inside], (window.x1 - window.x0) / 40.0)
            arrows = np.flatnonzero(inside)[arrows]
        arrows = arrows[window.contains(x[arrows])]
        cell = (window.x1 - window.x0) / 40.0
        scale = self.limits.speed / (1.3 * cell)  # the fastest arrows are ~1.3 cells long
        values = (frame.speed, frame.vorticity, frame.divergence)
        for n, (ax, norm, value) in enumerate(zip(self.axes, self.norms, values)):
            size = self._marker_size(ax, window)
            sc = ax.scatter(x[inside, 0], x[inside, 1], c=value[inside], s=size, cmap=self.cmap,
                            norm=norm, linewidths=0, marker="o", rasterized=True, zorder=1)
            disc = Circle(tuple(frame.ball), frame.R, facecolor="0.62", edgecolor="0.35",
                          linewidth=0.8, zorder=3)
            ax.add_patch(disc)
            self._artists += [sc, disc]
            if n > 0 and len(arrows):
                q = ax.quiver(x[arrows, 0], x[arrows, 1], frame.velocity[arrows, 0],
                              frame.velocity[arrows, 1], angles="xy", scale_units="xy", scale=scale,
                              width=0.0022, headwidth=3.5, headlength=4.0, color="k", zorder=2)
                key = ax.quiverkey(q, 0.97, 0.93, self.limits.arrow,
                                   rf"${number_label(self.limits.arrow)}\,V_x$", labelpos="W",
                                   coordinates="axes", fontproperties={"size": "small"})
                self._artists += [q, key]

    def render(self) -> None:
        """Draw only what the last :meth:`draw` added (and the panel frames) onto the canvas'
        current renderer: blitting for videos, whose axes, ticks and colour bars are drawn once."""
        for ax in self.axes:
            mine = sorted((a for a in self._artists if a.axes is ax), key=lambda a: a.get_zorder())
            for artist in mine:
                ax.draw_artist(artist)
            for spine in ax.spines.values():
                ax.draw_artist(spine)


def _field_caption(frame: FieldFrame, what: str) -> str:
    return (f"{what}: P = {number_label(frame.load)}, t = {frame.time:.2f} ({frame.phase} phase), "
            f"R = {frame.R:g}, $V_x$ = {frame.vx:g}")


def figure_fields(run: Run | str | os.PathLike, k: int, *, cmap: str = DEFAULT_CMAP,
                  title: str | None = None) -> Figure:
    """Figures 3–5: the three-panel view of snapshot k of ``run``, zoomed on the ball
    (±3R in x, slab bottom to ball top), colour limits from the automata in view."""
    run = as_run(run)
    frame = field_frame(run, k)
    window = field_window(frame)
    limits = field_limits([frame], [window])
    aspect = (window.y1 - window.y0) / (window.x1 - window.x0)
    width = 7.5
    fig = Figure(figsize=(width, 3 * aspect * width * 0.82 + 0.9), layout="compressed")
    panels = FieldPanels(fig, limits, cmap=cmap, layout="column", spacing=lattice_spacing(run))
    fig.suptitle(_field_caption(frame, title or "Snapshot"), fontsize="medium")
    panels.freeze(window)
    panels.draw(frame, window)
    return fig


# ------------------------------------------------------------------------------ Figure 2


FIG2_OBSERVABLES = (
    ("contact_length", "(a) contact area", r"$A$ (contact length, dimensionless)"),
    ("Fx", "(b) tangential force", r"$F_x$ (dimensionless)"),
    ("Fz", "(c) normal force", r"$F_z$ (dimensionless)"),
    ("indentation", "(d) indentation depth", r"$D_\mathrm{ind}$ (dimensionless)"),
)

_FIXED_COLOURS = {-50.0: "red", -45.0: "#e8c000", -10.0: "blue", -5.0: "#00c4d4", 0.0: "#74a9e8"}
"""Figure 2 caption: red and yellow the detaching loads, blue the saddle P_crit ≈ −10, cyan and
light blue the small negative loads (−5, 0)."""


def load_colour(load: float, positive_loads: Sequence[float] = ()) -> tuple[float, float, float]:
    """The Figure 2 colour of a load: the caption's fixed colours, and for positive loads a
    ramp from magenta (smallest) to black (largest) over ``positive_loads``."""
    if float(load) in _FIXED_COLOURS:
        return mcolors.to_rgb(_FIXED_COLOURS[float(load)])
    positives = sorted({float(p) for p in [*positive_loads, load] if p > 0})
    if load > 0:
        f = positives.index(float(load)) / max(len(positives) - 1, 1)
        magenta = np.array(mcolors.to_rgb("magenta"))
        return tuple((1.0 - f) * magenta * 0.95)  # type: ignore[return-value]
    grey = 0.35 + 0.4 * (abs(math.sin(load)))  # other negative loads: distinct greys
    return (grey, grey, grey)


def _phase_lines(ax, spans: Sequence[PhaseSpan], labels: bool) -> None:
    """Dashed lines at the phase changes; phase names above the axes (a phase too short for a
    centred name gets it left-aligned at its start)."""
    for p in spans[:-1]:
        ax.axvline(p.end, color="0.45", linestyle="--", linewidth=0.9, zorder=0)
    if labels and spans:
        total = spans[-1].end - spans[0].start
        for p in spans:
            narrow = p.end - p.start < 0.12 * total
            ax.text(p.start if narrow else 0.5 * (p.start + p.end), 1.0, p.name,
                    transform=ax.get_xaxis_transform(), ha="left" if narrow else "center",
                    va="bottom", fontsize="small", color="0.3")


OFF_SCALE = 5.0
"""Figure 2: a curve whose range is this many times the median range of the curves leaves the
plot (the detaching runs' D_ind "goes to infinity", caption of Figure 2) instead of squashing
the others."""


def _robust_ylim(ax, curves: Sequence[tuple[str, np.ndarray]]) -> list[str]:
    """Fit the y range to the curves except those whose range exceeds OFF_SCALE × the median
    range; returns the labels of the curves left off scale."""
    spans = [(tag, float(np.nanmin(y)), float(np.nanmax(y))) for tag, y in curves
             if np.any(np.isfinite(y))]
    if len(spans) < 3:
        return []
    median = float(np.median([hi - lo for _, lo, hi in spans]))
    kept = [(lo, hi) for _, lo, hi in spans if hi - lo <= OFF_SCALE * max(median, 1e-12)]
    off = [tag for tag, lo, hi in spans if hi - lo > OFF_SCALE * max(median, 1e-12)]
    if not off or not kept:
        return []
    lo, hi = min(k[0] for k in kept), max(k[1] for k in kept)
    pad = 0.08 * (hi - lo or 1.0)
    ax.set_ylim(lo - pad, hi + pad)
    return off


def figure2(runs: Sequence[Run | str | os.PathLike]) -> Figure:
    """Figure 2: time evolution of the contact area A (a), tangential force Fx (b), normal force
    Fz (c) and indentation depth D_ind (d), one curve per load, dashed lines at the phase
    changes; the arrow in (b) and (d) points from the smallest to the largest positive load."""
    loaded = sorted((as_run(r) for r in runs), key=load_of)
    if not loaded:
        raise ValueError("figure2 needs at least one run")
    positives = [load_of(r) for r in loaded if load_of(r) > 0]
    fig = Figure(figsize=(11.0, 7.2), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    spans = phases(loaded[0])
    handles = []
    for ax, (name, title, label) in zip(axes.ravel(), FIG2_OBSERVABLES):
        curves = []
        for r in loaded:
            series = r.observables[name]
            tag = f"P = {number_label(load_of(r))}"
            if not r.complete:
                tag += f" ({r.status} at t = {series.time[-1]:.3g})" if len(series) else f" ({r.status})"
            (line,) = ax.plot(series.time, series.value, color=load_colour(load_of(r), positives),
                              linewidth=1.4, label=tag)
            curves.append((number_label(load_of(r)), series.value))
            if ax is axes[0, 0]:
                handles.append(line)
        off = _robust_ylim(ax, curves)
        if off:
            ax.text(0.99, 0.02, f"P = {', '.join(off)}: off scale", transform=ax.transAxes,
                    ha="right", va="bottom", fontsize="small", color="0.3")
        _phase_lines(ax, spans, labels=ax in axes[0])
        ax.set_title(title, loc="left", fontsize="medium", pad=14 if ax in axes[0] else 6)
        ax.set_ylabel(label)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.margins(x=0.0)
    for ax in axes[1]:
        ax.set_xlabel("t (dimensionless)")
    for ax, name in ((axes[0, 1], "Fx"), (axes[1, 1], "indentation")):
        _load_arrow(ax, [r for r in loaded if load_of(r) > 0], name)
    fig.legend(handles=handles, loc="outside right center", title="load", frameon=False)
    return fig


def _load_arrow(ax, runs: Sequence[Run], name: str) -> None:
    """The caption's arrow: from the smallest to the largest positive load at late time."""
    if len(runs) < 2:
        return
    t_end = min(float(r.observables[name].time[-1]) for r in runs)
    t = 0.9 * t_end
    lo, hi = runs[0], runs[-1]

    def at(r: Run) -> float:
        s = r.observables[name]
        window = (s.time > t - 0.05 * t_end) & (s.time <= t + 0.05 * t_end)
        if np.any(window):
            return float(np.mean(s.value[window]))
        return float(np.interp(t, s.time, s.value))

    y0, y1 = at(lo), at(hi)
    if not (math.isfinite(y0) and math.isfinite(y1)) or y0 == y1:
        return
    ax.annotate("", xy=(t, y1), xytext=(t, y0),
                arrowprops=dict(arrowstyle="-|>", color="0.2", linewidth=1.0, shrinkA=0, shrinkB=0))
    ax.annotate(f"P = {number_label(load_of(lo))} → {number_label(load_of(hi))}",
                xy=(t, 0.5 * (y0 + y1)),
                xytext=(-6, 0), textcoords="offset points", ha="right", va="center",
                fontsize="small", color="0.2",
                bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="none", alpha=0.85))


# ------------------------------------------------------------------------------ Figure 6


def figure6(run: Run | str | os.PathLike, *, cmap: str = DEFAULT_CMAP, n_x: int = 400,
            floor: float = 0.1) -> Figure:
    """Figure 6: space–time maps of the top layer's horizontal velocity vx/Vx (a) and of the
    inverse ball–surface gap 1/max(gap, floor) (b, log colour scale), one row per snapshot;
    dashed lines at the phase changes (end of relaxation black, end of indentation magenta)."""
    run = as_run(run)
    snaps = run.snapshots
    top = np.asarray(run.parameters["reference"]["top"], dtype=np.int64)
    times = snaps["position"].time
    if len(times) < 2:
        raise ValueError(f"{run.path}: Figure 6 needs at least two snapshots, found {len(times)}")
    R, vx = ball_radius(run), pull_speed(run)
    xs_v, vs, xs_g, gs = [], [], [], []
    for k in range(len(times)):
        x, v = snaps["position"].value[k], snaps["velocity"].value[k]
        xt, vt = fields.top_layer_vx(x, v, top)
        xg, g = fields.inverse_gap(x, top, ball_centre(run, k), R, floor=floor)
        xs_v.append(xt), vs.append(vt / vx), xs_g.append(xg), gs.append(g)
    lo = min(float(a.min()) for a in xs_v)
    hi = max(float(a.max()) for a in xs_v)
    grid = np.linspace(lo, hi, n_x)
    v_map = fields.space_time(xs_v, vs, grid)
    g_map = fields.space_time(xs_g, gs, grid)

    fig = Figure(figsize=(11.5, 5.2), layout="constrained")
    fig.get_layout_engine().set(wspace=0.06)
    ax_v, ax_g = fig.subplots(1, 2, sharey=True)
    vmax = float(np.nanpercentile(np.abs(v_map), 99.5)) or 1.0
    m_v = ax_v.pcolormesh(grid, times, v_map, cmap=cmap, shading="nearest", rasterized=True,
                          norm=mcolors.Normalize(-vmax, vmax))
    fig.colorbar(m_v, ax=ax_v, pad=0.02).set_label(r"$v_x/V_x$ of the top layer (dimensionless)")
    g_lo = max(float(np.nanpercentile(g_map, 1.0)), 1e-4)
    m_g = ax_g.pcolormesh(grid, times, g_map, cmap=cmap, shading="nearest", rasterized=True,
                          norm=mcolors.LogNorm(g_lo, 1.0 / floor))
    fig.colorbar(m_g, ax=ax_g, pad=0.02).set_label(
        rf"$1/\max(\mathrm{{gap}}, {floor:g})$ (dimensionless, log scale)")
    ax_v.set_title(r"(a) top layer's tangential velocity $v_x(x, t)$", loc="left", fontsize="medium")
    ax_g.set_title(r"(b) inverse distance between the ball and the top layer", loc="left",
                   fontsize="medium")
    spans = phases(run)
    for ax in (ax_v, ax_g):
        for n, p in enumerate(spans[:-1]):
            ax.axhline(p.end, color=PHASE_LINE_COLOURS[n % len(PHASE_LINE_COLOURS)], linestyle="--",
                       linewidth=1.3, label=f"end of {p.name}, t = {p.end:g}")
        ax.set_xlabel("x (dimensionless)")
    ax_v.set_ylabel("t (dimensionless)")
    if len(spans) > 1:
        ax_g.legend(loc="upper right", fontsize="small", framealpha=0.85)
    fig.suptitle(f"Figure 6, {run.parameters['scene'].get('name', '?')} scene: "
                 f"P = {number_label(load_of(run))}, R = {R:g}, $V_x$ = {vx:g}", fontsize="medium")
    return fig


# ---------------------------------------------------------------------------------- output


def save(fig: Figure, out_dir: str | os.PathLike, stem: str, formats: Sequence[str] = ("png", "pdf"),
         dpi: int = 200) -> list[Path]:
    """Write ``fig`` as ``out_dir/stem.<format>`` for each format; return the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = out / f"{stem}.{fmt}"
        fig.savefig(path, dpi=dpi)
        paths.append(path)
    return paths


def draw(name: str, paths: Sequence[str | os.PathLike], out: str | os.PathLike,
         cmap: str = DEFAULT_CMAP) -> list[Path]:
    """Draw figure ``name`` ('fig2' … 'fig6') from its run files and save it as PNG and PDF
    (Figure 2 reads every path, the others the first); return the paths written."""
    if name == "fig2":
        fig = figure2(list(paths))
    elif name == "fig3":
        run = open_run(paths[0])
        fig = figure_fields(run, last_snapshot_in(run, "pull"), cmap=cmap,
                            title="Figure 3, sliding (paper scene)")
    elif name in ("fig4", "fig5"):
        run = open_run(paths[0])
        lifting = name == "fig5"  # while the ball still holds bonded automata (lifting)
        what = ("Figure 5, negative load, lifting (lift scene)" if lifting
                else "Figure 4, indentation")
        fig = figure_fields(run, fastest_snapshot_in(run, "load", in_contact=lifting),
                            cmap=cmap, title=what)
    elif name == "fig6":
        fig = figure6(paths[0], cmap=cmap)
    else:
        raise ValueError(f"unknown figure {name!r}: figures are fig2 … fig6")
    return save(fig, out, name)
