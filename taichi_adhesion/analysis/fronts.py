"""Travelling fronts in a space–time map (plain NumPy; docs/friction.md): where each row of
``map[t, x]`` (e.g. the attached state along the ball's surface, 1 attached, 0 not) crosses a
level, and the front's speed fitted to those positions.

A front is the first crossing of ``level`` along x in the given direction (``"falling"``: from
above the level to below it as x grows, e.g. the attached region's right edge; ``"rising"``:
the reverse), placed by linear interpolation between the two grid points around it. Rows
without such a crossing get NaN and are left out of the fit. The speed is in the map's x per
t; in the ball's frame, subtract the sliding speed (or build the map in that frame).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EDGES = ("falling", "rising")


@dataclass(frozen=True)
class Front:
    """A front's positions per time (NaN: none in that row) and the straight line fitted to
    them: x = intercept + speed·t, with the speed's standard error and the residuals' RMS."""

    times: np.ndarray
    positions: np.ndarray
    speed: float
    speed_error: float
    intercept: float
    residual: float


def front_positions(space_time: np.ndarray, x: np.ndarray, level: float = 0.5,
                    edge: str = "falling") -> np.ndarray:
    """The x of each row's first crossing of ``level`` in the direction ``edge`` (NaN where a
    row has none): ndarray(shape=[T]) for ``space_time`` of shape [T, X] and ``x`` of shape [X]
    (increasing)."""
    m = np.asarray(space_time, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    if m.ndim != 2 or x.shape != (m.shape[1],) or len(x) < 2:
        raise ValueError(f"the map must be [T, X] with x of shape [X >= 2], got {m.shape}, "
                         f"{x.shape}")
    if edge not in EDGES:
        raise ValueError(f"edge = {edge!r} is invalid: one of {', '.join(EDGES)}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be increasing")
    above = m > level if edge == "falling" else m < level
    crossing = above[:, :-1] & ~above[:, 1:] & np.isfinite(m[:, 1:])
    out = np.full(len(m), np.nan)
    rows = np.flatnonzero(crossing.any(axis=1))
    j = np.argmax(crossing[rows], axis=1)
    y0, y1 = m[rows, j], m[rows, j + 1]
    out[rows] = x[j] + (level - y0) / (y1 - y0) * (x[j + 1] - x[j])
    return out


def front_speed(space_time: np.ndarray, t: np.ndarray, x: np.ndarray, level: float = 0.5,
                edge: str = "falling") -> Front:
    """The front of :func:`front_positions` and the least-squares line through it (at least
    three rows with a front, else ValueError)."""
    t = np.asarray(t, dtype=np.float64)
    if t.shape != (np.shape(space_time)[0],):
        raise ValueError(f"t must have one entry per row of the map, got {t.shape}")
    positions = front_positions(space_time, x, level, edge)
    found = np.isfinite(positions)
    if found.sum() < 3:
        raise ValueError(f"a {edge} front crossing {level:g} is in {found.sum()} rows: "
                         f"at least 3 are needed to fit its speed")
    (speed, intercept), cov = np.polyfit(t[found], positions[found], 1, cov="unscaled")
    residuals = positions[found] - (intercept + speed * t[found])
    dof = max(1, found.sum() - 2)
    variance = float(residuals @ residuals) / dof
    return Front(t, positions, float(speed), float(np.sqrt(cov[0, 0] * variance)),
                 float(intercept), float(np.sqrt(np.mean(residuals ** 2))))
