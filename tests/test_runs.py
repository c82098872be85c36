"""analysis/runs.py beyond tests/test_figures.py: phase spans and their edges, the pull speed of
scenes that do not pull or pull backwards, records matched to snapshots, and the refusals.
Scenes are plain parameter dictionaries; snapshots come from test_figures' synthetic run."""
from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from test_figures import synthetic_run

from taichi_adhesion.analysis import runs
from taichi_adhesion.io.h5md import Run


def scene(*phases: dict, load: float = 25.0) -> SimpleNamespace:
    """A stand-in run whose parameters hold the phases as a run file stores them."""
    return SimpleNamespace(parameters={"scene": {"load": load, "phases": {
        f"{i:02d}": p for i, p in enumerate(phases)}}, "model": {"ball": {"R": 7.5}}})


def test_phase_spans_follow_one_another_in_their_numbers_order():
    """Keys "10" and "9": numeric order (9 before 10), not text order; each span starts where
    the last ended; a phase without a ball mode reads "?" and without vx 0."""
    raw = {str(i): {"name": f"p{i}", "duration": 1.0 + i, "ball": "pull", "vx": -0.5 * i}
           for i in (10, 9, 0)}
    raw["0"] = {"name": "p0", "duration": 2.0}
    spans = runs.phases(SimpleNamespace(parameters={"scene": {"phases": raw}}))
    assert [p.name for p in spans] == ["p0", "p9", "p10"]
    assert [(p.start, p.end) for p in spans] == [(0.0, 2.0), (2.0, 12.0), (12.0, 23.0)]
    assert (spans[0].ball, spans[0].vx) == ("?", 0.0) and spans[2].vx == -5.0
    as_list = runs.phases(SimpleNamespace(parameters={"scene": {"phases": [raw["0"]]}}))
    assert as_list == spans[:1]
    assert runs.phases(SimpleNamespace(parameters={})) == []


def test_a_span_covers_its_records_from_the_skip_to_its_end():
    span = runs.PhaseSpan("pull", "pull", 2.0, 5.0, 1.0)
    t = np.array([1.9, 2.0, 3.0, 3.5, 5.0, 5.1])
    np.testing.assert_array_equal(span.covers(t), [0, 1, 1, 1, 1, 0])
    np.testing.assert_array_equal(span.covers(t, skip=1.5), [0, 0, 0, 1, 1, 0])


def test_the_phase_at_a_time_and_after_the_last():
    run = scene({"name": "load", "duration": 2.0}, {"name": "pull", "duration": 3.0})
    assert runs.phase_at(run, 0.0).name == "load" and runs.phase_at(run, 1.999).name == "load"
    assert runs.phase_at(run, 2.0).name == "pull"  # a phase runs from its start
    assert runs.phase_at(run, 9.0).name == "pull"  # after the end: the last one
    three = scene({"name": "a", "duration": 1.0}, {"name": "b", "duration": 1.0},
                  {"name": "c", "duration": 1.0})
    assert runs.phase_at(three, 9.0).name == "c"
    assert runs.phase_at(scene(), 1.0) is None


def test_the_pull_speed_is_that_of_the_first_phase_pulling():
    run = scene({"name": "push", "duration": 1.0, "ball": "force", "vx": 9.0},
                {"name": "rest", "duration": 1.0, "ball": "pull", "vx": 0.0},
                {"name": "back", "duration": 1.0, "ball": "pull", "vx": -0.25},
                {"name": "pull", "duration": 1.0, "ball": "pull", "vx": 2.0}, load=-40.0)
    assert runs.pull_speed(run) == 0.25  # |Vx|: pulling backwards is pulling
    assert runs.pull_speed(scene({"name": "load", "duration": 1.0})) == 1.0
    assert runs.load_of(run) == -40.0 and runs.ball_radius(run) == 7.5


@pytest.fixture
def run(tmp_path):
    return synthetic_run(tmp_path / "paper_P+25.h5", t_end=20.0, n_snapshots=21)


