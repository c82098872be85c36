"""Figures 2–6 (taichi_adhesion.plot.figures, scripts/make_figures.py): the drawing functions on
synthetic run files (no simulation), and the --quick pipeline end to end in a subprocess."""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib import colors as mcolors

from taichi_adhesion.plot import figures as F
from taichi_adhesion.analysis import field_claims, runs
from taichi_adhesion.io.h5md import RunWriter, open_run
from taichi_adhesion.lattice import triangular
from taichi_adhesion.simulate.observables import OBSERVABLES
from taichi_adhesion.params import ModelParams
from taichi_adhesion.scene import paper
from taichi_adhesion.studies import paper_figures

ROOT = Path(__file__).resolve().parents[1]
OMEGA = 0.05
"""Angular velocity of the synthetic rigid rotation: vorticity 2Ω everywhere."""


def synthetic_run(path: Path, *, load: float = 25.0, scale: float = 1.0, t_end: float = 12.0,
                  n_snapshots: int = 13, columns: int = 24, rows: int = 8, R: float = 6.0,
                  status: str = "complete", bonded_until: float = -1.0):
    """A run file shaped like the runner's, for the paper scene cut at ``t_end``: a triangular
    slab of spacing ``scale`` in rigid rotation at OMEGA·exp(−((t − 6)/3)²) about the ball,
    which sits on it and moves at Vx = 1 after t = 12; a snapshot every 4th record; the top
    row bonded to the ball in the snapshots up to t = ``bonded_until``."""
    params = ModelParams().replace(slab={"columns": columns, "rows": rows}, ball={"R": R})
    lattice = triangular(params.slab)
    x0 = lattice.positions * scale
    top = lattice.top
    surface = float(x0[top, 1].mean())
    scene = paper(load).truncated(t_end)
    centre = np.array([x0[:, 0].mean(), surface + R])
    w = RunWriter(path, n_particles=len(x0), box=np.array([[-20.0, -5.0], [60.0, 40.0]]),
                  parameters={"model": params.to_dict(), "scene": scene.to_dict(),
                              "reference": {"surface_y": surface, "top": top.tolist()}},
                  metadata={"creator_version": "test"}, observables=OBSERVABLES,
                  snapshot_fields=("position", "velocity", "attached"))
    times = np.linspace(0.0, t_end, 4 * (n_snapshots - 1) + 1)
    for k, t in enumerate(times):
        ball = centre + np.array([max(t - 12.0, 0.0), -0.1 * t])
        values = {name: (np.zeros(shape) if shape else 0.0) for name, shape in OBSERVABLES.items()}
        values.update(contact_length=10.0 + load * 0.1 * math.tanh(t), Fx=-0.1 * load * (t > 12),
                      Fz=load * (1 - math.exp(-t)), indentation=0.01 * load * t, ball_position=ball,
                      phase=float(0 if t < 2 else 1 if t < 12 else 2))
        w.write_observables(k, float(t), values)
        if k % 4 == 0:
            a = math.exp(-((t - 6.0) / 3.0) ** 2)
            r = x0 - centre
            v = OMEGA * a * np.stack([-r[:, 1], r[:, 0]], axis=1)
            attached = np.zeros(len(x0), dtype=np.int8)
            attached[top] = t <= bonded_until
            w.write_snapshot(k, float(t), position=x0, velocity=v, attached=attached)
    w.set_status(status)
    w.close()
    return open_run(path)


@pytest.fixture
def run(tmp_path):
    return synthetic_run(tmp_path / "paper_P+25.h5", t_end=20.0, n_snapshots=21)


# --------------------------------------------------------------- reading the run file


def test_phases_and_selection(run):
    spans = runs.phases(run)
    assert [p.name for p in spans] == ["relax", "load", "pull"]
    assert [p.end for p in spans] == [2.0, 12.0, 20.0]
    assert runs.phase_at(run, 1.0).name == "relax" and runs.phase_at(run, 12.5).name == "pull"
    assert runs.pull_speed(run) == 1.0 and runs.load_of(run) == 25.0 and runs.ball_radius(run) == 6.0
    t = run.snapshots["position"].time
    assert t[runs.last_snapshot_in(run, "pull")] == 20.0
    assert t[runs.fastest_snapshot_in(run, "load")] == 6.0  # the rotation peaks at t = 6
    with pytest.raises(ValueError, match="no phase 'lift'"):
        runs.last_snapshot_in(run, "lift")


