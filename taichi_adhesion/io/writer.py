"""The run file's writer, :class:`RunWriter`, robust to being killed: its record machinery
(time-dependent elements appended and committed record by record) and its checkpoint slots.

The writer creates every dataset up front and then switches to HDF5 SWMR mode, in which the
file stays consistent on disk at every moment. A record is committed in two phases: its
datasets are extended, written and flushed, then the record counter is rewritten and flushed.
Readers show only committed records, so a writer killed at any moment (SIGKILL included) leaves
a file that ``open_run`` (io/reader.py) reads, holding every record committed before the kill.
Such a file is marked as still open for writing: HDF5 opens it only as an SWMR reader (as
``open_run`` does); ``repair`` (io/repair.py, ``taichi-adhesion repair FILE``) rewrites it as a
closed file holding every committed record, which any HDF5 reader opens (no ``h5clear``
needed).

Times are the writer's to give; the run driver (``simulate.driver``) gives ``step * dt`` in
float64. Dimensionful datasets carry H5MD ``unit`` attributes: the model's reduced units are
pure numbers, ``"1"`` (``/h5md/modules/units``, system ``reduced``; docs/model.md).

A writer given ``xdmf=`` keeps a ParaView sidecar (XDMF 3, io/xdmf.py) beside the file from the
first snapshot on, rewritten (atomically) after every snapshot.

A checkpoint (the arrays a run needs to continue) is kept in two fixed slots written in place:
the new one goes to the slot not in use, is flushed, and only then does ``current`` point at
it, so a writer killed while writing a checkpoint leaves the previous one readable. Each slot
carries a CRC32 of its step and arrays (``slot_crc32``, written with ``slot_step``), which
``read_checkpoint`` verifies: a slot whose bytes were overwritten on disk is found, and the
other slot used.

A write that the file system refuses (a full disk, the process's file-size limit, an I/O
error) raises :class:`WriteError`, an OSError naming the file, the step and the reason, and
saying what the file keeps: every record committed before it (the two-phase commit holds for
a refused write as for a kill). HDF5 cannot close a file whose flush failed (closing it
fails, and the objects it leaves crash the interpreter at exit), so the writer then abandons
the file: it is left open, as a killed writer leaves it, and ``run --resume`` continues it.

NumPy and h5py only (no Taichi).
"""
from __future__ import annotations

import ctypes
import errno
import json
import operator
import os
import re
import socket
import sys
from typing import Any, Callable

import h5py
import numpy as np
from h5py import h5s, h5t

from .encoding import encode_tree, write_tree
from .layout import (CHECKPOINT, CONTACT, CONTACT_RECORDS, CREATOR, FORMAT, LIBVER, MESSAGE_BYTES,
                     STATUSES, UNIT, checked_name, utf8_prefix)
from .reader import Run, Series, abandon, checkpoint_crc32
from .xdmf import Sidecar

_CHUNK_RECORDS = 512  # records per chunk of step, time and observable values
_GZIP_LEVEL = 4
_COMPRESSIONS = (None, "gzip", "lzf")
_FIELD_LAYOUTS: dict[str, tuple[tuple[int, ...], type]] = {"attached": ((), np.int8)}
_DEFAULT_LAYOUT: tuple[tuple[int, ...], type] = ((2,), np.float64)  # any other field: (N, 2) floats
_UNITLESS_FIELDS = ("attached",)
_CONTACT_CHUNK = 64  # records per chunk of the contact map (M·16 bytes each)
_CACHED_CHUNKS = 2  # chunks each extensible dataset keeps in memory (HDF5's chunk cache)


class WriteError(OSError):
    """A run file that the file system refused to write (``errno``: ENOSPC, EFBIG, EIO, ...):
    the message names the file, the step and the reason, and what the file keeps.
    ``committed``: whether the file holds any record (False: the file could not be created,
    and nothing is left at its path)."""

    def __init__(self, code: int | None, message: str, path: str = "", committed: bool = True) -> None:
        super().__init__(code, message)
        self.path, self.committed = path, committed

    def __str__(self) -> str:
        return self.strerror


