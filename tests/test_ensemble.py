"""The batched ensemble (``Simulation(members=M)``, ``driver.run_ensemble``): each member steps
exactly as its run alone (bitwise on the CPU: same forces, same neighbour-list rebuilds, same
reductions), its checkpoint continues alone, its file equals the single run's file, and a
member that fails stops the ensemble with its own diagnosis while the others stay resumable."""
import dataclasses

import numpy as np
import pytest

from cases import small_params
from taichi_adhesion import Simulation
from taichi_adhesion.simulate import driver, sweep
from taichi_adhesion.engine import GridEscape, NeighbourOverflow
from taichi_adhesion.simulate.stability import Guard
from taichi_adhesion.io.h5md import open_run, read_checkpoint
from taichi_adhesion.scene import Scene, paper

LOADS = (25.0, -5.0, 8.0)
SHIFT = np.array([[0.0, 0.0], [2.3, 0.1], [-1.7, -0.2]])
"""Each member's ball start relative to the first: members that differ from the first step on,
so that their neighbour lists are rebuilt at different steps."""


def engine_params(rule: str, attraction: str, kinetics: str = "none"):
    detach = "stretch" if rule == "tether" else "force"
    return small_params(slab={"columns": 24, "rows": 8}, ball={"R": 8.0},
                        pair={"attraction": attraction, "pm_spacing": 2.0, "d": 4.0},
                        adhesion={"rule": rule, "detach": detach, "spread": 0.5,
                                  "kinetics": kinetics, "k_off": 0.5, "seed": 3})


def ball_start(sim_or_params, lattice_positions: np.ndarray, R: float) -> np.ndarray:
    top = lattice_positions[:, 1].max()
    return np.array([lattice_positions[:, 0].mean(), top + R - 0.4]) + SHIFT


def protocol(sim: Simulation, loads) -> None:
    """Load, then pull in chunks (the deferred half kick inside a chunk)."""
    sim.drive(load=loads, vertical=True)
    for _ in range(3):
        sim.step(40)
    sim.drive(vx=0.6)
    for _ in range(3):
        sim.step(40)


def state_of(sim: Simulation) -> dict[str, np.ndarray]:
    return {"x": sim.positions, "v": sim.velocities, "attached": sim.attached,
            "ball": np.reshape(sim.ball.position, (-1, 2)), "F": sim.ball_forces(),
            "K": sim.kinetic_energies()}


@pytest.mark.slow
@pytest.mark.parametrize("rule,attraction,kinetics", [("tether", "direct", "none"),
                                                      ("glue", "pm", "none"),
                                                      ("tether", "direct", "bell")])
def test_members_step_bitwise_as_their_runs_alone(rule, attraction, kinetics):
    """Bell kinetics too: its draws are keyed on the automaton's index within its member."""
    params = engine_params(rule, attraction, kinetics)
    singles, builds = [], []
    for k, load in enumerate(LOADS):
        with Simulation(params) as sim:
            sim.set_ball(ball_start(sim, sim.positions, params.ball.R)[k])
            protocol(sim, load)
            singles.append(state_of(sim))
            builds.append(sim.grid.builds)
    assert len(set(builds)) > 1, builds  # the members' lists are rebuilt at different steps
    with Simulation(params, members=len(LOADS)) as ens:
        ens.set_ball(ball_start(ens, ens.positions[:ens.per], params.ball.R))
        protocol(ens, list(LOADS))
        got = state_of(ens)
        per = ens.per
    assert any(s["attached"].any() for s in singles)
    for k, want in enumerate(singles):
        rows = slice(k * per, (k + 1) * per)
        for name in ("x", "v", "attached"):
            np.testing.assert_array_equal(got[name][rows], want[name], err_msg=f"{name}, member {k}")
        for name in ("ball", "F", "K"):
            np.testing.assert_array_equal(got[name][k], want[name][0], err_msg=f"{name}, member {k}")


@pytest.mark.slow
def test_a_members_checkpoint_continues_alone():
    params = engine_params("glue", "pm")
    with Simulation(params, members=len(LOADS)) as ens:
        ens.set_ball(ball_start(ens, ens.positions[:ens.per], params.ball.R))
        ens.drive(load=list(LOADS), vertical=True)
        ens.step(60)
        cp = ens.checkpoints()[2]
        ens.step(90)
        want = ens.positions[2 * ens.per:], ens.ball_forces()[2]
    with Simulation(params) as sim:
        sim.restore(cp)
        assert sim.load == LOADS[2]
        sim.step(90)
        np.testing.assert_array_equal(sim.positions, want[0])
        np.testing.assert_array_equal(sim.ball_force(), want[1])


def test_bad_ensemble_use_is_a_clear_error():
    params = engine_params("tether", "direct")
    with pytest.raises(ValueError, match="members = 0 is invalid"):
        Simulation(params, members=0)
    with Simulation(params, members=3) as ens:
        with pytest.raises(ValueError, match="load has 2 values; this Simulation has 3 members"):
            ens.drive(load=[1.0, 2.0])
        with pytest.raises(ValueError, match="load = 'x' is invalid"):
            ens.drive(load=[1.0, "x", 2.0])
        with pytest.raises(ValueError, match="use ball_forces"):
            ens.ball_force()
        with pytest.raises(ValueError, match="use checkpoints"):
            ens.checkpoint()
        with pytest.raises(ValueError, match="minimise needs a one-member"):
            ens.minimise()
        with pytest.raises(ValueError, match=r"ball position has shape \(2, 2\)"):
            ens.set_ball(np.zeros((2, 2)))
        ens.drive(load=4.0)  # one load for all
        np.testing.assert_array_equal(ens.load, [4.0, 4.0, 4.0])


