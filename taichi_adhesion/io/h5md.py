"""Simulation runs as H5MD 1.1 files, robust to the writer being killed; the parameter tree's
encoder; the XDMF sidecar.

A run file is HDF5 in the H5MD 1.1 layout::

    /h5md                       version = [1, 1]; author (name), creator (name, version)
    /particles/slab/box         dimension = 2, boundary = ["none", "none"], lo; edges (2,)
    /particles/slab/<field>     step (K,), time (K,), value (K, N, 2) or (K, N) for "attached"
    /observables/<name>         step (K,), time (K,), value (K, *shape)
    /taichi_adhesion/contact    (only with a contact map) automata (M,): the automata mapped;
                                H5MD elements position, velocity (K, M, 2), attached (K, M),
                                ball (K, 2), sharing one step (K,) and time (K,)
    /parameters                 the parameters dict: groups and attributes (None is "none")
    /taichi_adhesion            format; metadata (group); status, message, diagnosis (JSON);
                                committed record counts
    /taichi_adhesion/checkpoint slot0/<name>, slot1/<name> (fixed arrays), slot_step (2,), current

The snapshot fields share one ``step`` and one ``time`` dataset (HDF5 hard links, as H5MD
allows); so do the observables, and the contact map's elements (a few automata recorded
densely, on a trigger of their own, where snapshots of all would be too large). The contact
map lives in the package's group, not in ``/observables``: MDAnalysis's H5MD reader reads
every observable at the index of the snapshot frame, which a map of other records breaks.

The writer creates every dataset up front and then switches to HDF5 SWMR mode, in which the
file stays consistent on disk at every moment. A record is committed in two phases: its
datasets are extended, written and flushed, then the record counter is rewritten and flushed.
Readers show only committed records, so a writer killed at any moment (SIGKILL included) leaves
a file that :func:`open_run` reads, holding every record committed before the kill. Such a file
is marked as still open for writing: HDF5 opens it only as an SWMR reader (as ``open_run``
does); :func:`repair` (``taichi-adhesion repair FILE``) rewrites it as a closed file holding
every committed record, which any HDF5 reader opens (no ``h5clear`` needed).

Times are the writer's to give; the run driver (``simulate.driver``) gives ``step * dt`` in
float64. Dimensionful
datasets carry H5MD ``unit`` attributes: the model's reduced units are pure numbers, ``"1"``
(``/h5md/modules/units``, system ``reduced``; docs/model.md).

A writer given ``xdmf=`` keeps a ParaView sidecar (XDMF 3) beside the file from the first
snapshot on, rewritten (atomically) after every snapshot.

A checkpoint (the arrays a run needs to continue) is kept in two fixed slots written in place:
the new one goes to the slot not in use, is flushed, and only then does ``current`` point at
it, so a writer killed while writing a checkpoint leaves the previous one readable.

This module uses only NumPy, h5py and the standard library (no Taichi, nothing of the package:
tests/test_h5md.py loads it as a lone file), for plotting code; that is why the tree's encoder
and the XDMF sidecar, which the writer needs, live here and not in modules of their own.
"""
from __future__ import annotations

import errno
import json
import operator
import os
import socket
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from h5py import h5s, h5t

CREATOR = "taichi_adhesion"
FORMAT = 1
STATUSES = ("running", "complete", "failed", "interrupted")

_LIBVER = ("v110", "latest")  # SWMR needs the 1.10 format; readable by any HDF5 >= 1.10
_MESSAGE_BYTES = 4096
_CHECKPOINT = "checkpoint"
_CHUNK_RECORDS = 512  # records per chunk of step, time and observable values
_GZIP_LEVEL = 4
_COMPRESSIONS = (None, "gzip", "lzf")
_FIELD_LAYOUTS: dict[str, tuple[tuple[int, ...], type]] = {"attached": ((), np.int8)}
_DEFAULT_LAYOUT: tuple[tuple[int, ...], type] = ((2,), np.float64)  # any other field: (N, 2) floats
NONE = "none"
"""How a None of the parameter tree is stored (HDF5 attributes have no null)."""
UNIT = "1"
"""The H5MD ``unit`` of every dimensionful dataset: the model's reduced units (pure numbers)."""
_UNITLESS_FIELDS = ("attached",)
CONTACT = "contact"
"""The contact map's subgroup of ``/observables``."""
_CONTACT_RECORDS = "contact_records"
_CONTACT_CHUNK = 64  # records per chunk of the contact map (M·16 bytes each)
_SERIES = (("particles/slab", "snapshot_records"), ("observables", "observable_records"),
           (f"{CREATOR}/{CONTACT}", _CONTACT_RECORDS))
"""Each group of time-dependent elements and the counter of its committed records."""


# ----------------------------------------------------------------------------------- writing