def test_snapshots_of_a_phase_and_the_ball_at_each(run):
    """Snapshots every 4th record at t = 0, 1, ..., 20; the load phase is (2, 12]."""
    t = run.snapshots["position"].time
    np.testing.assert_array_equal(t[runs.snapshots_in(run, "load")], np.arange(3.0, 13.0))
    for k in (0, 7, 20):
        np.testing.assert_array_equal(runs.ball_centre(run, k), run["ball_position"][4 * k])


def test_a_snapshot_is_matched_to_the_record_of_its_step_or_the_nearest(run):
    steps = run.observables["ball_position"].step
    assert runs._record_index(run, int(steps[8])) == 8
    assert runs._record_index(run, int(steps[-1]) + 50) == len(steps) - 1
    sparse = SimpleNamespace(observables={"ball_position": SimpleNamespace(
        step=np.array([0, 10, 20]))})
    assert runs._record_index(sparse, 12) == 1 and runs._record_index(sparse, 18) == 2


def test_the_contact_snapshots_are_those_with_one_bonded_automaton_or_more():
    """Attached counts 0, 1, 2, 0 in the snapshots at t = 1…4 of the phase (0, 5]."""
    run = scene({"name": "load", "duration": 5.0})
    flags = np.zeros((5, 3), np.int8)
    flags[2, 0] = flags[3, :2] = 1
    run.snapshots = {"position": SimpleNamespace(time=np.arange(5.0)),
                     "attached": SimpleNamespace(value=flags)}
    np.testing.assert_array_equal(runs.contact_snapshots_in(run, "load"), [2, 3])
    run.snapshots.pop("attached")
    run.path = "flagless.h5"
    with pytest.raises(ValueError, match="flagless.h5: the snapshots record no attached flags"):
        runs.contact_snapshots_in(run, "load")


def test_a_phase_without_snapshots_is_refused(tmp_path):
    """Snapshots at t = 0, 10, 20: none after the relax phase's start (t = 0 is not in it)."""
    sparse = synthetic_run(tmp_path / "sparse.h5", t_end=20.0, n_snapshots=3)
    with pytest.raises(ValueError, match="no snapshot in phase 'relax'"):
        runs.snapshots_in(sparse, "relax")
    assert runs.last_snapshot_in(sparse, "load") == 1 and runs.last_snapshot_in(sparse, "pull") == 2


def test_the_spacing_of_a_slab_not_built_from_its_parameters(run):
    """Positions of another automaton count than the stored slab: the nearest-neighbour median
    (here a square grid of spacing 0.5)."""
    grid = 0.5 * np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2)
    assert runs.lattice_spacing(run, grid) == pytest.approx(0.5)


@pytest.mark.parametrize("gap", [1.0, 200.0])
def test_the_nearest_neighbour_search_widens_from_2_to_256(gap):
    """The neighbour radius doubles from 2 eight times (2 … 256): pairs 200 apart are found,
    300 apart are too sparse; more than half the automata need a neighbour."""
    pair_and_one = np.array([[0.0, 0.0], [gap, 0.0], [0.0, 1e4]])
    assert runs._nearest_neighbour_spacing(pair_and_one) == pytest.approx(gap)
    with pytest.raises(ValueError, match="too sparse"):
        runs._nearest_neighbour_spacing(np.array([[0.0, 0.0], [300.0, 0.0]]))
    with pytest.raises(ValueError, match="too sparse"):  # 2 of 4 with a neighbour: not enough
        runs._nearest_neighbour_spacing(np.vstack([pair_and_one, [[1e4, 1e4]]]))


def test_the_field_frame_is_in_units_of_the_pull_speed(run):
    """The same run pulled at Vx = 2, its rigid rotation given an expansion at rate 0.01
    (divergence 0.02): velocities, speeds, vorticity 2Ω and divergence over 2; a gradient
    radius below the spacing (1) finds no neighbours."""
    for p in run.parameters["scene"]["phases"].values():
        p["vx"] = 2.0 if p["ball"] == "pull" else p.get("vx", 0.0)
    x, v = run.snapshots["position"].value[6], run.snapshots["velocity"].value[6]
    v += 0.01 * (x - x.mean(axis=0))
    frame = runs.field_frame(run, 6)
    np.testing.assert_allclose(frame.velocity, v / 2.0)
    np.testing.assert_allclose(frame.speed, np.linalg.norm(v, axis=1) / 2.0)
    interior = np.isfinite(frame.vorticity)
    assert interior.sum() > 0.9 * len(interior)
    omega = 0.05 * np.exp(-(((6.0 - 6.0) / 3.0) ** 2))
    np.testing.assert_allclose(frame.vorticity[interior], 2 * omega / 2.0, rtol=1e-9)
    np.testing.assert_allclose(frame.divergence[interior], 0.02 / 2.0, rtol=1e-9)
    assert (frame.R, frame.load, frame.vx) == (6.0, 25.0, 2.0)
    assert np.isnan(runs.field_frame(run, 6, radius=0.5).vorticity).all()