RUN_PARAMS = dict(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})


def short_scene(t_end: float = 4.0) -> Scene:
    """Relaxation and the start of the load, a snapshot every 50 steps."""
    return dataclasses.replace(paper().truncated(t_end), snapshot_every=50)


SUMS = ("potential_energy", "kinetic_energy")
"""The observables that are sums over the automata (the rest are read off one state)."""


@pytest.mark.slow
def test_ensemble_files_equal_the_single_runs(tmp_path):
    params = small_params(**RUN_PARAMS)
    scene = short_scene()
    outs = [tmp_path / f"e{k}.h5" for k in range(len(LOADS))]
    results = driver.run_ensemble(outs, params, scene, LOADS, progress=False, checkpoint_every=100)
    assert [r.status for r in results] == ["complete"] * len(LOADS)
    for out, load in zip(outs, LOADS):
        single = tmp_path / f"s{load:+g}.h5"
        driver.run(single, params, scene.with_load(load), progress=False, checkpoint_every=100)
        a, b = open_run(out), open_run(single)
        assert a.complete and a.parameters["scene"]["load"] == load
        assert "3 members" in a.metadata["ensemble"]
        for kind in ("observables", "snapshots"):
            sa, sb = getattr(a, kind), getattr(b, kind)
            assert sa.keys() == sb.keys()
            for name in sa:
                np.testing.assert_array_equal(sa[name].step, sb[name].step)
                # The energies are sums over a member's automata, which LLVM vectorises (Taichi's
                # fast math) with partial sums that depend on where the member starts in the
                # ensemble's arrays: equal to rounding, not bitwise (kinetic_energy differs by
                # 1 ulp on an AMD EPYC, 2026-12-21); the trajectory itself is compared bitwise.
                tol = 1e-12 * max(1.0, np.abs(sb[name].value).max()) if name in SUMS else 0
                np.testing.assert_allclose(sa[name].value, sb[name].value, rtol=0, atol=tol,
                                           err_msg=f"{kind} {name}, P = {load:g}")
        ca, cb = read_checkpoint(out), read_checkpoint(single)
        assert ca[0] == cb[0]
        for name in cb[1]:
            np.testing.assert_array_equal(ca[1][name], cb[1][name], err_msg=f"checkpoint {name}")


@pytest.mark.slow
def test_a_failing_member_leaves_the_others_resumable(tmp_path, monkeypatch):
    """The second member's stability guard fails at step 40 (the implicit ball step holds even
    at P = 1e8, so the failure is injected); the ensemble stops, that member's file holds the
    diagnosis, the others are interrupted at their checkpoint, and a sweep finishes them alone,
    as their runs alone would have gone."""
    params = small_params(**RUN_PARAMS)
    scene = short_scene(2.4)
    loads = (5.0, 7.0, 10.0)
    made = []

    class FailingGuard(Guard):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            made.append(self)

        def check(self, step, time, values, terms, drive_speed) -> None:
            if self is made[1] and step >= 40:
                self._fail("energy", step, time, "injected by the test")
            super().check(step, time, values, terms, drive_speed)

    monkeypatch.setattr(driver, "Guard", FailingGuard)
    paths = [sweep.run_path(tmp_path, scene, v) for v in loads]
    with pytest.raises(driver.RunFailed, match=r"member P = 7 of the ensemble failed: .*injected"):
        driver.run_ensemble(paths, params, scene, loads, progress=False, checkpoint_every=20)
    runs = [open_run(p) for p in paths]
    assert [r.status for r in runs] == ["interrupted", "failed", "interrupted"]
    assert "member P = 7 failed" in runs[0].message and "--resume" in runs[0].message
    assert runs[1].diagnosis["kind"] == "energy" and runs[1].diagnosis["step"] == 40
    monkeypatch.setattr(driver, "Guard", Guard)
    sweep.sweep(loads, tmp_path, params, scene, progress=False, ensemble=True)
    assert all(open_run(p).complete for p in paths)  # the failed one was run again, alone
    single = tmp_path / "single.h5"
    driver.run(single, params, scene.with_load(loads[2]), progress=False, checkpoint_every=20)
    np.testing.assert_array_equal(open_run(paths[2]).observables["Fx"].value,
                                  open_run(single).observables["Fx"].value)


def test_an_escape_is_charged_to_its_member():
    class Ensemble:
        members, per = 3, 10
    assert driver._failed_member(GridEscape(25, "left the grid"), Ensemble) == 2
    assert driver._failed_member(NeighbourOverflow("full"), Ensemble) is None


def test_sweep_refuses_ensemble_with_jobs(tmp_path):
    with pytest.raises(ValueError, match="jobs = 2 with ensemble = True"):
        sweep.sweep((1.0, 2.0), tmp_path, small_params(**RUN_PARAMS), short_scene(), jobs=2,
                    ensemble=True)


@pytest.mark.slow
def test_ensemble_benchmark_reports_equal_results(tmp_path):
    """benchmarks/ensemble.py on a few steps: both variants run, the table holds both rows, and
    the ensemble's observables equal the sequential runs' (0 difference)."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "ensemble.py"
    res = subprocess.run([sys.executable, str(script), "--t-end", "0.1", "--no-warm",
                          "--variants", "sequential", "ensemble", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    rows = {line.split("|")[1].strip(): line for line in res.stdout.splitlines()
            if line.startswith("| sequential") or line.startswith("| ensemble")}
    assert set(rows) == {"sequential", "ensemble"}
    assert rows["ensemble"].rstrip(" |").endswith("| 0 | 0 | 0"), rows["ensemble"]
