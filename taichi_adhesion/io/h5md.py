"""Simulation runs as H5MD 1.1 files, robust to the writer being killed: the entry point.

Users, docs and the package's other layers import run files from here
(``from taichi_adhesion.io.h5md import open_run, RunWriter``); each name is defined in the
module of its job, which the io modules import directly:

    layout.py    the names the modules below agree on (STATUSES, ...)
    encoding.py  the parameter tree as groups and attributes
    writer.py    RunWriter: records committed in two phases under SWMR, checkpoint slots
    reader.py    open_run -> Run of Series, read_checkpoint, is_run_file
    repair.py    plain_readable, repair (a killed writer's file, opened in any reader)
    exports.py   check_output (what every export refuses to overwrite)
    xdmf.py      write_xdmf, sidecar_path (the ParaView sidecar)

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
    /taichi_adhesion/checkpoint slot0/<name>, slot1/<name> (fixed arrays), slot_step (2,),
                                slot_crc32 (2,), current

The snapshot fields share one ``step`` and one ``time`` dataset (HDF5 hard links, as H5MD
allows); so do the observables, and the contact map's elements (a few automata recorded
densely, on a trigger of their own, where snapshots of all would be too large). The contact
map lives in the package's group, not in ``/observables``: MDAnalysis's H5MD reader reads
every observable at the index of the snapshot frame, which a map of other records breaks.

A writer killed at any moment (SIGKILL included) leaves a file that :func:`open_run` reads,
holding every record committed before the kill (how: io/writer.py); :func:`repair` makes it
open in any HDF5 reader.

Reading a run file needs only NumPy and h5py: importing this module, or any io module but
tree.py (which compares a file's parameters with the package's ``ModelParams`` and ``Scene``),
loads no other package and nothing of taichi_adhesion outside ``io`` (tests/test_h5md.py
checks it; plotting code relies on it). No module needs to load as a lone file.
"""
from __future__ import annotations

from .exports import check_output
from .layout import STATUSES
from .reader import Run, Series, is_run_file, open_run, read_checkpoint
from .repair import plain_readable, repair
from .writer import RunWriter
from .xdmf import sidecar_path, write_xdmf

__all__ = ["STATUSES", "Run", "RunWriter", "Series", "check_output", "is_run_file", "open_run",
           "plain_readable", "read_checkpoint", "repair", "sidecar_path", "write_xdmf"]
