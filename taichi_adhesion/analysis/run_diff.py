"""Two run files compared object by object, dataset by dataset (scripts/compare_runs.py
reports it for every run file of two directories).

Every object of the two files (the root, and each group and dataset h5py's ``visititems`` walks)
must be in both, each dataset of the same dtype and shape; numeric datasets must be
``np.array_equal`` (NaN equal to NaN; so -0.0 equals 0.0), others (strings) equal. Attributes
are compared the same way, but for the ignored ones below. A file meeting all that is
``bitwise``; otherwise ``file_row`` gives the largest absolute difference ``|a - b|`` and the
largest relative one ``|a - b| / max(|a|, |b|)`` (elementwise, over every numeric dataset and
attribute; a NaN against a number, or an infinity against anything else, counts as infinite) and
where each occurs (``/dataset/path[index]`` or ``/group/path@attribute``); differences that have
no size (an object in one file only, another dtype or shape, a string) are named there too;
``details`` lists every differing dataset and attribute. Files written by older versions of the
writer (fewer attributes, no checkpoint, even bare HDF5 files of datasets) compare the same way;
files left by a killed writer are opened as SWMR readers. Datasets over 2**24 elements (128 MiB
of float64) are read in blocks of rows, never whole.

Ignored: the attributes that two runs of the same inputs legitimately differ in, all provenance
(who, where, with which code), none physical. They are what ``taichi_adhesion/io/writer.py`` and
``simulate/provenance.py`` write about the writer rather than the run:

    /taichi_adhesion@writer_host              the writing machine's host name (h5md.RunWriter;
                                              repair uses it to tell a live writer)
    /taichi_adhesion@writer_pid               the writing process's id (same use)
    /taichi_adhesion/metadata@git_commit      the repository commit of the code
                                              (provenance.git_commit)
    /taichi_adhesion/metadata@git_tree        whether the code's tracked files matched it
                                              (provenance.git_tree)
    /taichi_adhesion/metadata@creator_version the package version (taichi_adhesion.__version__)
    /h5md/creator@version                     the same version, in the H5MD header
    /taichi_adhesion/metadata@author          $USER of whoever ran it (simulate.provenance)
    /h5md/author@name                         the same, in the H5MD header
    /taichi_adhesion/metadata@resumed_from_step  where a run killed and resumed was resumed
                                              (simulate.driver.resume, which continues it bitwise)

Run files hold no wall-clock time, date or timing row: every ``time`` dataset is the simulated
time ``step * dt`` (physical, compared), a run's wall time (RunResult.wall_s) and the progress
line's steps/s never reach the file, and HDF5's own object timestamps are not datasets or
attributes. Everything else is compared, settings that change the numbers included
(metadata arch, backend, precision, threads, ensemble) and the status, message and
diagnosis. Two files that hold the same run can still differ in data that is not physics:
an interrupted run's message names its path, and a resumed run may hold its two checkpoints
in the other slots (/taichi_adhesion/checkpoint/slot0, slot1, current).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from taichi_adhesion.io.layout import PROVENANCE

IGNORED = PROVENANCE
"""Attributes (``object path@name``) left out of the comparison: provenance, not physics."""

BLOCK_ELEMENTS = 1 << 24
"""Datasets with more elements are read in blocks of rows of at most about this many."""

_NUMERIC = "biufc"


# ------------------------------------------------------------------------------ comparison


@dataclass
class Difference:
    """One differing dataset or attribute: its largest differences and where they are, or,
    for a difference without a size (``abs`` None), what differs."""

    where: str
    abs: float | None = None
    abs_at: str = ""
    rel: float | None = None
    rel_at: str = ""
    what: str = ""


@dataclass
class FileResult:
    """One file's comparison: its differences, or why it could not be read."""

    name: str
    differences: list[Difference] = field(default_factory=list)
    error: str = ""  # the file could not be read

    @property
    def numeric(self) -> list[Difference]:
        """The differences with a size (numbers)."""
        return [d for d in self.differences if d.abs is not None]

    @property
    def other(self) -> list[Difference]:
        """The differences without a size (an object missing, a dtype, a shape, a string)."""
        return [d for d in self.differences if d.abs is None]

    @property
    def bitwise(self) -> bool:
        """Read, and no difference at all."""
        return not self.error and not self.differences

    def largest(self, key: str) -> tuple[float, str]:
        """(largest abs or rel, where), over the numeric differences (0, "": none)."""
        best = max(self.numeric, key=lambda d: getattr(d, key), default=None)
        return (0.0, "") if best is None else (getattr(best, key), getattr(best, f"{key}_at"))

    def within(self, tolerance: float) -> bool:
        """Bitwise, or differing only in numbers, by at most ``tolerance`` (relative)."""
        return self.bitwise or (not self.error and not self.other
                                and self.largest("rel")[0] <= tolerance)


