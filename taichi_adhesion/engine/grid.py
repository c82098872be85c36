"""Dense cell grid (count -> prefix sum -> scatter) and a Verlet neighbour list with a skin.

Counting and scattering run serially (a few microseconds for 10^4 automata) so that the order
of automata inside a cell, and hence every force sum, is the same on every run.
"""

import math

import numpy as np
import taichi as ti

from ..params import STENCIL
from .arena import Arena
from .state import member_of


class GridEscape(RuntimeError):
    """An automaton left the cell grid or has a non-finite position (``automaton``: which)."""

    def __init__(self, automaton: int, message: str) -> None:
        super().__init__(message)
        self.automaton = automaton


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
    early, with no per-pair branch); near = cutoff puts every pair first. ``near`` is a
    run-time value (``configure``); the cutoff, which sets the cells, is compiled in.
    """

    def __init__(self, x, lo: np.ndarray, hi: np.ndarray, cutoff: float, capacity: int, real,
                 arena: Arena, members: int = 1) -> None:
        self.x = x
        self.n = x.shape[0]
        self.members = members
        self.per = self.n // members
        self.cutoff = float(cutoff)
        self.cell = self.cutoff / STENCIL
        self.near = self.cutoff  # until configure
        self.near2 = arena.value(real)
        self.lo = np.asarray(lo, float)
        self.nc = np.maximum(1, np.ceil((np.asarray(hi) - self.lo) / self.cell).astype(int))
        self.hi = self.lo + self.nc * self.cell
        # Scalars for the kernels (compile-time constants).
        self.x0, self.y0 = float(self.lo[0]), float(self.lo[1])
        self.x1, self.y1 = float(self.hi[0]), float(self.hi[1])
        self.ncx, self.ncy = int(self.nc[0]), int(self.nc[1])
        self.capacity = int(capacity)
        self.real = real
        self.ncell = int(self.nc[0] * self.nc[1])
        a = arena
        # Every grid field is written by build() before it is read: scratch for Arena.reset.
        self.cell_count = a.field(ti.i32, members * self.ncell, scratch=True)
        self.cell_start = a.field(ti.i32, members * self.ncell, scratch=True)
        self.cell_of = a.field(ti.i32, self.n, scratch=True)
        self.slot = a.field(ti.i32, self.n, scratch=True)
        self.sorted = a.field(ti.i32, self.n, scratch=True)
        self.x_sorted = a.vector(2, real, self.n, scratch=True)
        self.nbr_count = a.field(ti.i32, self.n, scratch=True)
        self.nbr_near = a.field(ti.i32, self.n, scratch=True)
        self.nbr = a.field(ti.i32, (self.n, self.capacity), scratch=True)
        self.x_built = a.vector(2, real, self.n, scratch=True)
        # The first automaton that left the grid, + 1 (0: none).
        self.escaped = a.field(ti.i32, scratch=True)
        # The largest neighbour count: a 0-D field, so that Taichi reduces the parallel fill's
        # atomic max per thread (docs/performance.md, "0-D accumulators").
        self.most = a.field(ti.i32, scratch=True)
        # Per member: the largest squared displacement.
        self.moved = a.field(real, members, scratch=True)
        # One run's in a 0-D field, which a parallel loop's atomic max reduces per thread.
        self.farthest = a.field(real, scratch=True)
        self.stale = a.field(ti.i32, members, scratch=True)  # per member: rebuild it now
        self.builds = 0

    def configure(self, near: float) -> list[tuple[object, float]]:
        """Pairs closer than ``near`` (at most the cutoff) first in each list; returns the
        run-time value's (field, number) pair for ``Arena.write_values``."""
        self.near = min(float(near), self.cutoff)
        return [(self.near2, self.near * self.near)]

    @ti.func
    def member(self, i):
        return member_of(i, self.per, self.members)

    @ti.func
    def base(self, i):
        """Index of the first cell of automaton i's member."""
        return self.member(i) * self.ncell

    @ti.func
    def cell_coords(self, p):
        cx = ti.cast(ti.floor((p[0] - self.x0) / self.cell), ti.i32)
        cy = ti.cast(ti.floor((p[1] - self.y0) / self.cell), ti.i32)
        return cx, cy

    @ti.kernel
    def _bin(self):
        self.escaped[None] = 0
        # Counting and the prefix sum run serially per member (a fixed order; members in
        # parallel); member m's automata take the slots from m·per on.
        for m in range(self.members):
            if self.stale[m]:
                c_lo, c_hi = m * self.ncell, (m + 1) * self.ncell
                for c in range(c_lo, c_hi):
                    self.cell_count[c] = 0
                first = 0
                for i in range(m * self.per, (m + 1) * self.per):
                    p = self.x[i]
                    inside = self.finite(p) and (p[0] >= self.x0) and (p[0] < self.x1) and \
                        (p[1] >= self.y0) and (p[1] < self.y1)
                    if not inside:
                        if first == 0:
                            first = i + 1
                        self.cell_of[i] = -1
                    else:
                        cx, cy = self.cell_coords(p)
                        c = c_lo + cy * self.ncx + cx
                        self.cell_of[i] = c
                        k = self.cell_count[c]  # plain stores: no atomics (integrate.py)
                        self.slot[i] = k
                        self.cell_count[c] = k + 1
                if first:
                    ti.atomic_max(self.escaped[None], first)
                total = m * self.per
                for c in range(c_lo, c_hi):
                    self.cell_start[c] = total
                    total += self.cell_count[c]
        for i in range(self.n):
            if self.stale[self.member(i)]:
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
            if self.stale[self.member(i)]:
                self.fill(i)

    @ti.func
    def fill(self, i):
        """Automaton i's list: the pairs in the 5×5 cells around it (its member's cells)."""
        p = self.x[i]
        cx, cy = self.cell_coords(p)
        cap = self.capacity
        base = self.base(i)
        near, far, cnt = 0, 0, 0
        for dy in ti.static(range(-STENCIL, STENCIL + 1)):
            ccy = cy + dy
            if 0 <= ccy < self.ncy:
                # The cells of one row of the stencil are contiguous in the sorted order.
                c0 = base + ccy * self.ncx + ti.max(cx - STENCIL, 0)
                c1 = base + ccy * self.ncx + ti.min(cx + STENCIL, self.ncx - 1)
                for k in range(self.cell_start[c0], self.cell_start[c1] + self.cell_count[c1]):
                    j = self.sorted[k]
                    r2 = (self.x_sorted[k] - p).norm_sqr()
                    if j != i and r2 < self.cutoff * self.cutoff:
                        if cnt < cap:  # near pairs from the front, far ones from the back
                            if r2 < self.near2[None]:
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
        """Bin every automaton and rebuild every neighbour list; raise on escape or overflow."""
        self.stale.fill(1)
        self._rebuild()

    def _rebuild(self) -> None:
        """Rebuild the lists of the members marked in ``stale``."""
        self._bin()
        escaped = int(self.escaped[None])
        if escaped:
            i = escaped - 1
            p = self.x[i]
            where = f" (ensemble member {i // self.per})" if self.members > 1 else ""
            raise GridEscape(i,
                f"automaton {i}{where} at ({p[0]:.6g}, {p[1]:.6g}) left the grid "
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
        if ti.static(self.members == 1):
            self.farthest[None] = 0.0
            for i in range(self.n):
                ti.atomic_max(self.farthest[None], self.displacement2(i))
            self.moved[0] = self.farthest[None]
        else:
            for m in range(self.members):
                self.moved[m] = 0.0
            for i in range(self.n):
                ti.atomic_max(self.moved[self.member(i)], self.displacement2(i))
        return self.largest_move()

    @ti.func
    def largest_move(self):
        """The largest of the members' ``moved`` (serial: a few members)."""
        d2 = 0.0
        ti.loop_config(serialize=True)
        for m in range(self.members):
            d2 = ti.max(d2, self.moved[m])
        return d2

    @ti.kernel
    def _mark(self, limit2: float) -> ti.i32:
        """stale[m] = 1 for each member that moved more than sqrt(limit2) (or has a NaN);
        returns how many."""
        count = 0
        for m in range(self.members):
            self.stale[m] = 0 if self.moved[m] <= limit2 else 1
            count += self.stale[m]
        return count

    def update(self, skin: float, displacement2: float | None = None) -> bool:
        """Rebuild the lists of the members whose automata moved more than skin/2 since their
        last build (or have a NaN); displacement2: the largest squared displacement over all
        members, if already known (then ``moved`` holds each member's). Returns True when it
        rebuilt."""
        d2 = self._displacement() if displacement2 is None else displacement2
        if not (d2 <= 0.25 * skin * skin):
            if self._mark(0.25 * skin * skin) == 0:  # a NaN the comparisons did not see
                self.stale.fill(1)
            self._rebuild()
            return True
        return False

    def pairs(self) -> np.ndarray:
        """The neighbour list as ndarray(shape=[n_pairs, 2]) of (i, j), each ordered pair once."""
        counts = self.nbr_count.to_numpy()
        table = self.nbr.to_numpy()
        i = np.repeat(np.arange(self.n), counts)
        j = np.concatenate([table[k, :counts[k]] for k in range(self.n)]) if self.n else np.zeros(0, int)
        return np.stack([i, j], axis=1)
