"""Writers on triggers (``run(..., writers=[...])``): a user's writer is called at the start and
on its trigger, sees the state the run's own writers record, and changes nothing in the file."""
from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from cases import small_params
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.scene import paper
from taichi_adhesion.simulate.triggers import NEVER, Periodic, PhaseEnds, RunEnd

PARAMS = dict(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})


def moment(step: int, phase_end: bool = False, run_end: bool = False) -> SimpleNamespace:
    return SimpleNamespace(step=step, phase_end=phase_end, run_end=run_end)


def test_triggers_fire_on_their_steps():
    assert [s for s in range(0, 31) if Periodic(10).fires(moment(s))] == [0, 10, 20, 30]
    assert Periodic(10).steps_to_next(0) == 10 and Periodic(10).steps_to_next(13) == 7
    assert not Periodic(0).fires(moment(0)) and Periodic(0).steps_to_next(5) == NEVER
    assert PhaseEnds().fires(moment(7, phase_end=True)) and not PhaseEnds().fires(moment(10))
    assert RunEnd().fires(moment(7, True, True)) and not RunEnd().fires(moment(7, True))
    either = Periodic(10) | Periodic(4) | RunEnd()
    assert either.steps_to_next(9) == 1 and either.steps_to_next(13) == 3
    assert [s for s in range(13) if either.fires(moment(s))] == [0, 4, 8, 10, 12]
    with pytest.raises(ValueError, match="Periodic"):
        Periodic(-1)


class Probe:
    """A user's writer: what it saw at each call."""

    def __init__(self, trigger) -> None:
        self.trigger, self.seen = trigger, []

    def write(self, moment) -> None:
        self.seen.append((moment.step, moment.time, moment.phase, moment.values[0]["Fx"],
                          moment.sim.positions.shape))


@pytest.mark.slow
def test_a_user_writer_is_called_on_its_trigger_and_sees_the_state(tmp_path):
    params = small_params(**PARAMS)
    scene = dataclasses.replace(paper(25.0).truncated(2.4), record_every=10, snapshot_every=0)
    probe = Probe(Periodic(7) | PhaseEnds())
    run(tmp_path / "with.h5", params, scene, progress=False, writers=[probe])
    run(tmp_path / "without.h5", params, scene, progress=False)
    steps = [s for s, *_ in probe.seen]
    # relax: 100 steps (t = 2), load: 20 more; the start, every 7 steps, and each phase's end
    assert steps == [*range(0, 100, 7), 100, 105, 112, 119, 120]
    assert [p for _, _, p, _, _ in probe.seen] == ["relax"] * 16 + ["load"] * 4
    dt = np.float64(params.numerics.dt)
    assert all(t == float(np.float64(s) * dt) for s, t, *_ in probe.seen)
    assert all(shape == (params.slab.columns * params.slab.rows, 2) for *_, shape in probe.seen)
    run_with, run_without = open_run(tmp_path / "with.h5"), open_run(tmp_path / "without.h5")
    fx = dict(zip(run_with.observables["Fx"].step.tolist(), run_with["Fx"].tolist()))
    assert [f for s, _, _, f, _ in probe.seen if s in fx] == [fx[s] for s in steps if s in fx]
    assert fx.keys() & set(steps) == {0, 70, 100, 120}
    for name, series in run_without.observables.items():
        np.testing.assert_array_equal(run_with.observables[name].value, series.value)
    for name, series in run_without.snapshots.items():
        np.testing.assert_array_equal(run_with.snapshots[name].value, series.value)


@pytest.mark.slow
def test_the_contact_map_records_the_top_row_and_the_ball_and_changes_nothing(tmp_path):
    """contact_every = 5: the top row's positions, velocities and attachment and the ball, at
    every 5th step, equal to the snapshots and records at the steps they share; the rest of
    the file as without it; resumed from a checkpoint, the same map bitwise."""
    from taichi_adhesion.simulate.driver import resume

    params = small_params(**PARAMS)
    plain = dataclasses.replace(paper(25.0).truncated(13.0), record_every=10, snapshot_every=50)
    scene = dataclasses.replace(plain, contact_every=5)
    run(tmp_path / "map.h5", params, scene, progress=False, checkpoint_every=200)
    run(tmp_path / "plain.h5", params, plain, progress=False, checkpoint_every=200)
    with_map, without = open_run(tmp_path / "map.h5"), open_run(tmp_path / "plain.h5")
    assert without.contact == {} and len(without.contact_automata) == 0
    columns, rows = params.slab.columns, params.slab.rows
    top = np.arange((rows - 1) * columns, rows * columns)  # the top row, left to right
    np.testing.assert_array_equal(with_map.contact_automata, top)
    np.testing.assert_array_equal(with_map.contact["position"].step, np.arange(0, 651, 5))
    snaps = with_map.snapshots
    for name in ("position", "velocity", "attached"):
        shared = np.isin(with_map.contact[name].step, snaps[name].step)
        np.testing.assert_array_equal(with_map.contact[name].value[shared],
                                      snaps[name].value[:, top][:len(np.flatnonzero(shared))])
    assert with_map.contact["attached"].value.dtype == np.int8
    assert with_map.contact["attached"].value[-1].sum() > 0  # the ball holds some of the top row
    shared = np.isin(with_map.contact["ball"].step, with_map.observables["ball_position"].step)
    np.testing.assert_array_equal(with_map.contact["ball"].value[shared],
                                  with_map["ball_position"][np.isin(
                                      with_map.observables["ball_position"].step,
                                      with_map.contact["ball"].step)])
    for name, series in without.observables.items():
        np.testing.assert_array_equal(with_map.observables[name].value, series.value, err_msg=name)

    def stop(sim):
        if sim.steps >= 500:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(tmp_path / "cut.h5", params, scene, progress=False, checkpoint_every=200, observer=stop)
    assert open_run(tmp_path / "cut.h5").checkpoint_step == 400
    resume(tmp_path / "cut.h5", progress=False)
    resumed = open_run(tmp_path / "cut.h5")
    for name, series in with_map.contact.items():
        np.testing.assert_array_equal(resumed.contact[name].step, series.step)
        np.testing.assert_array_equal(resumed.contact[name].value, series.value)


def test_contact_every_is_checked():
    with pytest.raises(ValueError, match=r"contact_every = -1 is invalid: must be an integer >= 0"):
        dataclasses.replace(paper(), contact_every=-1)
