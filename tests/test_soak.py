"""The soak test's package code (scripts/soak.py; issue 36 item 2) on synthetic inputs: its
measures (analysis/soak.py), its observer and scene (studies/soak.py) and the splice of its part
into docs/soak.md (studies/soak_report.py). The script itself: tests/test_script_smoke.py."""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from taichi_adhesion.analysis.energy import Balance
from taichi_adhesion.analysis.soak import (books_per_window, bytes_per_record, leg_friction,
                                           rates, records_at, slope, trend)
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import Slab
from taichi_adhesion.analysis.soak import Leg
from taichi_adhesion.studies.soak import Monitor, Window, far_automata, soak_scene
from taichi_adhesion.studies.soak_report import BEGIN, END, Context, report, spliced
from taichi_adhesion.terms import CONSERVATIVE, KINETIC, LEDGER

DOC = Path(__file__).resolve().parents[1] / "docs" / "soak.md"


def test_rates_are_steps_over_wall_time_per_window():
    np.testing.assert_array_equal(rates([0, 10, 30], [0.0, 0.5, 2.5]), [20.0, 10.0])


def test_trend_compares_the_last_tenth_with_the_first():
    values = np.full(20, 7.0)
    values[:2], values[-2:] = (100.0, 102.0), (96.0, 98.0)  # means 101 and 97
    assert trend(values) == pytest.approx(97 / 101 - 1, abs=1e-15)
    assert trend([4.0, 5.0]) == pytest.approx(0.25, abs=1e-15)  # at least one value each
    with pytest.raises(ValueError, match="fraction"):
        trend([1.0, 2.0], fraction=0.6)


def test_slope_of_a_line_and_bytes_per_record_of_a_linear_file():
    steps = np.array([0, 100, 200, 300])
    assert slope(steps, 3.0 * steps + 2.0) == pytest.approx(3.0, abs=1e-12)
    records = records_at([0, 10, 20, 25, 30, 40], [0, 20, 30, 40])  # 25: a phase's end
    np.testing.assert_array_equal(records, [1, 3, 5, 6])
    per_record, added = bytes_per_record(1000 + 50 * records, records)
    np.testing.assert_allclose(per_record, [1050, 1150 / 3, 250, 1300 / 6], rtol=1e-15)
    assert added == pytest.approx(50.0, abs=1e-9)
    with pytest.raises(ValueError, match="distinct"):
        slope([1, 1], [2, 3])


def test_leg_friction_is_the_mean_fx_of_each_leg():
    phase = np.array([0, 1, 2, 2, 2, 3, 3, 2.0])
    fx = np.array([9.0, 9.0, 1.0, 2.0, 3.0, -4.0, -6.0, 6.0])
    legs = leg_friction(phase, fx, [(2, "pull0", 1.0), (3, "pull1", -1.0), (4, "pull2", 1.0)])
    assert [(g.name, g.vx, g.records, g.mean_fx) for g in legs] == [
        ("pull0", 1.0, 4, 3.0), ("pull1", -1.0, 2, -5.0)]  # pull2 has no record


def synthetic_balance(residual: np.ndarray) -> Balance:
    """One record per entry of ``residual``, at k = 0, 1, ...: each column's work k·(its index
    + 1), ΔKE the kinetic columns' sum plus ``residual``, ΔU = −Σ conservative W + 0.5·k (so
    ε = 0.5·k − W_drive − W_events)."""
    k = np.arange(float(len(residual)))
    columns = {c: (i + 1) * k for i, c in enumerate(LEDGER)}
    conservative = np.sum([columns[c] for c in CONSERVATIVE], axis=0)
    kinetic = np.sum([columns[c] for c in KINETIC], axis=0) + residual
    return Balance(time=k, kinetic=kinetic, potential=-conservative + 0.5 * k, columns=columns)


def test_books_per_window_from_a_synthetic_balance():
    residual = np.array([0.0, 1e-12, 0.0, 3e-12, 0.0])
    b = synthetic_balance(residual)
    scale = sum(range(1, len(LEDGER) + 1))  # Σ|W| per unit of k
    drive, events = LEDGER.index("drive") + 1, LEDGER.index("events") + 1
    eps_per_k = 0.5 - drive - events
    dissipation = LEDGER.index("dissipation") + 1
    books = books_per_window(b, np.array([0, 10, 20, 30, 40]), np.array([0, 20, 40]))
    assert [(w.start, w.end) for w in books] == [(0, 20), (20, 40)]
    assert books[0].identity == pytest.approx(1e-12 / scale, rel=1e-12)  # record at step 10
    assert books[1].identity == pytest.approx(3e-12 / (3 * scale), rel=1e-12)
    assert books[1].mismatch == pytest.approx(4 * eps_per_k, rel=1e-12)
    assert books[1].mismatch_change == pytest.approx(2 * eps_per_k, rel=1e-12)
    assert books[0].dissipated == pytest.approx(-2 * dissipation, rel=1e-12)
    assert books_per_window(b, np.array([0, 10, 20, 30, 40]), np.array([40, 50])) == []


