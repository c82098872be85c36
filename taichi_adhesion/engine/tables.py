"""Radial functions of r² from a linearly interpolated table (``Numerics.gaussian_table``).

A pair term evaluated this way costs one multiply, one cast and one load of two numbers per
pair instead of an exponential (and, for a shifted-force term, a square root and a division).
The table is 0 from its reach on, so a loop over a neighbour list needs no cutoff branch.
"""
from typing import Callable

import numpy as np
import taichi as ti

from .arena import Arena


@ti.data_oriented
class RadialTable:
    """f(r²) for r² < reach², linear in r² between M + 1 nodes r²_k = k·reach²/M, and 0 from
    reach² on. Entry k holds (f_k, f_{k+1} − f_k); entry M holds (0, 0) and serves every r²
    beyond. The error of f is at most h²·max|f″|/8 over an interval (h = reach²/M)."""

    def __init__(self, f: Callable[[np.ndarray], np.ndarray], reach2: float, intervals: int,
                 real, np_dtype, arena: Arena) -> None:
        self.scale = intervals / reach2  # intervals per unit of r²
        self.last = intervals
        values = f(np.arange(intervals + 1) / self.scale)
        entries = np.zeros((intervals + 1, 2))
        entries[:-1, 0], entries[:-1, 1] = values[:-1], values[1:] - values[:-1]
        self.entries = arena.vector(2, real, intervals + 1, init=entries.astype(np_dtype))

    @ti.func
    def at(self, r2):
        t = r2 * self.scale
        k = ti.min(ti.cast(t, ti.i32), self.last)
        e = self.entries[k]
        return e[0] + (t - k) * e[1]
