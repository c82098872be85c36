"""Run summaries computed from files (synthetic runs: no simulation)."""
import dataclasses

import numpy as np
import pytest

from taichi_adhesion.io.h5md import RunWriter, open_run
from taichi_adhesion.simulate.observables import OBSERVABLES
from taichi_adhesion.scene import paper
from taichi_adhesion.analysis.summary import slope, summarise


def synthetic(path, load, D_of_t, A_of_t, t_end=30.0, dt=0.1, *, Fx_of_t=None, Fz_of_t=None,
              slab=None, snapshot_dt=5.0, model=None, reference=None, ball_of_t=None,
              bonded_of_t=None, scene=None):
    """A run file of the paper scene at ``load`` cut at ``t_end``, recorded every ``dt``:
    D_ind, A given, Fx = −A/2 and Fz = P unless given, the bonded count ``n_attached`` 1 while
    A > 0 unless given (functions of t). ``slab``: t → (positions, velocities[, attached
    flags]) [n, 2] each ([n]), snapshots every ``snapshot_dt`` from t = 0 (step 0); ``model``,
    ``reference``: the parameters' groups of those names; ``ball_of_t``: t → (X, Y); ``scene``
    another scene (cut at ``t_end`` too)."""
    scene = (paper(load) if scene is None else scene.with_load(load)).truncated(t_end)
    n = 4 if slab is None else len(slab(0.0)[0])
    parameters = {"scene": scene.to_dict()}
    parameters.update({k: v for k, v in (("model", model), ("reference", reference)) if v is not None})
    w = RunWriter(path, n_particles=n, box=np.array([[0.0, 0.0], [10.0, 10.0]]),
                  parameters=parameters, metadata={"creator_version": "t"},
                  observables=OBSERVABLES, snapshot_fields=("position", "velocity", "attached"))
    every = int(round(snapshot_dt / dt))
    for k, t in enumerate(np.arange(0.0, t_end + 1e-9, dt)):
        values = {name: (np.zeros(shape) if shape else 0.0) for name, shape in OBSERVABLES.items()}
        values.update(indentation=D_of_t(t), contact_length=A_of_t(t),
                      Fx=-0.5 * A_of_t(t) if Fx_of_t is None else Fx_of_t(t),
                      Fz=float(load) if Fz_of_t is None else Fz_of_t(t),
                      n_attached=float(A_of_t(t) > 0 if bonded_of_t is None else bonded_of_t(t)))
        if ball_of_t is not None:
            values["ball_position"] = np.asarray(ball_of_t(t), dtype=float)
        w.write_observables(k, float(t), values)
        if slab is not None and k % every == 0:
            x, v, *attached = slab(float(t))
            w.write_snapshot(k, float(t), position=x, velocity=v,
                             attached=(attached[0] if attached else np.zeros(len(x))).astype(np.int8))
    w.set_status("complete")
    w.close()
    return open_run(path)


def test_settled_contact_is_summarised(tmp_path):
    run = synthetic(tmp_path / "a.h5", 25.0, lambda t: min(t, 4.0), lambda t: 30.0)
    s = summarise(run)
    assert s.D_load == 4.0 and abs(s.D_rate_load) < 1e-9 and s.A_load == 30.0
    assert s.Fx_slide == -15.0 and not s.detached and s.Fz_load == 25.0


def test_detachment_is_detected_with_its_rate(tmp_path):
    D = lambda t: 0.0 if t < 12 else -5.0 * (t - 12.0)
    A = lambda t: 20.0 if t < 14 else 0.0
    s = summarise(synthetic(tmp_path / "b.h5", -50.0, D, A))
    assert s.detached and 14.0 <= s.contact_lost_at <= 14.2
    assert abs(s.D_rate_slide + 5.0) < 1e-9


def test_contact_lost_during_the_load_is_dated_when_it_happens(tmp_path):
    """Contact made at t = 3 and lost at 5.5, inside the load phase (2 … 12): lost at 5.5, not
    at the end of the load; a contact never made is not 'lost'; one kept is nan."""
    A = lambda t: 20.0 if 3.0 <= t < 5.5 else 0.0
    s = summarise(synthetic(tmp_path / "c.h5", -50.0, lambda t: 0.0, A))
    assert 5.5 <= s.contact_lost_at <= 5.6
    never = summarise(synthetic(tmp_path / "d.h5", -50.0, lambda t: 0.0, lambda t: 0.0))
    assert np.isnan(never.contact_lost_at)
    kept = summarise(synthetic(tmp_path / "e.h5", 25.0, lambda t: 1.0,
                               lambda t: 0.0 if t < 3.0 else 20.0))
    assert np.isnan(kept.contact_lost_at)


def test_the_load_end_and_sliding_window_are_read_at_their_bounds(tmp_path):
    """D rises at 0.2 per unit, then as 0.25·(t − 10)² over t = 10–12, the end of loading: the
    least-squares rate over those last 2 units is 0.25·(0 + 2) = 0.5 (over the last 1 or 3 it
    would be 0.75 or less than 0.5), D there 3. A contact under one unit long (A = 0.5) until
    t = 14 is a contact, lost at 14. Fx = t from t = 19.95 on, −100 before: the default window,
    the last 10 units of a run ending at t = 30, averages t over 20…30."""
    D = lambda t: 0.2 * min(t, 10.0) + 0.25 * min(max(t - 10.0, 0.0), 2.0) ** 2
    run = synthetic(tmp_path / "f.h5", 25.0, D, lambda t: 0.5 if t < 14.0 else 0.0,
                    Fx_of_t=lambda t: t if t >= 19.95 else -100.0)
    s = summarise(run)
    assert s.t_end == pytest.approx(30.0) and s.D_load == pytest.approx(3.0)
    assert s.D_rate_load == pytest.approx(0.5, rel=1e-6)
    assert 14.0 <= s.contact_lost_at <= 14.1
    assert s.Fx_slide == pytest.approx(25.0, abs=0.06)
    assert summarise(run, window=11.0).Fx_slide < 20.0  # reaches the −100 records


def test_a_run_cut_inside_its_load_phase_ends_loading_at_its_last_record(tmp_path):
    """Cut at t = 8 in the load phase: the load's end state is the last record's (D = t)."""
    s = summarise(synthetic(tmp_path / "h.h5", 25.0, lambda t: t, lambda t: 30.0, t_end=8.0))
    assert s.D_load == pytest.approx(8.0) and s.t_end == pytest.approx(8.0)


def test_a_contact_of_one_record_is_lost_at_the_next(tmp_path):
    """Contact at the record t = 3 only, then none until t = 6: lost at 3.1 (the contact made
    again later does not undo that)."""
    A = lambda t: 20.0 if abs(t - 3.0) < 0.01 or t >= 6.0 else 0.0
    s = summarise(synthetic(tmp_path / "i.h5", -50.0, lambda t: 0.0, A))
    assert s.contact_lost_at == pytest.approx(3.1)


def test_the_slope_needs_two_samples():
    assert slope(np.array([0.0, 1.0]), np.array([1.0, 3.0])) == pytest.approx(2.0)
    assert np.isnan(slope(np.array([0.0]), np.array([1.0])))


def test_a_summary_is_a_value(tmp_path):
    """Frozen: a summary handed to a table or a sweep cannot be changed afterwards."""
    s = summarise(synthetic(tmp_path / "g.h5", 25.0, lambda t: 1.0, lambda t: 30.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.load = 0.0
    assert s.as_dict()["detached"] is False and s.as_dict()["load"] == 25.0
