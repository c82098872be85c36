"""The run file's reader: :func:`open_run` (a file read into a :class:`Run` of
:class:`Series`, committed records only), :func:`read_checkpoint`, :func:`is_run_file`, and
what the other io modules read a file with (:func:`open_file`, :func:`element_groups`,
:func:`committed_records`, :func:`read_box`, :func:`text_of`).

It opens files as an SWMR reader, so that a file still being written, or left by a killed
writer, reads as well as a closed one. NumPy and h5py only: reading a run file loads no Taichi
(plotting code relies on it; tests/test_h5md.py checks it).
"""
from __future__ import annotations

import errno
import json
import os
import sys
import zlib
from dataclasses import dataclass
from typing import Any, Callable

import h5py
import numpy as np

from .encoding import read_tree
from .layout import CHECKPOINT, CONTACT, CONTACT_RECORDS, CREATOR, FORMAT


@dataclass
class Series:
    """One H5MD time-dependent element: ``value[k]`` was recorded at ``step[k]``, ``time[k]``."""

    step: np.ndarray
    time: np.ndarray
    value: np.ndarray

    def __len__(self) -> int:
        return len(self.step)


@dataclass
class Run:
    """A run file read into memory (committed records only)."""

    path: str
    status: str
    message: str
    complete: bool
    parameters: dict[str, Any]
    metadata: dict[str, Any]
    box: np.ndarray
    observables: dict[str, Series]
    snapshots: dict[str, Series]
    diagnosis: dict[str, Any]
    checkpoint_step: int | None  # the step of the committed checkpoint (None: there is none)
    contact: dict[str, Series]   # the contact map (position, velocity, attached, ball); {}: none
    contact_automata: np.ndarray  # the automata of the contact map (empty: none)

    def __getitem__(self, name: str) -> np.ndarray:
        """``run["Fx"]`` is ``run.observables["Fx"].value``."""
        try:
            return self.observables[name].value
        except KeyError:
            raise KeyError(f"no observable {name!r} in {self.path}; observables: "
                           f"{', '.join(self.observables) or 'none'}") from None


def open_run(path: str | os.PathLike) -> Run:
    """Read a run file, finished, still being written or left by a killed writer.

    Raises FileNotFoundError if there is no such file, ValueError if it is not a run file.
    """
    path = os.fspath(path)
    with open_file(path) as f:
        app = f[CREATOR]
        status = text_of(app["status"][()])
        return Run(path=path, status=status, message=text_of(app["message"][()]),
                   complete=status == "complete", parameters=read_tree(f["parameters"]),
                   metadata=read_tree(app["metadata"]), box=read_box(f),
                   observables=_read_elements(f["observables"], int(app["observable_records"][()])),
                   snapshots=_read_elements(f["particles/slab"], int(app["snapshot_records"][()])),
                   diagnosis=_read_diagnosis(app), checkpoint_step=_checkpoint_slot(app)[1],
                   **_read_contact(f))


def read_checkpoint(path: str | os.PathLike, warn: Callable[[str], None] | None = None
                    ) -> tuple[int, dict[str, np.ndarray]] | None:
    """The committed checkpoint of a run file as (step, arrays), or None if it has none.

    Each slot's CRC32 (``slot_crc32``, io/writer.py) is verified: a committed slot that is
    damaged (its bytes overwritten, or unreadable) gives way to the other slot, the checkpoint
    before it, if that one is intact, and ``warn`` (default: a ``warning:`` line on stderr)
    says so; with both damaged it is a ValueError saying why. A file written before slots
    carried checksums is read unverified."""
    path = os.fspath(path)
    with open_file(path) as f:
        app = f[CREATOR]
        slot, step = _checkpoint_slot(app)
        if step is None:
            return None
        group = app[CHECKPOINT]
        arrays, damage = _slot(group, slot, step)
        if damage is None:
            return step, arrays
        other = 1 - slot
        other_step = int(group["slot_step"][other])
        if other_step < 0:
            raise ValueError(f"{path}: its checkpoint (step {step}, slot {slot}) is damaged "
                             f"({damage}) and there is no earlier one: the run cannot be resumed; "
                             f"start it anew")
        arrays, other_damage = _slot(group, other, other_step)
        if other_damage is not None:
            raise ValueError(f"{path}: both checkpoint slots are damaged (step {step}: {damage}; "
                             f"step {other_step}: {other_damage}): the run cannot be resumed; "
                             f"start it anew")
        (warn or _warn)(f"{path}: the checkpoint at step {step} (slot {slot}) is damaged "
                        f"({damage}); using the one before it, at step {other_step} (slot {other})")
        return other_step, arrays


def _slot(group: h5py.Group, slot: int, step: int) -> tuple[dict[str, np.ndarray], str | None]:
    """The arrays of checkpoint ``slot`` and why it is damaged (None: its CRC32 matches, or
    the file has none)."""
    try:
        arrays = {name: ds[()] for name, ds in group[f"slot{slot}"].items()}
        if "slot_crc32" not in group:
            return arrays, None
        stored = int(group["slot_crc32"][slot])
    except (OSError, RuntimeError, KeyError) as e:
        return {}, f"unreadable: {_one_line(e)}"
    crc = checkpoint_crc32(step, arrays)
    if crc != stored:
        return arrays, f"checksum mismatch: CRC32 {crc:#010x}, stored {stored & 0xFFFFFFFF:#010x}"
    return arrays, None


