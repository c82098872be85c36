"""Checkpoints and resume: a run killed by SIGKILL and resumed gives bitwise the observables of
an uninterrupted run; two runs of the same inputs are bitwise equal (determinism); resuming a
complete run does nothing; a file without a checkpoint is a clear error."""
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from clirun import cli
from taichi_adhesion.io.h5md import RunWriter, open_run, read_checkpoint

SMALL = ["--preset", "paper", "--set", "slab.columns=30", "--set", "slab.rows=8", "--set", "ball.R=8.0",
         "--threads", "1", "--quiet"]  # the paper's preset, which these tests were written for
RUN = ["run", "--load", "25", "--t-end", "14", "--checkpoint-every", "40", *SMALL]  # 700 steps




@pytest.fixture(scope="module")
def reference(env, tmp_path_factory):
    """The uninterrupted run (checkpointing at the same steps as the killed one)."""
    out = tmp_path_factory.mktemp("ref") / "ref.h5"
    res = cli(env, *RUN, "--out", str(out))
    assert res.returncode == 0, res.stderr
    return open_run(out)


def assert_same_records(a, b) -> None:
    for kind in ("observables", "snapshots"):
        sa, sb = getattr(a, kind), getattr(b, kind)
        assert sa.keys() == sb.keys()
        for name in sa:
            for part in ("step", "time", "value"):
                np.testing.assert_array_equal(getattr(sa[name], part), getattr(sb[name], part),
                                              err_msg=f"{kind} {name} {part}")


@pytest.mark.slow
def test_two_runs_of_the_same_inputs_are_bitwise_equal(env, tmp_path, reference):
    out = tmp_path / "again.h5"
    res = cli(env, *RUN, "--out", str(out))
    assert res.returncode == 0, res.stderr
    again = open_run(out)
    assert again.complete and reference.complete
    assert_same_records(again, reference)


@pytest.mark.slow
def test_sigkilled_run_resumes_bitwise(env, tmp_path, reference):
    killed_and_resumed(env, tmp_path, RUN, 200, reference)


@pytest.mark.slow
def test_sigkilled_spring_driven_run_resumes_bitwise(env, tmp_path):
    """Killed in the pull (steps 600-1000), where the stage and the spring hold state."""
    spring = [*RUN, "--t-end", "20", "--drive", "spring", "--k-drive", "20", "--ball-mass", "5"]
    out = tmp_path / "spring.h5"
    res = cli(env, *spring, "--out", str(out))
    assert res.returncode == 0, res.stderr
    reference = open_run(out)
    assert "drive_stage" in reference.observables
    killed_and_resumed(env, tmp_path, spring, 640, reference)


