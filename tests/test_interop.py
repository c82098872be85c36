"""The run files and their exports opened by the readers researchers use, as a user would open
them (no patching), against ``open_run``: h5py and pyh5md read the run file bitwise, VTK's XDMF
reader (ParaView's) the sidecar bitwise with its times, OVITO and ASE the extended XYZ within
1e-12, MDAnalysis the 3D H5MD export with its times (positions within 1e-6: it reads float32).

Needs the ``interop`` extra (``pip install -e '.[interop]'``) and runs with ``pytest -m
interop``; a reader is skipped only where the extra leaves it out (no wheel for the platform),
and a reader missing elsewhere fails the test.
"""
from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import warnings

import h5py
import numpy as np
import pytest

from taichi_adhesion.io.h5md3d import export_h5md3d
from taichi_adhesion.io.xyz import export_xyz
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.presets import preset
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.scene import Phase, paper

pytestmark = pytest.mark.interop

DISTRIBUTIONS = {"ovito": "ovito", "ase": "ase", "MDAnalysis": "MDAnalysis", "vtk": "vtk", "pyh5md": "pyh5md"}
PARAMS = preset("paper").replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
# Three phases of 0.4 (20 steps each at dt = 0.02); a snapshot every 7 steps, which divides no
# phase: the final state (step 60) is a snapshot of its own; times such as 35 * 0.02 =
# 0.7000000000000001 must come out as step * dt. A contact map every 3 steps: the readers
# must open a file that has one, and the pull's spring drive observables.
SCENE = dataclasses.replace(paper(25.0), snapshot_every=7, record_every=5, contact_every=3, phases=(
    Phase("relax", 0.4), Phase("load", 0.4, "load"),
    Phase("pull", 0.4, "pull", vx=1.0, drive="spring", k_drive=5.0)))
STEPS = [0, 7, 14, 21, 28, 35, 42, 49, 56, 60]


