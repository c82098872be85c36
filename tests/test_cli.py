"""The `taichi-adhesion` command line: runs, sweeps, info, export, and its error handling."""
import errno
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from cases import sigint_default
from clirun import cli, cli_here
from taichi_adhesion.io.h5md import open_run

SMALL = ["--preset", "paper", "--set", "slab.columns=30", "--set", "slab.rows=8", "--set", "ball.R=8.0",
         "--threads", "1"]  # the paper's preset, which these tests were written for (the default changed)




@pytest.mark.slow
def test_run_records_on_the_trigger(env, tmp_path):
    out = tmp_path / "r.h5"
    res = cli(env, "run", "--load", "25", "--t-end", "3", "--out", str(out), *SMALL)
    assert res.returncode == 0, res.stderr
    run = open_run(out)
    assert run.complete
    steps = run.observables["Fx"].step
    # record_every = 10 steps, dt = 0.02: t = 3 is 150 steps -> records at 0, 10, ..., 150
    assert np.array_equal(steps, np.arange(0, 151, 10))
    assert np.allclose(run.observables["Fx"].time, steps * 0.02)
    for name in ("contact_length", "Fz", "indentation", "n_attached", "kinetic_energy"):
        assert len(run.observables[name].value) == len(steps)
    assert run.observables["ball_position"].value.shape == (len(steps), 2)
    assert run.snapshots["position"].value.shape[1:] == (240, 2)
    # snapshot_every = 250 steps: t = 0 on the trigger, and the final state (t = 3) of the run
    assert np.array_equal(run.snapshots["position"].step, [0, 150])
    # every time is step * dt in float64 (not a running sum: 0.19999999999999998 at step 10)
    for series in (*run.observables.values(), *run.snapshots.values()):
        assert series.time.tolist() == [float(np.float64(k) * np.float64(0.02)) for k in series.step]
    assert run.observables["Fx"].time[1] == 0.2 and run.observables["Fx"].time[7] == 1.4000000000000001
    assert run.parameters["scene"]["load"] == 25.0
    assert run.parameters["model"]["slab"]["columns"] == 30
    with h5py.File(out, "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
    # The ball pressed with P = 25 goes down during the load phase (t in [2, 3]).
    y = run.observables["ball_position"].value[:, 1]
    t = run.observables["ball_position"].time
    assert y[t >= 2.9].mean() < y[t <= 2.0].mean()
    assert (tmp_path / "r.xdmf").exists()  # ParaView sidecar written beside every run
    info = cli(env, "info", str(out))
    assert info.returncode == 0 and "status complete" in info.stdout and "Fx" in info.stdout
    assert "checkpoint" not in info.stdout and "repair" not in info.stdout  # a complete run
    assert "ETA -" not in res.stderr and "60s" not in res.stderr


def test_an_existing_run_is_never_overwritten(env, tmp_path, capsys):
    """A second `run --out` onto a complete run, and `export --out` onto the run file (any
    format), leave it bitwise unchanged; --overwrite replaces it."""
    out = tmp_path / "keep.h5"
    assert cli(env, "run", "--t-end", "0.4", "--out", str(out), *SMALL).returncode == 0
    before = out.read_bytes()
    res = cli(env, "run", "--t-end", "0.2", "--out", str(out), *SMALL)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "is a run file (status complete)" in lines[0] and "--overwrite" in lines[0]
    for fmt in ("xyz", "xdmf", "h5md"):
        res = cli_here(capsys, "export", str(out), "--format", fmt, "--out", str(out))
        assert res.returncode == 2 and "is the run file" in res.stderr and res.stdout == "", res.stderr
        link = tmp_path / f"other_name_{fmt}.h5"
        os.link(out, link)  # the same file by another name
        res = cli_here(capsys, "export", str(out), "--format", fmt, "--out", str(link))
        assert res.returncode == 2 and "is the run file" in res.stderr, res.stderr
        link.unlink()
    other = tmp_path / "other.h5"
    assert cli(env, "run", "--t-end", "0.2", "--out", str(other), *SMALL).returncode == 0
    res = cli_here(capsys, "export", str(out), "--format", "xyz", "--out", str(other))
    assert res.returncode == 2 and "is an existing run file" in res.stderr
    assert out.read_bytes() == before
    res = cli(env, "run", "--t-end", "0.2", "--out", str(out), "--overwrite", *SMALL)
    assert res.returncode == 0, res.stderr
    assert open_run(out).observables["Fx"].step[-1] == 10
    plain = tmp_path / "notes.txt"
    plain.write_text("mine")
    res = cli(env, "run", "--t-end", "0.2", "--out", str(plain), *SMALL)
    assert res.returncode == 2 and f"--out {plain} exists" in res.stderr and plain.read_text() == "mine"


@pytest.mark.slow
def test_reading_commands_do_not_import_taichi_and_print_only_their_output(env, tmp_path):
    out = tmp_path / "read.h5"
    assert cli(env, "run", "--t-end", "0.2", "--out", str(out), *SMALL).returncode == 0
    for args, check in ((["info", str(out)], lambda o: o.startswith(f"{out}: status complete")),
                        (["export", str(out), "--format", "xyz"], lambda o: o == f"{tmp_path / 'read.xyz'}\n"),
                        (["export", str(out), "--format", "h5md"], lambda o: o == f"{tmp_path / 'read.h5md'}\n"),
                        (["export", str(out), "--format", "xdmf", "--out", str(tmp_path / "v.xdmf")],
                         lambda o: o == f"{tmp_path / 'v.xdmf'}\n"),
                        (["repair", str(out)], lambda o: "left as it is" in o)):
        code = ("import sys\nfrom taichi_adhesion.cli import main\nrc = main(sys.argv[1:])\n"
                "print('TAICHI', sorted(k for k in sys.modules if k == 'taichi' or k.startswith('taichi.')),"
                " file=sys.stderr)\nsys.exit(rc)\n")
        res = subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True,
                             text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        assert "TAICHI []" in res.stderr, (args, res.stderr)
        assert check(res.stdout) and "[Taichi]" not in res.stdout, (args, res.stdout)
    code = ("import sys\nfrom taichi_adhesion import open_run\nopen_run(sys.argv[1])\n"
            "print(sorted(k for k in sys.modules if k == 'taichi' or k.startswith('taichi.')))")
    res = subprocess.run([sys.executable, "-c", code, str(out)], env=env, capture_output=True, text=True,
                         timeout=120)
    assert res.stdout.strip() == "[]", res.stdout + res.stderr


@pytest.mark.slow
@pytest.mark.skipif(os.name != "posix", reason="needs SIGKILL")
def test_a_sigkilled_run_opens_in_plain_h5py_after_repair(env, tmp_path):
    """The README's one line: `taichi-adhesion repair FILE`; every committed record kept; the
    sidecar was there from the first snapshot on; `run --resume` still continues the run."""
    out = tmp_path / "k.h5"
    toml = tmp_path / "k.toml"
    toml.write_text('[scene]\nname = "k"\nsnapshot_every = 20\n[[phase]]\nname = "relax"\nduration = 200.0\n')
    assert cli(env, "run", "--t-end", "0.1", "--out", str(tmp_path / "warm.h5"), *SMALL).returncode == 0
    proc = subprocess.Popen([sys.executable, "-m", "taichi_adhesion.cli", "run", "--scene", str(toml),
                             "--out", str(out), "--checkpoint-every", "40", *SMALL], env=env,
                            stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline:
        time.sleep(0.3)
        try:
            if len(open_run(out).snapshots["position"].step) >= 4:
                break
        except Exception:
            pass
    proc.kill()
    proc.wait(timeout=60)
    killed = open_run(out)
    assert not killed.complete and len(killed.snapshots["position"].step) >= 4
    sidecar = ET.parse(tmp_path / "k.xdmf").getroot().findall("Domain/Grid/Grid")
    assert len(sidecar) >= len(killed.snapshots["position"].step) - 1  # rewritten at each snapshot
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(out, "r")
    info = cli(env, "info", str(out))
    assert f"taichi-adhesion repair {out}" in info.stdout
    res = cli(env, "repair", str(out))
    assert res.returncode == 0 and "repaired" in res.stdout, res.stderr
    with h5py.File(out, "r") as f:  # a plain reader now
        for kind, series in (("observables", killed.observables), ("particles/slab", killed.snapshots)):
            for name, s in series.items():
                for part in ("step", "time", "value"):
                    np.testing.assert_array_equal(f[f"{kind}/{name}/{part}"][()], getattr(s, part))
    repaired = open_run(out)
    assert repaired.status == "interrupted" and "--resume" in repaired.message
    assert repaired.checkpoint_step == killed.checkpoint_step
    grids = ET.parse(tmp_path / "k.xdmf").getroot().findall("Domain/Grid/Grid")
    assert len(grids) == len(killed.snapshots["position"].step)
    again = cli(env, "repair", str(out))
    assert again.returncode == 0 and "left as it is" in again.stdout


@pytest.mark.parametrize("sig", [pytest.param(signal.SIGINT, marks=pytest.mark.slow), signal.SIGKILL])
def test_killed_run_leaves_a_readable_file(env, tmp_path, sig):
    out = tmp_path / f"killed_{sig.name}.h5"
    # Make sure the equilibrium is cached so that the run is stepping when we kill it.
    assert cli(env, "run", "--t-end", "0.1", "--out", str(tmp_path / "warm.h5"), *SMALL).returncode == 0
    proc = subprocess.Popen([sys.executable, "-m", "taichi_adhesion.cli", "run", "--t-end", "200",
                             "--out", str(out), *SMALL], env=env, stderr=subprocess.PIPE, text=True,
                            preexec_fn=sigint_default)
    deadline = time.time() + 300
    while time.time() < deadline:
        time.sleep(0.5)
        if out.exists():
            try:
                if len(open_run(out).observables["Fx"].step) > 5:
                    break
            except Exception:
                pass
    proc.send_signal(sig)
    proc.wait(timeout=60)
    run = open_run(out)
    n = len(run.observables["Fx"].step)
    assert n > 5 and not run.complete
    assert all(len(s.time) == len(s.step) == len(s.value) for s in run.observables.values())
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and run.status == "interrupted"


@pytest.mark.slow
def test_sweep_skips_complete_runs(env, tmp_path):
    d = tmp_path / "sweep"
    args = ["sweep", "--loads", "0,25", "--t-end", "2.2", "--out-dir", str(d), *SMALL]
    res = cli(env, *args, "--jobs", "2")  # two worker processes
    assert res.returncode == 0, res.stderr
    files = sorted(d.glob("*.h5"))
    assert [f.name for f in files] == ["paper_P+0.h5", "paper_P+25.h5"]
    mtimes = {f: f.stat().st_mtime_ns for f in files}
    files[1].unlink()  # half done
    res = cli(env, *args)
    assert res.returncode == 0 and "paper_P+0.h5: complete, skipped" in res.stderr
    assert files[0].stat().st_mtime_ns == mtimes[files[0]]
    assert open_run(files[1]).complete
    res = cli(env, *args)
    assert res.stderr.count("complete, skipped") == 2
    for f in files:
        f.unlink()
    res = cli(env, *args, "--ensemble")  # both loads as one batched ensemble
    assert res.returncode == 0, res.stderr
    assert all(open_run(f).complete and "2 members" in open_run(f).metadata["ensemble"]
               for f in files)


@pytest.mark.slow
def test_run_vx_sets_the_pull_speed_and_records_it(env, tmp_path):
    """`run --vx V`: every pull phase at V, in the file's scene tree and in the ball's motion;
    friction_signal reads the speed back; a resumed run refuses it; `info` lists the scene's
    contact map."""
    toml = tmp_path / "v.toml"
    toml.write_text('[scene]\nname = "v"\nrecord_every = 2\ncontact_every = 3\n[[phase]]\nname = "relax"\n'
                    'duration = 0.2\n[[phase]]\nname = "pull"\nduration = 0.4\nball = "pull"\n'
                    'vx = 1.0\n')
    out = tmp_path / "v.h5"
    res = cli(env, "run", "--scene", str(toml), "--vx", "2.5", "--out", str(out), *SMALL)
    assert res.returncode == 0, res.stderr
    run = open_run(out)
    assert run.parameters["scene"]["phases"]["01"]["vx"] == 2.5
    assert run.parameters["scene"]["phases"]["00"]["vx"] == 0.0
    assert run.observables["ball_velocity"].value[-1, 0] == pytest.approx(2.5)
    from taichi_adhesion.analysis.stickslip import friction_signal
    t, friction, v, spacing = friction_signal(run)
    assert v == 2.5 and spacing == 1.0 and len(t) == 11 and t[0] == pytest.approx(0.2)
    res = cli(env, "run", "--resume", str(out), "--vx", "1", timeout=120)
    assert res.returncode == 2 and "--vx cannot change a resumed run" in res.stderr, res.stderr
    info = cli(env, "info", str(out)).stdout  # the scene's contact map, every 3 steps
    n = run.parameters["model"]["slab"]["columns"]
    assert f"contact    attached               11 records, shape ({n},)" in info, info
    assert f"(the top row's {n} automata and the ball)" in info


@pytest.mark.parametrize("args,match", [
    (["run", "--load", "heavy", "--out", "x.h5"], "--load must be a number"),
    (["run", "--vx", "fast", "--out", "x.h5"], "--vx must be a number, got 'fast'"),
    (["run", "--vx", "0", "--out", "{tmp}/x.h5"],
     "vx = 0.0 is invalid: a 'pull' phase needs vx != 0"),
    (["run", "--scene", "indent", "--vx", "2", "--out", "{tmp}/x.h5"],
     "scene 'indent': vx = 2.0 is invalid: the scene has no pull phase"),
    (["run", "--dt", "-0.01", "--out", "{tmp}/x.h5"], "Numerics.dt = -0.01"),
    (["run", "--arch", "tpu", "--out", "{tmp}/x.h5"], "arch = 'tpu' is invalid"),
    (["run", "--scene", "moon", "--out", "{tmp}/x.h5"], "unknown scene 'moon'"),
    (["run", "--out", "/nonexistent/dir/x.h5"], "directory /nonexistent/dir does not exist"),
    (["run", "--set", "bonds.K9=1", "--out", "{tmp}/x.h5"], "--set bonds.K9=1: unknown field of bonds; fields: model, K0"),
    (["run", "--scene", "{tmp}/bad.toml", "--out", "{tmp}/x.h5"], r"bad.toml:3: unknown key 'lod'"),
    (["sweep", "--loads", "1,a", "--out-dir", "{tmp}"], "--loads must be comma-separated numbers"),
    (["info", "{tmp}/none.h5"], "none.h5"),
    (["info", "{tmp}"], "is a directory, not a run file"),
    (["export", "{tmp}", "--format", "xyz"], "is a directory, not a run file"),
    (["repair", "{tmp}/bad.toml"], "cannot repair .*bad.toml: .*not a taichi_adhesion run file"),
    (["run", "--set", "nosuch.K0=1", "--out", "{tmp}/x.h5"],
     "'nosuch' is no parameter group; groups: slab, pair, plate, bonds, ball, dissipation, adhesion, numerics"),
    (["run", "--preset", "best", "--out", "{tmp}/x.h5"], "preset = 'best' is invalid"),
    (["run", "--checkpoint-every", "0", "--out", "{tmp}/x.h5"], "--checkpoint-every must be a whole number >= 1"),
    (["run", "--out", "{tmp}/x.h5", "--resume", "{tmp}/y.h5"], "not allowed with argument"),
    (["run", "--resume", "{tmp}/none.h5"], "cannot resume .*none.h5"),
    (["export", "{tmp}/bad.toml", "--format", "xyz"], "cannot export .*bad.toml: .*not a taichi_adhesion run file"),
    (["export", "{tmp}/bad.toml", "--format", "xyz", "--every", "0"], "--every must be a whole number >= 1"),
    (["sweep", "--out-dir", "{tmp}/bad.toml"], "--out-dir .*bad.toml is not a directory: choose"),
    (["sweep", "--ensemble", "--jobs", "2", "--out-dir", "{tmp}"], "--jobs 2 with --ensemble"),
])
def test_bad_input_is_one_clear_line(env, tmp_path, args, match):
    (tmp_path / "bad.toml").write_text('[scene]\nname = "b"\nlod = 3\n[[phase]]\nname = "a"\nduration = 1\n')
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    res = cli(env, *args, timeout=120)
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = [line for line in res.stderr.splitlines() if line.strip() and not line.startswith("[Taichi]")]
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    import re
    assert re.search(match, lines[0]), lines[0]


def test_a_ball_started_deep_in_the_slab_is_a_clear_usage_error(env, tmp_path):
    toml = tmp_path / "deep.toml"
    toml.write_text('[scene]\nname = "deep"\nball_gap = -10.0\n[[phase]]\nname = "relax"\nduration = 1.0\n')
    res = cli(env, "run", "--scene", str(toml), "--out", str(tmp_path / "d.h5"), *SMALL)
    lines = [line for line in res.stderr.splitlines() if line.strip() and not line.startswith("[Taichi]")]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "ball_gap = -10.0 is invalid" in lines[0] and "raise ball_gap by at least" in lines[0]


def test_unwritable_output(env, tmp_path):
    """A read-only directory (as a normal user) or /proc (where even root cannot create files)."""
    if os.geteuid() == 0:
        target = "/proc/taichi_adhesion_test.h5"
    else:
        d = tmp_path / "ro"
        d.mkdir()
        d.chmod(0o500)
        target = str(d / "x.h5")
    res = cli(env, "run", "--t-end", "0.1", "--out", target, *SMALL)
    lines = [line for line in res.stderr.splitlines() if line.strip() and not line.startswith("[Taichi]")]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    # The start's usage check (cli/args.writable), before any run: not a run stopped later.
    head = f"taichi-adhesion: error: cannot write {target}: "
    assert lines[0].startswith(head), lines[0]
    if os.geteuid() == 0:  # the open itself refused: the system's reason
        reasons = {os.strerror(e) for e in (errno.EACCES, errno.ENOENT, errno.EPERM, errno.EROFS)}
        assert lines[0][len(head):] in reasons, lines[0]
    else:
        assert lines[0][len(head):] == "permission denied (choose a writable path)", lines[0]


def test_export_xdmf_and_xyz(env, tmp_path, capsys):
    out = tmp_path / "e.h5"
    assert cli(env, "run", "--t-end", "1", "--out", str(out), *SMALL).returncode == 0
    res = cli_here(capsys, "export", str(out), "--format", "xdmf")
    assert res.returncode == 0, res.stderr
    tree = ET.parse(tmp_path / "e.xdmf")
    with h5py.File(out, "r") as f:
        for item in tree.iter("DataItem"):
            text = (item.text or "").strip()
            if ":" in text:
                path = text.split(":", 1)[1]
                assert path in f, path
    res = cli_here(capsys, "export", str(out), "--format", "xyz")
    assert res.returncode == 0, res.stderr
    first = (tmp_path / "e.xyz").read_text().splitlines()[0]
    assert first.strip() == "240"
    res = cli_here(capsys, "export", str(out), "--format", "h5md", "--every", "2")
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "e.h5md", "r") as f:
        assert f["particles/trajectory/position/value"].shape == (1, 240, 3)


def test_help_documents_every_flag(env):
    """Every argument of every subcommand is in its --help with a help text of its own (hidden
    ones, argparse.SUPPRESS, aside); and the installed command prints it."""
    import argparse

    from taichi_adhesion.cli.commands import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert {"run", "sweep", "pcrit", "info", "export", "repair", "study", "calibrate", "bench"} <= set(sub.choices)
    for name, parser in sub.choices.items():
        text = parser.format_help()
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction) or action.help == argparse.SUPPRESS:
                continue
            assert action.help, f"{name}: {action.option_strings or action.dest} has no help"
            for flag in action.option_strings or [action.metavar or action.dest]:
                assert flag in text, f"{name} --help lacks {flag}"
    res = cli(env, "run", "--help")
    assert res.returncode == 0
    assert all(f in res.stdout for a in sub.choices["run"]._actions for f in a.option_strings)


