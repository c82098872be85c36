"""Continuum fields of the slab from its automata, for the paper's Figures 3–6 (plain NumPy).

Everything here works on saved positions ``x`` (shape [N, 2]) and velocities ``v`` (shape
[N, 2]) only; nothing imports Taichi or the engine.

Velocity gradient estimator
---------------------------
At each automaton i the gradient G_ab = ∂v_a/∂x_b is the least-squares fit over its
neighbours j within ``radius``::

    G_i = argmin_G  Σ_j |(v_j − v_i) − G (x_j − x_i)|²  =  B_i M_i⁻¹,
    M_i = Σ_j dx_j dx_jᵀ,   B_i = Σ_j dv_j dx_jᵀ,   dx_j = x_j − x_i,  dv_j = v_j − v_i.

Unweighted. It is exact for any affine field v = A x + b, interior and edge automata alike.
For a smooth field the bias comes from the Taylor remainder: with H the largest Hessian norm
of the components, |G_i − ∇v|_F ≤ (√2/2) H Σ_j |dx_j|³ / λ_min(M_i), i.e. O(k² h) for a
field of wavenumber k sampled at spacing h (relative error O(k h)); where the neighbourhood is
centrally symmetric (interior of an unperturbed lattice) the third moments cancel and the
error drops to O(k³ h²) (relative O(k² h²)).

Default radius 1.6: the automata sit on a triangular lattice of spacing ≈ 1, whose first
neighbour shell (6 neighbours) is at distance 1 and second at √3 ≈ 1.73. A radius of 1.6
takes the whole first shell with a 60 % margin, enough for the lattice swelling of the
minimised slab and for thermal/sliding disorder, while staying below the second shell so the
estimate stays local (the fit window is ≈ 3 automata wide). Scale it with the actual spacing
if the lattice is strained beyond that. Automata with fewer than ``min_neighbours``
neighbours, or whose neighbours are (numerically) collinear, get NaN.

Vorticity ω = ∂v_y/∂x − ∂v_x/∂y (positive = counter-clockwise, x right, y up; a rigid
rotation at angular velocity Ω has ω = 2Ω) and divergence ∇·v = ∂v_x/∂x + ∂v_y/∂y
(compression < 0, extension > 0) are read off G.
"""
from __future__ import annotations

import numpy as np

__all__ = ["neighbours", "velocity_gradient", "vorticity", "divergence", "speed_ratio",
           "top_layer_vx", "inverse_gap", "space_time"]

DEFAULT_RADIUS = 1.6
"""Neighbour radius of the gradient estimator (see the module docstring)."""

_SINGULAR = 1e-10
"""A neighbourhood whose moment matrix has det(M) ≤ _SINGULAR · tr(M)² (≈ λ_min/λ_max) is
treated as collinear."""

_CELL_MARGIN = 1e-9
"""Cells are (1 + _CELL_MARGIN) · radius wide, so rounding in the binning can never put two
points closer than ``radius`` more than one cell apart."""


