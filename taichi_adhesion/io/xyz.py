"""The XYZ export of a run file's snapshots: extended XYZ at full precision, for OVITO and ASE.

Like every export (``h5md3d``, and the XDMF of ``xdmf.write_xdmf``) it reads only committed
records, writes to a scratch file that replaces the output only when whole, and refuses an
output that is its input or any other run file (:func:`exports.check_output`). NumPy and h5py
only (no Taichi, no reader library): tests/test_interop.py holds the file against the readers.
"""
from __future__ import annotations

import os

import h5py
import numpy as np

from .exports import check_output, checked_every, snapshot_elements
from .reader import open_file, read_box

SPECIES = "X"
"""The species of every automaton in XYZ: ASE's dummy element (an unknown one is a KeyError
there), which OVITO shows as a particle type of that name."""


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
    every = checked_every(every)
    h5_path, out_path = os.fspath(h5_path), os.fspath(out_path)
    check_output(out_path, (h5_path,), "XYZ output")
    with open_file(h5_path) as f:
        elements, n = snapshot_elements(f, h5_path)
        m = _mass(f, h5_path, mass)
        box = read_box(f)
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