@pytest.mark.slow
def test_acceptance_command_full_size(env, tmp_path):
    """The issue's acceptance run: N = 8000, P = 25, t = 20 on the CPU."""
    out = tmp_path / "r.h5"
    import shutil
    from pathlib import Path
    exe = Path(sys.executable).parent / "taichi-adhesion"  # the installed console script
    exe = str(exe) if exe.exists() else shutil.which("taichi-adhesion")
    assert exe, "the taichi-adhesion console script is not installed"
    res = subprocess.run([exe, "run", "--load", "25", "--t-end", "20", "--out", str(out), "--preset", "paper"],
                         env=env, capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-2000:]
    run = open_run(out)
    assert run.complete and len(run.observables["Fx"].step) == 101
    t = run.observables["Fz"].time
    # settled under the load before the pull starts: Fz within 5 % of P at t = 12
    assert abs(run["Fz"][np.argmin(abs(t - 12.0))] - 25.0) < 0.05 * 25.0
    assert run["indentation"][-1] > 0


@pytest.mark.slow
def test_snapshot_trigger_is_independent_of_the_record_trigger(env, tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text('[scene]\nname = "s"\nrecord_every = 10\nsnapshot_every = 25\n'
                    '[[phase]]\nname = "relax"\nduration = 2.0\n')
    out = tmp_path / "s.h5"
    res = cli(env, "run", "--scene", str(toml), "--out", str(out), *SMALL)
    assert res.returncode == 0, res.stderr
    run = open_run(out)
    assert np.array_equal(run.snapshots["position"].step, [0, 25, 50, 75, 100])
    assert np.array_equal(run.observables["Fx"].step, np.arange(0, 101, 10))


@pytest.mark.slow
def test_pcrit_bisection_brackets_the_critical_load(env, tmp_path):
    d = tmp_path / "pcrit"
    args = ["pcrit", "--lo", "-120", "--hi", "10", "--tol", "20", "--t-end", "9", "--out-dir", str(d),
            *SMALL]
    res = cli(env, *args)
    assert res.returncode == 0, res.stderr
    import re
    m = re.search(r"P_crit = (\S+) ± (\S+) \(detaches at (\S+), keeps contact at (\S+);", res.stdout)
    est, half, det, hold = (float(v) for v in m.groups())
    assert half <= 20 and det < hold and est == pytest.approx((det + hold) / 2)
    from taichi_adhesion.analysis.summary import summarise
    assert summarise(open_run(d / f"paper_P{det:+g}.h5"), 5.0).detached
    assert not summarise(open_run(d / f"paper_P{hold:+g}.h5"), 5.0).detached
    # A bracket that does not bracket is a clear error (the runs are reused: no new simulation).
    res = cli(env, "pcrit", "--lo", f"{hold:g}", "--hi", "10", "--t-end", "9", "--out-dir", str(d), *SMALL)
    assert res.returncode == 2 and "does not bracket" in res.stderr


@pytest.mark.slow
def test_a_failing_run_does_not_stop_the_sweep(env, tmp_path):
    """dt far above the stability limit: every run blows up; each still gets its file with the
    diagnosis, and the sweep exits 3 naming them."""
    d = tmp_path / "bad"
    res = cli(env, "sweep", "--loads", "0,25", "--t-end", "3", "--dt", "0.5", "--out-dir", str(d),
              *SMALL)
    assert res.returncode == 3, res.stderr
    assert "2 of 2 runs failed" in res.stderr
    for name in ("paper_P+0.h5", "paper_P+25.h5"):
        run = open_run(d / name)
        assert run.status == "failed" and run.message


def test_set_reads_values_as_a_toml_file_would():
    """--set GROUP.FIELD=VALUE: numbers, booleans and inf (the default's δv_crit was ∞; a TOML
    file says inf) as values, other words as strings."""
    import math

    from taichi_adhesion.cli.args import setting

    assert setting("adhesion.dv_crit=inf") == ("adhesion", "dv_crit", math.inf)
    assert setting("adhesion.dv_crit=-inf")[2] == -math.inf
    assert setting("bonds.K0=10") == ("bonds", "K0", 10)
    assert setting("adhesion.rule=glue") == ("adhesion", "rule", "glue")
    assert setting("pair.D=1e-2")[2] == 0.01
    from taichi_adhesion.params import ModelParams
    assert ModelParams().replace(adhesion={"dv_crit": setting("adhesion.dv_crit=inf")[2]}).adhesion.dv_crit == math.inf
