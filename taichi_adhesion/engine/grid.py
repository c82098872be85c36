"""Dense cell grid (count -> prefix sum -> scatter) and a Verlet neighbour list with a skin.

Counting and scattering run serially (a few microseconds for 10^4 automata) so that the order
of automata inside a cell, and hence every force sum, is the same on every run.
"""

import math

import numpy as np
import taichi as ti

from ..params import STENCIL
from .arena import Arena


class GridEscape(RuntimeError):
    """An automaton left the cell grid or has a non-finite position."""


class NeighbourOverflow(RuntimeError):
    """An automaton has more neighbours than the list can hold."""


@ti.data_oriented
class CellGrid:
    """Cells of side ``cell`` covering [lo, hi] (a rectangle fixed at construction).

    x: the Taichi vector field of positions, shape [n]. ``cutoff`` is the list radius
    (interaction cutoff + skin). Cells have side cutoff/2, so the 5x5 cells around an
    automaton's cell hold every pair: 6.25 cutoff² of candidates per automaton, not the 9 of
    cells of side cutoff (``_fill``'s cost is its candidates). Binning also copies the
    positions in cell order, so that the candidates' positions are read contiguously.
    Each automaton's list holds first the ``nbr_near[i]`` pairs closer than ``near`` at the
    build, then the others (so a loop over pairs that only a shorter-ranged term needs stops
    early, with no per-pair branch); near = cutoff puts every pair first.
    """

    def __init__(self, x, lo: np.ndarray, hi: np.ndarray, cutoff: float, capacity: int, real,
                 arena: Arena, near: float | None = None) -> None:
        self.x = x
        self.n = x.shape[0]
        self.cutoff = float(cutoff)
        self.cell = self.cutoff / STENCIL
        self.near = float(cutoff if near is None else min(near, cutoff))
        self.lo = np.asarray(lo, float)
        self.nc = np.maximum(1, np.ceil((np.asarray(hi) - self.lo) / self.cell).astype(int))
        self.hi = self.lo + self.nc * self.cell
        # Scalars for the kernels (compile-time constants).
        self.x0, self.y0 = float(self.lo[0]), float(self.lo[1])
        self.x1, self.y1 = float(self.hi[0]), float(self.hi[1])
        self.ncx, self.ncy = int(self.nc[0]), int(self.nc[1])
        self.capacity = int(capacity)
        self.real = real
        ncell = int(self.nc[0] * self.nc[1])
        a = arena
        self.cell_count = a.field(ti.i32, ncell)
        self.cell_start = a.field(ti.i32, ncell)
        self.cell_of = a.field(ti.i32, self.n)
        self.slot = a.field(ti.i32, self.n)
        self.sorted = a.field(ti.i32, self.n)
        self.x_sorted = a.vector(2, real, self.n)
        self.nbr_count = a.field(ti.i32, self.n)
        self.nbr_near = a.field(ti.i32, self.n)
        self.nbr = a.field(ti.i32, (self.n, self.capacity))
        self.x_built = a.vector(2, real, self.n)
        self.escaped = a.field(ti.i32)  # first automaton that left the grid, + 1 (0: none)
        # The largest neighbour count: a 0-D field, so that Taichi reduces the parallel fill's
        # atomic max per thread (on an element of a 1-D field it contended on every automaton:
        # 1.32x slower fills on 2 threads).
        self.most = a.field(ti.i32)
        self.max_disp2 = a.field(real)
        self.builds = 0

    @ti.func
    def cell_coords(self, p):
        cx = ti.cast(ti.floor((p[0] - self.x0) / self.cell), ti.i32)
        cy = ti.cast(ti.floor((p[1] - self.y0) / self.cell), ti.i32)
        return cx, cy

    @ti.kernel
    def _bin(self):
        for c in self.cell_count:
            self.cell_count[c] = 0
        self.escaped[None] = 0
        ti.loop_config(serialize=True)
        for i in range(self.n):
            p = self.x[i]
            inside = self.finite(p) and (p[0] >= self.x0) and (p[0] < self.x1) and \
                (p[1] >= self.y0) and (p[1] < self.y1)
            if not inside:
                if self.escaped[None] == 0:
                    self.escaped[None] = i + 1
                self.cell_of[i] = -1
            else:
                cx, cy = self.cell_coords(p)
                c = cy * self.ncx + cx
                self.cell_of[i] = c
                self.slot[i] = self.cell_count[c]
                self.cell_count[c] += 1
        ti.loop_config(serialize=True)
        for _ in range(1):
            total = 0
            for c in range(self.ncx * self.ncy):
                self.cell_start[c] = total
                total += self.cell_count[c]
        for i in range(self.n):
            c = self.cell_of[i]
            if c >= 0:
                k = self.cell_start[c] + self.slot[i]
                self.sorted[k] = i
                self.x_sorted[k] = self.x[i]
            self.x_built[i] = self.x[i]

    @ti.kernel
    def _fill(self):
        self.most[None] = 0
        for i in range(self.n):
            p = self.x[i]
            cx, cy = self.cell_coords(p)
            cap = self.capacity
            near, far, cnt = 0, 0, 0
            for dy in ti.static(range(-STENCIL, STENCIL + 1)):
                ccy = cy + dy
                if 0 <= ccy < self.ncy:
                    # The cells of one row of the stencil are contiguous in the sorted order.
                    c0 = ccy * self.ncx + ti.max(cx - STENCIL, 0)
                    c1 = ccy * self.ncx + ti.min(cx + STENCIL, self.ncx - 1)
                    for k in range(self.cell_start[c0], self.cell_start[c1] + self.cell_count[c1]):
                        j = self.sorted[k]
                        r2 = (self.x_sorted[k] - p).norm_sqr()
                        if j != i and r2 < self.cutoff * self.cutoff:
                            if cnt < cap:  # near pairs from the front, far ones from the back
                                if r2 < self.near * self.near:
                                    self.nbr[i, near] = j
                                    near += 1
                                else:
                                    far += 1
                                    self.nbr[i, cap - far] = j
                            cnt += 1
            # Close the gap: the far pairs in [s0, cap) move down to follow the near ones
            # (source and destination ranges are disjoint).
            s0 = ti.max(near + far, cap - far)
            for q in range(cap - s0):
                self.nbr[i, near + q] = self.nbr[i, s0 + q]
            self.nbr_near[i] = near
            self.nbr_count[i] = near + far
            ti.atomic_max(self.most[None], cnt)

    def build(self) -> None:
        """Bin every automaton and rebuild the neighbour list; raise on escape or overflow."""
        self._bin()
        escaped = int(self.escaped[None])
        if escaped:
            i = escaped - 1
            p = self.x[i]
            raise GridEscape(
                f"automaton {i} at ({p[0]:.6g}, {p[1]:.6g}) left the grid "
                f"[{self.x0:.6g}, {self.x1:.6g}] x [{self.y0:.6g}, {self.y1:.6g}] "
                f"or has a non-finite position (increase Numerics.margin if the slab legitimately "
                f"moves that far; otherwise the run has become unstable: reduce dt)")
        self._fill()
        needed = int(self.most[None])
        if needed > self.capacity:
            raise NeighbourOverflow(
                f"an automaton has {needed} neighbours within {self.cutoff:.6g} but the list holds "
                f"{self.capacity}; set Numerics.neighbour_capacity >= {math.ceil(1.5 * needed)}")
        self.builds += 1

    @ti.func
    def finite(self, p):
        """True if both coordinates of p are finite, by their exponent bits (Taichi compiles
        with fast math, under which a float comparison may not see a NaN)."""
        ok = True
        for k in ti.static(range(2)):
            if ti.static(self.real == ti.f64):
                ok = ok and (ti.bit_cast(p[k], ti.i64) >> 52) & 0x7FF != 0x7FF
            else:
                ok = ok and (ti.bit_cast(p[k], ti.i32) >> 23) & 0xFF != 0xFF
        return ok

    @ti.func
    def displacement2(self, i):
        """Squared displacement of automaton i since the list was built; 1e30 (forcing a
        rebuild, which reports it) if its position is not finite."""
        d2 = (self.x[i] - self.x_built[i]).norm_sqr()
        if not self.finite(self.x[i]):
            d2 = 1e30
        return d2

    @ti.kernel
    def _displacement(self) -> float:
        self.max_disp2[None] = 0.0
        for i in range(self.n):
            ti.atomic_max(self.max_disp2[None], self.displacement2(i))
        return self.max_disp2[None]

    def update(self, skin: float, displacement2: float | None = None) -> bool:
        """Rebuild if any automaton moved more than skin/2 since the last build (or a NaN
        appeared); displacement2: the largest squared displacement if already known.
        Returns True when it rebuilt."""
        d2 = self._displacement() if displacement2 is None else displacement2
        if not (d2 <= 0.25 * skin * skin):
            self.build()
            return True
        return False

    def pairs(self) -> np.ndarray:
        """The neighbour list as ndarray(shape=[n_pairs, 2]) of (i, j), each ordered pair once."""
        counts = self.nbr_count.to_numpy()
        table = self.nbr.to_numpy()
        i = np.repeat(np.arange(self.n), counts)
        j = np.concatenate([table[k, :counts[k]] for k in range(self.n)]) if self.n else np.zeros(0, int)
        return np.stack([i, j], axis=1)
