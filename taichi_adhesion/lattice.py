"""The initial slab: a triangular lattice of automata and its bond list (plain NumPy)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import Slab

MAX_BONDS = 6
"""Neighbours of an automaton on the triangular lattice."""


@dataclass(frozen=True)
class Lattice:
    """Initial configuration of the slab.

    positions: ndarray(shape=[n, 2]) — automaton positions, row-major (row 0 at the bottom).
    bonds: ndarray(shape=[n, 6], int32) — indices of each automaton's lattice neighbours, −1 pads.
    row: ndarray(shape=[n], int32) — row index of each automaton.
    fixed: ndarray(shape=[n], bool) — automata held fixed (the glued bottom row).
    """

    positions: np.ndarray
    bonds: np.ndarray
    row: np.ndarray
    fixed: np.ndarray

    @property
    def n(self) -> int:
        return len(self.positions)

    @property
    def top(self) -> np.ndarray:
        """Indices of the top row, left to right."""
        return np.flatnonzero(self.row == self.row.max())

    @property
    def bottom(self) -> np.ndarray:
        """Indices of the bottom row, left to right."""
        return np.flatnonzero(self.row == 0)

    def bond_pairs(self) -> np.ndarray:
        """Each bond once, as ndarray(shape=[n_bonds, 2]) with i < j."""
        i = np.repeat(np.arange(self.n), MAX_BONDS)
        j = self.bonds.ravel()
        keep = j > i
        return np.stack([i[keep], j[keep]], axis=1)


def triangular(slab: Slab) -> Lattice:
    """Triangular lattice: ``slab.rows`` rows of ``slab.columns``, odd rows shifted by spacing/2."""
    nx, ny, s = slab.columns, slab.rows, slab.spacing
    col, row = np.meshgrid(np.arange(nx), np.arange(ny))
    col, row = col.ravel(), row.ravel()
    x = col * s + 0.5 * s * (row % 2)
    y = slab.bottom_y + row * s * np.sqrt(3.0) / 2.0
    positions = np.stack([x, y], axis=1).astype(np.float64)

    def index(c: np.ndarray, r: np.ndarray) -> np.ndarray:
        ok = (c >= 0) & (c < nx) & (r >= 0) & (r < ny)
        return np.where(ok, r * nx + c, -1)

    odd = row % 2
    # Neighbour columns in the rows above/below: (c - 1, c) for even rows, (c, c + 1) for odd.
    lo, hi = col - 1 + odd, col + odd
    candidates = [
        index(col - 1, row), index(col + 1, row),
        index(lo, row + 1), index(hi, row + 1),
        index(lo, row - 1), index(hi, row - 1),
    ]
    bonds = np.stack(candidates, axis=1).astype(np.int32)
    # Pack the valid neighbours to the front of each row of the table.
    order = np.argsort(bonds < 0, axis=1, kind="stable")
    bonds = np.take_along_axis(bonds, order, axis=1)
    fixed = (row == 0) if slab.anchor == "glued" else np.zeros(len(row), bool)
    return Lattice(positions=positions, bonds=bonds, row=row.astype(np.int32), fixed=fixed)