class RunWriter:
    """Writes one run file; see the module docstring for the layout and the kill guarantee.

    ``observables`` maps each name to its per-record shape (``()`` scalar, ``(2,)`` vector);
    every :meth:`write_observables` record holds all of them. ``snapshot_fields`` are
    per-automaton arrays, ``(N, 2)`` floats except ``"attached"`` (``(N,)`` int8); every
    :meth:`write_snapshot` holds all of them. Used as a context manager, the run ends
    ``complete`` on a clean exit, ``interrupted`` on KeyboardInterrupt/SystemExit and ``failed``
    on any other exception, unless :meth:`set_status` already ended it. ``checkpoint``, a
    template (name -> array), declares the arrays of :meth:`write_checkpoint` (their shapes
    and dtypes); without it the file holds no checkpoint.

    An existing ``path`` is a FileExistsError unless ``overwrite``. ``xdmf``: the path of a
    ParaView sidecar to keep (written after every snapshot, describing the file at
    ``xdmf_target``, default ``path``: the name the file will have once complete).
    ``contact``: the indices of the automata of a contact map (:meth:`write_contact`); None:
    the file has none.
    """

    def __init__(self, path: str | os.PathLike, *, n_particles: int, box: np.ndarray,
                 parameters: dict[str, Any], metadata: dict[str, Any],
                 observables: dict[str, tuple[int, ...]],
                 snapshot_fields: tuple[str, ...] = ("position", "velocity"),
                 compression: str | None = "gzip",
                 checkpoint: dict[str, np.ndarray] | None = None,
                 overwrite: bool = False,
                 xdmf: str | os.PathLike | None = None,
                 xdmf_target: str | os.PathLike | None = None,
                 contact: np.ndarray | None = None) -> None:
        if isinstance(n_particles, bool) or not isinstance(n_particles, (int, np.integer)) or n_particles < 1:
            raise ValueError(f"n_particles = {n_particles!r} is invalid: must be an integer >= 1")
        box = _checked_box(box)
        observable_layouts = {_checked_name(name, "observable"): (_checked_shape(name, shape), np.float64)
                              for name, shape in observables.items()}
        fields = tuple(_checked_name(name, "snapshot field") for name in snapshot_fields)
        if len(set(fields)) != len(fields):
            raise ValueError(f"snapshot_fields = {snapshot_fields!r} has duplicates")
        field_layouts = {name: ((int(n_particles), *shape), dtype) for name in fields
                         for shape, dtype in [_FIELD_LAYOUTS.get(name, _DEFAULT_LAYOUT)]}
        if compression not in _COMPRESSIONS:
            raise ValueError(f"compression = {compression!r} is invalid: allowed are "
                             f"{', '.join(map(repr, _COMPRESSIONS))}")
        if "creator_version" not in metadata:
            raise ValueError("metadata has no 'creator_version' (needed for /h5md/creator)")
        params_tree = encode_tree(parameters, "parameters")
        metadata_tree = encode_tree(metadata, "metadata")
        automata = None if contact is None else _checked_automata(contact, int(n_particles))
        checkpoint_layouts = {_checked_name(name, "checkpoint array"): (np.shape(a), np.asarray(a).dtype)
                              for name, a in (checkpoint or {}).items()}

        self.path = os.fspath(path)
        self.n_particles = int(n_particles)
        self._status = "running"
        if not overwrite and os.path.lexists(self.path):
            raise FileExistsError(errno.EEXIST, "run file exists (a run is never overwritten "
                                  "silently): choose another path, or pass overwrite=True", self.path)
        self._sidecar = _Sidecar(xdmf, xdmf_target or self.path, self.path) if xdmf is not None else None
        self._file: h5py.File | None = h5py.File(self.path, "w" if overwrite else "x", libver=_LIBVER)
        try:
            f = self._file
            _write_h5md_header(f, str(metadata["creator_version"]), str(metadata.get("author", "unknown")))
            slab = f.create_group("particles/slab", track_order=True)
            _write_box(slab, box)
            _write_tree(f.create_group("parameters", track_order=True), params_tree)
            app = f.create_group(CREATOR)
            app.attrs["format"] = FORMAT
            app.attrs["writer_host"] = np.bytes_(socket.gethostname().encode())
            app.attrs["writer_pid"] = np.int64(os.getpid())
            _write_tree(app.create_group("metadata", track_order=True), metadata_tree)
            self._status_ds = app.create_dataset("status", data=np.bytes_(self._status), dtype="S16")
            self._message_ds = app.create_dataset("message", data=np.bytes_(b""), dtype=f"S{_MESSAGE_BYTES}")
            self._diagnosis_ds = app.create_dataset("diagnosis", data=np.bytes_(b""),
                                                    dtype=f"S{_MESSAGE_BYTES}")
            self._checkpoints = _Checkpoints(app.create_group(_CHECKPOINT), checkpoint_layouts) \
                if checkpoint_layouts else None
            self._snapshots = _Elements(slab, field_layouts, app.create_dataset(
                "snapshot_records", data=0, dtype=np.int64), "snapshot field", chunk_records=1,
                compress=_compression_options(compression))
            self._observables = _Elements(f.create_group("observables", track_order=True),
                                          observable_layouts, app.create_dataset(
                                              "observable_records", data=0, dtype=np.int64),
                                          "observable", chunk_records=_CHUNK_RECORDS, compress={})
            self._contact = None if automata is None else _contact_map(app, automata)
            _write_units(f)
            f.swmr_mode = True
            if self._sidecar is not None:
                self._sidecar.declare(slab, fields)
        except BaseException:
            self._file.close()
            os.remove(self.path)
            raise

    @property
    def status(self) -> str:
        return self._status

    def write_observables(self, step: int, time: float, values: dict[str, Any]) -> None:
        """Append one record holding every declared observable."""
        self._require_open()
        self._observables.append(step, time, values)

    def write_snapshot(self, step: int, time: float, /, **fields: np.ndarray) -> None:
        """Append one snapshot holding every declared field, e.g. ``position=(N, 2) array``."""
        self._require_open()
        self._snapshots.append(step, time, fields)
        self._sidecar_add([(operator.index(step), float(time))])

    def write_contact(self, step: int, time: float, /, **fields: np.ndarray) -> None:
        """Append one record of the contact map: ``position``, ``velocity`` (M, 2) and
        ``attached`` (M,) of its automata, and the ``ball`` centre (2,)."""
        self._require_open()
        if self._contact is None:
            raise ValueError(f"run file {self.path} was created without a contact map")
        self._contact.append(step, time, fields)

    def write_checkpoint(self, step: int, arrays: dict[str, np.ndarray]) -> None:
        """Replace the checkpoint by ``arrays`` (every declared name, of its shape), taken at
        ``step``; a writer killed meanwhile leaves the previous checkpoint readable."""
        self._require_open()
        if self._checkpoints is None:
            raise ValueError(f"run file {self.path} was created without a checkpoint template")
        self._checkpoints.write(operator.index(step), arrays)

    def append_history(self, run: Run, last_step: int) -> None:
        """Append the records of ``run`` (read by :func:`open_run`) up to ``last_step``: its
        observables and snapshots, which must be the ones this writer declares."""
        self._require_open()
        self._observables.extend(run.observables, last_step)
        n = self._snapshots.extend(run.snapshots, last_step)
        if (self._contact is None) != (not run.contact):
            raise ValueError(f"{run.path} {'has' if run.contact else 'has no'} contact map; "
                             f"this file {'declares none' if self._contact is None else 'declares one'}")
        if self._contact is not None:
            self._contact.extend(run.contact, last_step)
        if n:
            first = next(iter(run.snapshots.values()))
            self._sidecar_add(list(zip(first.step[:n].tolist(), first.time[:n].tolist())))

    def _sidecar_add(self, records: list[tuple[int, float]]) -> None:
        """Describe the committed snapshots ``records`` in the sidecar; a sidecar that cannot
        be written is a warning, never the run's failure."""
        if self._sidecar is None:
            return
        try:
            self._sidecar.add(records)
        except OSError as e:
            print(f"warning: XDMF sidecar {self._sidecar.path} not written ({e}); "
                  f"`taichi-adhesion export {self.path} --format xdmf` writes it later", file=sys.stderr)
            self._sidecar = None

    def set_status(self, status: str, message: str = "", diagnosis: dict[str, Any] | None = None) -> None:
        """Record the run's status (one of STATUSES), a message and a diagnosis (a dict of
        plain values, stored as JSON), each UTF-8 cut at 4096 bytes."""
        if status not in STATUSES:
            raise ValueError(f"status = {status!r} is invalid: allowed are {', '.join(STATUSES)}")
        self._require_open()
        self._message_ds[()] = np.bytes_(_utf8_prefix(str(message), _MESSAGE_BYTES))
        self._diagnosis_ds[()] = np.bytes_(_utf8_prefix(json.dumps(diagnosis) if diagnosis else "",
                                                        _MESSAGE_BYTES))
        self._status_ds[()] = np.bytes_(status)
        self._status = status
        self._file.flush()

    def close(self) -> None:
        """Flush and close the file (idempotent); the status is left as it is."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: object) -> None:
        try:
            if self._file is not None and self._status == "running":
                if exc_type is None:
                    self.set_status("complete")
                elif issubclass(exc_type, Exception):
                    self.set_status("failed", f"{exc_type.__name__}: {exc}")
                else:
                    self.set_status("interrupted", exc_type.__name__)
        finally:
            self.close()

    def _require_open(self) -> None:
        if self._file is None:
            raise ValueError(f"run file {self.path} is closed")


class _Column:
    """An extensible dataset appended one record at a time through h5py's low-level API, with
    every HDF5 object made once: several times faster than ``resize`` + ``ds[i] = x``, and it
    creates no h5py objects per record, whose clean-up callbacks would swallow a Ctrl-C."""

    def __init__(self, dataset: h5py.Dataset) -> None:
        self._id = dataset.id
        self._dtype = dataset.dtype
        self._mtype = h5t.py_create(dataset.dtype)
        self._row = (1, *dataset.shape[1:])
        self._memory = h5s.create_simple(self._row)
        self._space = dataset.id.get_space()

    def write(self, index: int, row: Any) -> None:
        """Set record ``index``, extending the dataset to ``index + 1`` records."""
        self._write(index, self._memory, self._row, row)

    def write_block(self, index: int, rows: np.ndarray) -> None:
        """Set records ``index`` to ``index + len(rows) - 1``, extending the dataset to them."""
        block = (len(rows), *self._row[1:])
        self._write(index, h5s.create_simple(block), block, rows)

    def _write(self, index: int, memory: h5s.SpaceID, block: tuple[int, ...], data: Any) -> None:
        extent = (index + block[0], *block[1:])
        self._id.set_extent(extent)
        self._space.set_extent_simple(extent)
        self._space.select_hyperslab((index, *(0 for _ in block[1:])), block)
        data = np.ascontiguousarray(data, dtype=self._dtype).reshape(block)
        self._id.write(memory, self._space, data, mtype=self._mtype)


class _Whole:
    """A fixed-shape dataset (a scalar or an array) rewritten whole in place, the low-level way
    of :class:`_Column`."""

    def __init__(self, dataset: h5py.Dataset) -> None:
        self._id = dataset.id
        self._dtype = dataset.dtype
        self._shape = dataset.shape
        self._mtype = h5t.py_create(dataset.dtype)
        self._space = dataset.id.get_space()

    def write(self, value: Any) -> None:
        data = np.ascontiguousarray(value, dtype=self._dtype).reshape(self._shape)
        self._id.write(self._space, self._space, data, mtype=self._mtype)


class _Checkpoints:
    """Two slots of fixed arrays, their steps and the index of the committed one (-1: none)."""

    def __init__(self, group: h5py.Group, layouts: dict[str, tuple[tuple[int, ...], np.dtype]]) -> None:
        self._layouts = layouts
        self._file = group.file
        # Written with data so that the storage exists before SWMR mode (no allocation later).
        self._slots = [{name: _Whole(group.create_dataset(f"slot{k}/{name}", data=np.zeros(shape, dtype)))
                        for name, (shape, dtype) in layouts.items()} for k in (0, 1)]
        self._steps = np.array([-1, -1], dtype=np.int64)
        self._slot_step = _Whole(group.create_dataset("slot_step", data=self._steps))
        self._current = _Whole(group.create_dataset("current", data=np.int64(-1)))
        self._in_use = -1

    def write(self, step: int, arrays: dict[str, np.ndarray]) -> None:
        checked = _checked_record(arrays, self._layouts, "checkpoint array")
        slot = 1 - self._in_use if self._in_use >= 0 else 0
        for name, column in self._slots[slot].items():
            column.write(checked[name])
        self._steps[slot] = step
        self._slot_step.write(self._steps)
        self._file.flush()  # the slot reaches the file before the pointer that makes it current
        self._current.write(slot)
        self._file.flush()
        self._in_use = slot


class _Elements:
    """H5MD time-dependent elements written together, record by record, sharing (by hard links)
    one ``step`` and one ``time`` dataset, with a counter of the committed records."""

    def __init__(self, parent: h5py.Group, layouts: dict[str, tuple[tuple[int, ...], type]],
                 counter: h5py.Dataset, what: str, *, chunk_records: int, compress: dict[str, Any]) -> None:
        self._layouts, self._counter, self._what = layouts, _Whole(counter), what
        self._file = parent.file
        self._values: dict[str, _Column] = {}
        self._clock: list[_Column] = []  # time, step: made in the first element, linked from the others
        first: h5py.Group | None = None
        for name, (shape, dtype) in layouts.items():
            group = parent.create_group(name)
            if first is None:
                first = group
                time = _extensible(group, "time", (), np.float64, _CHUNK_RECORDS)
                time.attrs["unit"] = np.bytes_(UNIT)
                self._clock = [_Column(time), _Column(_extensible(group, "step", (), np.int64, _CHUNK_RECORDS))]
            else:
                group["time"], group["step"] = first["time"], first["step"]
            value = _extensible(group, "value", shape, dtype, chunk_records, **compress)
            if name not in _UNITLESS_FIELDS and np.dtype(dtype).kind == "f":
                value.attrs["unit"] = np.bytes_(UNIT)
            self._values[name] = _Column(value)
        self._count = 0

    def append(self, step: int, time: float, values: dict[str, Any]) -> None:
        """Write and commit one record (a partial record left by an error is overwritten)."""
        arrays = _checked_record(values, self._layouts, self._what)
        clock = (float(time), operator.index(step))
        for name, column in self._values.items():
            column.write(self._count, arrays[name])
        for column, item in zip(self._clock, clock):
            column.write(self._count, item)
        self._commit(1)

    def extend(self, history: dict[str, Series], last_step: int, block: int = 64) -> int:
        """Write and commit the records of ``history`` (one Series per declared name, as read
        back from a run file) whose step is at most ``last_step``, ``block`` records at a time;
        return how many."""
        if set(history) != set(self._layouts):
            raise ValueError(f"history has {self._what}s {', '.join(map(repr, history)) or 'none'}; "
                             f"this file declares {', '.join(map(repr, self._layouts))}")
        for name, (shape, _) in self._layouts.items():
            if history[name].value.shape[1:] != shape:
                raise ValueError(f"history {self._what} {name!r} has records of shape "
                                 f"{history[name].value.shape[1:]}, expected {shape}")
        first = next(iter(history.values()))
        n = int(np.searchsorted(first.step, last_step, side="right"))
        for lo in range(0, n, block):
            hi = min(lo + block, n)
            for name, column in self._values.items():
                column.write_block(self._count, history[name].value[lo:hi])
            for column, item in zip(self._clock, (first.time, first.step)):
                column.write_block(self._count, item[lo:hi])
            self._commit(hi - lo)
        return n

    def _commit(self, records: int) -> None:
        self._file.flush()  # the records reach the file before the counter that makes them visible
        self._count += records
        self._counter.write(self._count)
        self._file.flush()


def _extensible(group: h5py.Group, name: str, shape: tuple[int, ...], dtype: type, chunk_records: int,
                **compress: Any) -> h5py.Dataset:
    """An empty dataset of records of ``shape``, extensible along its first axis."""
    return group.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape),
                                chunks=(chunk_records, *shape), dtype=dtype, **compress)


def _contact_map(app: h5py.Group, automata: np.ndarray) -> _Elements:
    """The contact map's elements in ``/taichi_adhesion/contact``, the automata it maps beside
    them. Uncompressed: a record is a small part of a chunk, and a compressed chunk rewritten
    record by record takes new file space every time (the file grew to 12× its data)."""
    group = app.create_group(CONTACT, track_order=True)
    group["automata"] = automata
    m = len(automata)
    layouts = {"position": ((m, 2), np.float64), "velocity": ((m, 2), np.float64),
               "attached": ((m,), np.int8), "ball": ((2,), np.float64)}
    return _Elements(group, layouts, app.create_dataset(_CONTACT_RECORDS, data=0, dtype=np.int64),
                     "contact field", chunk_records=_CONTACT_CHUNK, compress={})


def _checked_automata(automata: np.ndarray, n: int) -> np.ndarray:
    """The contact map's automata: distinct indices in [0, n), at least one."""
    a = np.asarray(automata)
    if a.ndim != 1 or not len(a) or a.dtype.kind not in "iu" or len(np.unique(a)) != len(a) \
            or a.min() < 0 or a.max() >= n:
        raise ValueError(f"contact = {automata!r} is invalid: must be distinct automaton indices "
                         f"in [0, {n}), at least one")
    return a.astype(np.int64)


