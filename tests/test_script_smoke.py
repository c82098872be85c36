"""One smoke test per report script that has none elsewhere: each runs as a subprocess on a tiny
input and its real output is checked (the computations are tested through the package; this is
the driver: its arguments, calls and the page it writes). compare_runs.py is run by
test_compare_runs.py, make_figures.py and make_videos.py by their --quick tests."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from taichi_adhesion.analysis.energy import balance
from taichi_adhesion.analysis.validation import SPECS
from taichi_adhesion.analysis.validation_report import LOADS
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.studies.kinetics_checks import SPEEDS
from taichi_adhesion.studies.soak_report import END
from taichi_adhesion.studies.study import load_study

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow

TINY_SCENE = """[scene]
name = "speed_sweep"
load = 25.0
record_every = 5
contact_every = 5
snapshot_every = 0

[[phase]]
name = "relax"
duration = 1.0
ball = "rest"

[[phase]]
name = "load"
duration = 3.0
ball = "load"

[[phase]]
name = "pull"
duration = 100.0
ball = "pull"
vx = 1.0
"""


def script(name: str, *args: str, env: dict[str, str] | None = None,
           timeout: float = 600) -> subprocess.CompletedProcess:
    """scripts/NAME.py run with ``args`` from the repository's root."""
    return subprocess.run([sys.executable, str(ROOT / "scripts" / f"{name}.py"), *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=timeout)


def tiny_study(tmp_path: Path, name: str, head: str, points: list[dict[str, float]]) -> Path:
    """A study file over TINY_SCENE whose points are all run here (no Dask), the study's
    command having nothing left to do."""
    (tmp_path / "scene.toml").write_text(TINY_SCENE)
    body = "".join("[[points]]\n" + "".join(f'"{k}" = {v}\n' for k, v in p.items()) + "\n"
                   for p in points)
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[study]\nscene = "scene.toml"\nout = "{name}_runs"\nwindow = 2.0\n'
                    f'slide_skip = 1.0\nplot = ["scene.vx", "scene.load"]\n{head}\n{body}')
    study = load_study(path)
    for p in study.points:
        study.path(p).parent.mkdir(parents=True, exist_ok=True)
        run(study.path(p), p.params, p.scene, progress=False)
    return path


def table_rows(page: str, heading: str) -> list[str]:
    """The data rows of the first table under ``heading`` (its header and rule left out)."""
    lines = page[page.index(heading):].splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("|"))
    end = next((k for k in range(start, len(lines)) if not lines[k].startswith("|")), len(lines))
    return lines[start + 2:end]