def _as_points(a: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape [N, 2], got {a.shape}")
    return a


def neighbours(positions: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """All ordered pairs (i, j), i ≠ j, with |x_i − x_j| < radius.

    positions: ndarray(shape=[N, 2]). Returns (i, j), two int64 arrays of equal length (each
    unordered pair appears twice), sorted by i then j. Exact (the test is
    dx² + dy² < radius²); O(N) work through a binning into square cells of side ≈ radius,
    with occupied cells found by binary search, so memory does not depend on the extent.
    """
    x = _as_points(positions, "positions")
    radius = float(radius)
    if not radius > 0.0 or not np.isfinite(radius):
        raise ValueError(f"radius must be positive and finite, got {radius}")
    if not np.all(np.isfinite(x)):
        raise ValueError("positions must be finite")
    n = len(x)
    empty = np.zeros(0, dtype=np.int64)
    if n < 2:
        return empty, empty.copy()
    side = radius * (1.0 + _CELL_MARGIN)
    cell = np.floor((x - x.min(axis=0)) / side).astype(np.int64)
    nx, ny = int(cell[:, 0].max()) + 3, int(cell[:, 1].max()) + 3  # one empty ring around
    if nx * ny >= 2 ** 62:
        raise ValueError("radius too small for the extent of the positions")
    key = (cell[:, 0] + 1) * ny + (cell[:, 1] + 1)
    order = np.argsort(key, kind="stable")
    ukey, start, count = np.unique(key[order], return_index=True, return_counts=True)
    # Work in cell-sorted numbering (better locality); map back through ``order`` at the end.
    qkey = key[order]
    px, py = x[order, 0].copy(), x[order, 1].copy()
    r2 = radius * radius
    lo_i, lo_j = [], []
    # Half stencil: each unordered pair once (same cell with b > a, plus 4 forward cells).
    for ox, oy in ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1)):
        q = qkey + (ox * ny + oy)
        loc = np.minimum(np.searchsorted(ukey, q), len(ukey) - 1)
        cnt = np.where(ukey[loc] == q, count[loc], 0)
        total = int(cnt.sum())
        if total == 0:
            continue
        a = np.repeat(np.arange(n, dtype=np.int64), cnt)
        first = np.cumsum(cnt) - cnt
        b = np.arange(total, dtype=np.int64) - np.repeat(first - start[loc], cnt)
        if ox == 0 and oy == 0:
            up = b > a
            a, b = a[up], b[up]
        dx = px[b] - px[a]
        dy = py[b] - py[a]
        keep = dx * dx + dy * dy < r2
        lo_i.append(a[keep])
        lo_j.append(b[keep])
    if not lo_i:
        return empty, empty.copy()
    a = order[np.concatenate(lo_i)]
    b = order[np.concatenate(lo_j)]
    i = np.concatenate([a, b])
    j = np.concatenate([b, a])
    s = np.argsort(i * n + j, kind="stable")
    return i[s], j[s]