def _checked_box(box: np.ndarray) -> np.ndarray:
    box = np.asarray(box, dtype=np.float64)
    if box.shape != (2, 2) or not np.all(np.isfinite(box)) or not np.all(box[1] > box[0]):
        raise ValueError(f"box = {box.tolist()!r} is invalid: must be finite [[xlo, ylo], [xhi, yhi]] "
                         "with hi > lo")
    return box


def _checked_name(name: object, what: str) -> str:
    if not isinstance(name, str) or not name or "/" in name or name == ".":
        raise ValueError(f"{what} name {name!r} is invalid: must be a non-empty string without '/'")
    return name


def _checked_shape(name: str, shape: object) -> tuple[int, ...]:
    dims = tuple(shape) if isinstance(shape, (tuple, list)) else None
    if dims is None or not all(isinstance(d, (int, np.integer)) and not isinstance(d, bool) and d >= 1
                               for d in dims):
        raise ValueError(f"observable {name!r}: shape {shape!r} is invalid: must be a tuple of "
                         "integers >= 1 (() for a scalar)")
    return tuple(int(d) for d in dims)


def _checked_record(values: dict[str, Any], layouts: dict[str, tuple[tuple[int, ...], type]],
                    what: str) -> dict[str, np.ndarray]:
    """Every declared name present, no other, each of its declared shape; as arrays."""
    unknown = [name for name in values if name not in layouts]
    if unknown:
        raise ValueError(f"unknown {what}(s) {', '.join(map(repr, unknown))}; declared: "
                         f"{', '.join(map(repr, layouts))}")
    missing = [name for name in layouts if name not in values]
    if missing:
        raise ValueError(f"missing {what}(s) {', '.join(map(repr, missing))}: every record holds "
                         f"all of {', '.join(map(repr, layouts))}")
    arrays = {}
    for name, (shape, dtype) in layouts.items():
        try:
            a = np.asarray(values[name], dtype=dtype)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{what} {name!r} = {values[name]!r} is not numeric: {e}") from None
        if a.shape != shape:
            raise ValueError(f"{what} {name!r} has shape {a.shape}, expected {shape}")
        arrays[name] = a
    return arrays