def checkpoint_crc32(step: int, arrays: dict[str, np.ndarray]) -> int:
    """The CRC32 of a checkpoint slot: its step (int64), then its arrays' bytes in name order
    (the writer stores it with the slot; :func:`read_checkpoint` computes it again)."""
    crc = zlib.crc32(np.int64(step).tobytes())
    for name in sorted(arrays):
        crc = zlib.crc32(np.ascontiguousarray(arrays[name]).tobytes(), crc)
    return crc


def _warn(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)


def is_run_file(path: str | os.PathLike) -> bool:
    """True if ``path`` is a taichi_adhesion run file (of any status)."""
    try:
        open_file(os.fspath(path)).close()
        return True
    except (OSError, ValueError):
        return False


_ABANDONED: dict[str, tuple[int, int]] = {}
"""The files that this process's writers abandoned after a refused write (io/writer.py), by
real path: their (device, inode)."""


def abandon(path: str) -> None:
    """Record that this process's writer of ``path`` gave it up after a refused write."""
    try:
        st = os.stat(path)
    except OSError:
        return
    _ABANDONED[os.path.realpath(path)] = (st.st_dev, st.st_ino)


def abandoned(path: str | os.PathLike) -> bool:
    """True if ``path`` is a file that this process's writer abandoned (HDF5 holds it open,
    unclosable: this process cannot read it; another process can)."""
    key = _ABANDONED.get(os.path.realpath(os.fspath(path)))
    if key is None:
        return False
    try:
        st = os.stat(path)
    except OSError:
        return False
    return (st.st_dev, st.st_ino) == key


def open_file(path: str) -> h5py.File:
    """Open a run file read-only as an SWMR reader (which also opens files never closed)."""
    if not os.path.lexists(path):
        raise FileNotFoundError(errno.ENOENT, "no such run file", path)
    if abandoned(path):
        raise ValueError(f"{path} cannot be read by this process: its writer here gave it up after "
                         f"a refused write (HDF5 holds it open); another process reads it")
    if os.path.isdir(path):
        raise ValueError(f"{path} is a directory, not a run file (give the path of a .h5 run file)")
    try:
        f = h5py.File(path, "r", swmr=True)
    except OSError as e:
        raise ValueError(f"{path} is not a taichi_adhesion run file (not readable as HDF5: "
                         f"{_one_line(e)})") from None
    creator = f.get("h5md/creator")
    if creator is None or text_of(creator.attrs.get("name", b"")) != CREATOR or CREATOR not in f:
        f.close()
        raise ValueError(f"{path} is not a taichi_adhesion run file (no /h5md/creator name={CREATOR!r})")
    found = f[CREATOR].attrs.get("format")
    if found != FORMAT:
        f.close()
        raise ValueError(f"{path} is a taichi_adhesion run file of format {found}; this reader reads "
                         f"format {FORMAT}")
    return f


def element_groups(group: h5py.Group) -> dict[str, h5py.Group]:
    """The H5MD time-dependent elements (groups with step, time, value) directly in ``group``."""
    return {name: g for name, g in group.items()
            if isinstance(g, h5py.Group) and {"step", "time", "value"} <= set(g)}


def committed_records(elements: dict[str, h5py.Group], n: int) -> int:
    """Records readable in every element: the committed count, bounded by every dataset length."""
    return min([n, *(len(g[k]) for g in elements.values() for k in ("step", "time", "value"))])


def read_box(f: h5py.File) -> np.ndarray:
    """[[xlo, ylo], [xhi, yhi]] from the H5MD box (edges) and its ``lo`` attribute."""
    box = f["particles/slab/box"]
    lo = np.asarray(box.attrs["lo"], dtype=np.float64)
    return np.array([lo, lo + box["edges"][()]])


def text_of(value: bytes | str) -> str:
    """A string dataset's or attribute's value (bytes, or str) as str."""
    return value.decode() if isinstance(value, bytes) else str(value)


def _checkpoint_slot(app: h5py.Group) -> tuple[int, int | None]:
    """(slot, step) of the committed checkpoint; step None when there is none."""
    group = app.get(CHECKPOINT)
    slot = int(group["current"][()]) if group is not None else -1
    return (slot, int(group["slot_step"][slot])) if slot >= 0 else (slot, None)


def _read_diagnosis(app: h5py.Group) -> dict[str, Any]:
    text = text_of(app["diagnosis"][()]) if "diagnosis" in app else ""
    return json.loads(text) if text else {}


def _read_elements(group: h5py.Group, n: int) -> dict[str, Series]:
    elements = element_groups(group)
    n = committed_records(elements, n)
    return {name: Series(step=g["step"][:n].astype(np.int64), time=g["time"][:n].astype(np.float64),
                         value=g["value"][:n]) for name, g in elements.items()}


def _read_contact(f: h5py.File) -> dict[str, Any]:
    """The contact map's records and automata (empty when the file has none)."""
    group = f[CREATOR].get(CONTACT)
    if group is None:
        return {"contact": {}, "contact_automata": np.zeros(0, np.int64)}
    return {"contact": _read_elements(group, int(f[CREATOR][CONTACT_RECORDS][()])),
            "contact_automata": group["automata"][()]}


def _one_line(e: BaseException) -> str:
    """An HDF5 error message on one line, without its C-level details (time, buffer, offsets)."""
    text = " ".join(str(e).split())
    return text.split(", filename = ")[0].split(" (file read failed: time = ")[0]
