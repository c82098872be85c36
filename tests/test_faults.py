"""The faults a long study meets (issue 36, item 4), each a one-line error and an exit status,
losing nothing already committed: a full disk (the process's file-size limit, SIGXFSZ ignored,
so that writes fail with EFBIG as on a full disk), a damaged checkpoint slot, a reader opening
the file in a loop while it is written (SWMR), a study point whose file cannot be written."""
import errno
import hashlib
import os
import resource
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

from cases import STUDY_SCENE
from clirun import cli
from taichi_adhesion.io.h5md import RunWriter, open_run, read_checkpoint

SMALL = ["--preset", "paper", "--set", "slab.columns=30", "--set", "slab.rows=8", "--set", "ball.R=8.0",
         "--threads", "1", "--quiet"]
RUN = ["run", "--load", "25", "--t-end", "14", "--checkpoint-every", "40", *SMALL]  # 700 steps
PROG = "taichi-adhesion:"


@pytest.fixture(scope="module")
def reference(env, tmp_path_factory):
    """The uninterrupted run (it also fills the module's slab and kernel caches, so that the
    limited runs below write only their run files)."""
    out = tmp_path_factory.mktemp("ref") / "ref.h5"
    res = cli(env, *RUN, "--out", str(out))
    assert res.returncode == 0, res.stderr
    return open_run(out)


def limited(env, limit: int | None, *args: str) -> subprocess.CompletedProcess:
    """``taichi-adhesion ARGS`` with every file it writes limited to ``limit`` bytes
    (RLIMIT_FSIZE) and SIGXFSZ ignored: a write past the limit fails with EFBIG."""
    def cap():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return subprocess.run([sys.executable, "-m", "taichi_adhesion.cli", *args], env=env,
                          capture_output=True, text=True, timeout=300, preexec_fn=cap)


def one_error_line(res: subprocess.CompletedProcess) -> str:
    """The command's one message line (Taichi's banner goes to stdout; nothing else is ours)."""
    assert "Traceback" not in res.stderr, res.stderr
    lines = [line for line in res.stderr.splitlines() if line.startswith(PROG)]
    assert len(lines) == 1, res.stderr
    return lines[0]


def assert_prefix(run, reference) -> None:
    """Every record of ``run`` is bitwise the reference's record of the same index."""
    for kind in ("observables", "snapshots"):
        for name, series in getattr(run, kind).items():
            ref = getattr(reference, kind)[name]
            n = len(series)
            assert n <= len(ref)
            for part in ("step", "time", "value"):
                np.testing.assert_array_equal(getattr(series, part), getattr(ref, part)[:n],
                                              err_msg=f"{kind} {name} {part}")


def assert_same_records(a, b) -> None:
    for kind in ("observables", "snapshots"):
        assert getattr(a, kind).keys() == getattr(b, kind).keys()
        assert all(len(s) == len(getattr(b, kind)[n]) for n, s in getattr(a, kind).items())
    assert_prefix(a, b)