def test_figure5_snapshot_is_the_fastest_while_the_ball_still_holds_the_slab(tmp_path):
    # The rotation peaks at t = 6; the ball lets go after t = 4: Fig. 5 shows t = 4 (lifting),
    # not the faster t = 6 after release.
    run = synthetic_run(tmp_path / "lift_P-40.h5", load=-40.0, n_snapshots=13, bonded_until=4.0)
    t = run.snapshots["position"].time
    assert list(t[runs.contact_snapshots_in(run, "load")]) == [3.0, 4.0]
    assert t[runs.fastest_snapshot_in(run, "load", in_contact=True)] == 4.0
    assert t[runs.fastest_snapshot_in(run, "load")] == 6.0
    # Fig. 5's claims read the same lifting stage (the old selection took t = 4…8).
    assert list(t[field_claims.lifting_snapshots(run)]) == [3.0, 4.0]
    assert list(t[field_claims.loading_snapshots(run)]) == [4.0, 5.0, 6.0, 7.0, 8.0]
    gone = synthetic_run(tmp_path / "gone.h5", load=-40.0, bonded_until=1.0)
    with pytest.raises(ValueError, match="no snapshot of the 'load' phase has a bonded"):
        runs.fastest_snapshot_in(gone, "load", in_contact=True)


@pytest.mark.parametrize("scale", [1.0, 1.25])
def test_lattice_spacing_is_the_median_bond(tmp_path, scale):
    run = synthetic_run(tmp_path / "s.h5", scale=scale)
    assert runs.lattice_spacing(run) == pytest.approx(scale, rel=1e-12)
    # Without usable slab parameters: the median nearest-neighbour distance.
    assert runs._nearest_neighbour_spacing(run.snapshots["position"].value[0]) == pytest.approx(scale)


def test_field_frame_of_a_rigid_rotation(run):
    k = runs.fastest_snapshot_in(run, "load")
    frame = runs.field_frame(run, k)
    interior = np.isfinite(frame.vorticity)
    assert interior.sum() > 0.9 * len(interior)
    np.testing.assert_allclose(frame.vorticity[interior], 2 * OMEGA, rtol=1e-9)
    np.testing.assert_allclose(frame.divergence[interior], 0.0, atol=1e-9)
    np.testing.assert_allclose(frame.ball, run["ball_position"][4 * k])
    assert frame.phase == "load" and frame.time == 6.0


def test_window_limits_and_arrow_sites(run):
    frame = runs.field_frame(run, 6)
    win = F.field_window(frame)
    assert win.x1 - win.x0 <= 6 * frame.R + 1e-9
    assert win.y0 < frame.positions[:, 1].min() and win.y1 >= frame.ball[1] + frame.R
    lim = F.field_limits([frame], [win])
    assert 0 < lim.speed and lim.vorticity == pytest.approx(2 * OMEGA)
    assert lim.arrow <= lim.speed and f"{lim.arrow:e}"[0] in "125"
    sites = F.arrow_sites(frame.positions, 3.0)
    assert 0 < len(sites) < len(frame.positions) and len(set(sites)) == len(sites)


# ----------------------------------------------------------------------- the figures


def test_load_colours_follow_the_caption():
    pos = [25, 50, 75, 100]
    assert F.load_colour(-50, pos) == mcolors.to_rgb("red")
    assert F.load_colour(-10, pos) == mcolors.to_rgb("blue")
    assert F.load_colour(100, pos) == (0.0, 0.0, 0.0)
    r, g, b = F.load_colour(25, pos)
    assert r > 0.5 and b > 0.5 and g == 0.0  # magenta
    assert len({F.load_colour(p, pos) for p in [-50, -45, -10, -5, 0, *pos]}) == 9


