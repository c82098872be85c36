"""What the exports of a run file (io/xdmf.py, io/xyz.py, io/h5md3d.py) share: the committed
snapshots they read (:func:`snapshot_elements`), the refusal of an output that would destroy a
run (:func:`check_output`) and the check of their ``every``. NumPy and h5py only."""
from __future__ import annotations

import os
from typing import Any

import h5py
import numpy as np

from .layout import CREATOR
from .reader import committed_records, element_groups, is_run_file


def snapshot_elements(f: h5py.File, path: str) -> tuple[dict[str, h5py.Group], int]:
    """The snapshot elements of an open run file and their committed length."""
    elements = element_groups(f["particles/slab"])
    if "position" not in elements:
        raise ValueError(f"{path} has no position snapshots")
    return elements, committed_records(elements, int(f[CREATOR]["snapshot_records"][()]))


def check_output(out: str | os.PathLike, inputs: tuple = (), what: str = "output") -> None:
    """Refuse to write ``out`` where that would destroy a run: ``out`` is one of ``inputs`` (the
    same file, by any name) or any existing run file. Raises ValueError naming it."""
    out = os.fspath(out)
    for path in inputs:
        path = os.fspath(path)
        same = os.path.exists(out) and os.path.exists(path) and os.path.samefile(out, path)
        if same or os.path.abspath(out) == os.path.abspath(path):
            raise ValueError(f"{what} {out} is the run file {path} itself: writing it would destroy "
                             f"the run; choose another output path")
    if os.path.exists(out) and is_run_file(out):
        raise ValueError(f"{what} {out} is an existing run file: an export never overwrites a run; "
                         f"choose another output path")


def checked_every(every: Any) -> int:
    """An export's ``every`` (every k-th snapshot) if it is an integer >= 1; else a ValueError."""
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every = {every!r} is invalid: must be an integer >= 1")
    return int(every)