def _compression_options(compression: str | None) -> dict[str, Any]:
    if compression is None:
        return {}
    if compression == "gzip":
        return {"compression": "gzip", "compression_opts": _GZIP_LEVEL, "shuffle": True}
    return {"compression": compression, "shuffle": True}


def _write_h5md_header(f: h5py.File, creator_version: str, author: str) -> None:
    h5md = f.create_group("h5md")
    h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
    h5md.create_group("author").attrs["name"] = np.bytes_(author.encode())
    creator = h5md.create_group("creator")
    creator.attrs["name"] = np.bytes_(CREATOR)
    creator.attrs["version"] = np.bytes_(creator_version.encode())


def _write_box(slab: h5py.Group, box: np.ndarray) -> None:
    group = slab.create_group("box")
    group.attrs["dimension"] = np.int32(2)
    group.attrs["boundary"] = np.array([b"none", b"none"])
    group.attrs["lo"] = box[0]
    group.create_dataset("edges", data=box[1] - box[0]).attrs["unit"] = np.bytes_(UNIT)


def _write_units(f: h5py.File) -> None:
    """The H5MD units module: which system the ``unit`` attributes are in."""
    units = f.require_group("h5md/modules/units")
    units.attrs["version"] = np.array([1, 0], dtype=np.int32)
    units.attrs["system"] = np.bytes_(b"reduced")


