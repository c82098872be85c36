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
    beyond. The error of f is at most h²·max|f″|/8 over an interval (h = reach²/M).
    M is compiled in; f and reach are written by ``write`` (run-time values)."""

    def __init__(self, intervals: int, real, np_dtype, arena: Arena) -> None:
        self.last = intervals
        self.np_dtype = np_dtype
        self.scale = arena.value(real)  # intervals per unit of r²
        self.entries = arena.vector(2, real, intervals + 1, scratch=True)

    def write(self, f: Callable[[np.ndarray], np.ndarray], reach2: float):
        """Tabulate f up to reach²; returns the (field, value) pair of the scale for
        ``Arena.write_values``."""
        scale = self.last / reach2
        values = f(np.arange(self.last + 1) / scale)
        entries = np.zeros((self.last + 1, 2))
        entries[:-1, 0], entries[:-1, 1] = values[:-1], values[1:] - values[:-1]
        self.entries.from_numpy(entries.astype(self.np_dtype))
        return self.scale, scale

    @ti.func
    def at(self, r2):
        # Clamped before the cast: r²·scale may exceed the i32 range (a reach of 1e-8 gives a
        # scale of ~1e20), and the cast of such a float is undefined (a negative index).
        t = ti.min(r2 * self.scale[None], self.last)
        k = ti.cast(t, ti.i32)
        e = self.entries[k]
        return e[0] + (t - k) * e[1]
