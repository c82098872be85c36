"""A run file whose writer was killed: whether a plain (not SWMR) HDF5 reader opens a file
(:func:`plain_readable`), and :func:`repair`, which rewrites it as a closed file that any
reader opens (``taichi-adhesion repair FILE``). NumPy and h5py only."""
from __future__ import annotations

import os
import socket

import h5py
import numpy as np

from .layout import CREATOR, LIBVER, MESSAGE_BYTES, SERIES, utf8_prefix
from .reader import committed_records, element_groups, open_file, open_run, text_of
from .xdmf import write_xdmf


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
    with open_file(path) as f:
        app = f[CREATOR]
        host, pid = text_of(app.attrs.get("writer_host", b"")), int(app.attrs.get("writer_pid", -1))
    if not force and host == socket.gethostname() and pid > 0 and pid != os.getpid() and _alive(pid):
        raise ValueError(f"{path} is still being written by process {pid} on this host: stop it "
                         f"first (Ctrl-C marks the run interrupted), or pass --force if that "
                         f"process is not the writer")
    scratch = path + ".repairing"
    with open_file(path) as src, h5py.File(scratch, "w", libver=LIBVER) as dst:
        for key, value in src.attrs.items():
            dst.attrs[key] = value
        for name in src:
            src.copy(src[name], dst, name=name)  # one H5Ocopy per top-level object: hard links kept
        app = dst[CREATOR]
        for group, counter in SERIES:
            if group not in dst:
                continue
            elements = element_groups(dst[group])
            n = committed_records(elements, int(app[counter][()]))
            for element in elements.values():
                for key in ("step", "time", "value"):
                    if element[key].shape[0] != n:
                        element[key].resize(n, axis=0)
            app[counter][()] = n
        message = ""
        if text_of(app["status"][()]) == "running":
            message = (f"the writer was killed; file repaired (taichi-adhesion repair); continue it "
                       f"with: taichi-adhesion run --resume {path}")
            app["status"][()] = np.bytes_(b"interrupted")
            app["message"][()] = np.bytes_(utf8_prefix(message, MESSAGE_BYTES))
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
