"""The 3D H5MD export of a run file's snapshots, with units and times, for MDAnalysis (whose H5MD
reader takes only 3D boxes and physical units; the run file itself is H5MD 1.1, 2D). It reads
only committed records, writes a scratch file that replaces the output only when whole, and
refuses an output that is its input or any other run file. NumPy and h5py only.
"""
from __future__ import annotations

import os

import h5py
import numpy as np

from .. import __version__
from .exports import check_output, checked_every, snapshot_elements
from .layout import CREATOR, LIBVER
from .reader import open_file, text_of

MDANALYSIS_UNITS = {"time": "ps", "length": "Angstrom", "velocity": "Angstrom ps-1"}
"""The units written into the MDAnalysis export: MDAnalysis reads only physical units, and
converts every other one to these; labelled so, the model's values reach it unscaled."""


def export_h5md3d(h5_path: str | os.PathLike, out_path: str | os.PathLike, every: int = 1) -> str:
    """Write every ``every``-th snapshot as a 3D H5MD file that MDAnalysis reads with the
    snapshot times (``MDAnalysis.Universe(out_path)``); return the path.

    ``/particles/trajectory`` (the group name MDAnalysis looks for when it counts the particles
    of a file given alone): box of dimension 3, boundary none in every direction and no edges
    (MDAnalysis then gives ``dimensions = None``, as for any non-periodic system, rather than
    a periodic cell it would wrap distances in); ``position`` and ``velocity`` (z = 0) in
    float64 with the run's ``step`` and ``time`` (hard-linked, as H5MD allows); ``attached``
    if recorded. Units: :data:`MDANALYSIS_UNITS` (the model's units under MDAnalysis's names,
    so that it converts nothing). ``/parameters`` is copied from the run. No observables:
    MDAnalysis reads ``/observables`` as one record per frame, and the run's are not.

    MDAnalysis's own ``H5MDWriter`` would fit, but it writes times in float32 and marks every
    box periodic.
    """
    every = checked_every(every)
    h5_path, out_path = os.fspath(h5_path), os.fspath(out_path)
    check_output(out_path, (h5_path,), "H5MD output")
    scratch = f"{out_path}.{os.getpid()}.tmp"
    try:
        with open_file(h5_path) as f, h5py.File(scratch, "w", libver=LIBVER) as out:
            elements, n = snapshot_elements(f, h5_path)
            picked = np.arange(0, n, every)
            h5md = out.create_group("h5md")
            h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
            author = f["h5md/author"].attrs.get("name", b"unknown")
            h5md.create_group("author").attrs["name"] = np.bytes_(text_of(author).encode())
            creator = h5md.create_group("creator")
            creator.attrs["name"] = np.bytes_(CREATOR)
            creator.attrs["version"] = np.bytes_(__version__.encode())
            slab = out.create_group("particles/trajectory", track_order=True)
            box = slab.create_group("box")
            box.attrs["dimension"] = np.int32(3)
            box.attrs["boundary"] = np.array([b"none"] * 3)
            source = elements["position"]
            first = None
            for name, element in elements.items():
                group = slab.create_group(name)
                if first is None:
                    first = group
                    group.create_dataset("step", data=source["step"][:n][picked].astype(np.int64))
                    time = group.create_dataset("time", data=source["time"][:n][picked].astype(np.float64))
                    time.attrs["unit"] = MDANALYSIS_UNITS["time"]  # str: MDAnalysis does not decode bytes
                else:
                    group["step"], group["time"] = first["step"], first["time"]
                value = element["value"][:n][picked]
                if value.ndim == 3:  # (K, N, 2) -> (K, N, 3), z = 0
                    value = np.concatenate([value, np.zeros((*value.shape[:2], 1), value.dtype)], axis=2)
                ds = group.create_dataset("value", data=value, chunks=(1, *value.shape[1:]),
                                          compression="gzip", compression_opts=4, shuffle=True)
                unit = {"position": "length", "velocity": "velocity"}.get(name)
                if unit is not None:
                    ds.attrs["unit"] = MDANALYSIS_UNITS[unit]
            if "parameters" in f:
                f.copy(f["parameters"], out, name="parameters")
        os.replace(scratch, out_path)
    finally:
        if os.path.exists(scratch):
            os.remove(scratch)
    return out_path