def velocity_gradient(positions: np.ndarray, velocities: np.ndarray,
                      radius: float = DEFAULT_RADIUS, min_neighbours: int = 3,
                      pairs: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Least-squares velocity gradient G_ab = ∂v_a/∂x_b at each automaton.

    positions, velocities: ndarray(shape=[N, 2]). Fits Σ_j |(v_j − v_i) − G (x_j − x_i)|²
    over the neighbours j within ``radius`` (see the module docstring). ``pairs`` may pass a
    precomputed ``neighbours(positions, radius)``. Returns ndarray(shape=[N, 2, 2]); rows with
    fewer than ``min_neighbours`` neighbours or a collinear neighbourhood are NaN.
    """
    x = _as_points(positions, "positions")
    v = _as_points(velocities, "velocities")
    if v.shape != x.shape:
        raise ValueError(f"velocities {v.shape} and positions {x.shape} differ in shape")
    n = len(x)
    i, j = neighbours(x, radius) if pairs is None else (np.asarray(pairs[0]),
                                                        np.asarray(pairs[1]))
    dx = x[j] - x[i]
    dv = v[j] - v[i]

    def acc(w: np.ndarray) -> np.ndarray:
        return np.bincount(i, weights=w, minlength=n)

    m = np.empty((n, 2, 2))
    m[:, 0, 0] = acc(dx[:, 0] * dx[:, 0])
    m[:, 0, 1] = m[:, 1, 0] = acc(dx[:, 0] * dx[:, 1])
    m[:, 1, 1] = acc(dx[:, 1] * dx[:, 1])
    bt = np.empty((n, 2, 2))  # Bᵀ_ba = Σ dx_b dv_a
    for b in range(2):
        for a in range(2):
            bt[:, b, a] = acc(dx[:, b] * dv[:, a])
    count = np.bincount(i, minlength=n)
    trace = m[:, 0, 0] + m[:, 1, 1]
    det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
    ok = (count >= max(int(min_neighbours), 2)) & (det > _SINGULAR * trace * trace)
    g = np.full((n, 2, 2), np.nan)
    if np.any(ok):
        # G M = B with M symmetric  ⇔  M Gᵀ = Bᵀ.
        g[ok] = np.swapaxes(np.linalg.solve(m[ok], bt[ok]), 1, 2)
    return g


def vorticity(positions: np.ndarray, velocities: np.ndarray,
              radius: float = DEFAULT_RADIUS) -> np.ndarray:
    """Circulation density ∂v_y/∂x − ∂v_x/∂y, ndarray(shape=[N]); > 0 counter-clockwise.

    From ``velocity_gradient`` (least squares over neighbours within ``radius``); NaN where
    the gradient is undefined.
    """
    g = velocity_gradient(positions, velocities, radius)
    return g[:, 1, 0] - g[:, 0, 1]


def divergence(positions: np.ndarray, velocities: np.ndarray,
               radius: float = DEFAULT_RADIUS) -> np.ndarray:
    """Divergence ∂v_x/∂x + ∂v_y/∂y, ndarray(shape=[N]); < 0 compression, > 0 extension.

    From ``velocity_gradient`` (least squares over neighbours within ``radius``); NaN where
    the gradient is undefined.
    """
    g = velocity_gradient(positions, velocities, radius)
    return g[:, 0, 0] + g[:, 1, 1]


def speed_ratio(velocities: np.ndarray, vx: float) -> np.ndarray:
    """|v_i| / |vx| (speed relative to the ball's sliding speed), ndarray(shape=[N]).

    velocities: ndarray(shape=[N, 2]). Raises ValueError if vx is 0 or not finite.
    """
    v = _as_points(velocities, "velocities")
    vx = float(vx)
    if vx == 0.0 or not np.isfinite(vx):
        raise ValueError(f"vx must be finite and non-zero, got {vx}")
    return np.hypot(v[:, 0], v[:, 1]) / abs(vx)


def _sorted_top(positions: np.ndarray, top: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = _as_points(positions, "positions")
    top = np.asarray(top, dtype=np.int64).ravel()
    idx = top[np.argsort(x[top, 0], kind="stable")]
    return x, idx


def top_layer_vx(positions: np.ndarray, velocities: np.ndarray,
                 top: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal velocity along the top layer.

    positions, velocities: ndarray(shape=[N, 2]); top: indices of the top-row automata
    (shape [M]). Returns (x, vx), each ndarray(shape=[M]), sorted by x.
    """
    x, idx = _sorted_top(positions, top)
    v = _as_points(velocities, "velocities")
    return x[idx, 0], v[idx, 0]


def inverse_gap(positions: np.ndarray, top: np.ndarray, ball_centre: np.ndarray,
                radius: float, floor: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Inverse distance between the ball and the top layer.

    positions: ndarray(shape=[N, 2]); top: indices of the top-row automata (shape [M]);
    ball_centre: shape [2]; radius: ball radius. Gap g_j = |x_j − centre| − radius and the
    result is 1 / max(g_j, floor) (``floor`` > 0 caps it where the ball touches or overlaps).
    Returns (x, inverse gap), each ndarray(shape=[M]), sorted by x.
    """
    if not float(floor) > 0.0:
        raise ValueError(f"floor must be positive, got {floor}")
    x, idx = _sorted_top(positions, top)
    c = np.asarray(ball_centre, dtype=np.float64).reshape(2)
    p = x[idx]
    gap = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - float(radius)
    return p[:, 0], 1.0 / np.maximum(gap, float(floor))


def space_time(xs: list[np.ndarray], values: list[np.ndarray],
               x_grid: np.ndarray) -> np.ndarray:
    """Stack per-frame profiles into a space-time map.

    xs[f], values[f]: ndarray(shape=[M_f]), frame f's profile at its own x positions (sorted;
    unsorted input is sorted here). x_grid: shape [G]. Returns ndarray(shape=[n_frames, G]),
    linear interpolation (np.interp) of each frame onto x_grid, NaN outside the frame's
    [min x, max x] (and everywhere for an empty frame).
    """
    if len(xs) != len(values):
        raise ValueError(f"{len(xs)} x profiles but {len(values)} value profiles")
    grid = np.asarray(x_grid, dtype=np.float64).ravel()
    out = np.full((len(xs), len(grid)), np.nan)
    for f, (xf, vf) in enumerate(zip(xs, values)):
        xf = np.asarray(xf, dtype=np.float64).ravel()
        vf = np.asarray(vf, dtype=np.float64).ravel()
        if xf.shape != vf.shape:
            raise ValueError(f"frame {f}: x {xf.shape} and values {vf.shape} differ in shape")
        if len(xf) == 0:
            continue
        if np.any(np.diff(xf) < 0):
            s = np.argsort(xf, kind="stable")
            xf, vf = xf[s], vf[s]
        out[f] = np.interp(grid, xf, vf, left=np.nan, right=np.nan)
    return out