def killed_and_resumed(env, tmp_path, args: list[str], at: int, reference) -> None:
    """A run of ``args`` SIGKILLed once its checkpoint is at step ``at`` or later, resumed, gives
    bitwise ``reference``'s records."""
    out = tmp_path / "killed.h5"
    proc = subprocess.Popen([sys.executable, "-m", "taichi_adhesion.cli", *args, "--out", str(out)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
        try:
            if (open_run(out).checkpoint_step or 0) >= at:
                break
        except (OSError, ValueError, KeyError):
            pass
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    killed = open_run(out)
    assert not killed.complete, "the run ended before it was killed: lengthen RUN"
    assert killed.checkpoint_step >= at
    assert killed.observables["Fx"].step[-1] >= killed.checkpoint_step  # records past it: dropped
    info = cli(env, "info", str(out))
    assert f"checkpoint at step {killed.checkpoint_step} (continue with: taichi-adhesion run --resume" in info.stdout
    res = cli(env, "run", "--resume", str(out))
    assert res.returncode == 0, res.stderr
    resumed = open_run(out)
    assert resumed.complete and resumed.metadata["resumed_from_step"] == killed.checkpoint_step
    assert_same_records(resumed, reference)
    assert not list(tmp_path.glob("*.resuming"))


@pytest.mark.slow
def test_resuming_a_complete_run_does_nothing(env, reference, tmp_path):
    before = os.stat(reference.path).st_mtime_ns
    res = cli(env, "run", "--resume", reference.path)
    assert res.returncode == 0 and "complete; nothing to resume" in res.stderr + res.stdout
    assert os.stat(reference.path).st_mtime_ns == before


@pytest.mark.slow
def test_resume_refuses_to_change_the_run(env, reference):
    res = cli(env, "run", "--resume", reference.path, "--dt", "0.01", "--set", "ball.R=5")
    assert res.returncode == 2
    assert "--dt, --set cannot change a resumed run" in res.stderr


def test_a_file_without_checkpoint_is_a_clear_error(env, tmp_path):
    path = tmp_path / "old.h5"
    w = RunWriter(path, n_particles=3, box=[[0, 0], [1, 1]], parameters={},
                  metadata={"creator_version": "0", "precision": "f64"}, observables={"Fx": ()})
    w.write_observables(0, 0.0, {"Fx": 1.0})
    w.close()  # status "running": as a killed run leaves it
    assert read_checkpoint(path) is None and open_run(path).checkpoint_step is None
    res = cli(env, "run", "--resume", str(path))
    assert res.returncode == 2 and "holds no checkpoint" in res.stderr and "start the run anew" in res.stderr


def test_checkpoint_killed_while_written_keeps_the_previous_one(tmp_path):
    """SIGKILL inside the second checkpoint's slot write, part of it on disk: the first
    checkpoint stays the committed one, whole."""
    script = tmp_path / "w.py"
    script.write_text(f"""
import os, signal, numpy as np
from taichi_adhesion.io import writer as h5md  # RunWriter and its _Whole
w = h5md.RunWriter({str(tmp_path / 'c.h5')!r}, n_particles=2, box=[[0, 0], [1, 1]],
                   parameters={{}}, metadata={{"creator_version": "0"}}, observables={{"Fx": ()}},
                   checkpoint={{"x": np.zeros((2, 2)), "n": np.zeros(3, np.int32)}})
w.write_checkpoint(10, {{"x": np.ones((2, 2)), "n": np.arange(3)}})
original = h5md._Whole.write
def die(self, value):
    if np.asarray(value).shape == (3,):  # slot 1's x is written (and on disk), its n not yet
        w._file.flush()
        os.kill(os.getpid(), signal.SIGKILL)
    original(self, value)
h5md._Whole.write = die
w.write_checkpoint(20, {{"x": np.full((2, 2), 2.0), "n": np.arange(3) + 5}})
""")
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert res.returncode == -signal.SIGKILL, res.stderr
    step, arrays = read_checkpoint(tmp_path / "c.h5")
    assert step == 10
    np.testing.assert_array_equal(arrays["x"], np.ones((2, 2)))
    np.testing.assert_array_equal(arrays["n"], np.arange(3))
    with h5py.File(tmp_path / "c.h5", "r", swmr=True) as f:
        np.testing.assert_array_equal(f["taichi_adhesion/checkpoint/slot1/x"][()], 2.0)


@pytest.mark.slow
def test_sweep_resumes_an_interrupted_run_of_the_same_inputs(tmp_path, capsys):
    """A run stopped by Ctrl-C after its checkpoint at step 500 is resumed by the sweep (not
    started again) and ends as the uninterrupted run."""
    from taichi_adhesion.params import ModelParams
    from taichi_adhesion.simulate.driver import run
    from taichi_adhesion.simulate.sweep import run_path, sweep
    from taichi_adhesion.scene import paper

    params = ModelParams().replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
    scene = paper().truncated(14.0)  # 700 steps; checkpoints at 0 and 500

    def stop(sim):
        if sim.steps >= 560:
            raise KeyboardInterrupt

    path = run_path(tmp_path, scene, scene.load)
    with pytest.raises(KeyboardInterrupt):
        run(path, params, scene, progress=False, observer=stop)
    assert open_run(path).status == "interrupted" and open_run(path).checkpoint_step == 500
    sweep([scene.load], tmp_path, params, scene, progress=True)
    assert "resuming at step 500" in capsys.readouterr().err
    run(tmp_path / "whole.h5", params, scene, progress=False)
    assert_same_records(open_run(path), open_run(tmp_path / "whole.h5"))


def test_run_never_overwrites_a_file_unless_asked(tmp_path):
    from taichi_adhesion.simulate.driver import run
    from taichi_adhesion.scene import paper

    path = tmp_path / "mine.h5"
    path.write_bytes(b"a user's file")
    with pytest.raises(FileExistsError, match="overwrite=True"):
        run(path, scene=paper().truncated(0.2), progress=False)  # refused before any simulation
    assert path.read_bytes() == b"a user's file"
    with pytest.raises(FileExistsError):
        RunWriter(path, n_particles=3, box=[[0, 0], [1, 1]], parameters={},
                  metadata={"creator_version": "0"}, observables={"Fx": ()})
    assert path.read_bytes() == b"a user's file"


def test_default_parameters_are_the_default_preset_read_at_call_time(monkeypatch):
    from taichi_adhesion import presets
    from taichi_adhesion.params import ModelParams
    from taichi_adhesion.simulate.driver import default_params

    assert default_params() == presets.preset(presets.DEFAULT)
    monkeypatch.setattr(presets, "DEFAULT", "paper")
    assert default_params() == ModelParams()


@pytest.mark.slow
def test_sweep_and_pcrit_reuse_only_a_complete_run_of_the_same_inputs(tmp_path):
    """And run_or_resume (every sweep, study and search point) and a worker's run_point."""
    from taichi_adhesion.params import ModelParams
    from taichi_adhesion.studies.pcrit import find_pcrit
    from taichi_adhesion.io.tree import first_difference
    from taichi_adhesion.simulate.driver import run
    from taichi_adhesion.simulate.sweep import run_or_resume, run_path, run_point, sweep
    from taichi_adhesion.scene import paper

    params = ModelParams().replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
    scene = paper(-5.0).truncated(0.4)
    path = run_path(tmp_path, scene, -5.0)
    run(path, params, scene, progress=False)
    before = path.read_bytes()
    recorded = open_run(path).parameters
    assert first_difference(recorded, params, scene) is None
    other = params.replace(bonds={"K0": 7.0})
    assert first_difference(recorded, other, scene) == "model.bonds.K0 = 1.0 (requested 7.0)"
    assert sweep([-5.0], tmp_path, params, scene, progress=False) == [path]  # reused as it is
    with pytest.raises(ValueError, match=r"complete run of other parameters \(model.bonds.K0 = 1.0 "
                                         r"\(requested 7.0\)\)"):
        sweep([-5.0], tmp_path, other, scene, progress=False)
    with pytest.raises(ValueError, match=r"scene.phases.00.duration = 0.4 \(requested 0.2\)"):
        find_pcrit(params, paper(-5.0).truncated(0.2), tmp_path, lo=-5.0, hi=0.0, progress=False)
    assert run_or_resume(path, params, scene, progress=False) == "complete"  # reused as it is
    assert run_point(path, params, scene) == ""
    assert run_point(path, other, scene) == (
        f"ValueError: {path} is a complete run of other parameters (model.bonds.K0 = 1.0 "
        f"(requested 7.0)): delete it or choose another output directory")
    assert path.read_bytes() == before


def test_eta_is_whole_seconds_and_never_negative():
    from taichi_adhesion.simulate.progress import _duration

    assert [_duration(s) for s in (-0.4, 0.0, 59.4, 59.7, 61.0, 3599.6)] == \
        ["0m00s", "0m00s", "0m59s", "1m00s", "1m01s", "60m00s"]