_ABANDONED: list[Any] = []
"""The HDF5 objects of files abandoned after a refused write, kept alive to the end of the
process: closing or freeing them crashes HDF5 (the list holds one reference more than Python
counts, so it is never freed, not even at exit)."""
ctypes.pythonapi.Py_IncRef(ctypes.py_object(_ABANDONED))


def _reason(e: BaseException) -> tuple[int | None, str]:
    """(errno, its text) of an error of the file system as h5py raises it (an OSError, or a
    RuntimeError whose message holds HDF5's ``errno = 28, error message = '...'``)."""
    found = re.search(r"errno = (\d+), error message = '([^']*)'", str(e))
    if found:
        return int(found.group(1)), found.group(2)
    if isinstance(e, OSError) and e.errno is not None:
        return e.errno, os.strerror(e.errno)
    return None, " ".join(str(e).split())


class RunWriter:
    """Writes one run file: the layout drawn in io/h5md.py, robust to kills (module docstring).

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
        observable_layouts = {checked_name(name, "observable"): (_checked_shape(name, shape), np.float64)
                              for name, shape in observables.items()}
        fields = tuple(checked_name(name, "snapshot field") for name in snapshot_fields)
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
        checkpoint_layouts = {checked_name(name, "checkpoint array"): (np.shape(a), np.asarray(a).dtype)
                              for name, a in (checkpoint or {}).items()}

        self.path = os.fspath(path)
        self.n_particles = int(n_particles)
        self._status = "running"
        if not overwrite and os.path.lexists(self.path):
            raise FileExistsError(errno.EEXIST, "run file exists (a run is never overwritten "
                                  "silently): choose another path, or pass overwrite=True", self.path)
        self._sidecar = Sidecar(xdmf, xdmf_target or self.path, self.path) if xdmf is not None else None
        self._failed: WriteError | None = None
        existed = os.path.lexists(self.path)
        try:
            self._file: h5py.File | None = h5py.File(self.path, "w" if overwrite else "x", libver=LIBVER)
        except FileExistsError:
            raise
        except (OSError, RuntimeError) as e:
            if not existed and os.path.isfile(self.path):  # made by this call: removed
                os.remove(self.path)
            code, why = _reason(e)
            raise WriteError(code, f"cannot create run file {self.path}: {why}", self.path,
                             committed=False) from None
        st = os.stat(self.path)
        self._inode = (st.st_dev, st.st_ino)
        self._target = os.fspath(xdmf_target) if xdmf_target is not None else self.path
        try:
            f = self._file
            _write_h5md_header(f, str(metadata["creator_version"]), str(metadata.get("author", "unknown")))
            slab = f.create_group("particles/slab", track_order=True)
            _write_box(slab, box)
            write_tree(f.create_group("parameters", track_order=True), params_tree)
            app = f.create_group(CREATOR)
            app.attrs["format"] = FORMAT
            app.attrs["writer_host"] = np.bytes_(socket.gethostname().encode())
            app.attrs["writer_pid"] = np.int64(os.getpid())
            write_tree(app.create_group("metadata", track_order=True), metadata_tree)
            self._status_ds = app.create_dataset("status", data=np.bytes_(self._status), dtype="S16")
            self._message_ds = app.create_dataset("message", data=np.bytes_(b""), dtype=f"S{MESSAGE_BYTES}")
            self._diagnosis_ds = app.create_dataset("diagnosis", data=np.bytes_(b""),
                                                    dtype=f"S{MESSAGE_BYTES}")
            self._checkpoints = _Checkpoints(app.create_group(CHECKPOINT), checkpoint_layouts) \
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
        except (OSError, RuntimeError) as e:  # the file system refused the layout
            self._abandon()
            os.remove(self.path)
            code, why = _reason(e)
            raise WriteError(code, f"cannot create run file {self.path}: {why} (nothing was "
                             f"written; the partial file is removed)", self.path,
                             committed=False) from None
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
        self._writing(step, self._observables.append, step, time, values)

    def write_snapshot(self, step: int, time: float, /, **fields: np.ndarray) -> None:
        """Append one snapshot holding every declared field, e.g. ``position=(N, 2) array``."""
        self._require_open()
        self._writing(step, self._snapshots.append, step, time, fields)
        self._sidecar_add([(operator.index(step), float(time))])

    def write_contact(self, step: int, time: float, /, **fields: np.ndarray) -> None:
        """Append one record of the contact map: ``position``, ``velocity`` (M, 2) and
        ``attached`` (M,) of its automata, and the ``ball`` centre (2,)."""
        self._require_open()
        if self._contact is None:
            raise ValueError(f"run file {self.path} was created without a contact map")
        self._writing(step, self._contact.append, step, time, fields)

    def write_checkpoint(self, step: int, arrays: dict[str, np.ndarray]) -> None:
        """Replace the checkpoint by ``arrays`` (every declared name, of its shape), taken at
        ``step``; a writer killed meanwhile leaves the previous checkpoint readable."""
        self._require_open()
        if self._checkpoints is None:
            raise ValueError(f"run file {self.path} was created without a checkpoint template")
        self._writing(step, self._checkpoints.write, operator.index(step), arrays)

    def append_history(self, run: Run, last_step: int) -> None:
        """Append the records of ``run`` (read by :func:`open_run`) up to ``last_step``: its
        observables and snapshots, which must be the ones this writer declares."""
        self._require_open()
        if (self._contact is None) != (not run.contact):
            raise ValueError(f"{run.path} {'has' if run.contact else 'has no'} contact map; "
                             f"this file {'declares none' if self._contact is None else 'declares one'}")
        self._writing(last_step, self._observables.extend, run.observables, last_step)
        n = self._writing(last_step, self._snapshots.extend, run.snapshots, last_step)
        if self._contact is not None:
            self._writing(last_step, self._contact.extend, run.contact, last_step)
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

        def write() -> None:
            self._message_ds[()] = np.bytes_(utf8_prefix(str(message), MESSAGE_BYTES))
            self._diagnosis_ds[()] = np.bytes_(utf8_prefix(json.dumps(diagnosis) if diagnosis else "",
                                                            MESSAGE_BYTES))
            self._status_ds[()] = np.bytes_(status)
            self._file.flush()

        self._writing(None, write)
        self._status = status

    def close(self) -> None:
        """Flush and close the file (idempotent); the status is left as it is. A file abandoned
        after a refused write (:class:`WriteError`) is left as it is on disk."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def _writing(self, step: int | None, write: Callable[..., Any], *args: Any) -> Any:
        """``write(*args)``, a write of the record or checkpoint at ``step``; a write the file
        system refuses abandons the file and raises :class:`WriteError`."""
        try:
            return write(*args)
        except (OSError, RuntimeError) as e:  # h5py: OSError, or RuntimeError from a flush
            code, why = _reason(e)
            path = self._where()
            self._failed = WriteError(code, f"cannot write run file {path}"
                                      f"{'' if step is None else f' at step {step}'}: {why}; "
                                      f"it keeps {self.committed()}", path, committed=True)
            self._abandon()
            raise self._failed from None

    def _where(self) -> str:
        """Where the file is now: its path, or the target it was renamed to (a resume writes a
        scratch file, then moves it over the run's file)."""
        for path in (self.path, self._target):
            try:
                st = os.stat(path)
            except OSError:
                continue
            if (st.st_dev, st.st_ino) == self._inode:
                return path
        return self.path

    def committed(self) -> str:
        """What the file holds, in words: its committed records and checkpoint."""
        records = self._observables.last_step
        checkpoint = self._checkpoints.step if self._checkpoints is not None else None
        return (f"{self._observables.count} records (to step {records})" if records is not None
                else "no record") + \
            (f" and its checkpoint at step {checkpoint}" if checkpoint is not None else ", no checkpoint")

    def _abandon(self) -> None:
        """Give up the file without closing it (a failed flush leaves HDF5 unable to close it:
        :data:`_ABANDONED`); it stays on disk as a killed writer leaves it."""
        _ABANDONED.append(self.__dict__.copy())
        abandon(self._where())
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
        if self._failed is not None:
            raise self._failed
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
        self._crcs = np.zeros(2, dtype=np.int64)
        self._slot_step = _Whole(group.create_dataset("slot_step", data=self._steps))
        self._slot_crc = _Whole(group.create_dataset("slot_crc32", data=self._crcs))
        self._current = _Whole(group.create_dataset("current", data=np.int64(-1)))
        self._in_use = -1

    @property
    def step(self) -> int | None:
        """The committed checkpoint's step (None: none yet)."""
        return int(self._steps[self._in_use]) if self._in_use >= 0 else None

    def write(self, step: int, arrays: dict[str, np.ndarray]) -> None:
        checked = _checked_record(arrays, self._layouts, "checkpoint array")
        slot = 1 - self._in_use if self._in_use >= 0 else 0
        for name, column in self._slots[slot].items():
            column.write(checked[name])
        self._steps[slot] = step
        self._crcs[slot] = checkpoint_crc32(step, checked)
        self._slot_step.write(self._steps)
        self._slot_crc.write(self._crcs)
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
        self.last_step: int | None = None  # the step of the last committed record

    @property
    def count(self) -> int:
        return self._count

    def append(self, step: int, time: float, values: dict[str, Any]) -> None:
        """Write and commit one record (a partial record left by an error is overwritten)."""
        arrays = _checked_record(values, self._layouts, self._what)
        clock = (float(time), operator.index(step))
        for name, column in self._values.items():
            column.write(self._count, arrays[name])
        for column, item in zip(self._clock, clock):
            column.write(self._count, item)
        self._commit(1)
        self.last_step = clock[1]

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
            self.last_step = int(first.step[hi - 1])
        return n

    def _commit(self, records: int) -> None:
        self._file.flush()  # the records reach the file before the counter that makes them visible
        self._count += records
        self._counter.write(self._count)
        self._file.flush()


