"""The contact map's analysis (analysis/contact_map.py) on synthetic maps of known speed,
frequency and wavelength, with the cases that must fail; examples/speed_sweep.toml read as a
study (every point valid, the same sliding distance, dense enough records)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from taichi_adhesion.analysis.contact_map import ContactMap, edges, travel

T = np.arange(0.0, 40.0, 0.05)
XI = np.arange(-15.0, 15.0, 0.25)


def wave(c: float, wavelength: float = 4.0) -> np.ndarray:
    """A square wave of attachment running at c through a contact |ξ| < 10."""
    phase = 2 * np.pi * (XI[None, :] - c * T[:, None]) / wavelength
    return (np.sin(phase) > 0).astype(float) * (np.abs(XI) < 10)


@pytest.mark.parametrize("c", [-1.0, 0.4, 2.5])
def test_travel_recovers_speed_frequency_and_wavelength(c):
    r = travel(wave(c), T, XI)
    assert r.speed == pytest.approx(c, rel=0.01)  # measured: 0.2 %
    assert r.frequency == pytest.approx(abs(c) / 4.0, rel=0.02)
    assert r.wavelength == pytest.approx(4.0, rel=0.02)
    assert r.speed == pytest.approx(np.sign(c) * r.wavelength * r.frequency, rel=0.03)


def test_a_standing_pattern_does_not_travel():
    """Must fail: a pattern that breathes in place (no travel) has no speed of ±λf."""
    breathing = (np.sin(2 * np.pi * XI[None, :] / 4.0 + 0.6 * np.sin(T[:, None])) > 0) * (np.abs(XI) < 10)
    r = travel(breathing.astype(float), T, XI)
    assert abs(r.speed) < 0.05 and abs(r.speed) < 0.1 * r.wavelength * r.frequency


def test_a_still_map_and_a_pattern_too_fast_for_the_records_are_errors():
    with pytest.raises(ValueError, match="does not change in time"):
        travel(np.ones((len(T), len(XI))), T, XI)
    noise = np.random.default_rng(3).normal(size=(len(T), len(XI)))
    with pytest.raises(ValueError, match=r"followed over 0 lag\(s\), fewer than MIN_LAGS = 5"):
        travel(noise, T, XI)


def test_edges_of_the_attached_zone_follow_the_sliding_direction():
    rear, front = -6.0 + 0.5 * np.sin(T), 8.0 + 0.2 * np.cos(T)
    zone = ((XI[None, :] > rear[:, None]) & (XI[None, :] < front[:, None])).astype(float)
    m = ContactMap(T, XI, zone, np.zeros_like(zone), speed=1.0, spacing=1.0)
    got_rear, got_front = edges(m)
    np.testing.assert_allclose(got_rear, rear, atol=0.25)  # the grid step
    np.testing.assert_allclose(got_front, front, atol=0.25)
    back = edges(ContactMap(T, XI, zone, zone, speed=-1.0, spacing=1.0))
    np.testing.assert_array_equal(back[0], got_front)  # pulled to −x: the front is on the left


def test_the_speed_study_file_holds_the_issue_protocol():
    """examples/speed_sweep.toml: P = 25 and −5 at 8 speeds over > 1.5 decades, each pulled
    D = 40, records and contact-map records every max(1, floor(steps per a/V / 20)) steps, plus
    the two checks."""
    from taichi_adhesion.studies.study import load_study

    study = load_study(Path(__file__).parents[1] / "examples" / "speed_sweep.toml")
    sweep = [p for p in study.points if dict(p.values)["slab.columns"] == 200
             and not (dict(p.values)["numerics.dt"] == 0.01 and dict(p.values)["scene.vx"] == 1.0)]
    for load in (25.0, -5.0):
        speeds = sorted(dict(p.values)["scene.vx"] for p in sweep if p.scene.load == load)
        assert len(speeds) == 8 and np.log10(speeds[-1] / speeds[0]) >= 1.5
    _same_protocol(study.points)
    assert len(study.points) == 18
    checks = load_study(Path(__file__).parents[1] / "examples" / "speed_sweep_checks.toml")
    _same_protocol(checks.points)  # the checks beside it: R = 60 or 400 columns, at P = 25
    for p in checks.points:
        values = dict(p.values)
        assert p.scene.load == 25.0 and (values["ball.R"], values["slab.columns"]) in ((60.0, 200), (30.0, 400))
        twin = [q for q in study.points if q.scene.load == 25.0 and dict(q.values)["scene.vx"] == values["scene.vx"]
                and dict(q.values)["slab.columns"] == 200 and dict(q.values)["numerics.dt"] == values["numerics.dt"]]
        assert len(twin) == 1 and twin[0].scene == p.scene  # the sweep's point at its speed, but R or width


def _same_protocol(points) -> None:
    """Each point pulled D = 40, recorded every max(1, floor(steps per a/V / 20)) steps."""
    for p in points:
        pull = [ph for ph in p.scene.phases if ph.ball == "pull"][-1]
        dt = p.params.numerics.dt
        assert pull.vx * round(pull.duration / dt) * dt == pytest.approx(40.0, abs=pull.vx * dt)  # a step
        per_spacing = p.params.slab.spacing / (pull.vx * dt)  # steps per a/V
        every = max(1, int(per_spacing / 20))  # the file's rule: >= 20 per a/V where dt allows
        assert p.scene.record_every == p.scene.contact_every == every
        assert per_spacing / every >= 17.5  # the issue asks >= 10


def test_friction_figures_reads_the_contact_growth_and_the_checks():
    """analysis/friction_speeds.py (scripts/friction_figures.py): a contact length that steps
    from 20 to 43 at a known sliding distance is found there (and a steady one is not); the
    checks' verdict is the difference in combined standard errors."""
    from types import SimpleNamespace

    from taichi_adhesion.analysis import friction_speeds as ff

    t = np.arange(0.0, 100.0, 0.5)
    v, pull_start = 0.5, 12.0
    length = np.where(t < pull_start + 30.0 / v, 20.0, 43.0)  # grows after 30 spacings
    series = lambda value: SimpleNamespace(time=t, value=value)  # noqa: E731
    run = SimpleNamespace(observables={"contact_length": series(length), "Fx": series(-0.25 * length)})
    d = ff.drift(run, v, pull_start, pull_start + 10.0, 100.0)
    assert d["growth"] == pytest.approx(30.0, abs=v * 0.5)  # a record's sliding
    assert (d["A_first"], d["A_last"], d["F_last"]) == (20.0, 43.0, 0.25 * 43.0)
    steady = SimpleNamespace(observables={"contact_length": series(np.full_like(t, 51.0)), "Fx": series(-t)})
    assert np.isnan(ff.drift(steady, v, pull_start, 20.0, 100.0)["growth"])
    row = lambda kind, f, se: {"kind": kind, "scene.vx": 1.0, "scene.load": 25.0, "friction": f,  # noqa: E731
                               "friction_sem": se, "A_span": 50.0, "tau_span": f / 50.0}
    table = ff.checks([row("sweep", 11.30, 0.03), row("dt/2", 11.33, 0.04), row("wide", 11.46, 0.03)])
    assert table[3].endswith("| 0.6 | yes |") and table[4].endswith("| 3.77 | no |")
    other = {**row("sweep", 11.46, 0.03), "ball.R": 60.0, "slab.columns": 200, "regime": "steady", "regime_x0.5": "steady",
             "regime_x2": "steady", "ss_events": 0, "lattice_events": 139, "washboard_fraction": 0.3,
             "peak_frequency": 1.0}
    base = {**other, **row("sweep", 11.30, 0.04), "ball.R": 30.0}
    lines = ff.beside([base, {**base, "kind": "dt/2", "friction": 99.0}], [other])
    assert len(lines) == 4 and "the sweep's" in lines[2] and "| 1 | 30 | 200 | 11.3 |" in lines[2]  # the sweep's point, not dt/2
    assert "| 60 | 200 | 11.46 |" in lines[3] and "| 3.2 |" in lines[3]  # 0.16 / hypot(0.03, 0.04)