def encode_tree(tree: object, where: str = "parameters") -> dict[str, Any]:
    """The one encoder of a parameter tree: validate a nested dict of plain values and turn it
    into what HDF5 stores, a dict per group and an attribute value per leaf. A non-empty list of
    dicts (a scene's phases) is a group of groups keyed "00", "01", ...; None is stored as
    ``NONE``; lists and tuples of numbers or of strings are arrays. Raises ValueError naming
    the first bad key or value."""
    if not isinstance(tree, dict):
        raise ValueError(f"{where} must be a dict, got {type(tree).__name__}")
    out: dict[str, Any] = {}
    for key, value in tree.items():
        path = f"{where}/{_checked_name(key, f'{where} key')}"
        if isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value):
            value = {f"{i:02d}": item for i, item in enumerate(value)}
        out[key] = encode_tree(value, path) if isinstance(value, dict) else _encode_value(value, path)
    return out


def _encode_value(value: object, where: str) -> Any:
    if value is None:
        return NONE
    if isinstance(value, (bool, int, float, str, np.bool_, np.integer, np.floating)):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            array = np.asarray(value)
        except ValueError:  # ragged nested lists
            array = np.asarray(None)  # dtype object: rejected below
        if array.dtype.kind in "biuf":
            return array
        if array.dtype.kind == "U" and all(isinstance(x, str) for x in np.asarray(value, dtype=object).flat):
            return array.astype(h5py.string_dtype())
    raise ValueError(f"{where} = {value!r} cannot be stored: allowed are str, int, float, bool, None, "
                     "dicts and rectangular lists of numbers or of strings")