def _extensible(group: h5py.Group, name: str, shape: tuple[int, ...], dtype: type, chunk_records: int,
                **compress: Any) -> h5py.Dataset:
    """An empty dataset of records of ``shape``, extensible along its first axis. Its chunk
    cache holds _CACHED_CHUNKS chunks, the one being filled and the one before: records are
    appended and never read back here, and HDF5's default cache of 1 MiB per dataset only kept
    the chunks written last, a process that grew with its file up to 1 MiB × datasets
    (docs/soak.md)."""
    chunk_bytes = chunk_records * int(np.prod(shape, dtype=np.int64)) * np.dtype(dtype).itemsize
    return group.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape),
                                chunks=(chunk_records, *shape), dtype=dtype,
                                rdcc_nbytes=_CACHED_CHUNKS * chunk_bytes, **compress)


def _contact_map(app: h5py.Group, automata: np.ndarray) -> _Elements:
    """The contact map's elements in ``/taichi_adhesion/contact``, the automata it maps beside
    them. Uncompressed: a record is a small part of a chunk, and a compressed chunk rewritten
    record by record takes new file space every time (the file grew to 12× its data)."""
    group = app.create_group(CONTACT, track_order=True)
    group["automata"] = automata
    m = len(automata)
    layouts = {"position": ((m, 2), np.float64), "velocity": ((m, 2), np.float64),
               "attached": ((m,), np.int8), "ball": ((2,), np.float64)}
    return _Elements(group, layouts, app.create_dataset(CONTACT_RECORDS, data=0, dtype=np.int64),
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