def compare_files(path: Path, ref: Path, block: int = BLOCK_ELEMENTS) -> FileResult:
    """Every object, dataset and attribute of ``path`` against ``ref`` (module docstring)."""
    result = FileResult(path.name)
    current: Path | str = path
    try:
        with _open(path) as fa:
            current = ref
            with _open(ref) as fb:
                current = f"{path} against {ref}"  # reading: either file
                a, b = _objects(fa), _objects(fb)
                for name in sorted(set(a) | set(b), key=_order):
                    if name not in b:
                        result.differences.append(Difference(name, what=f"only in {path.parent}"))
                    elif name not in a:
                        result.differences.append(Difference(name, what=f"only in {ref.parent}"))
                    else:
                        result.differences += _compare_object(name, a[name], b[name], path,
                                                              ref, block)
    except (OSError, ValueError, KeyError, TypeError, RuntimeError) as e:
        result.differences = []
        result.error = f"{current}: " + (" ".join(str(e).split()) or type(e).__name__)
    return result


def _open(path: Path) -> h5py.File:
    # SWMR reading also opens a file whose writer was killed (still marked open for writing).
    return h5py.File(path, "r", swmr=True)


def _objects(f: h5py.File) -> dict[str, h5py.Group | h5py.Dataset]:
    """Every group and dataset of ``f`` by absolute path, the root included (an object with
    several hard links, e.g. the shared step and time, under the first name visited)."""
    found: dict[str, h5py.Group | h5py.Dataset] = {"/": f}
    f.visititems(lambda name, obj: found.__setitem__("/" + name, obj))
    return found


def _order(name: str) -> tuple[int, str]:
    return (name.count("/") if name != "/" else 0, name)


def _compare_object(name: str, a, b, path: Path, ref: Path, block: int) -> list[Difference]:
    out: list[Difference] = []
    kind_a, kind_b = _kind(a), _kind(b)
    if kind_a != kind_b:
        return [Difference(name, what=f"a {kind_a} in {path.parent}, a {kind_b} in {ref.parent}")]
    if isinstance(a, h5py.Dataset):
        d = _compare_dataset(name, a, b, block)
        if d is not None:
            out.append(d)
    out += _compare_attributes(name, a, b, path, ref)
    return out


def _kind(obj) -> str:
    return "dataset" if isinstance(obj, h5py.Dataset) else "group"