def _write_tree(group: h5py.Group, tree: dict[str, Any]) -> None:
    for key, value in tree.items():
        if isinstance(value, dict):
            _write_tree(group.create_group(key, track_order=True), value)
        else:
            group.attrs[key] = value


def _utf8_prefix(text: str, limit: int) -> bytes:
    """``text`` as UTF-8, cut to at most ``limit`` bytes at a character boundary."""
    return text.encode()[:limit].decode(errors="ignore").encode()


# ----------------------------------------------------------------------------------- reading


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
    with _open(path) as f:
        app = f[CREATOR]
        status = _text(app["status"][()])
        return Run(path=path, status=status, message=_text(app["message"][()]),
                   complete=status == "complete", parameters=_read_tree(f["parameters"]),
                   metadata=_read_tree(app["metadata"]), box=_read_box(f),
                   observables=_read_elements(f["observables"], int(app["observable_records"][()])),
                   snapshots=_read_elements(f["particles/slab"], int(app["snapshot_records"][()])),
                   diagnosis=_read_diagnosis(app), checkpoint_step=_checkpoint_slot(app)[1],
                   **_read_contact(f))


def read_checkpoint(path: str | os.PathLike) -> tuple[int, dict[str, np.ndarray]] | None:
    """The committed checkpoint of a run file as (step, arrays), or None if it has none."""
    path = os.fspath(path)
    with _open(path) as f:
        app = f[CREATOR]
        slot, step = _checkpoint_slot(app)
        if step is None:
            return None
        group = app[f"{_CHECKPOINT}/slot{slot}"]
        return step, {name: ds[()] for name, ds in group.items()}


def _checkpoint_slot(app: h5py.Group) -> tuple[int, int | None]:
    """(slot, step) of the committed checkpoint; step None when there is none."""
    group = app.get(_CHECKPOINT)
    slot = int(group["current"][()]) if group is not None else -1
    return (slot, int(group["slot_step"][slot])) if slot >= 0 else (slot, None)


def _read_diagnosis(app: h5py.Group) -> dict[str, Any]:
    text = _text(app["diagnosis"][()]) if "diagnosis" in app else ""
    return json.loads(text) if text else {}


def _open(path: str) -> h5py.File:
    """Open a run file read-only as an SWMR reader (which also opens files never closed)."""
    if not os.path.lexists(path):
        raise FileNotFoundError(errno.ENOENT, "no such run file", path)
    if os.path.isdir(path):
        raise ValueError(f"{path} is a directory, not a run file (give the path of a .h5 run file)")
    try:
        f = h5py.File(path, "r", swmr=True)
    except OSError as e:
        raise ValueError(f"{path} is not a taichi_adhesion run file (not readable as HDF5: "
                         f"{_one_line(e)})") from None
    creator = f.get("h5md/creator")
    if creator is None or _text(creator.attrs.get("name", b"")) != CREATOR or CREATOR not in f:
        f.close()
        raise ValueError(f"{path} is not a taichi_adhesion run file (no /h5md/creator name={CREATOR!r})")
    found = f[CREATOR].attrs.get("format")
    if found != FORMAT:
        f.close()
        raise ValueError(f"{path} is a taichi_adhesion run file of format {found}; this reader reads "
                         f"format {FORMAT}")
    return f


def _one_line(e: BaseException) -> str:
    """An HDF5 error message on one line, without its C-level details (time, buffer, offsets)."""
    text = " ".join(str(e).split())
    return text.split(", filename = ")[0].split(" (file read failed: time = ")[0]


def is_run_file(path: str | os.PathLike) -> bool:
    """True if ``path`` is a taichi_adhesion run file (of any status)."""
    try:
        _open(os.fspath(path)).close()
        return True
    except (OSError, ValueError):
        return False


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


def plain_readable(path: str | os.PathLike) -> bool:
    """True if a plain (not SWMR) HDF5 reader opens ``path`` (ParaView, pyh5md, h5py's default):
    false for a file whose writer is running or was killed (see :func:`repair`)."""
    try:
        h5py.File(os.fspath(path), "r").close()
        return True
    except OSError:
        return False


