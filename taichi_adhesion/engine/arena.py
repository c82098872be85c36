"""The Taichi fields of one Simulation in one SNode tree of their own, given back by ``free``.

Fields declared with ``ti.field(..., shape=...)`` go into implicit trees that live until
``ti.reset()``, a new tree each time a kernel has run since the last declaration, and a process
holds at most 512 trees (Taichi's limit on the CPU): a process that built ~100 Simulations of
4–5 trees each crashed with a segmentation fault in the next one. An ``Arena`` collects the
fields of one Simulation, finalizes them as one tree, writes their initial values, and frees
the tree (its memory and its slot) in ``free``.
"""
from __future__ import annotations

import numpy as np
import taichi as ti


class Arena:
    """Declare with ``field``/``vector``, then ``finalize`` once before any kernel uses them."""

    def __init__(self) -> None:
        self._builder = ti.FieldsBuilder()
        self._tree = None
        self._initial: list[tuple[object, object]] = []

    def field(self, dtype, shape: int | tuple[int, ...] = (), init=None):
        """A scalar field; ``init``: a number (every element) or an array, written at finalize."""
        self._check_open()
        return self._place(ti.field(dtype), shape, init)

    def vector(self, n: int, dtype, shape: int | tuple[int, ...] = (), init=None):
        """A field of n-vectors; ``init`` as for ``field``."""
        self._check_open()
        return self._place(ti.Vector.field(n, dtype), shape, init)

    def _check_open(self) -> None:
        # Before the field exists: Taichi refuses to run anything while a field is unplaced.
        if self._tree is not None:
            raise RuntimeError("this Arena is finalized: declare every field before finalize()")

    def _place(self, f, shape, init):
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        if shape:
            self._builder.dense(ti.axes(*range(len(shape))), shape).place(f)
        else:
            self._builder.place(f)
        if init is not None:
            self._initial.append((f, init))
        return f

    def finalize(self) -> None:
        """Allocate the tree and write the initial values."""
        self._tree = self._builder.finalize(raise_warning=False)
        for f, value in self._initial:
            if isinstance(value, np.ndarray):
                f.from_numpy(value)
            else:
                f.fill(value)
        self._initial = []

    def free(self) -> None:
        """Give the tree back (idempotent). The fields must not be used afterwards."""
        if self._tree is not None and not self._tree.destroyed:
            self._tree.destroy()
        self._tree = None