def test_friction_figures_writes_the_page_and_figures_7_8(tmp_path, env):
    points = [{"scene.load": load, "scene.vx": 1.0, "scene.t_end": 10.0, "numerics.dt": 0.02,
               "slab.columns": 200, "slab.rows": 4, "ball.R": 6.0} for load in (25.0, -5.0)]
    study = tiny_study(tmp_path, "speeds", 'plot_by = []', points)
    done = script("friction_figures", "--study", str(study), "--checks", "", "--out",
                  str(tmp_path / "docs"), env=env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    page = (tmp_path / "docs" / "friction_speeds.md").read_text()
    assert f"`taichi-adhesion study {study}`" in page
    for heading in ("## Friction and regime per speed", "## The contact map"):
        rows = table_rows(page, heading)
        assert [r.split(" | ")[:2] for r in rows] == [["| 25", "1"], ["| -5", "1"]], heading
    assert "| the sweep point |" in page  # the checks' base: Vx = 1, P = 25
    for n in (7, 8):
        assert (tmp_path / "docs" / "figures" / f"fig{n}.png").stat().st_size > 20_000


def test_kinetic_figures_writes_the_page_figures_9_10_and_its_video(tmp_path, env):
    points = [{"adhesion.seed": 0, "scene.load": 25.0, "scene.vx": vx, "scene.t_end": 4.0 + 6 / vx,
               "slab.columns": 40, "slab.rows": 8, "ball.R": 8.0} for vx in (1.0, 2.0)]
    study = tiny_study(tmp_path, "kinetic", 'preset = "kinetic"\nplot_by = []', points)
    out, videos = tmp_path / "docs", tmp_path / "videos"
    done = script("kinetic_figures", "--study", str(study), "--regimes", str(study), "--out",
                  str(out), "--videos", str(videos), env=env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    speeds_page = (out / "kinetic_speeds.md").read_text()
    regimes_page = (out / "kinetic_regimes.md").read_text()
    for page, heading in ((speeds_page, "## τ per speed"),
                          (regimes_page, "# The kinetic preset's regime map")):
        assert "(2 of 2 runs complete)" in page
        rows = table_rows(page, heading)
        assert [r.split(" | ")[:2] for r in rows] == [["| 25", "1"], ["| 25", "2"]], heading
    for n in (9, 10):
        assert (out / "figures" / f"fig{n}.png").stat().st_size > 10_000
    # A study with no complete run leaves its page as it is.
    (out / "kinetic_regimes.md").write_text("kept")
    empty = tmp_path / "none.toml"  # the same points, none of them run
    empty.write_text(study.read_text().replace('out = "kinetic_runs"', 'out = "none_runs"'))
    done = script("kinetic_figures", "--study", str(study), "--regimes", str(empty), "--out",
                  str(out), "--videos", str(videos), env=env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert (out / "kinetic_regimes.md").read_text() == "kept"
    assert f"left {out / 'kinetic_regimes.md'} as it is" in done.stdout


def test_validate_scores_every_claim_of_a_preset(tmp_path):
    from test_summary import synthetic

    runs = tmp_path / "runs" / "x"
    runs.mkdir(parents=True)
    model = {"adhesion": {"dv_crit": 1.0}, "ball": {"R": 30.0, "gamma": 0.1}}
    for p in LOADS:
        synthetic(runs / f"paper_P{p:+g}.h5", p, lambda t: 1.0, lambda t: 20.0, model=model)
    out = tmp_path / "validation.md"
    done = script("validate", "--runs", str(tmp_path / "runs"), "--presets", "x", "--out",
                  str(out), "--bench", str(tmp_path / "none.json"))
    assert done.returncode in (0, 1), done.stdout + done.stderr  # 1: a claim fails
    page = out.read_text()
    section = page[page.index("## Preset `x`"):]
    scored = [line.split("`")[1] for line in section.splitlines() if line.startswith("| `")]
    assert scored[:len(SPECS)] == [s.key for s in SPECS]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    n_scored = sum("sanity check, not scored" not in line for line in rows)
    assert n_scored < len(rows)  # fig4_pair is a sanity check: not counted below
    assert f"/{n_scored} claims pass, total margin" in done.stdout
    assert "Sanity checks: `fig4_pair`" in done.stdout and f"wrote {out}" in done.stdout
    assert "No " in page and "taichi-adhesion bench --out" in page  # no bench: says how


def test_soak_reports_the_ledger_and_keeps_the_hand_kept_sections(tmp_path):
    out = tmp_path / "soak.md"
    out.write_text((ROOT / "docs" / "soak.md").read_text())
    kept = out.read_text().split(END)[1]
    done = script("soak", "--steps", "1000", "--leg", "5", "--window", "100", "--threads", "1",
                  "--set", "slab.columns=30", "--set", "slab.rows=8", "--set", "ball.R=8.0",
                  "--run-file", str(tmp_path / "soak.h5"), "--out", str(out), env=dict(os.environ))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    page = out.read_text()
    assert page.split(END)[1] == kept  # ## Faults, ## Kill storm, ## The guard and the books
    assert "Preset `sliding`" in page and "**Shortened run**: 1000 steps" in page
    assert "Status: **complete** after 1000 steps (t = 20.0)" in page
    assert "| 0–100 |" in page and "| 900–1000 |" in page
    assert "| pull0 | +1 | 25 |" in page and "| pull1 | -1 | 15 |" in page  # 5 and 3 time units
    b = balance(open_run(tmp_path / "soak.h5"))
    assert np.all(np.abs(b.residual) <= 1e-10 * b.scale)  # issue 36's criterion in f64
    assert "(criterion 1e-10: **holds**)" in page


def test_kinetics_report_writes_every_check(tmp_path):
    out = tmp_path / "checks.md"
    done = script("kinetics_report", "--out", str(out), timeout=1800)  # ~1 min on an idle core
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    page = out.read_text()
    for heading in ("## Survival at constant force", "## The bound fraction at rest",
                    "## Rupture under a force ramp", "## The continuous law as dt shrinks",
                    "## Dragged bonds"):
        assert heading in page, heading
    assert len(table_rows(page, "## Dragged bonds")) == len(SPEEDS)


def test_parameter_table_of_docs_model_md_is_current():
    done = script("parameter_table", "--check")
    assert done.returncode == 0, done.stderr


def test_energy_ledger_writes_the_books_of_each_run(tmp_path):
    """scripts/energy_ledger.py on a 20 x 8 paper slab to t = 13: four runs (dt and dt/2, with
    and without the adhesion rule), each row's identity at round-off, and ε's ratio between dt
    and dt/2 on the rows at dt."""
    done = script("energy_ledger", "--presets", "paper", "--columns", "20", "--rows", "8",
                  "--t-end", "13", "--out", str(tmp_path), env=dict(os.environ))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    rows = [line.split(" | ") for line in (tmp_path / "energy_ledger.md").read_text().splitlines()
            if line.startswith("| paper")]
    assert [(r[0], r[2]) for r in rows] == [("| paper", "0.02"), ("| paper", "0.01"),
                                             ("| paper, rule off", "0.02"),
                                             ("| paper, rule off", "0.01")]
    assert all(float(r[4]) < 1e-12 for r in rows)  # the identity
    assert all(float(r[-1].rstrip(" |")) > 0 for r in rows[::2])  # ε(dt)/ε(dt/2) given at dt