def repair(path: str | os.PathLike, *, force: bool = False) -> str:
    """Make a run file whose writer was killed open in any HDF5 reader, keeping every committed
    record; return what was done, in one line.

    A killed writer leaves the file marked as open for writing, which only SWMR readers (and
    ``h5clear -s``) get past. This copies every object of the file into a new, closed file
    (same format, same hard links), cuts each series to its committed records (a record being
    written at the kill is dropped, as :func:`open_run` drops it), marks a run left ``running``
    as ``interrupted`` (``run --resume`` continues it), replaces the file with the copy and
    rewrites the ``.xdmf`` sidecar. A file that plain readers open already is left as it is.
    Refuses (ValueError) a file whose writer process is still alive on this host, unless
    ``force`` (its process id may have been reused).
    """
    path = os.fspath(path)
    run = open_run(path)  # a run file, or FileNotFoundError / ValueError
    if plain_readable(path):
        return f"{path}: opens in any HDF5 reader already (status {run.status}); left as it is"
    with _open(path) as f:
        app = f[CREATOR]
        host, pid = _text(app.attrs.get("writer_host", b"")), int(app.attrs.get("writer_pid", -1))
    if not force and host == socket.gethostname() and pid > 0 and pid != os.getpid() and _alive(pid):
        raise ValueError(f"{path} is still being written by process {pid} on this host: stop it "
                         f"first (Ctrl-C marks the run interrupted), or pass --force if that "
                         f"process is not the writer")
    scratch = path + ".repairing"
    with _open(path) as src, h5py.File(scratch, "w", libver=_LIBVER) as dst:
        for key, value in src.attrs.items():
            dst.attrs[key] = value
        for name in src:
            src.copy(src[name], dst, name=name)  # one H5Ocopy per top-level object: hard links kept
        app = dst[CREATOR]
        for group, counter in _SERIES:
            if group not in dst:
                continue
            elements = _elements(dst[group])
            n = _committed(elements, int(app[counter][()]))
            for element in elements.values():
                for key in ("step", "time", "value"):
                    if element[key].shape[0] != n:
                        element[key].resize(n, axis=0)
            app[counter][()] = n
        message = ""
        if _text(app["status"][()]) == "running":
            message = (f"the writer was killed; file repaired (taichi-adhesion repair); continue it "
                       f"with: taichi-adhesion run --resume {path}")
            app["status"][()] = np.bytes_(b"interrupted")
            app["message"][()] = np.bytes_(_utf8_prefix(message, _MESSAGE_BYTES))
    os.replace(scratch, path)
    try:
        write_xdmf(path)
    except (OSError, ValueError) as e:
        return f"{path}: repaired, but no XDMF sidecar ({e})"
    repaired = open_run(path)
    counts = f"{len(next(iter(repaired.observables.values()), []))} records, " \
             f"{len(next(iter(repaired.snapshots.values()), []))} snapshots"
    return f"{path}: repaired ({counts}; status {repaired.status}); it opens in any HDF5 reader"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _read_box(f: h5py.File) -> np.ndarray:
    """[[xlo, ylo], [xhi, yhi]] from the H5MD box (edges) and its ``lo`` attribute."""
    box = f["particles/slab/box"]
    lo = np.asarray(box.attrs["lo"], dtype=np.float64)
    return np.array([lo, lo + box["edges"][()]])


def _elements(group: h5py.Group) -> dict[str, h5py.Group]:
    """The H5MD time-dependent elements (groups with step, time, value) directly in ``group``."""
    return {name: g for name, g in group.items()
            if isinstance(g, h5py.Group) and {"step", "time", "value"} <= set(g)}


def _committed(elements: dict[str, h5py.Group], n: int) -> int:
    """Records readable in every element: the committed count, bounded by every dataset length."""
    return min([n, *(len(g[k]) for g in elements.values() for k in ("step", "time", "value"))])


def _read_elements(group: h5py.Group, n: int) -> dict[str, Series]:
    elements = _elements(group)
    n = _committed(elements, n)
    return {name: Series(step=g["step"][:n].astype(np.int64), time=g["time"][:n].astype(np.float64),
                         value=g["value"][:n]) for name, g in elements.items()}


def _read_contact(f: h5py.File) -> dict[str, Any]:
    """The contact map's records and automata (empty when the file has none)."""
    group = f[CREATOR].get(CONTACT)
    if group is None:
        return {"contact": {}, "contact_automata": np.zeros(0, np.int64)}
    return {"contact": _read_elements(group, int(f[CREATOR][_CONTACT_RECORDS][()])),
            "contact_automata": group["automata"][()]}


def _read_tree(group: h5py.Group) -> dict[str, Any]:
    tree = {key: decode(value) for key, value in group.attrs.items()}
    tree.update((key, _read_tree(sub)) for key, sub in group.items())
    return tree


def decode(value: Any) -> Any:
    """An attribute value as plain Python (str, int, float, bool, nested lists)."""
    if isinstance(value, np.ndarray):
        return decode(value.tolist())
    if isinstance(value, list):
        return [decode(x) for x in value]
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _text(value: bytes | str) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


# ----------------------------------------------------------------------------------- exports


def write_xdmf(h5_path: str | os.PathLike, xdmf_path: str | os.PathLike | None = None) -> str:
    """Write an XDMF 3 file describing the snapshots for ParaView; return its path.

    A temporal collection of Polyvertex grids, one per committed snapshot, reading hyperslabs
    of the run file (referenced relative to the XDMF file). Two-component fields become
    ``<name>_x`` and ``<name>_y`` scalars (ParaView wants three-component vectors), (N,) fields
    one scalar. ParaView opens files as a plain (not SWMR) HDF5 reader: a run still being
    written, or whose writer was killed, opens there after :func:`repair`. ``xdmf_path`` may
    not be the run file or any other run file (ValueError).
    """
    h5_path = os.fspath(h5_path)
    xdmf_path = os.fspath(xdmf_path) if xdmf_path is not None else sidecar_path(h5_path)
    check_output(xdmf_path, (h5_path,), "XDMF file")
    with _open(h5_path) as f:
        elements, n = _snapshots(f, h5_path)
        position = elements["position"]
        sidecar = _Sidecar(xdmf_path, h5_path, h5_path)
        sidecar.declare(f["particles/slab"], tuple(elements))
        sidecar.add(list(zip(position["step"][:n].tolist(), position["time"][:n].tolist())))
    return xdmf_path


def sidecar_path(h5_path: str | os.PathLike) -> str:
    """Where the ParaView sidecar of a run file goes: beside it, suffix .xdmf."""
    path = Path(h5_path)
    return str(path.with_suffix(".xdmf") if path.suffix != ".xdmf" else path.with_name(path.name + ".xdmf"))


