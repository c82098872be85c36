"""Parameter studies: a 2×2 grid on a 2-worker LocalCluster, resuming, a worker killed
mid-run, the sequential fallback without Dask (with a failing point), bad study files, the
summary's stick–slip columns."""
import argparse
import csv
import math
import os
import signal
import subprocess
import sys
import threading

import h5py
import numpy as np
import pytest

from taichi_adhesion.analysis import stickslip
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.cli.studies import cmd_study, register_study
from cases import STUDY_SCENE as SCENE

from taichi_adhesion.cli.commands import main as cli_main
from taichi_adhesion.studies.study import (COLUMNS, FRICTION_COLUMNS, TEXT_COLUMNS, load_study,
                                           run_study, summary_rows)

SMALL = """[set]
slab.columns = 30
slab.rows = 8
"ball.R" = 8.0
"""


def main(argv):
    """``taichi-adhesion study ARGV`` in this process."""
    return cli_main(["study", *argv])


@pytest.fixture(scope="module", autouse=True)
def slab_cache(tmp_path_factory):
    """The relaxed slab cached for this module's processes (Dask workers inherit it)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TAICHI_ADHESION_CACHE", str(tmp_path_factory.mktemp("cache")))
        yield


def study_file(tmp_path, body, pull=1.6, name="s.toml", head=""):
    """``head``: more [study] keys, from line 4."""
    (tmp_path / "scene.toml").write_text(SCENE.format(pull=pull))
    path = tmp_path / name
    path.write_text('[study]\nscene = "scene.toml"\nwindow = 1.0\n' + head + SMALL + body)
    return path


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_grid_on_a_local_cluster_then_resumes_without_work(tmp_path, capsys):
    path = study_file(tmp_path, '"scene.vx" = 0.5\n\n[grid]\nscene.load = [10, 40]\n'
                                '"ball.U0adh" = [-0.1, -0.3]\n')
    assert main([str(path), "--workers", "2", "--threads", "1", "--plot"]) == 0
    out = tmp_path / "s"
    assert "LocalCluster of 2 workers" in capsys.readouterr().err
    rows = read_csv(out / "summary.csv")
    assert [(r["scene.load"], r["ball.U0adh"]) for r in rows] == \
        [("10", "-0.1"), ("10", "-0.3"), ("40", "-0.1"), ("40", "-0.3")]
    for r in rows:
        assert r["status"] == "complete" and r["error"] == "" and r["detached"] == "no"
        Fx, A, D, tau = (float(r[k]) for k in ("Fx", "A", "D_ind", "tau"))
        assert all(math.isfinite(v) for v in (Fx, A, D, tau)) and A > 0
        assert tau == pytest.approx(Fx / A)
        run = open_run(out / r["file"])
        assert run.complete and run.parameters["scene"]["load"] == float(r["scene.load"])
        assert run.parameters["model"]["ball"]["U0adh"] == float(r["ball.U0adh"])
        assert run.parameters["model"]["slab"]["columns"] == 30  # the fixed [set]
        assert run.parameters["scene"]["phases"]["02"]["vx"] == 0.5  # scene.vx: the pull speed
    assert rows[0]["file"] == "load=+10_ball.U0adh=-0.1.h5"
    by = {(float(r["scene.load"]), float(r["ball.U0adh"])): r for r in rows}
    for u in (-0.1, -0.3):  # the heavier load indents deeper
        assert float(by[40, u]["D_ind"]) > float(by[10, u]["D_ind"]) > 0
    with h5py.File(out / "summary.h5", "r") as f:
        assert list(f["scene.load"][()]) == [10, 10, 40, 40]
        assert [s.decode() for s in f["status"][()]] == ["complete"] * 4
        assert list(f["Fx"][()]) == pytest.approx([float(r["Fx"]) for r in rows])
    assert (out / "phase.png").stat().st_size > 10_000

    before = {p: p.stat().st_mtime_ns for p in out.iterdir()}
    assert main([str(path), "--workers", "2"]) == 0
    assert "4 complete (skipped), 0 to run" in capsys.readouterr().err
    assert {p: p.stat().st_mtime_ns for p in out.iterdir()} == before


def holder(path, pids):
    """The process among ``pids`` that has ``path`` open (Linux /proc), or None."""
    target = os.path.realpath(path)
    for pid in pids:
        fd_dir = f"/proc/{pid}/fd"
        try:
            if any(os.path.realpath(os.path.join(fd_dir, fd)) == target for fd in os.listdir(fd_dir)):
                return pid
        except OSError:
            continue
    return None


@pytest.mark.slow
@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="finds the writer through /proc")
def test_a_worker_killed_mid_run_does_not_lose_the_study(tmp_path):
    """SIGKILL the worker writing a point's file mid-run: Dask reruns its task on a restarted
    worker, which resumes the file from its last checkpoint."""
    from distributed import Client, LocalCluster

    study = load_study(study_file(tmp_path, '[grid]\nscene.load = [10, 40]\n', pull=8.0))
    killed, finished = {}, threading.Event()

    def kill_a_writer(client):
        while not finished.wait(0.05) and not killed:
            for point in study.points:
                path = study.path(point)
                try:
                    run = open_run(path)
                except (OSError, ValueError):
                    continue
                # a checkpoint committed: before it the rerun starts anew, with nothing to resume
                if run.status == "running" and run.checkpoint_step is not None:
                    pid = holder(path, client.run(os.getpid).values())
                    if pid is not None:
                        os.kill(pid, signal.SIGKILL)
                        killed[path.name] = pid
                        break

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        watcher = threading.Thread(target=kill_a_writer, args=(client,))
        watcher.start()
        try:
            rows = run_study(study, scheduler=cluster.scheduler_address, threads=1, progress=False)
        finally:
            finished.set()
            watcher.join()
    assert len(killed) == 1, "no worker was killed while it wrote a run"
    assert [r["status"] for r in rows] == ["complete", "complete"], rows
    runs = {r["file"]: open_run(study.out / r["file"]) for r in rows}
    assert all(run.complete for run in runs.values())
    assert {name for name, run in runs.items() if "resumed_from_step" in run.metadata} == set(killed)


@pytest.mark.slow
def test_sequential_without_dask_records_a_failed_point_and_goes_on(tmp_path):
    """dt = 0.5 is far above the stability limit: that point blows up, the other completes."""
    path = study_file(tmp_path, '[[points]]\nnumerics.dt = 0.02\n\n[[points]]\nnumerics.dt = 0.5\n')
    code = ("import sys; sys.modules['distributed'] = None; "
            "from taichi_adhesion.cli.commands import main; "
            "sys.exit(main(['study', *sys.argv[1:]]))")
    res = subprocess.run([sys.executable, "-c", code, str(path), "--threads", "1"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 3, res.stderr
    assert "Dask is not installed: running the points sequentially" in res.stderr
    assert "1 of 2 points failed" in res.stderr
    good, bad = read_csv(tmp_path / "s" / "summary.csv")
    assert good["file"] == "numerics.dt=+0.02.h5" and good["status"] == "complete"
    assert math.isfinite(float(good["Fx"]))
    assert bad["status"] == "failed" and bad["error"].startswith("RunFailed: ") and bad["Fx"] == "nan"
    assert open_run(tmp_path / "s" / bad["file"]).status == "failed"


@pytest.mark.parametrize("body,match", [
    ('[grid]\n"ball.U0adh" = [-0.1, 0.5]\n', r"s.toml:9: Ball.U0adh = 0.5 is invalid: must be <= 0"),
    ("[grid]\nball.R9 = [1]\n", r"s.toml:9: ball.R9 = 1 is invalid: unknown field of ball; fields: R, U0rep, "),
    ("[grid]\nscene.speed = [1]\n", r"s.toml:9: scene.speed = 1 is invalid: scene keys are load, vx, t_end"),
    ("[grid]\nscene.load = 3\n", r"s.toml:9: scene.load = 3 is invalid: a \[grid\] entry is a non-empty list"),
    ("[grid]\nscene.vx = [1, 0]\n", r"s.toml:9: phase 'pull': vx = 0 is invalid: a 'pull' phase needs vx != 0"),
    ("[[points]]\nscene.load = 1\n[[points]]\nscene.load = 'heavy'\n",
     r"s.toml:11: scene 'short': load = 'heavy' is invalid: must be a finite number"),
    ("[[points]]\nscene.load = 1\n[[points]]\nball.R = 9\n", r"points = .* must all set the same keys"),
    ("[grid]\n'slab.columns' = [20, 30]\n", r"slab.columns = 30 is invalid: this key is swept"),
    ("[grid]\nx = [1]\n", r"s.toml:9: x = 1 is invalid: keys are GROUP.FIELD"),
    ("[gird]\nscene.load = [1]\n", r"s.toml:8: gird = .* allowed tables are \[study\], \[set\], \[grid\]"),
    ("", r"s.toml: a study needs either a \[grid\] table or \[\[points\]\] tables"),
])
def test_bad_study_files_name_the_key(tmp_path, body, match):
    with pytest.raises(ValueError, match=match):
        load_study(study_file(tmp_path, body))


@pytest.mark.parametrize("flags,match", [
    ([], "s.toml:3: preset = 'best' is invalid: allowed values are paper"),
    (["--arch", "tpu"], "--arch = 'tpu' is invalid: allowed values are cpu, gpu"),
    (["--workers", "0"], "--workers must be a whole number >= 1, got '0'"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers applies to the LocalCluster only"),
])
def test_bad_input_through_the_command_line_is_one_line(tmp_path, capsys, flags, match):
    path = study_file(tmp_path, "[grid]\nscene.load = [1]\n")
    if not flags:
        path.write_text(path.read_text().replace('window = 1.0', 'preset = "best"'))
    try:
        status = main([str(path), *flags])
    except SystemExit as e:  # argparse's errors, as in cli/args.py
        status = e.code
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0], err
    assert not (tmp_path / "s").exists()  # nothing ran


@pytest.mark.slow
def test_changed_fixed_settings_do_not_reuse_old_runs(tmp_path):
    """A complete run of other parameters under a point's name is an error, not reused."""
    path = study_file(tmp_path, "[grid]\nscene.load = [10]\n", pull=0.2)
    study = load_study(path)
    assert [r["status"] for r in run_study(study, workers=1, threads=1, progress=False)] == ["complete"]
    changed = load_study(path, settings=[("ball", "U0adh", -0.2)])
    with pytest.raises(ValueError, match=r"load=\+10.h5 is a complete run of other parameters"):
        run_study(changed, progress=False)


