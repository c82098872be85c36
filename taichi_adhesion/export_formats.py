"""Moved: the XYZ export to :mod:`taichi_adhesion.io.xyz`, the 3D H5MD export to
:mod:`taichi_adhesion.io.h5md3d`; this name stays for imports written before."""
from .io.h5md3d import MDANALYSIS_UNITS, export_h5md3d
from .io.xyz import SPECIES, export_xyz

__all__ = ["MDANALYSIS_UNITS", "SPECIES", "export_h5md3d", "export_xyz"]