class _Sidecar:
    """The XDMF 3 text of a run file's snapshots, one grid per snapshot (kept as text, so that
    rewriting it after every snapshot costs one file write), written atomically: a writer
    killed meanwhile leaves the previous sidecar whole."""

    def __init__(self, xdmf_path: str | os.PathLike, target: str | os.PathLike, run_path: str) -> None:
        self.path = os.fspath(xdmf_path)
        if os.path.abspath(self.path) in (os.path.abspath(os.fspath(target)), os.path.abspath(run_path)):
            raise ValueError(f"XDMF sidecar {self.path} is the run file itself; choose another name")
        self.source = os.path.relpath(os.path.abspath(os.fspath(target)),
                                      os.path.dirname(os.path.abspath(self.path)))
        self._grids: list[str] = []
        # (name, component or None, (dataset path, record shape, dtype)); "geometry": positions
        self._items: list[tuple[str, int | None, tuple[str, tuple[int, ...], np.dtype]]] = []

    def declare(self, slab: h5py.Group, fields: tuple[str, ...]) -> None:
        """The snapshot fields of ``slab`` (position first) and their datasets' layouts."""
        if "position" not in fields:
            raise ValueError("no position snapshots: nothing for ParaView to show")
        self._n_particles = slab["position/value"].shape[1]
        self._items = []
        for name in ("position", *(f for f in fields if f != "position")):
            value = slab[f"{name}/value"]
            layout = (value.name, value.shape[1:], value.dtype)
            if name == "position":
                self._items.append(("geometry", None, layout))
            elif value.ndim == 2:
                self._items.append((name, None, layout))
            else:
                for component, axis in enumerate("xy"):
                    self._items.append((f"{name}_{axis}", component, layout))

    def add(self, records: list[tuple[int, float]]) -> None:
        """Grids for the snapshots ``records`` (step, time) after those already there; rewrite."""
        for step, time in records:
            self._grids.append(self._grid(len(self._grids), int(step), float(time)))
        self.write()

    def write(self) -> None:
        n = len(self._grids)
        text = (_XDMF_HEAD + "".join(self._grids) + _XDMF_TAIL).replace("@RECORDS@", str(n))
        scratch = f"{self.path}.{os.getpid()}.tmp"
        with open(scratch, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(scratch, self.path)

    def _grid(self, k: int, step: int, time: float) -> str:
        lines = [f'      <Grid Name="step_{step}" GridType="Uniform">',
                 f'        <Time Value="{time!r}"/>',
                 f'        <Topology TopologyType="Polyvertex" NumberOfElements="{self._n_particles}" '
                 f'NodesPerElement="1"/>']
        for name, component, (dataset, shape, dtype) in self._items:
            if name == "geometry":
                lines.append('        <Geometry GeometryType="XY">')
                lines += self._hyperslab(k, dataset, shape, dtype, None, "          ")
                lines.append("        </Geometry>")
            else:
                lines.append(f'        <Attribute Name="{name}" AttributeType="Scalar" Center="Node">')
                lines += self._hyperslab(k, dataset, shape, dtype, component, "          ")
                lines.append("        </Attribute>")
        lines.append("      </Grid>")
        return "\n".join(lines) + "\n"

    def _hyperslab(self, k: int, dataset: str, shape: tuple, dtype: np.dtype, component: int | None,
                   indent: str) -> list[str]:
        """A DataItem selecting record ``k`` (and one component of the last axis) of ``dataset``."""
        rank = 1 + len(shape)
        start, count = [k] + [0] * len(shape), [1, *shape]
        if component is not None:
            start[-1], count[-1] = component, 1
        kind = {"f": "Float", "i": "Int", "u": "UInt"}[dtype.kind]
        if dtype.itemsize == 1:
            kind = {"Int": "Char", "UInt": "UChar"}.get(kind, kind)
        full = " ".join(map(str, ("@RECORDS@", *shape)))
        return [f'{indent}<DataItem ItemType="HyperSlab" Type="HyperSlab" Dimensions="{" ".join(map(str, count))}">',
                f'{indent}  <DataItem Dimensions="3 {rank}" NumberType="Int" Format="XML">',
                f'{indent}    {" ".join(map(str, start))}',
                f'{indent}    {" ".join(["1"] * rank)}',
                f'{indent}    {" ".join(map(str, count))}',
                f'{indent}  </DataItem>',
                f'{indent}  <DataItem Dimensions="{full}" NumberType="{kind}" Precision="{dtype.itemsize}" '
                f'Format="HDF">{_xml(self.source)}:{dataset}</DataItem>',
                f'{indent}</DataItem>']


def _xml(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


_XDMF_HEAD = ('<?xml version="1.0" encoding="utf-8"?>\n'
              '<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n'
              '<Xdmf xmlns:xi="http://www.w3.org/2001/XInclude" Version="3.0">\n'
              '  <Domain>\n'
              '    <Grid Name="slab" GridType="Collection" CollectionType="Temporal">\n')
_XDMF_TAIL = '    </Grid>\n  </Domain>\n</Xdmf>\n'


def _snapshots(f: h5py.File, path: str) -> tuple[dict[str, h5py.Group], int]:
    """The snapshot elements of an open run file and their committed length."""
    elements = _elements(f["particles/slab"])
    if "position" not in elements:
        raise ValueError(f"{path} has no position snapshots")
    return elements, _committed(elements, int(f[CREATOR]["snapshot_records"][()]))


def checked_every(every: Any) -> int:
    """An export's ``every`` (every k-th snapshot) if it is an integer >= 1; else a ValueError."""
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every = {every!r} is invalid: must be an integer >= 1")
    return int(every)