def test_register_adds_the_study_subcommand():
    parser = argparse.ArgumentParser(prog="taichi-adhesion")
    register_study(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["study", "s.toml", "--workers", "3", "--set", "bonds.K0=10"])
    assert args.handler is cmd_study and args.workers == 3
    assert args.settings == [("bonds", "K0", 10)]


# --- the stick–slip columns -------------------------------------------------------------------
VX, PULL = 2.0, 4.0  # the pull phase from t = 2.4 to 6.4, a record every 0.04: 12.5 per a/V


@pytest.fixture(scope="module")
def pulled(tmp_path_factory, slab_cache, taichi_runtime):
    """A study of two points run in this process (without Dask): the scene cut before its
    pull phase, and whole; slide_skip = 1 (0.5 in time at Vx = 2)."""
    tmp_path = tmp_path_factory.mktemp("pulled")
    path = study_file(tmp_path, f'"scene.vx" = {VX}\n"scene.record_every" = 2\n\n'
                                '[[points]]\nscene.t_end = 2.4\n\n[[points]]\nscene.t_end = 6.4\n',
                      pull=PULL, head="slide_skip = 1.0\n")
    study = load_study(path)
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(sys.modules, "distributed", None)
        rows = run_study(study, threads=taichi_runtime.threads, progress=False)
    return study, rows


