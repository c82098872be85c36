"""Run files (H5MD 1.1 over HDF5 SWMR): round trip, layout, status, errors, writers killed by
SIGKILL/SIGINT (real subprocesses), XDMF and extended-XYZ exports."""
import contextlib
import math
import os
import select
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from cases import sigint_default
from taichi_adhesion.io import h5md
from taichi_adhesion.io.xyz import export_xyz
from taichi_adhesion.io.h5md import RunWriter, open_run, write_xdmf

N = 7
BOX = np.array([[-1.0, 0.0], [9.0, 4.0]])
PARAMETERS = {
    "slab": {"N": N, "rho": 1.5, "anchor": "glued", "glued": True},
    "adhesion": {"dv_crit": math.inf, "rule": None, "thresholds": [0.1, 0.2], "names": ["a", "b"]},
    "grid": [[1, 2], [3, 4]],
    "empty": {},
    "seed": 42,
}
METADATA = {"creator_version": "0.1.0", "git_commit": "abc123", "arch": "cpu", "precision": "f64",
            "threads": 2, "author": "tester"}
OBSERVABLES = {"Fx": (), "ball": (2,)}
posix_only = pytest.mark.skipif(os.name != "posix", reason="needs POSIX signals")


def make_writer(path, **kw) -> RunWriter:
    args = dict(n_particles=N, box=BOX, parameters=PARAMETERS, metadata=METADATA,
                observables=OBSERVABLES)
    return RunWriter(path, **{**args, **kw})


def positions(k: int) -> np.ndarray:
    return np.arange(2 * N, dtype=float).reshape(N, 2) + 0.25 * k


def write_records(w: RunWriter, n: int, snapshot_every: int = 0, attached: bool = False) -> None:
    for k in range(n):
        w.write_observables(10 * k, 0.5 * k, {"Fx": float(k), "ball": [k, -k]})
        if snapshot_every and k % snapshot_every == 0:
            extra = {"attached": np.arange(N) % 2 == k % 2} if attached else {}
            w.write_snapshot(10 * k, 0.5 * k, position=positions(k), velocity=-positions(k), **extra)


