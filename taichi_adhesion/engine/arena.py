"""The Taichi fields of one engine in one SNode tree of their own, reset by ``reset`` and given
back by ``free``.

Fields declared with ``ti.field(..., shape=...)`` go into implicit trees that live until
``ti.reset()``, a new tree each time a kernel has run since the last declaration, and a process
holds at most 512 trees (Taichi's limit on the CPU): a process that built ~100 Simulations of
4–5 trees each crashed with a segmentation fault in the next one. An ``Arena`` collects the
fields of one engine (pool.py), finalizes them as one tree, writes their initial values, writes
them again when the engine is reused (``reset``), and frees the tree (its memory and its slot)
in ``free``. The model's parameters are run-time values of the engine: 0-D fields declared with
``value`` and written together by ``write_values`` (one kernel, compiled once per engine) each
time the engine is loaded with a parameter set.
"""

import numpy as np
import taichi as ti
from taichi.lang.matrix import MatrixField


class Arena:
    """Declare with ``field``/``vector``, then ``finalize`` once before any kernel uses them."""

    def __init__(self) -> None:
        self._builder = ti.FieldsBuilder()
        self._tree = None
        self._constant: list[tuple[object, float]] = []   # (field, value of every element)
        self._arrays: list[tuple[object, np.ndarray]] = []
        self._values: list[object] = []

    def field(self, dtype, shape: int | tuple[int, ...] = (), init=None, scratch: bool = False):
        """A scalar field; ``init``: a number (every element; default 0) or an array.
        scratch: every kernel that reads it has written it first, so ``reset`` leaves it."""
        self._check_open()
        return self._place(ti.field(dtype), shape, init, scratch)

    def vector(self, n: int, dtype, shape: int | tuple[int, ...] = (), init=None,
               scratch: bool = False):
        """A field of n-vectors; ``init`` and ``scratch`` as for ``field``."""
        self._check_open()
        return self._place(ti.Vector.field(n, dtype), shape, init, scratch)

    def value(self, dtype):
        """A 0-D field holding one run-time value of the model (a parameter or a number derived
        from one), written by ``write_values``; ``reset`` leaves it."""
        self._check_open()
        f = self._place(ti.field(dtype), (), None, scratch=True)
        self._values.append(f)
        return f

    def write_values(self, pairs) -> None:
        """Write every field declared with ``value`` from ``pairs`` of (field, number), in one
        kernel; a field left out is an error (no stale value from an earlier parameter set)."""
        given = {id(f): v for f, v in pairs}
        if set(given) != {id(f) for f in self._values}:
            missing = sum(1 for f in self._values if id(f) not in given)
            raise ValueError(f"{missing} of the engine's {len(self._values)} run-time values not "
                             f"given, or values given for fields not declared with value()")
        if self._values:
            _write(tuple(self._values),
                   np.array([given[id(f)] for f in self._values], dtype=np.float64))

    def _check_open(self) -> None:
        # Before the field exists: Taichi refuses to run anything while a field is unplaced.
        if self._tree is not None:
            raise RuntimeError("this Arena is finalized: declare every field before finalize()")

    def _place(self, f, shape, init, scratch):
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        if shape:
            self._builder.dense(ti.axes(*range(len(shape))), shape).place(f)
        else:
            self._builder.place(f)
        if isinstance(init, np.ndarray):
            self._arrays.append((f, init))
        elif not scratch:
            self._constant.append((f, 0 if init is None else init))
        return f

    def finalize(self) -> None:
        """Allocate the tree (Taichi zeroes it) and write the initial values that are not 0."""
        self._tree = self._builder.finalize(raise_warning=False)
        for f, value in self._constant:
            if value != 0:
                f.fill(value)
        self._write_arrays()

    def reset(self) -> None:
        """Write every field's initial value again (0 where none was given), scratch fields
        excepted: one kernel for the constant ones, compiled at the first reset, and
        ``from_numpy`` for the arrays."""
        if self._constant:
            _fill(tuple(f for f, _ in self._constant), tuple(v for _, v in self._constant))
        self._write_arrays()

    def _write_arrays(self) -> None:
        for f, value in self._arrays:
            f.from_numpy(value)

    def free(self) -> None:
        """Give the tree back (idempotent). The fields must not be used afterwards."""
        if self._tree is not None and not self._tree.destroyed:
            self._tree.destroy()
        self._tree = None


@ti.data_oriented
class Values:
    """Named run-time values of one part of the engine, each a 0-D field of ``arena``
    (``Arena.value``) that its kernels read as ``values.name[None]``."""

    def __init__(self, arena: Arena, dtype, names: tuple[str, ...]) -> None:
        self.names = tuple(names)
        for name in self.names:
            setattr(self, name, arena.value(dtype))

    def pairs(self, **numbers: float) -> list[tuple[object, float]]:
        """(field, number) for ``Arena.write_values``; every name, and only those, given."""
        if set(numbers) != set(self.names):
            raise ValueError(f"values {sorted(set(self.names) ^ set(numbers))} missing or "
                             f"unknown; expected {', '.join(self.names)}")
        return [(getattr(self, name), float(numbers[name])) for name in self.names]


# Fields per unrolled block of ``_fill`` and ``_write`` (Taichi warns above 32 unrolled
# iterations).
_BLOCK = 16


@ti.kernel
def _fill(fields: ti.template(), values: ti.template()):
    for b in ti.static(range(0, len(fields), _BLOCK)):
        for k in ti.static(range(b, min(b + _BLOCK, len(fields)))):
            for I in ti.grouped(fields[k]):
                if ti.static(isinstance(fields[k], MatrixField)):
                    fields[k][I] = ti.Vector([values[k]] * fields[k].n, dt=fields[k].dtype)
                else:
                    fields[k][I] = ti.cast(values[k], fields[k].dtype)


@ti.kernel
def _write(fields: ti.template(), values: ti.types.ndarray()):
    for b in ti.static(range(0, len(fields), _BLOCK)):  # top-level stores: one serial task
        for k in ti.static(range(b, min(b + _BLOCK, len(fields)))):
            fields[k][None] = ti.cast(values[k], fields[k].dtype)