@pytest.mark.slow
def test_the_summary_has_the_stick_slip_analysis_of_the_last_pull(pulled):
    """The columns are stickslip's on the same run, over the pull phase from slide_skip / Vx
    after its start; summary.h5 holds numbers as floats and text as strings."""
    study, rows = pulled
    header = list(read_csv(study.out / "summary.csv")[0])
    assert header == ["scene.t_end", *COLUMNS]
    assert header[header.index("detached") + 1:header.index("status")] == list(FRICTION_COLUMNS)
    row = read_csv(study.out / "summary.csv")[1]
    assert row["status"] == "complete" and row["error"] == "" and row["regime"] in \
        ("steady", "periodic", "irregular")
    run = open_run(study.out / row["file"])
    t, f, v, a = stickslip.friction_signal(run, skip=1.0 / VX)
    assert 2.4 + 1.0 / VX <= t[0] + 1e-9 < 2.4 + 1.0 / VX + 0.04 and v == VX
    r = stickslip.analyse(t, f, v, a)
    other = stickslip.sensitivity(t, f, v, a)
    expected = {"friction": np.mean(f), "friction_std": np.std(f, ddof=1),
                "friction_sem": stickslip.standard_error(f), "regime": r.classification,
                "regime_x0.5": other[0.5], "regime_x2": other[2.0],
                "ss_events": len(r.stick_slip_intervals), "lattice_events": r.lattice.sum(),
                "ss_period": r.period, "ss_cv": r.cv, "drop_median": r.drop_median,
                "peak_frequency": r.peak_frequency, "peak_fraction": r.peak_fraction,
                "washboard_fraction": sum(w.power_fraction for w in r.washboard),
                "resolved": "yes"}
    assert set(expected) == set(FRICTION_COLUMNS)
    for c, value in expected.items():
        if c in TEXT_COLUMNS:
            assert row[c] == value, c
        else:
            assert float(row[c]) == pytest.approx(value, nan_ok=True), c
    for c in ("friction", "friction_std", "peak_frequency", "peak_fraction", "washboard_fraction"):
        assert math.isfinite(float(row[c])), c
    assert float(row["friction"]) > 0 and 0 < float(row["washboard_fraction"]) <= 1
    assert int(row["ss_events"]) + int(row["lattice_events"]) == len(r.intervals)
    with h5py.File(study.out / "summary.h5", "r") as h5:
        for c in FRICTION_COLUMNS:
            if c in TEXT_COLUMNS:
                assert [s.decode() for s in h5[c][()]] == ["", row[c]], c
            else:
                assert h5[c].dtype == np.float64 and math.isnan(h5[c][0]), c
                assert h5[c][1] == pytest.approx(float(row[c]), nan_ok=True), c


