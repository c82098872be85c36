"""The spring drive (issue 38; integrate.py, docs/model.md "The spring drive"): a stage moving at
vx pulls the ball through a spring k_drive. Free of the slab, the spring's extension follows the
implicit step's closed form and relaxes at the rate γ·k; against a constant friction F its steady
extension is (F + vx/γ)/k; a stiff spring reproduces the rigid pull, closer as k grows; a mass
makes the ball oscillate at √(k/M); checkpoints restore the stage bitwise. Each check has a
twin that the same assertion must reject."""

import dataclasses
import math

import numpy as np
import pytest
import taichi as ti

from clirun import cli
from taichi_adhesion import Simulation, runtime
from taichi_adhesion.engine.integrate import spring_velocity
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.io.tree import stored_scene
from taichi_adhesion.presets import preset
from taichi_adhesion.scene import Phase, Scene, SceneError, paper
from taichi_adhesion.simulate.driver import run

FREE = preset("sliding").replace(slab={"columns": 14, "rows": 6})
"""A small slab; the ball is placed 40 above it and the ball terms are dropped: no slab force."""
BALL_TERMS = ("ball_repulsion", "ball_adhesion", "tether")
SMALL = preset("paper").replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
"""test_resume's small slab, on which the paper's preset presses in and pulls in 800 steps."""


def free_ball(**drive) -> Simulation:
    sim = Simulation(FREE)
    sim.set_terms([t for t in sim.terms if t not in BALL_TERMS])
    x, y = sim.ball.position
    sim.set_ball((x, y + 40.0))
    sim.drive(vx=1.0, vertical=False, **drive)
    return sim


def extensions(sim: Simulation, steps: int) -> np.ndarray:
    out = []
    for _ in range(steps):
        sim.step(1)
        out.append(sim.stages()[0] - sim.ball.position[0])
    return np.array(out)


def decay_rate(lag: np.ndarray, steady: float, dt: float) -> float:
    """The rate of the exponential approach of ``lag`` to ``steady`` (a fit of its log)."""
    t = dt * np.arange(1, len(lag) + 1)
    return -np.polyfit(t, np.log(steady - lag), 1)[0]


def test_free_ball_follows_the_stage_and_its_lag_relaxes_at_gamma_k():
    k, dt, gamma = 2.0, FREE.numerics.dt, FREE.ball.gamma
    with free_ball(k_drive=k) as sim:
        lag = extensions(sim, 400)
        assert np.abs(sim.ball_forces()).max() == 0.0  # nothing but the spring acts
    # The implicit step's exact recursion: L' = (L + dt·vx)/(1 + γ·dt·k), from L = 0.
    expected, value = [], 0.0
    for _ in range(400):
        value = (value + dt) / (1.0 + gamma * dt * k)
        expected.append(value)
    np.testing.assert_allclose(lag, expected, rtol=1e-12, atol=1e-13)
    steady = 1.0 / (gamma * k)  # vx/(γ·k): the drag the spring pulls against
    rate = decay_rate(lag, steady, dt)
    # ln(1 + γ·dt·k)/dt = γ·k·(1 − γ·dt·k/2 + …): 0.2 % below γ·k here; 2 % allowed.
    assert rate == pytest.approx(gamma * k, rel=0.02)
    assert rate != pytest.approx(1.2 * gamma * k, rel=0.02)  # the twin: a rate 20 % off


def test_the_mobility_sets_the_rate_and_the_mass_an_oscillation_at_root_k_over_m():
    k, dt = 2.0, FREE.numerics.dt
    with free_ball(k_drive=k, mobility=0.5) as sim:
        lag = extensions(sim, 300)
    assert decay_rate(lag, 1.0 / (0.5 * k), dt) == pytest.approx(0.5 * k, rel=0.02)
    mass = 2.0  # ω = 1, a drag 1/γ = 0.01: nearly undamped
    with free_ball(k_drive=k, mobility=100.0, ball_mass=mass) as sim:
        lag = extensions(sim, 2000)
    wiggle = lag - lag.mean()
    up = np.flatnonzero((wiggle[:-1] < 0) & (wiggle[1:] >= 0))
    period = dt * np.diff(up).mean()
    assert period == pytest.approx(2 * math.pi * math.sqrt(mass / k), rel=0.02)
    with free_ball(k_drive=k, mobility=100.0) as sim:  # the twin: no mass, no oscillation
        lag = extensions(sim, 2000)
    assert np.all(np.diff(lag) >= -1e-12)


def test_against_a_constant_friction_the_steady_lag_is_f_plus_drag_over_k():
    runtime.current()
    F, k, vx, gamma, dt = 7.0, 3.0, 0.5, 0.1, 0.02

    result = ti.Vector.field(2, ti.f64, shape=())

    @ti.kernel
    def slide(n: ti.i32, mass: ti.f64):
        for _ in range(1):  # the steps in order: Taichi parallelises only the outermost loop
            x, s, v = 0.0, 0.0, 0.0
            for _step in range(n):
                s += dt * vx
                v = spring_velocity(-F, v, s - x, 0.0, 0.0, k, gamma, mass, dt)
                x += dt * v
            result[None] = ti.Vector([s - x, v])

    for mass in (0.0, 0.5):
        slide(20_000, mass)
        lag, v = result[None].to_numpy()
        assert v == pytest.approx(vx, rel=1e-9)
        assert lag == pytest.approx((F + vx / gamma) / k, rel=1e-9)
        assert lag != pytest.approx(F / k, rel=0.05)  # the twin: the drag left out