def reader(module: str):
    """Import a reader of the interop extra; skip where the extra does not install it here (no
    wheel for this platform), fail where it should be installed and is not."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        dist = DISTRIBUTIONS[module]
        if not _in_extra_here(dist):
            pytest.skip(f"{dist} has no wheel for this platform (the interop extra leaves it out here)")
        pytest.fail(f"{dist} is not installed ({e}): pip install -e '.[interop]'")


def _in_extra_here(dist: str) -> bool:
    """Whether the interop extra installs ``dist`` on this platform (its environment marker)."""
    from packaging.requirements import Requirement

    for text in importlib.metadata.requires("taichi_adhesion") or []:
        req = Requirement(text)
        if req.name.lower() == dist.lower() and req.marker is not None \
                and req.marker.evaluate({"extra": "interop"}):
            return True
    return False


def assert_close(a, b, rtol: float, what: str) -> None:
    """max |a - b| <= rtol * max |b| (relative to the field's scale, as ``cases.relative_error``)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    scale = np.abs(b).max()
    assert np.abs(a - b).max() <= rtol * scale, (what, np.abs(a - b).max(), scale)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("interop")
    h5 = d / "run.h5"
    run(h5, PARAMS, SCENE, progress=False)
    return {"h5": h5, "xdmf": d / "run.xdmf", "xyz": export_xyz(h5, d / "run.xyz"),
            "h5md": export_h5md3d(h5, d / "run.h5md"), "run": open_run(h5)}


def test_the_run_stores_computed_times_and_its_final_state(files):
    snap = files["run"].snapshots["position"]
    assert snap.step.tolist() == STEPS
    assert snap.time.tolist() == [float(np.float64(s) * np.float64(0.02)) for s in STEPS]
    assert snap.time[5] == 0.7000000000000001
    fx = files["run"].observables["Fx"]
    assert fx.time.tolist() == [float(np.float64(s) * np.float64(0.02)) for s in fx.step]


def test_h5py_and_pyh5md_read_the_run_file_bitwise(files):
    pyh5md = reader("pyh5md")
    run = files["run"]
    with h5py.File(files["h5"], "r") as f:  # a plain reader: the file is closed and clean
        for name, series in run.snapshots.items():
            for part in ("step", "time", "value"):
                np.testing.assert_array_equal(f[f"particles/slab/{name}/{part}"][()], getattr(series, part))
        assert f["particles/slab/position/time"].attrs["unit"] == b"1"
        assert f["h5md/modules/units"].attrs["system"] == b"reduced"
    with pyh5md.File(str(files["h5"]), "r") as f:
        slab = f.particles_group("slab")
        for name in ("position", "velocity", "attached"):
            element = pyh5md.element(slab, name)
            np.testing.assert_array_equal(element.value[()], run.snapshots[name].value)
            np.testing.assert_array_equal(element.time[()], run.snapshots[name].time)
            np.testing.assert_array_equal(element.step[()], run.snapshots[name].step)
        for name in ("Fx", "drive_stage", "drive_extension"):
            element = pyh5md.element(f["observables"], name)
            np.testing.assert_array_equal(element.value[()], run[name])
            np.testing.assert_array_equal(element.time[()], run.observables[name].time)


def test_vtk_reads_the_xdmf_sidecar_bitwise_with_its_times(files):
    """VTK's vtkXdmfReader, ParaView's XDMF reader (the VTK wheel has the XDMF 2 library)."""
    reader("vtk")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader

    run = files["run"]
    r = vtkXdmfReader()
    r.SetFileName(str(files["xdmf"]))
    r.UpdateInformation()
    times = r.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    assert list(times) == run.snapshots["position"].time.tolist()
    for k, t in enumerate(times):
        r.UpdateTimeStep(t)
        grid = r.GetOutputDataObject(0)
        points = vtk_to_numpy(grid.GetPoints().GetData())
        np.testing.assert_array_equal(points[:, :2], run.snapshots["position"].value[k])
        assert not points[:, 2].any()
        data = grid.GetPointData()
        for axis in (0, 1):
            got = vtk_to_numpy(data.GetArray(f"velocity_{'xy'[axis]}"))
            np.testing.assert_array_equal(got.ravel(), run.snapshots["velocity"].value[k][:, axis])
        np.testing.assert_array_equal(vtk_to_numpy(data.GetArray("attached")).ravel(),
                                      run.snapshots["attached"].value[k])


def test_ovito_reads_the_xyz_with_times_positions_and_velocities(files):
    io = reader("ovito") and importlib.import_module("ovito.io")
    run = files["run"]
    pipeline = io.import_file(str(files["xyz"]))
    assert pipeline.source.num_frames == len(STEPS)
    lo, hi = run.box
    for k in range(len(STEPS)):
        data = pipeline.compute(k)
        assert data.attributes["Time"] == run.snapshots["position"].time[k]
        assert data.attributes["Step"] == STEPS[k]
        x = np.asarray(data.particles.positions)
        assert_close(x[:, :2], run.snapshots["position"].value[k], 1e-12, "OVITO positions")
        assert_close(np.asarray(data.particles.velocities)[:, :2], run.snapshots["velocity"].value[k],
                     1e-12, "OVITO velocities")
        np.testing.assert_array_equal(np.asarray(data.particles["attached"]), run.snapshots["attached"].value[k])
        cell = np.asarray(data.cell[...])
        np.testing.assert_array_equal(cell[:2, 3], lo)  # the cell's origin: the box's lower corner
        np.testing.assert_array_equal(np.diag(cell[:2, :2]), hi - lo)
        assert (x[:, :2] >= lo).all() and (x[:, :2] <= hi).all()  # no automaton outside it
        assert np.all(cell[2, 3] <= x[:, 2]) and np.all(x[:, 2] <= cell[2, 3] + cell[2, 2])


def test_ase_reads_the_xyz_with_masses_velocities_and_times(files):
    io = reader("ase") and importlib.import_module("ase.io")
    run = files["run"]
    frames = io.read(str(files["xyz"]), index=":")
    assert len(frames) == len(STEPS)
    lo, hi = run.box
    for k, atoms in enumerate(frames):
        assert set(atoms.get_chemical_symbols()) == {"X"} and not atoms.pbc.any()
        np.testing.assert_array_equal(atoms.get_masses(), PARAMS.slab.mass)
        assert_close(atoms.positions[:, :2], run.snapshots["position"].value[k], 1e-12, "ASE positions")
        assert_close(atoms.get_velocities()[:, :2], run.snapshots["velocity"].value[k], 1e-12, "ASE velocities")
        assert atoms.info["Time"] == run.snapshots["position"].time[k] and atoms.info["Step"] == STEPS[k]
        np.testing.assert_array_equal(atoms.cell.lengths()[:2], hi - lo)
        np.testing.assert_array_equal(atoms.info["Origin"][:2], lo)


def test_mdanalysis_reads_the_h5md_export_with_its_times(files):
    mda = reader("MDAnalysis")
    run = files["run"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis warns that the file has no topology
        u = mda.Universe(str(files["h5md"]))
    assert u.trajectory.n_frames == len(STEPS) and len(u.atoms) == 240
    times = []
    for ts in u.trajectory:
        k = ts.frame
        times.append(ts.time)
        assert ts.data["step"] == STEPS[k]
        assert ts.dimensions is None  # non-periodic: no cell to wrap distances in
        assert_close(ts.positions[:, :2], run.snapshots["position"].value[k], 1e-6, "MDAnalysis positions")
        assert not ts.positions[:, 2].any()
        assert_close(ts.velocities[:, :2], run.snapshots["velocity"].value[k], 1e-6, "MDAnalysis velocities")
    assert times == run.snapshots["position"].time.tolist()