def digest(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


# ------------------------------------------------------------------------------ a full disk

WRITER = """
import os, resource, signal, sys, numpy as np
from taichi_adhesion.io.writer import RunWriter, WriteError
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
path, room = sys.argv[1], int(sys.argv[2])
make = lambda: RunWriter(path, n_particles=200, box=[[0, 0], [1, 1]], parameters={{}},
                         metadata={{"creator_version": "0"}}, observables={{"Fx": ()}},
                         checkpoint={{"x": np.zeros((200, 2))}})
{body}
"""


def writer_script(tmp_path, body: str, *args) -> subprocess.CompletedProcess:
    script = tmp_path / "w.py"
    script.write_text(WRITER.format(body=textwrap.dedent(body)))
    return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_a_refused_write_keeps_every_committed_record_and_the_process_exits_cleanly(tmp_path):
    """Records written until the file-size limit refuses one: a WriteError naming the file,
    the step and what it keeps; the next write raises it again; the process exits without
    the crash that closing the file would cause; the file reads to its last committed record."""
    path = tmp_path / "full.h5"
    res = writer_script(tmp_path, """
        w = make()
        resource.setrlimit(resource.RLIMIT_FSIZE, (os.path.getsize(path) + room,) * 2)
        rng = np.random.default_rng(0)
        try:
            for k in range(10 ** 6):
                w.write_observables(k, 0.1 * k, {"Fx": k})
                if k % 10 == 0:
                    w.write_checkpoint(k, {"x": rng.random((200, 2))})
        except WriteError as e:
            first = e
            print(e.errno, e.path, e.committed, e, sep="\\n")
        try:
            w.write_observables(k + 1, 0.0, {"Fx": 0})
        except WriteError as again:
            print(again is first)
        w.close()
    """, path, 50_000)
    assert res.returncode == 0, res.stderr
    code, where, committed, message, again = res.stdout.splitlines()
    assert (int(code), where, committed, again) == (errno.EFBIG, str(path), "True", "True")
    run = open_run(path)
    n = len(run["Fx"])
    assert n > 100
    np.testing.assert_array_equal(run["Fx"], np.arange(n))  # each record whole
    assert read_checkpoint(path)[0] == run.checkpoint_step >= n - 11
    # refused: the record after the last (step n) or the checkpoint of the last (step n - 1)
    assert message.startswith((f"cannot write run file {path} at step {n}: File too large; ",
                               f"cannot write run file {path} at step {n - 1}: File too large; "))
    assert message.endswith(f"; it keeps {n} records (to step {n - 1}) and its checkpoint at "
                            f"step {run.checkpoint_step}")


def test_a_file_that_cannot_be_created_leaves_nothing(tmp_path):
    path = tmp_path / "none.h5"
    res = writer_script(tmp_path, """
        resource.setrlimit(resource.RLIMIT_FSIZE, (room, room))
        try:
            make()
        except WriteError as e:
            print(e.committed, e, sep="\\n")
    """, path, 4000)
    assert res.returncode == 0, res.stderr
    committed, message = res.stdout.splitlines()
    assert committed == "False" and message.startswith(f"cannot create run file {path}: File too large")
    assert not path.exists()


@pytest.mark.slow
def test_a_full_disk_stops_the_run_and_resume_goes_on_once_there_is_space(env, tmp_path, reference):
    out = tmp_path / "full.h5"
    limit = os.path.getsize(reference.path) - 8000  # past the first checkpoints, before the end
    res = limited(env, limit, *RUN, "--out", str(out))
    assert res.returncode == 4, res.stderr
    line = one_error_line(res)
    assert line.startswith(f"{PROG} run stopped: cannot write run file {out} at step ")
    assert ": File too large; it keeps " in line and "(open_run reads them)" in line
    assert f"continue it with `taichi-adhesion run --resume {out}` once there is space: resume " \
           f"writes a copy of the file ({os.path.getsize(out) / 1e6:.2f} MB) before replacing it" in line
    stopped = open_run(out)
    assert stopped.status == "running" and stopped.checkpoint_step is not None
    assert_prefix(stopped, reference)  # readable to its last committed record, each one whole
    before = digest(out)

    res = limited(env, os.path.getsize(out) // 2, "run", "--resume", str(out))
    assert res.returncode == 4, res.stderr
    assert one_error_line(res) == (
        f"{PROG} run stopped: cannot resume {out}: resume writes a copy of the file "
        f"({os.path.getsize(out) / 1e6:.2f} MB) beside it before replacing it, and the process's "
        f"file-size limit (ulimit -f) allows {os.path.getsize(out) // 2 / 1e6:.2f} MB: free at "
        f"least {os.path.getsize(out) / 1e6:.2f} MB (and more for the run to go on), then resume "
        f"again; {out} is left as it was")
    assert digest(out) == before and not list(tmp_path.glob("*.resuming"))

    res = limited(env, None, "run", "--resume", str(out))
    assert res.returncode == 0, res.stderr
    resumed = open_run(out)
    assert resumed.complete and resumed.metadata["resumed_from_step"] == stopped.checkpoint_step
    assert_same_records(resumed, reference)


# ------------------------------------------------------------------- a damaged checkpoint slot

def two_checkpoints(path, *, status="running"):
    """A run file (f64, as a run's) with checkpoints at steps 10 (slot 0) and 20 (slot 1)."""
    w = RunWriter(path, n_particles=3, box=[[0, 0], [1, 1]], parameters={},
                  metadata={"creator_version": "0", "precision": "f64"}, observables={"Fx": ()},
                  checkpoint={"x": np.zeros((3, 2)), "n": np.zeros(3, np.int32)})
    for step in (10, 20):
        w.write_observables(step, 0.1 * step, {"Fx": float(step)})
        w.write_checkpoint(step, {"x": np.full((3, 2), step / 10), "n": np.arange(3) + step})
    if status != "running":
        w.set_status(status)
    w.close()  # status "running": as a killed run leaves it


def damage(path, slot: int, name: str = "x") -> None:
    """Overwrite 8 bytes of checkpoint ``slot``'s array ``name`` on disk."""
    with h5py.File(path, "r") as f:
        offset = f[f"taichi_adhesion/checkpoint/slot{slot}/{name}"].id.get_offset()
    with open(path, "r+b") as f:
        f.seek(offset + 8)
        f.write(b"\xde\xad\xbe\xef" * 2)


def test_a_damaged_slot_gives_way_to_the_other_and_two_are_refused(tmp_path):
    path = tmp_path / "ck.h5"
    two_checkpoints(path)
    step, arrays = read_checkpoint(path)
    assert step == 20 and arrays["n"].tolist() == [20, 21, 22]
    damage(path, 1)
    said = []
    step, arrays = read_checkpoint(path, warn=said.append)
    assert step == 10 and arrays["n"].tolist() == [10, 11, 12]
    np.testing.assert_array_equal(arrays["x"], np.ones((3, 2)))
    assert len(said) == 1 and said[0].startswith(
        f"{path}: the checkpoint at step 20 (slot 1) is damaged (checksum mismatch: CRC32 0x")
    assert said[0].endswith("; using the one before it, at step 10 (slot 0)")
    damage(path, 0, "n")
    with pytest.raises(ValueError, match=r"both checkpoint slots are damaged \(step 20: checksum "
                                         r"mismatch.*; step 10: checksum mismatch.*\): the run "
                                         r"cannot be resumed; start it anew"):
        read_checkpoint(path)


def test_the_only_checkpoint_damaged_is_refused_and_an_old_file_reads_unverified(tmp_path):
    path = tmp_path / "one.h5"
    two_checkpoints(path)
    with h5py.File(path, "r+") as f:  # slot 0 never written
        f["taichi_adhesion/checkpoint/slot_step"][0] = -1
    damage(path, 1)
    with pytest.raises(ValueError, match=r"its checkpoint \(step 20, slot 1\) is damaged \(checksum "
                                         r"mismatch.*\) and there is no earlier one"):
        read_checkpoint(path)
    old = tmp_path / "old.h5"
    two_checkpoints(old)
    drop_checksums(old)
    step, arrays = read_checkpoint(old, warn=pytest.fail)
    assert step == 20 and arrays["n"].tolist() == [20, 21, 22]


def test_resume_refuses_a_file_whose_slots_are_both_damaged(env, tmp_path):
    path = tmp_path / "both.h5"
    two_checkpoints(path)
    damage(path, 0)
    damage(path, 1)
    before = digest(path)
    res = cli(env, "run", "--resume", str(path))
    assert res.returncode == 2
    assert one_error_line(res).startswith(f"{PROG} error: {path}: both checkpoint slots are damaged")
    assert digest(path) == before


def damage_current(path) -> None:
    with h5py.File(path, "r") as f:
        current = int(f["taichi_adhesion/checkpoint/current"][()])
    damage(path, current)


def drop_checksums(path) -> None:
    """The file as the version before checksums wrote it."""
    with h5py.File(path, "r+") as f:
        del f["taichi_adhesion/checkpoint/slot_crc32"]


@pytest.mark.slow
def test_resume_from_the_intact_slot_is_bitwise_and_an_old_file_resumes(env, tmp_path, reference):
    """The reference's file marked interrupted, its last checkpoint (step 680) damaged: resume
    warns, goes on from step 640 and ends bitwise as the reference; so does a copy without
    checksums (a file of the version before them)."""
    for name, spoil in (("damaged", damage_current), ("old", drop_checksums)):
        path = tmp_path / f"{name}.h5"
        shutil.copy(reference.path, path)
        with h5py.File(path, "r+") as f:
            f["taichi_adhesion/status"][()] = np.bytes_(b"interrupted")
            steps = sorted(f["taichi_adhesion/checkpoint/slot_step"][()].tolist())
        spoil(path)
        res = cli(env, "run", "--resume", str(path))
        assert res.returncode == 0, res.stderr
        warnings = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
        resumed = open_run(path)
        assert resumed.complete
        if name == "damaged":
            assert len(warnings) == 1 and f"the checkpoint at step {steps[1]} (slot " in warnings[0]
            assert warnings[0].endswith(f"using the one before it, at step {steps[0]} (slot "
                                        f"{1 - int(warnings[0].split('(slot ')[1][0])})")
            assert resumed.metadata["resumed_from_step"] == steps[0]
        else:
            assert warnings == [] and resumed.metadata["resumed_from_step"] == steps[1]
        assert_same_records(resumed, reference)
        with h5py.File(path, "r") as f:  # the resumed file carries checksums again
            assert "slot_crc32" in f["taichi_adhesion/checkpoint"]


# ------------------------------------------------------------- a reader while the run writes

@pytest.mark.slow
def test_a_reader_in_a_loop_never_sees_a_torn_record_and_counts_only_grow(env, tmp_path, reference):
    out = tmp_path / "read.h5"
    proc = subprocess.Popen([sys.executable, "-m", "taichi_adhesion.cli", *RUN, "--out", str(out)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = []  # (records, snapshots, checkpoint step) of each read
    try:
        while proc.poll() is None:
            try:
                run = open_run(out)
            except (OSError, ValueError):
                assert not seen, "the file became unreadable while it was written"
                time.sleep(0.01)
                continue  # not created yet, or not yet in SWMR mode
            assert_prefix(run, reference)  # every record whole and as it ends
            counts = {len(s) for s in run.observables.values()}
            assert len(counts) == 1
            seen.append((counts.pop(), len(run.snapshots["position"]), run.checkpoint_step or -1))
    finally:
        proc.wait(timeout=120)
    assert proc.returncode == 0, proc.stderr.read()
    assert len(seen) >= 20 and len(set(seen)) >= 10, seen
    for column in zip(*seen):
        assert list(column) == sorted(column)
    assert_same_records(open_run(out), reference)


# ------------------------------------------------------------- a study point that cannot write



@pytest.mark.slow
def test_a_study_point_whose_file_cannot_be_written_fails_and_the_others_finish(tmp_path, monkeypatch):
    """Three points run in this process (no Dask): one file's path is a directory (it cannot
    be created), one file refuses a write at step 100 (an injected ENOSPC, as a full disk
    gives); each is reported failed with its reason, the third completes."""
    from taichi_adhesion.io import writer
    from taichi_adhesion.studies.study import load_study, run_study

    (tmp_path / "scene.toml").write_text(STUDY_SCENE.format(pull=1.6))
    path = tmp_path / "s.toml"
    path.write_text('[study]\nscene = "scene.toml"\nwindow = 1.0\n[set]\nslab.columns = 30\n'
                    'slab.rows = 8\n"ball.R" = 8.0\n[[points]]\nscene.load = 10\n'
                    '[[points]]\nscene.load = 25\n[[points]]\nscene.load = 40\n')
    monkeypatch.setenv("TAICHI_ADHESION_CACHE", str(tmp_path / "cache"))
    monkeypatch.setitem(sys.modules, "distributed", None)
    study = load_study(path)
    (study.out / "load=+40.h5").mkdir(parents=True)
    append = writer._Elements.append

    def full_disk(self, step, time, values):
        if self._file.filename.endswith("load=+25.h5") and step >= 100:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        append(self, step, time, values)

    monkeypatch.setattr(writer._Elements, "append", full_disk)
    rows = {r["scene.load"]: r for r in run_study(study, threads=2, progress=False)}
    assert rows[10]["status"] == "complete" and rows[10]["error"] == ""
    assert np.isfinite(rows[10]["Fx"])
    assert rows[40]["status"] == "failed"
    assert rows[40]["error"] == f"WriteError: cannot create run file {study.out / 'load=+40.h5'}: " \
                                f"Is a directory"
    assert rows[25]["status"] == "failed"
    assert rows[25]["error"] == f"WriteError: cannot write run file {study.out / 'load=+25.h5'} " \
                                f"at step 100: No space left on device; it keeps 10 records (to " \
                                f"step 90) and its checkpoint at step 0"
    summary = (study.out / "summary.csv").read_text()
    assert "No space left on device" in summary and "Is a directory" in summary