def pulled(scene: Scene, out) -> dict[str, np.ndarray]:
    """The pull phase's records of a run of ``scene`` from the relaxed slab of ``relaxed_slab``."""
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    run(out, SMALL, scene, progress=False, initial=relaxed_slab(SMALL, verbose=False))
    obs = open_run(out).observables
    pull = obs["phase"].value == 2
    return {name: obs[name].value[pull] for name in obs}


SCENE = Scene("short", load=25.0, record_every=5, snapshot_every=0, phases=(
    Phase("relax", 0.4), Phase("load", 2.0, "load"), Phase("pull", 2.0, "pull", vx=1.0)))
"""Pressed in for 100 steps, pulled for 100: in contact (n_attached > 0) all along the pull."""


def test_a_stiff_spring_reproduces_the_rigid_pull_ever_closer(tmp_path):
    rigid = pulled(SCENE, tmp_path / "rigid.h5")
    assert rigid["n_attached"].min() > 0
    gamma, vx = SMALL.ball.gamma, 1.0
    force = np.abs(rigid["Fx"]).max() + vx / gamma
    errors = []
    for k in (1e2, 1e3, 1e4):
        spring = pulled(SCENE.with_drive(k), tmp_path / f"k{k:g}.h5")
        gap = np.abs(spring["ball_position"][:, 0] - rigid["ball_position"][:, 0]).max()
        # The spring's quasi-static extension (F + vx/γ)/k bounds the gap (factor 2: its
        # transients and the contact's response to them).
        assert gap <= 2.0 * force / k, (k, gap)
        np.testing.assert_allclose(spring["drive_extension"],
                                   spring["drive_stage"] - spring["ball_position"][:, 0],
                                   rtol=0, atol=1e-12)
        errors.append(gap)
    assert errors[2] < 0.2 * errors[1] < 0.04 * errors[0]
    assert errors[2] < 1e-2 < errors[0]  # the twin: k = 100 misses the tolerance that 1e4 meets
    assert "drive_stage" not in rigid  # a rigid run's file is as before


def test_a_spring_checkpoint_restores_the_stage_bitwise():
    with free_ball(k_drive=2.0, ball_mass=1.0) as sim:
        sim.step(37)
        cp = sim.checkpoint()
        sim.step(25)
        ball, stage = sim.ball.position, sim.stages()
    with Simulation(FREE) as again:
        again.restore(cp)
        assert again.spring and again.k_drive == 2.0 and again.ball_mass == 1.0
        again.step(25)
        np.testing.assert_array_equal(again.ball.position, ball)
        np.testing.assert_array_equal(again.stages(), stage)
    old = {**cp, "drive": cp["drive"][:4]}  # a checkpoint from before the spring drive
    with Simulation(FREE) as again:
        again.restore(old)
        assert not again.spring and again.ball_mass == 0.0 and again.mobility is None
        # Eq. 13's mobility is stored as 0, not NaN: checkpoints compare equal to themselves
        # (test_pool's reused engines); the first files' NaN reads back as it.
        drive = again.checkpoint()["drive"]
        assert drive[6] == 0.0 and np.array_equal(drive, again.checkpoint()["drive"])
        again.restore({**cp, "drive": np.r_[cp["drive"][:6], np.nan]})
        assert again.spring and again.mobility is None


def test_drive_settings_are_checked_and_recorded():
    pull = Phase("pull", 1.0, "pull", vx=1.0, drive="spring", k_drive=5.0, ball_mass=2.0,
                 mobility=0.5)
    for bad, message in (({"drive": "elastic"}, "drive = 'elastic'"),
                         ({"k_drive": None}, "k_drive = None"),
                         ({"k_drive": -1.0}, "k_drive = -1.0"),
                         ({"k_drive": math.inf}, "k_drive = inf"),
                         ({"ball_mass": -1.0}, "ball_mass = -1.0"),
                         ({"mobility": 0.0}, "mobility = 0.0")):
        with pytest.raises(SceneError, match=message):
            dataclasses.replace(pull, **bad)
    with pytest.raises(SceneError, match="only a 'pull' phase"):
        Phase("load", 1.0, "load", drive="spring", k_drive=5.0)
    with pytest.raises(SceneError, match="k_drive = 5.0 is invalid: only a drive = 'spring'"):
        Phase("pull", 1.0, "pull", vx=1.0, k_drive=5.0)
    scene = paper().with_drive(5.0, 2.0, 0.5)
    assert scene.phases[2] == dataclasses.replace(pull, duration=48.0) and scene.spring
    assert scene.with_drive(math.inf) == paper() and not paper().spring
    from taichi_adhesion.io.tree import recorded
    assert stored_scene(recorded(scene.to_dict())) == scene
    assert stored_scene(recorded(paper().to_dict())) == paper()
    with pytest.raises(ValueError, match="k_drive = 0"):
        Simulation(FREE).drive(k_drive=0)


def test_the_command_line_refuses_half_a_spring(env, tmp_path):
    out = str(tmp_path / "x.h5")
    res = cli(env, "run", "--out", out, "--k-drive", "5")
    assert res.returncode == 2 and "--k-drive is a setting of the spring drive: give --drive " \
        "spring" in res.stderr
    res = cli(env, "run", "--out", out, "--drive", "spring")
    assert res.returncode == 2 and "--drive spring needs --k-drive" in res.stderr