def check_consistent(run, n_obs=None, n_snap=None) -> None:
    """Every element of a kind has the same length, and holds what write_records wrote."""
    for kind, expected in (("observables", n_obs), ("snapshots", n_snap)):
        series = getattr(run, kind)
        lengths = {len(s.step) for s in series.values()} | {len(s.time) for s in series.values()} \
            | {len(s.value) for s in series.values()}
        assert len(lengths) == 1, (kind, lengths)
        if expected is not None:
            assert lengths == {expected}, (kind, lengths, expected)
    k = run.observables["Fx"].step // 10
    assert np.array_equal(run["Fx"], k) and np.array_equal(run.observables["Fx"].time, 0.5 * k)
    assert np.array_equal(run["ball"], np.stack([k, -k], axis=1))
    for step, x in zip(run.snapshots["position"].step, run.snapshots["position"].value):
        assert np.array_equal(x, positions(step // 10))


# ------------------------------------------------------------------------------ in process


def test_round_trip(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path, snapshot_fields=("position", "velocity", "attached")) as w:
        write_records(w, 5, snapshot_every=2, attached=True)
    run = open_run(path)
    assert (run.status, run.message, run.complete) == ("complete", "", True)
    expected = {**PARAMETERS, "adhesion": {**PARAMETERS["adhesion"], "rule": "none"}}
    assert run.parameters == expected
    assert type(run.parameters["slab"]["glued"]) is bool and type(run.parameters["seed"]) is int
    assert run.metadata == METADATA
    assert np.array_equal(run.box, BOX)
    check_consistent(run, n_obs=5, n_snap=3)
    assert run["ball"].shape == (5, 2) and run.observables["Fx"].step.dtype == np.int64
    assert np.array_equal(run.snapshots["velocity"].value[2], -positions(4))
    attached = run.snapshots["attached"].value
    assert attached.dtype == np.int8 and np.array_equal(attached[1], np.arange(N) % 2 == 0)
    with pytest.raises(KeyError, match="no observable 'Fz'.*Fx, ball"):
        run["Fz"]


def test_h5md_layout(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path) as w:
        write_records(w, 3, snapshot_every=1)
    with h5py.File(path, "r") as f:  # closed cleanly: a plain (non-SWMR) reader opens it
        assert f["h5md"].attrs["version"].tolist() == [1, 1]
        assert f["h5md"].attrs["version"].dtype.kind == "i"
        assert f["h5md/author"].attrs["name"] == b"tester"
        assert f["h5md/creator"].attrs["name"] == b"taichi_adhesion"
        assert f["h5md/creator"].attrs["version"] == b"0.1.0"
        box = f["particles/slab/box"]
        assert box.attrs["dimension"] == 2 and box.attrs["boundary"].tolist() == [b"none", b"none"]
        assert box["edges"][()].tolist() == [10.0, 4.0] and box.attrs["lo"].tolist() == [-1.0, 0.0]
        for field in ("position", "velocity"):
            element = f[f"particles/slab/{field}"]
            assert element["step"].dtype == np.int64 and element["time"].dtype == np.float64
            assert element["step"][:].tolist() == [0, 10, 20]
            value = element["value"]
            assert value.shape == (3, N, 2) and value.chunks == (1, N, 2)
            assert (value.compression, value.compression_opts) == ("gzip", 4)
        assert f["observables/ball/value"].shape == (3, 2)
        assert f["observables/Fx/time"][:].tolist() == [0.0, 0.5, 1.0]
        assert f["parameters/adhesion"].attrs["rule"] == "none"


def test_status_lifecycle(tmp_path):
    path = tmp_path / "run.h5"
    w = make_writer(path)
    live = open_run(path)  # an SWMR reader sees the file while it is written
    assert (live.status, live.complete, len(live.observables["Fx"])) == ("running", False, 0)
    write_records(w, 2)
    assert len(open_run(path).observables["Fx"]) == 2
    with pytest.raises(ValueError, match="status = 'done' is invalid"):
        w.set_status("done")
    w.set_status("complete", "all steps done")
    assert w.status == "complete"
    w.close()
    w.close()
    run = open_run(path)
    assert (run.status, run.message, run.complete) == ("complete", "all steps done", True)
    with pytest.raises(ValueError, match="is closed"):
        write_records(w, 1)


@pytest.mark.parametrize("error,status,message", [
    (None, "complete", ""),
    (RuntimeError("boom"), "failed", "RuntimeError: boom"),
    (KeyboardInterrupt(), "interrupted", "KeyboardInterrupt"),
])
def test_context_manager_sets_the_final_status(tmp_path, error, status, message):
    """The status follows how the block ended, and the exception goes on out of it (the
    writer records it, never swallows it)."""
    path = tmp_path / "run.h5"
    raised = (contextlib.nullcontext() if error is None
              else pytest.raises(type(error), match="^boom$" if str(error) else "^$"))
    with raised as info:
        with make_writer(path) as w:
            write_records(w, 1)
            if error is not None:
                raise error
    if error is not None:
        assert info.value is error
    run = open_run(path)
    assert (run.status, run.message) == (status, message)


def test_context_manager_keeps_a_status_already_set(tmp_path):
    path = tmp_path / "run.h5"
    with pytest.raises(ValueError, match="later"), make_writer(path) as w:
        w.set_status("failed", "grid escape at step 7")
        raise ValueError("later")
    assert (open_run(path).status, open_run(path).message) == ("failed", "grid escape at step 7")


def test_bad_records_raise_and_write_nothing(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path) as w:
        with pytest.raises(ValueError, match="unknown observable.*'Fz'"):
            w.write_observables(0, 0.0, {"Fx": 1.0, "ball": [0, 0], "Fz": 2.0})
        with pytest.raises(ValueError, match="missing observable.*'ball'"):
            w.write_observables(0, 0.0, {"Fx": 1.0})
        with pytest.raises(ValueError, match="observable 'ball' has shape \\(3,\\), expected \\(2,\\)"):
            w.write_observables(0, 0.0, {"Fx": 1.0, "ball": [0, 0, 0]})
        with pytest.raises(ValueError, match="observable 'Fx' = 'x' is not numeric"):
            w.write_observables(0, 0.0, {"Fx": "x", "ball": [0, 0]})
        with pytest.raises(ValueError, match="unknown snapshot field.*'force'"):
            w.write_snapshot(0, 0.0, position=positions(0), velocity=positions(0), force=positions(0))
        with pytest.raises(ValueError, match="snapshot field 'velocity' has shape \\(7, 3\\)"):
            w.write_snapshot(0, 0.0, position=positions(0), velocity=np.zeros((N, 3)))
        with pytest.raises(TypeError):
            w.write_observables(1.5, 0.0, {"Fx": 1.0, "ball": [0, 0]})
        write_records(w, 2, snapshot_every=1)
    check_consistent(open_run(path), n_obs=2, n_snap=2)


@pytest.mark.parametrize("kw,match", [
    ({"parameters": {"ball": {"R": object()}}}, "parameters/ball/R = <object.*cannot be stored"),
    ({"parameters": {"mixed": [1, "a"]}}, "parameters/mixed = \\[1, 'a'\\] cannot be stored"),
    ({"parameters": {"ragged": [[1], [2, 3]]}}, "parameters/ragged .*cannot be stored"),
    ({"parameters": {"a/b": 1}}, "key name 'a/b' is invalid"),
    ({"metadata": {"git_commit": "abc"}}, "metadata has no 'creator_version'"),
    ({"observables": {"Fx": (0,)}}, "observable 'Fx': shape \\(0,\\) is invalid"),
    ({"box": [[0, 0], [0, 1]]}, "box = .* is invalid"),
    ({"n_particles": 0}, "n_particles = 0 is invalid"),
    ({"compression": "zstd"}, "compression = 'zstd' is invalid"),
    ({"snapshot_fields": ("position", "position")}, "has duplicates"),
])
def test_bad_writer_arguments_raise_before_creating_the_file(tmp_path, kw, match):
    path = tmp_path / "run.h5"
    with pytest.raises(ValueError, match=match):
        make_writer(path, **kw)
    assert not path.exists()


def test_open_run_rejects_what_is_not_a_run(tmp_path):
    with pytest.raises(FileNotFoundError):
        open_run(tmp_path / "missing.h5")
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5")
    with pytest.raises(ValueError, match="notes.h5 is not a taichi_adhesion run file"):
        open_run(text)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w", libver="latest") as f:
        f.create_group("h5md/creator").attrs["name"] = b"someone_else"
    with pytest.raises(ValueError, match="other.h5 is not a taichi_adhesion run file"):
        open_run(other)


def test_uncompressed_snapshots(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path, compression=None, snapshot_fields=("position",)) as w:
        w.write_snapshot(0, 0.0, position=positions(0))
    with h5py.File(path, "r") as f:
        assert f["particles/slab/position/value"].compression is None
    assert list(open_run(path).snapshots) == ["position"]


def test_every_extensible_dataset_caches_two_of_its_chunks(tmp_path):
    """The writer appends records and never reads them back: each extensible dataset's chunk
    cache holds the chunk being filled and the one before, 2 × its chunk's bytes, not HDF5's
    default 1 MiB, with which the process grew with its file (docs/soak.md). Read from each
    dataset's access property list in the writer's own handle (a reader's has its own)."""
    with make_writer(tmp_path / "run.h5", contact=np.arange(3)) as w:
        write_records(w, 3, snapshot_every=1)
        grown = []
        w._file.visititems(lambda name, obj: grown.append((name, obj)) if isinstance(
            obj, h5py.Dataset) and obj.maxshape[:1] == (None,) else None)
        caches = {name: (ds.id.get_access_plist().get_chunk_cache()[1],
                         2 * math.prod(ds.chunks) * ds.dtype.itemsize) for name, ds in grown}
    assert {"observables/Fx/value", "observables/ball/value", "observables/Fx/time",
            "particles/slab/position/value", "taichi_adhesion/contact/position/value"} <= set(caches)
    assert {name: c for name, c in caches.items() if c[0] != c[1]} == {}


# ------------------------------------------------------------------------------ killed writers

WRITER = r'''
import os, signal, sys, time
import h5py
import numpy as np

from taichi_adhesion.io import h5md, writer
assert "taichi" not in sys.modules, "h5md imported taichi"
path, mode = sys.argv[1], sys.argv[2]
N = %(N)d


def positions(k):
    return np.arange(2 * N, dtype=float).reshape(N, 2) + 0.25 * k


def kill_at(owner, name, call, after):
    """SIGKILL this process at the call-th call of owner.name (before it runs, or after)."""
    original, calls = getattr(owner, name), [0]

    def patched(*args, **kw):
        calls[0] += 1
        if calls[0] == call and not after:
            os.kill(os.getpid(), signal.SIGKILL)
        result = original(*args, **kw)
        if calls[0] == call and after:
            os.kill(os.getpid(), signal.SIGKILL)
        return result

    setattr(owner, name, patched)


with h5md.RunWriter(path, n_particles=N, box=[[-1.0, 0.0], [9.0, 4.0]], parameters={"N": N},
                    metadata={"creator_version": "test"}, observables={"Fx": (), "ball": (2,)},
                    contact=[1, 3] if mode == "loop" else None) as w:
    for k in range(10 ** 6):
        if mode != "loop" and k == 3:  # e.g. "write:2" or "flush:1": die inside record 3
            what, call = mode.split(":")
            if what == "write":
                kill_at(writer._Column, "write", int(call), after=False)
            else:
                kill_at(h5py.File, "flush", int(call), after=True)
        w.write_observables(10 * k, 0.5 * k, {"Fx": float(k), "ball": [k, -k]})
        if mode == "loop" and k %% 2 == 0:
            w.write_snapshot(10 * k, 0.5 * k, position=positions(k), velocity=-positions(k))
        if mode == "loop":
            w.write_contact(10 * k, 0.5 * k, position=positions(k)[[1, 3]], velocity=-positions(k)[[1, 3]],
                            attached=np.array([k %% 2, 1], np.int8), ball=[k, 2.0])
        if k == 5:
            print("READY", flush=True)
        time.sleep(0.002)
''' % {"N": N}


def start_writer(tmp_path, mode: str) -> tuple[subprocess.Popen, str]:
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    path = str(tmp_path / "run.h5")
    proc = subprocess.Popen([sys.executable, str(script), path, mode],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=sigint_default)
    return proc, path


def wait_ready(proc: subprocess.Popen) -> None:
    readable, _, _ = select.select([proc.stdout], [], [], 30)
    line = proc.stdout.readline() if readable else ""
    if line.strip() != "READY":
        proc.kill()
        pytest.fail(f"writer did not get ready: {line!r} {proc.communicate()[1]}")


def test_module_imports_without_taichi(tmp_path):
    """What plotting code imports to read run files (``io.h5md``, ``open_run`` of the package)
    loads no Taichi and nothing of the package but its ``io`` modules."""
    code = ("import sys\n"
            "from taichi_adhesion.io.h5md import Run, open_run, read_checkpoint\n"
            "from taichi_adhesion import open_run\n"
            "print(' '.join(sorted(k for k in sys.modules if k.startswith('taichi'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    loaded = out.stdout.split()
    assert "taichi_adhesion.io.reader" in loaded, loaded
    assert all(k in ("taichi_adhesion", "taichi_adhesion.io") or k.startswith("taichi_adhesion.io.")
               for k in loaded), loaded


@posix_only
@pytest.mark.parametrize("delay", [0.0, 0.013, 0.041])
def test_sigkill_leaves_a_readable_run(tmp_path, delay):
    proc, path = start_writer(tmp_path, "loop")
    wait_ready(proc)
    live = open_run(path)  # read while the writer runs
    assert live.status == "running" and len(live.observables["Fx"]) >= 6
    time.sleep(delay)
    proc.kill()  # SIGKILL: no cleanup at all
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    run = open_run(path)
    assert (run.status, run.complete) == ("running", False)
    assert run.parameters == {"N": N} and run.metadata == {"creator_version": "test"}
    check_consistent(run)
    assert len(run.observables["Fx"]) >= len(live.observables["Fx"])
    assert len(run.snapshots["position"]) >= 3


@posix_only
def test_sigint_marks_the_run_interrupted(tmp_path):
    proc, path = start_writer(tmp_path, "loop")
    wait_ready(proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert "KeyboardInterrupt" in err
    run = open_run(path)
    assert (run.status, run.message, run.complete) == ("interrupted", "KeyboardInterrupt", False)
    check_consistent(run)
    assert len(run.observables["Fx"]) >= 6
    with h5py.File(path, "r"):  # closed cleanly: plain HDF5 readers (ParaView, OVITO) open it
        pass


@posix_only
@pytest.mark.parametrize("mode,records", [
    ("write:1", 3),  # before anything of record 3 is written
    ("write:3", 3),  # values of record 3 written, its time and step not
    ("flush:1", 3),  # record 3 on disk, its counter not yet
    ("flush:2", 4),  # record 3 committed
])
def test_sigkill_inside_a_record(tmp_path, mode, records):
    proc, path = start_writer(tmp_path, mode)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL, err
    run = open_run(path)
    check_consistent(run, n_obs=records, n_snap=0)
    assert run.observables["Fx"].step.tolist() == [10 * k for k in range(records)]


# ------------------------------------------------------------------------------ exports


def test_xdmf_references_existing_datasets(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path, snapshot_fields=("position", "velocity", "attached")) as w:
        write_records(w, 5, snapshot_every=2, attached=True)
    xdmf = write_xdmf(path)
    assert xdmf == str(tmp_path / "run.xdmf")
    root = ET.parse(xdmf).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    collection = root.find("Domain/Grid")
    assert (collection.get("GridType"), collection.get("CollectionType")) == ("Collection", "Temporal")
    grids = collection.findall("Grid")
    run = open_run(path)
    assert [float(g.find("Time").get("Value")) for g in grids] == run.snapshots["position"].time.tolist()
    with h5py.File(path, "r") as f:
        for k, grid in enumerate(grids):
            topology = grid.find("Topology")
            assert (topology.get("TopologyType"), topology.get("NumberOfElements")) == ("Polyvertex", str(N))
            assert grid.find("Geometry").get("GeometryType") == "XY"
            names = [a.get("Name") for a in grid.findall("Attribute")]
            assert sorted(names) == ["attached", "velocity_x", "velocity_y"]
            items = [("position", None, grid.find("Geometry/DataItem"))]
            items += [(a.get("Name"), a.get("Name")[-1:], a.find("DataItem")) for a in grid.findall("Attribute")]
            for name, axis, slab in items:
                selection, data = slab.findall("DataItem")
                assert slab.get("ItemType") == "HyperSlab"
                file, dataset = data.text.split(":", 1)
                assert (tmp_path / file).exists()
                shape = tuple(map(int, data.get("Dimensions").split()))
                assert f[dataset].shape == shape
                assert int(data.get("Precision")) == f[dataset].dtype.itemsize
                start, stride, count = np.array(selection.text.split(), dtype=int).reshape(3, -1)
                assert tuple(count) == tuple(map(int, slab.get("Dimensions").split()))
                picked = f[dataset][tuple(slice(a, a + s * c, s) for a, s, c in zip(start, stride, count))]
                field = "velocity" if name.startswith("velocity") else name
                expected = run.snapshots[field].value[k]
                if axis in ("x", "y") and field == "velocity":
                    expected = expected[:, "xy".index(axis)]
                assert np.array_equal(picked.reshape(expected.shape), expected)


def test_xyz_export_parses_back(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path) as w:
        write_records(w, 5, snapshot_every=1)
    with pytest.raises(ValueError, match="records no model/slab/mass"):
        export_xyz(path, tmp_path / "run.xyz")
    out = export_xyz(path, tmp_path / "run.xyz", every=2, mass=0.5)
    lines = Path(out).read_text().splitlines()
    assert len(lines) == 3 * (N + 2)
    run = open_run(path)
    for frame, k in enumerate((0, 2, 4)):
        block = lines[frame * (N + 2):(frame + 1) * (N + 2)]
        assert block[0] == str(N)
        assert 'Lattice="10.0 0 0 0 4.0 0 0 0 1"' in block[1] and 'Origin="-1.0 0.0 -0.5"' in block[1]
        assert "Properties=species:S:1:pos:R:3:masses:R:1:velo:R:3:momenta:R:3 " in block[1]
        assert f"Time={float(run.snapshots['position'].time[k])!r} Step={10 * k}" in block[1]
        rows = [line.split() for line in block[2:]]
        assert all(len(r) == 11 and r[0] == "X" and r[3] == r[7] == r[10] == "0" for r in rows)
        table = np.array([[float(x) for x in r[1:]] for r in rows])
        # 17 significant digits: the values parse back bitwise
        np.testing.assert_array_equal(table[:, :2], run.snapshots["position"].value[k])
        np.testing.assert_array_equal(table[:, 3], 0.5)
        np.testing.assert_array_equal(table[:, 4:6], run.snapshots["velocity"].value[k])
        np.testing.assert_array_equal(table[:, 7:9], 0.5 * run.snapshots["velocity"].value[k])
    with pytest.raises(ValueError, match="every = 0 is invalid"):
        export_xyz(path, tmp_path / "x.xyz", every=0, mass=0.5)
    with pytest.raises(ValueError, match="mass = -1.0 is invalid"):
        export_xyz(path, tmp_path / "x.xyz", mass=-1.0)


def test_checkpoint_round_trip_and_errors(tmp_path):
    path = tmp_path / "ck.h5"
    template = {"x": np.zeros((N, 2), np.float32), "count": np.zeros(N, np.int32)}
    with make_writer(path, checkpoint=template) as w:
        assert open_run(path).checkpoint_step is None and h5md.read_checkpoint(path) is None
        for step in (10, 20, 30):  # three writes: the slots alternate
            w.write_checkpoint(step, {"x": positions(step), "count": np.arange(N) + step})
        with pytest.raises(ValueError, match="missing checkpoint array.*'count'"):
            w.write_checkpoint(40, {"x": positions(40)})
    step, arrays = h5md.read_checkpoint(path)
    assert step == 30 and open_run(path).checkpoint_step == 30
    assert arrays["x"].dtype == np.float32 and arrays["count"].dtype == np.int32
    np.testing.assert_array_equal(arrays["x"], positions(30).astype(np.float32))
    np.testing.assert_array_equal(arrays["count"], np.arange(N) + 30)
    with make_writer(tmp_path / "none.h5") as w, pytest.raises(ValueError, match="without a checkpoint"):
        w.write_checkpoint(0, {})


def test_append_history_copies_the_records_up_to_a_step(tmp_path):
    with make_writer(tmp_path / "a.h5") as w:
        write_records(w, 9, snapshot_every=2)
    old = open_run(tmp_path / "a.h5")
    with make_writer(tmp_path / "b.h5") as w:
        w.append_history(old, 50)  # steps 0, 10, ..., 50; snapshots at 0, 20, 40
        w.write_observables(60, 3.0, {"Fx": -1.0, "ball": [0, 0]})
    new = open_run(tmp_path / "b.h5")
    assert list(new.observables["Fx"].step) == [0, 10, 20, 30, 40, 50, 60]
    np.testing.assert_array_equal(new["ball"][:6], old["ball"][:6])
    assert list(new.snapshots["position"].step) == [0, 20, 40]
    np.testing.assert_array_equal(new.snapshots["velocity"].value, old.snapshots["velocity"].value[:3])
    with make_writer(tmp_path / "c.h5", observables={"Fx": ()}) as w, \
            pytest.raises(ValueError, match="history has observables 'Fx', 'ball'"):
        w.append_history(old, 50)


def test_contact_map_round_trip_history_and_errors(tmp_path):
    """The contact map: its automata and records read back, an H5MD observables subgroup
    sharing one step and time; copied by append_history; bad automata and a record without a
    map refused."""
    automata = np.array([2, 5, 6])

    def record(w, k):
        w.write_contact(10 * k, 0.5 * k, position=positions(k)[automata], velocity=-positions(k)[automata],
                        attached=np.array([1, 0, k % 2], np.int8), ball=[0.1 * k, 3.0])

    with make_writer(tmp_path / "a.h5", contact=automata) as w:
        write_records(w, 4)
        for k in range(6):
            record(w, k)
    run = open_run(tmp_path / "a.h5")
    np.testing.assert_array_equal(run.contact_automata, automata)
    assert set(run.contact) == {"position", "velocity", "attached", "ball"}
    assert list(run.contact["ball"].step) == [0, 10, 20, 30, 40, 50]
    np.testing.assert_array_equal(run.contact["velocity"].value[4], -positions(4)[automata])
    assert run.contact["attached"].value.dtype == np.int8 and "contact" not in run.observables
    with h5py.File(tmp_path / "a.h5", "r") as f:
        addr = {h5py.h5o.get_info(f[f"taichi_adhesion/contact/{n}/step"].id).addr for n in run.contact}
        assert len(addr) == 1  # one step dataset, hard-linked
    with make_writer(tmp_path / "b.h5", contact=automata) as w:
        w.append_history(run, 30)
        record(w, 7)
    assert list(open_run(tmp_path / "b.h5").contact["ball"].step) == [0, 10, 20, 30, 70]
    with make_writer(tmp_path / "c.h5") as w, pytest.raises(ValueError, match="has contact map; this file declares none"):
        w.append_history(run, 30)
    with make_writer(tmp_path / "d.h5") as w, pytest.raises(ValueError, match="without a contact map"):
        record(w, 0)
    assert open_run(tmp_path / "d.h5").contact == {}
    rng = np.random.default_rng(0)  # incompressible records
    with RunWriter(tmp_path / "f.h5", n_particles=300, box=BOX, parameters={}, metadata=METADATA,
                   observables={"Fx": ()}, contact=np.arange(300)) as w:
        for k in range(400):  # 400 records of 300 automata: 4 MB of data
            w.write_contact(k, 0.1 * k, position=rng.normal(size=(300, 2)), velocity=rng.normal(size=(300, 2)),
                            attached=rng.integers(0, 2, 300).astype(np.int8), ball=[k, 0.0])
    data = 400 * 300 * (16 + 16 + 1)
    assert os.path.getsize(tmp_path / "f.h5") < 1.5 * data  # the records written in place
    for bad in ([], [1, 1], [0, N], [0.5]):
        with pytest.raises(ValueError, match=r"contact = .* is invalid: must be distinct automaton indices"):
            make_writer(tmp_path / "e.h5", contact=bad)


def test_failure_diagnosis_is_stored_as_json(tmp_path):
    with make_writer(tmp_path / "d.h5") as w:
        w.set_status("failed", "it blew up", {"kind": "energy", "step": 120, "dt": 0.07})
    run = open_run(tmp_path / "d.h5")
    assert run.status == "failed" and run.diagnosis == {"kind": "energy", "step": 120, "dt": 0.07}


def test_sidecar_is_kept_from_the_first_snapshot_on(tmp_path):
    path, xdmf = tmp_path / "live.h5", tmp_path / "live.xdmf"
    w = make_writer(path, xdmf=xdmf)
    assert not xdmf.exists()
    for k in range(3):
        w.write_snapshot(10 * k, 0.5 * k, position=positions(k), velocity=-positions(k))
        grids = ET.parse(xdmf).getroot().findall("Domain/Grid/Grid")
        assert [float(g.find("Time").get("Value")) for g in grids] == [0.5 * j for j in range(k + 1)]
        dims = grids[0].find("Geometry/DataItem/DataItem[2]").get("Dimensions")
        assert dims == f"{k + 1} {N} 2"  # the dataset as committed now
    w.set_status("complete")
    w.close()
    with open(xdmf) as f:
        live = f.read()
    assert write_xdmf(path) == str(xdmf) and open(xdmf).read() == live  # the export writes the same
    with pytest.raises(ValueError, match="is the run file"):
        make_writer(tmp_path / "x.h5", xdmf=tmp_path / "x.h5")
    with pytest.raises(ValueError, match="is the run file"):
        write_xdmf(path, tmp_path / "live.h5")
    with make_writer(tmp_path / "other.h5"):
        pass
    with pytest.raises(ValueError, match="is an existing run file"):
        write_xdmf(path, tmp_path / "other.h5")


def test_writer_refuses_an_existing_file(tmp_path):
    path = tmp_path / "run.h5"
    with make_writer(path) as w:
        write_records(w, 2)
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match="overwrite=True"):
        make_writer(path)
    assert path.read_bytes() == before
    with make_writer(path, overwrite=True) as w:
        write_records(w, 1)
    assert len(open_run(path).observables["Fx"]) == 1


@posix_only
def test_repair_of_a_killed_writer(tmp_path):
    """Refused while the writer lives; after SIGKILL the file opens in plain h5py with every
    committed record (hard links kept), and a second repair leaves it as it is."""
    proc, path = start_writer(tmp_path, "loop")
    wait_ready(proc)
    with pytest.raises(ValueError, match=f"still being written by process {proc.pid}"):
        h5md.repair(path)
    proc.kill()
    proc.communicate(timeout=30)
    killed = open_run(path)
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(path, "r")
    assert "repaired" in h5md.repair(path)
    with h5py.File(path, "r") as f:
        for kind, series in (("observables", killed.observables), ("particles/slab", killed.snapshots)):
            for name, s in series.items():
                for part in ("step", "time", "value"):
                    np.testing.assert_array_equal(f[f"{kind}/{name}/{part}"][()], getattr(s, part))
        addr = [h5py.h5o.get_info(f[f"observables/{n}/time"].id).addr for n in ("Fx", "ball")]
        assert addr[0] == addr[1]  # still one time dataset, hard-linked
        contact = f["taichi_adhesion/contact"]
        assert {len(contact[f"{n}/{part}"]) for n in killed.contact for part in ("step", "time", "value")} \
            == {len(killed.contact["ball"])}  # the contact map cut to its committed records
    run = open_run(path)
    assert run.status == "interrupted" and "taichi-adhesion run --resume" in run.message
    check_consistent(run)
    k = run.contact["ball"].step // 10
    assert len(k) >= 5 and np.array_equal(k, np.arange(len(k)))
    np.testing.assert_array_equal(run.contact["position"].value, [positions(i)[[1, 3]] for i in k])
    np.testing.assert_array_equal(run.contact["ball"].value[:, 0], k)
    assert "left as it is" in h5md.repair(path)
