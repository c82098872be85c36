"""The XDMF 3 sidecar of a run file, for ParaView: :func:`write_xdmf` (the export) and
:class:`Sidecar` (the text, which the writer also keeps up to date during a run, rewritten
after every snapshot), :func:`sidecar_path` (where it goes). NumPy and h5py only."""
from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from .exports import check_output, snapshot_elements
from .reader import abandoned, open_file


def write_xdmf(h5_path: str | os.PathLike, xdmf_path: str | os.PathLike | None = None) -> str:
    """Write an XDMF 3 file describing the snapshots for ParaView; return its path.

    A temporal collection of Polyvertex grids, one per committed snapshot, reading hyperslabs
    of the run file (referenced relative to the XDMF file). Two-component fields become
    ``<name>_x`` and ``<name>_y`` scalars (ParaView wants three-component vectors), (N,) fields
    one scalar. ParaView opens files as a plain (not SWMR) HDF5 reader: a run still being
    written, or whose writer was killed, opens there after ``repair`` (io/repair.py).
    ``xdmf_path`` may not be the run file or any other run file (ValueError). The sidecar of a
    file that this process's writer abandoned after a refused write is left as that writer
    kept it.
    """
    h5_path = os.fspath(h5_path)
    xdmf_path = os.fspath(xdmf_path) if xdmf_path is not None else sidecar_path(h5_path)
    check_output(xdmf_path, (h5_path,), "XDMF file")
    if abandoned(h5_path) and os.path.exists(xdmf_path):
        return xdmf_path  # its writer kept it up to date to the last snapshot it committed
    with open_file(h5_path) as f:
        elements, n = snapshot_elements(f, h5_path)
        position = elements["position"]
        sidecar = Sidecar(xdmf_path, h5_path, h5_path)
        sidecar.declare(f["particles/slab"], tuple(elements))
        sidecar.add(list(zip(position["step"][:n].tolist(), position["time"][:n].tolist())))
    return xdmf_path


def sidecar_path(h5_path: str | os.PathLike) -> str:
    """Where the ParaView sidecar of a run file goes: beside it, suffix .xdmf."""
    path = Path(h5_path)
    return str(path.with_suffix(".xdmf") if path.suffix != ".xdmf" else path.with_name(path.name + ".xdmf"))


class Sidecar:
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