def _compare_dataset(name: str, a: h5py.Dataset, b: h5py.Dataset,
                     block: int) -> Difference | None:
    if a.dtype != b.dtype:
        return Difference(name, what=f"dtype {a.dtype} vs {b.dtype}")
    if a.shape != b.shape:
        return Difference(name, what=f"shape {a.shape} vs {b.shape}")
    if a.shape is None:  # an empty (null dataspace) dataset: nothing but its dtype
        return None
    size = int(np.prod(a.shape, dtype=np.int64))
    if a.ndim == 0 or size <= block:
        return _compare_values(name, a[()], b[()])
    rows = max(1, block // max(1, size // a.shape[0]))
    if a.chunks is not None and rows > a.chunks[0]:
        rows -= rows % a.chunks[0]  # whole chunks per block: each chunk read once
    found: Difference | None = None
    for lo in range(0, a.shape[0], rows):
        d = _compare_values(name, a[lo:lo + rows], b[lo:lo + rows], offset=lo)
        if d is None:
            continue
        if d.abs is None:
            return d  # not numbers: the first difference says it
        if found is None:
            found = d
            continue
        if d.abs > found.abs:
            found.abs, found.abs_at = d.abs, d.abs_at
        if d.rel > found.rel:
            found.rel, found.rel_at = d.rel, d.rel_at
    return found


def _compare_attributes(name: str, a, b, path: Path, ref: Path) -> list[Difference]:
    out: list[Difference] = []
    keys_a = {k for k in a.attrs if f"{name}@{k}" not in IGNORED}
    keys_b = {k for k in b.attrs if f"{name}@{k}" not in IGNORED}
    for key in sorted(keys_a | keys_b):
        where = f"{name}@{key}"
        if key not in keys_b:
            out.append(Difference(where, what=f"only in {path.parent}"))
            continue
        if key not in keys_a:
            out.append(Difference(where, what=f"only in {ref.parent}"))
            continue
        ida, idb = a.attrs.get_id(key), b.attrs.get_id(key)
        if ida.dtype != idb.dtype:
            out.append(Difference(where, what=f"dtype {ida.dtype} vs {idb.dtype}"))
        elif ida.shape != idb.shape:
            out.append(Difference(where, what=f"shape {ida.shape} vs {idb.shape}"))
        elif ida.shape is not None:  # None: an empty attribute, all in its dtype
            d = _compare_values(where, a.attrs[key], b.attrs[key])
            if d is not None:
                out.append(d)
    return out


def _compare_values(where: str, a, b, offset: int = 0) -> Difference | None:
    """None when equal; else the largest differences (numbers) or 'differs' (anything else)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind not in _NUMERIC or b.dtype.kind not in _NUMERIC:
        try:
            equal = bool(np.array_equal(a, b))
        except (TypeError, ValueError):
            equal = a.tobytes() == b.tobytes()
        if equal:
            return None
        return Difference(where, what="differs" if a.ndim == 0 else
                          f"differs at {_index(a, _first_unequal(a, b), offset)}")
    floating = a.dtype.kind in "fc"
    if np.array_equal(a, b, equal_nan=floating):
        return None
    x, y = _widened(a), _widened(b)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        same = x == y
        if floating:
            same |= np.isnan(x) & np.isnan(y)
        diff = np.where(same, 0.0, np.abs(x - y))
        diff = np.where(np.isnan(diff), np.inf, diff)
        rel = np.where(same, 0.0, diff / np.maximum(np.abs(x), np.abs(y)))
        rel = np.where(np.isnan(rel), np.inf, rel)
    i, j = int(np.argmax(diff)), int(np.argmax(rel))
    return Difference(where, abs=float(diff.flat[i]), abs_at=where + _index(a, i, offset),
                      rel=float(rel.flat[j]), rel_at=where + _index(a, j, offset))


def _widened(a: np.ndarray) -> np.ndarray:
    """Values in a type whose differences are exact enough: float64 (float16/32 exactly),
    longdouble for integers (exact for 64-bit ones on x86-64), complex128 for complex."""
    if a.dtype.kind == "b":
        return a.astype(np.int8)
    if a.dtype.kind in "iu":
        return a.astype(np.longdouble)
    if a.dtype.kind == "f":
        return a if a.dtype.itemsize >= 8 else a.astype(np.float64)
    return a if a.dtype.itemsize >= 16 else a.astype(np.complex128)


def _first_unequal(a: np.ndarray, b: np.ndarray) -> int:
    try:
        return int(np.argmax((a != b).ravel()))
    except (TypeError, ValueError):
        return 0


def _index(a: np.ndarray, flat: int, offset: int) -> str:
    """``[i, j]`` of element ``flat`` of a block whose first row is row ``offset``."""
    if a.ndim == 0:
        return ""
    index = list(np.unravel_index(flat, a.shape))
    index[0] += offset
    return "[" + ", ".join(str(int(i)) for i in index) + "]"


# ------------------------------------------------------------------------------ reports


def _number(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.4g}"


def cell(text: str) -> str:
    """Text for a markdown table cell (a bar would end the cell)."""
    return text.replace("|", "\\|")


def file_row(r: FileResult, tolerance: float) -> str:
    """The file's row of the table ``| file | result | largest abs | largest rel | where |``."""
    if r.error:
        return f"| {cell(r.name)} | unreadable | | | {cell(r.error)} |"
    if r.bitwise:
        return f"| {cell(r.name)} | bitwise | 0 | 0 | |"
    result = "within tolerance" if r.within(tolerance) else "differs"
    places = []
    if r.numeric:
        (big, big_at), (rel, rel_at) = r.largest("abs"), r.largest("rel")
        places.append(big_at if big_at == rel_at else f"abs: {big_at}; rel: {rel_at}")
        sizes = f"{_number(big)} | {_number(rel)}"
    else:
        sizes = "— | —"
    if r.other:
        first = r.other[0]
        more = f" (and {len(r.other) - 1} more)" if len(r.other) > 1 else ""
        places.append(f"{first.where}: {first.what}{more}")
    return f"| {cell(r.name)} | {result} | {sizes} | {cell('; '.join(places))} |"


def details(r: FileResult) -> list[str]:
    """Every differing dataset and attribute of the file, one a line, under its name."""
    lines = [f"{r.name}:"]
    for d in r.differences:
        if d.abs is None:
            lines.append(f"  {d.where}: {d.what}")
        else:
            lines.append(f"  {d.where}: abs {_number(d.abs)} at {d.abs_at}, "
                         f"rel {_number(d.rel)} at {d.rel_at}")
    return lines