def test_the_splice_keeps_the_rest_of_docs_soak_md_byte_for_byte():
    page = DOC.read_text()
    head, rest = page.split(BEGIN)
    tail = rest.split(END)[1]
    out = spliced(page, "# Soak test\n\nnew numbers\n")
    assert out == f"{head}{BEGIN}\n# Soak test\n\nnew numbers\n{END}{tail}"
    assert "## Faults" in tail and "## Kill storm" in tail and "## The guard and the books" in tail
    assert spliced(out, "# Soak test\n\nnew numbers") == out  # again: the same page


def test_a_page_without_markers_gets_them_at_its_top_and_bad_markers_are_refused():
    assert spliced("", "part") == f"{BEGIN}\npart\n{END}\n"
    assert spliced("## Faults\n", "part") == f"{BEGIN}\npart\n{END}\n\n## Faults\n"
    for bad in (f"{END}\n{BEGIN}\n", f"{BEGIN}\n{BEGIN}\n{END}\n", f"{BEGIN}\n"):
        with pytest.raises(ValueError, match="markers"):
            spliced(bad, "part")


def test_the_soak_scene_alternates_its_pulls_and_ends_at_the_steps():
    scene = soak_scene(1000, 0.02, load=25.0, leg=5.0)
    assert [(p.name, p.vx, p.duration) for p in scene.phases[2:]] == [
        ("pull0", 1.0, 5.0), ("pull1", -1.0, 3.0)]
    assert sum(p.duration for p in scene.phases) == pytest.approx(20.0, abs=1e-12)
    with pytest.raises(ValueError, match="leg = 0"):
        soak_scene(1000, 0.02, leg=0)
    assert scene.record_every == 10 and soak_scene(1000, 0.02, record_every=1).record_every == 1
    with pytest.raises(ValueError, match="record_every"):
        soak_scene(1000, 0.02, record_every=0)


def test_far_automata_are_the_free_outer_tenth_of_the_columns():
    lattice = triangular(Slab(columns=20, rows=3))
    far = far_automata(20, 3, lattice.fixed)
    assert list(far) == [20, 21, 38, 39, 40, 41, 58, 59]  # rows 1 and 2; row 0 is glued
    with pytest.raises(ValueError, match="fraction"):
        far_automata(20, 3, lattice.fixed, fraction=0.5)


def test_the_monitor_reads_a_window_every_window_steps(tmp_path):
    run_file = tmp_path / "run.h5"
    run_file.write_bytes(b"x" * 123)
    monitor = Monitor(20, run_file, np.array([0, 2]))
    x = np.zeros((3, 2))
    for steps in (0, 10, 20):
        monitor(SimpleNamespace(steps=steps, positions=x + [[steps, 0], [0, 0], [0, steps]]))
    assert [w.step for w in monitor.windows] == [0, 20]
    assert monitor.windows[1].far_drift == (10.0, 10.0)  # automata 0 and 2: (20, 0), (0, 20)
    assert monitor.windows[1].file_bytes == 123
    # both read (the peak, ru_maxrss, is updated lazily: it may lag the current RSS a little)
    assert monitor.windows[1].rss > 0 and monitor.windows[1].peak_rss > 0


def test_the_report_states_each_criterion_from_synthetic_windows():
    record_steps = np.arange(0, 1001, 10)  # 101 records
    rate = np.array([100.0] * 9 + [104.0])  # the last tenth 4 % faster than the first
    wall = np.concatenate([[0.0], np.cumsum(100 / rate)])
    windows = [Window(100 * k, wall[k], 200 + 0.1 * k, 250.0, 1000 + 80 * (10 * k + 1),
                      (0.0, 0.0)) for k in range(11)]  # RSS +0.1 MiB per 100 steps
    legs = [Leg("pull0", 1.0, 40, -2.0), Leg("pull1", -1.0, 40, 3.0), Leg("pull2", 1.0, 20, -4.0)]
    ctx = Context("provenance", "complete", record_steps)
    page = report(ctx, windows, synthetic_balance(np.zeros(101)), legs)
    assert "**Shortened run**: 1000 steps" in page
    assert "to the last: +4.0% (criterion: under 5%: **holds**)" in page
    assert "slope +1e+03 MiB per 10^6 steps" in page and "80 bytes per added record" in page
    assert "Legs at Vx = +1 (2): mean Fx -3, spread (max − min) 2." in page
    assert "(criterion 1e-10: **holds**)" in page
    residual = np.full(101, 2e-10 * sum(range(1, len(LEDGER) + 1)))  # 2e-10 of Σ|W| at k = 1
    residual[0] = 0.0  # the first record: no change yet
    assert "(criterion 1e-10: **fails**)" in report(ctx, windows, synthetic_balance(residual), legs)
    assert "Fewer than two window readings" in report(ctx, windows[:1],
                                                      synthetic_balance(np.zeros(101)), legs)