@pytest.mark.slow
def test_a_scene_without_a_pull_phase_has_no_stick_slip_columns(pulled):
    """The point cut before the pull: its other columns filled, these NaN and ''."""
    study, rows = pulled
    row = rows[0]
    assert row["status"] == "complete" and row["error"] == "" and math.isfinite(row["Fx"])
    assert stickslip.last_pull(open_run(study.out / row["file"])) is None
    for c in FRICTION_COLUMNS:
        assert (row[c] == "") if c in TEXT_COLUMNS else math.isnan(row[c]), c


@pytest.mark.slow
def test_slide_skip_sets_the_span(pulled):
    """The same runs summarised at slide_skip = 3 (1.5 in time): the friction of that span;
    at 8 (in time 4, the whole pull) too few records are left: NaN, no error."""
    study, rows = pulled
    run = open_run(study.out / rows[1]["file"])

    def summary(skip):
        path = study.source.with_name(f"skip{skip}.toml")  # beside the scene file
        text = study.source.read_text()
        path.write_text(text.replace("slide_skip = 1.0", f"slide_skip = {skip}"))
        return summary_rows(load_study(path, out=study.out))[1]

    later = summary(3.0)
    t, f, _, _ = stickslip.friction_signal(run, skip=3.0 / VX)
    assert later["friction"] == pytest.approx(np.mean(f)) != rows[1]["friction"]
    assert len(t) < len(stickslip.friction_signal(run, skip=1.0 / VX)[0])
    past = summary(8.0)
    assert past["error"] == "" and math.isfinite(past["Fx"]) and math.isnan(past["friction"])
    assert past["regime"] == ""


@pytest.mark.slow
def test_a_failing_analysis_keeps_the_row(pulled, monkeypatch):
    """The row keeps its other columns, and says why in ``error``."""
    study, _ = pulled

    def fail(*args, **kwargs):
        raise ValueError("no analysis")

    monkeypatch.setattr(stickslip, "analyse", fail)
    row = summary_rows(study)[1]
    assert row["status"] == "complete" and math.isfinite(row["Fx"]) and math.isnan(row["friction"])
    assert row["error"] == "ValueError: no analysis"


@pytest.mark.parametrize("value", ["-1", "inf", "nan", "'far'", "true"])
def test_a_bad_slide_skip_names_the_line(tmp_path, value):
    path = study_file(tmp_path, "[grid]\nscene.load = [1]\n", head=f"slide_skip = {value}\n")
    with pytest.raises(ValueError, match=r"s.toml:4: slide_skip = .* is invalid: must be a finite "
                                         r"number >= 0"):
        load_study(path)


def test_plot_by_chooses_the_keys_that_split_the_diagrams(tmp_path):
    """Every other swept key splits the phase diagrams by default; ``plot_by = []`` (a record
    interval set per speed, as examples/speed_sweep.toml does) draws one of every point; a key
    that is no other swept key is refused, naming its line."""
    from taichi_adhesion.studies.study import load_study, plot_study

    def diagrams(path):
        study = load_study(path)
        study.out.mkdir(exist_ok=True)
        rows = [{**dict(p.values), "Fx": -1.0 - i, "detached": "no"} for i, p in enumerate(study.points)]
        return sorted(p.name for p in plot_study(study, rows))

    points = "".join(f'[[points]]\n"scene.vx" = {v}\n"scene.load" = {P}\n"scene.record_every" = {e}\n'
                     for v, e in ((0.5, 20), (2.0, 5)) for P in (10, 40))
    axes = 'plot = ["scene.vx", "scene.load"]\n'
    assert diagrams(study_file(tmp_path, points, head=axes)) == \
        ["phase_record_every=+20.png", "phase_record_every=+5.png"]
    assert diagrams(study_file(tmp_path, points, head=axes + "plot_by = []\n", name="one.toml")) == ["phase.png"]
    with pytest.raises(ValueError, match=r"one.toml:5: plot_by = \['scene.vx'\] is invalid: a list of "
                                         r"the swept keys not on the plot axes: scene.record_every"):
        load_study(study_file(tmp_path, points, head=axes + 'plot_by = ["scene.vx"]\n', name="one.toml"))
