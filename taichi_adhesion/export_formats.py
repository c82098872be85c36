"""Exports of a run file's snapshots for the readers researchers use (the run file itself is H5MD
1.1, 2D, which h5py and pyh5md read as it is, and the ``.xdmf`` sidecar is ParaView's):

- :func:`export_xyz`: extended XYZ for OVITO and ASE, at full precision;
- :func:`export_h5md3d`: a 3D H5MD copy with units, for MDAnalysis.

Every export reads only committed records, writes to a scratch file that replaces the output
only when whole, and refuses an output that is its input or any other run file
(:func:`h5md.check_output`). NumPy and h5py only (no Taichi, no reader library): the readers
are optional, and tests/test_interop.py holds these files against them.
"""
from __future__ import annotations

import os
from typing import Any

import h5py
import numpy as np

from . import __version__
from .h5md import CREATOR, _LIBVER, _open, _read_box, _snapshots, _text, check_output

SPECIES = "X"
"""The species of every automaton in XYZ: ASE's dummy element (an unknown one is a KeyError
there), which OVITO shows as a particle type of that name."""

MDANALYSIS_UNITS = {"time": "ps", "length": "Angstrom", "velocity": "Angstrom ps-1"}
"""The units written into the MDAnalysis export: MDAnalysis reads only physical units, and
converts every other one to these; labelled so, the model's values reach it unscaled."""


def _every(every: Any) -> int:
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every = {every!r} is invalid: must be an integer >= 1")
    return int(every)


def _mass(f: h5py.File, path: str, mass: float | None) -> float:
    """The automata's mass: ``mass`` if given, else the run's ``model/slab/mass``."""
    if mass is None:
        slab = f.get("parameters/model/slab")
        if slab is None or "mass" not in slab.attrs:
            raise ValueError(f"{path} records no model/slab/mass: pass the automata's mass")
        mass = float(slab.attrs["mass"])
    if not (isinstance(mass, (int, float, np.floating)) and np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass = {mass!r} is invalid: must be a finite number > 0")
    return float(mass)


def export_xyz(h5_path: str | os.PathLike, out_path: str | os.PathLike, every: int = 1,
               mass: float | None = None) -> str:
    """Write every ``every``-th snapshot as extended XYZ; return the path.

    Per frame: N; a comment line with the box as ``Lattice`` (unit thickness in z, the slab
    in its middle plane) and ``Origin`` (its lower corner), ``pbc="F F F"``, ``Properties``,
    ``Time`` and ``Step``; then per automaton ``X x y 0 m vx vy 0 px py 0 [attached]`` at 17
    significant digits. The columns are named as the readers look for them: ``pos``;
    ``masses`` (ASE's masses; ``mass`` from the run's parameters unless given); ``velo``
    (OVITO's Velocity); ``momenta`` = m·v (ASE's, from which ``get_velocities()`` divides
    the masses back out); ``attached`` as an integer column if recorded.

    ASE's own writer (``ase.io.write``) would fit, but it prints reals as ``%16.8f``, eight
    decimals: the exported state would no longer be the run's.
    """
    every = _every(every)
    h5_path, out_path = os.fspath(h5_path), os.fspath(out_path)
    check_output(out_path, (h5_path,), "XYZ output")
    with _open(h5_path) as f:
        elements, n = _snapshots(f, h5_path)
        m = _mass(f, h5_path, mass)
        box = _read_box(f)
        lx, ly = (repr(float(x)) for x in box[1] - box[0])
        x0, y0 = (repr(float(x)) for x in box[0])
        velocity = "velocity" in elements
        props = "species:S:1:pos:R:3" + (":masses:R:1:velo:R:3:momenta:R:3" if velocity else "") \
            + (":attached:I:1" if "attached" in elements else "")
        header = f'Lattice="{lx} 0 0 0 {ly} 0 0 0 1" Origin="{x0} {y0} -0.5" pbc="F F F" Properties={props}'
        position = elements["position"]
        n_particles = position["value"].shape[1]
        real = "%.17g %.17g 0"
        fmt = f"{SPECIES} {real}" + (f" %.17g {real} {real}" if velocity else "") + \
            (" %d" if "attached" in elements else "")
        scratch = f"{out_path}.{os.getpid()}.tmp"
        try:
            with open(scratch, "w", encoding="ascii") as out:
                for k in range(0, n, every):
                    columns = [position["value"][k]]
                    if velocity:
                        v = elements["velocity"]["value"][k]
                        columns += [np.full((n_particles, 1), m), v, m * v]
                    if "attached" in elements:
                        columns.append(elements["attached"]["value"][k].reshape(n_particles, 1))
                    out.write(f"{n_particles}\n{header} Time={float(position['time'][k])!r} "
                              f"Step={int(position['step'][k])}\n")
                    np.savetxt(out, np.hstack(columns), fmt=fmt)
            os.replace(scratch, out_path)
        finally:
            if os.path.exists(scratch):
                os.remove(scratch)
    return out_path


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
    every = _every(every)
    h5_path, out_path = os.fspath(h5_path), os.fspath(out_path)
    check_output(out_path, (h5_path,), "H5MD output")
    scratch = f"{out_path}.{os.getpid()}.tmp"
    try:
        with _open(h5_path) as f, h5py.File(scratch, "w", libver=_LIBVER) as out:
            elements, n = _snapshots(f, h5_path)
            picked = np.arange(0, n, every)
            h5md = out.create_group("h5md")
            h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
            author = f["h5md/author"].attrs.get("name", b"unknown")
            h5md.create_group("author").attrs["name"] = np.bytes_(_text(author).encode())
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