def test_figure2_draws_every_load_with_phase_lines(tmp_path):
    loads = [-50.0, -10.0, 0.0, 25.0, 100.0]
    runs = [synthetic_run(tmp_path / f"p{p:+g}.h5", load=p, t_end=20.0,
                          status="failed" if p == -50 else "complete")
            for p in loads]
    fig = F.figure2(runs)
    axes = fig.axes[:4]
    for ax in axes:
        assert ax.get_ylabel().endswith("dimensionless)")
        dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert [ln.get_xdata()[0] for ln in dashed] == [2.0, 12.0]  # the phase changes
        assert len(ax.get_lines()) == len(loads) + len(dashed)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[0].startswith("P = \u221250 (failed") and labels[-1] == "P = 100"
    assert axes[2].get_xlabel() == "t (dimensionless)"
    paths = F.save(fig, tmp_path / "out", "fig2")
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_figure_fields_has_three_labelled_panels(run, tmp_path):
    fig = F.figure_fields(run, runs.last_snapshot_in(run, "pull"), title="Figure 3")
    panels, bars = fig.axes[:3], fig.axes[3:]
    assert len(bars) == 3 and all(b.get_ylabel() for b in bars)
    assert [ax.get_title(loc="left")[:3] for ax in panels] == ["(a)", "(b)", "(c)"]
    assert all(any(type(c).__name__ == "Circle" for c in ax.patches) for ax in panels)
    assert all(len(ax.collections) >= 2 for ax in panels[1:])  # scatter + quiver
    assert "t = 20.00 (pull phase)" in fig._suptitle.get_text()
    paths = F.save(fig, tmp_path, "fig3")
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_figure6_space_time_maps(run, tmp_path):
    fig = F.figure6(run)
    ax_v, ax_g = fig.axes[:2]
    mesh = ax_v.collections[0]
    assert mesh.get_array().shape == (len(run.snapshots["position"]), 400)
    # dashed lines at the phase changes t = 2 (black) and t = 12 (magenta)
    lines = [(ln.get_ydata()[0], ln.get_color()) for ln in ax_v.get_lines()]
    assert lines == [(2.0, "k"), (12.0, "m")]
    assert ax_v.get_ylabel() == "t (dimensionless)"
    paths = F.save(fig, tmp_path, "fig6")
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_figures_module_does_not_import_taichi():
    code = ("import sys, taichi_adhesion.plot.figures, taichi_adhesion.plot.video\n"
            "print('taichi' in sys.modules, 'taichi_adhesion.engine' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


# ------------------------------------------------------------ the script, end to end


def quick_dirs(factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """The runs directory and environment shared by the --quick script tests of this session
    (figures and videos): the slab is minimised once, complete runs are reused."""
    base = factory.getbasetemp()
    runs, cache = base / "quick-runs", base / "quick-cache"
    runs.mkdir(exist_ok=True)
    cache.mkdir(exist_ok=True)
    env = {**os.environ, "TAICHI_ADHESION_CACHE": str(cache)}
    return runs, env


def run_script(name: str, *args: str, env: dict[str, str], timeout: float = 400):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / name), *args], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out


@pytest.mark.slow
def test_make_figures_quick(tmp_path_factory):
    """The figures' 20 runs (whatever the videos' test, which shares `runs`, wrote before)."""
    runs, env = quick_dirs(tmp_path_factory)
    out = tmp_path_factory.mktemp("figures")
    first = run_script("make_figures.py", "--quick", "--runs", str(runs), "--out", str(out),
                       "--jobs", "2", env=env)
    for n in range(2, 7):
        png, pdf = out / f"fig{n}.png", out / f"fig{n}.pdf"
        assert png.stat().st_size > 50_000, png
        assert pdf.stat().st_size > 20_000, pdf
    made = paper_figures.runs_dir(runs, True)
    wanted = {job.path for jobs in paper_figures.figure_jobs(made, True).values() for job in jobs}
    wanted |= {job.path for job in paper_figures.validation_jobs(made, True)}
    assert len(wanted) == 20  # 12 for the figures, 8 for validation:
    assert made / "paper_P-30.h5" in wanted and made / "paper_P-20.h5" in wanted  # levitation
    assert len([p for p in wanted if p.name.startswith("hold_P")]) == 5 and made / "still_P+0.h5" in wanted
    written = set(made.glob("*.h5"))
    assert wanted <= written and all(open_run(p).complete for p in wanted)
    # Nothing else but the videos' runs: under xdist their test may have run first into `runs`.
    videos = {job.path for job in paper_figures.video_jobs(made, True).values()}
    assert written - wanted <= videos, sorted(p.name for p in written - wanted - videos)
    assert "runs to simulate" in first.stdout
    # A second call re-simulates nothing.
    again = run_script("make_figures.py", "--quick", "--runs", str(runs), "--out", str(out),
                       "--only", "2", env=env)
    assert "to simulate" not in again.stdout and again.stdout.count("complete, reused") == 17