def test_a_run_or_its_path(run):
    assert runs.as_run(run) is run
    opened = runs.as_run(str(run.path))
    assert isinstance(opened, Run) and opened is not run
    t = run.snapshots["position"].time
    np.testing.assert_array_equal(opened.snapshots["position"].time, t)


def test_the_fastest_snapshot_is_the_one_of_largest_rms_speed():
    """Snapshot 1: two of four automata at ±3 (RMS 2.12, mean velocity 0); snapshot 2: all four
    at 1 (RMS 1): snapshot 1 is the fastest."""
    v = np.zeros((3, 4, 2))
    v[1, 0, 0], v[1, 1, 0], v[2, :, 0] = 3.0, -3.0, 1.0
    run = scene({"name": "load", "duration": 5.0})
    run.snapshots = {"position": SimpleNamespace(time=np.array([0.0, 1.0, 2.0])),
                     "velocity": SimpleNamespace(value=v)}
    assert runs.fastest_snapshot_in(run, "load") == 1


def test_the_spacing_is_the_median_bond_not_the_nearest_neighbour(run):
    """The slab squeezed to 0.8 along x: its bonds are 0.8 (a third, along x) and
    √(0.4² + 0.75) ≈ 0.954 (two thirds): the median bond is 0.954, the nearest
    neighbour 0.8."""
    x = run.snapshots["position"].value[0] * [0.8, 1.0]
    assert runs.lattice_spacing(run, x) == pytest.approx(np.sqrt(0.4**2 + 0.75), rel=1e-9)
    assert runs._nearest_neighbour_spacing(x) == pytest.approx(0.8)


@pytest.mark.parametrize("slab", [None, {"columns": 10, "bogus": 1}, {"columns": -1}])
def test_without_usable_slab_parameters_the_spacing_is_the_nearest_neighbour(slab):
    """No slab group (KeyError), a key Slab does not take (TypeError) or a value it refuses
    (ValueError): the nearest-neighbour median of the positions (a square grid of spacing
    0.5)."""
    parameters = {} if slab is None else {"model": {"slab": slab}}
    grid = 0.5 * np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2)
    assert runs.lattice_spacing(SimpleNamespace(parameters=parameters), grid) == 0.5


def test_the_default_spacing_is_that_of_the_first_snapshot(run):
    run.snapshots["position"].value[1:] *= 1.1
    assert runs.lattice_spacing(run) == pytest.approx(1.0, rel=1e-12)


def test_the_default_gradient_radius_is_in_units_of_the_spacing(tmp_path):
    """A slab of spacing 1.5 with noisy velocities: the default radius is GRADIENT_RADIUS_FACTOR
    × 1.5 (the six nearest neighbours), not that factor / 1.5 (none: no gradient)."""
    run = synthetic_run(tmp_path / "s.h5", scale=1.5)
    v = run.snapshots["velocity"].value[2]
    v += np.random.default_rng(0).normal(0.0, 0.01, v.shape)
    default = runs.field_frame(run, 2).vorticity
    radius = runs.GRADIENT_RADIUS_FACTOR
    np.testing.assert_array_equal(default, runs.field_frame(run, 2, radius=radius * 1.5).vorticity)
    assert np.isfinite(default).mean() > 0.9
    assert np.isnan(runs.field_frame(run, 2, radius=radius / 1.5).vorticity).all()


def test_spans_and_frames_are_values(run):
    with pytest.raises(dataclasses.FrozenInstanceError):
        runs.phases(run)[0].end = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        runs.field_frame(run, 6).time = 0.0
