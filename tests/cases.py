"""Shared test configurations: small perturbed slabs with the ball close to the surface."""
from __future__ import annotations

import signal

import numpy as np

from taichi_adhesion import ModelParams, Simulation, reference
from taichi_adhesion.lattice import triangular

SMALL = dict(slab={"columns": 14, "rows": 7},
             pair={"repulsion_cutoff": 2.5, "attraction_cutoff": 7.0, "attraction": "direct"},
             dissipation={"cutoff": 3.0})


def small_params(**groups) -> ModelParams:
    merged = {k: dict(v) for k, v in SMALL.items()}
    for k, v in groups.items():
        merged.setdefault(k, {}).update(v)
    return ModelParams().replace(**merged)


def perturbed_case(params: ModelParams, seed: int = 0, amplitude: float = 0.15):
    """Perturbed lattice, random velocities, ball overlapping the top surface, some automata
    attached near the ball (anchors offset so the tether springs are stretched)."""
    rng = np.random.default_rng(seed)
    lat = triangular(params.slab)
    x = lat.positions + rng.uniform(-amplitude, amplitude, lat.positions.shape)
    v = rng.normal(0.0, 0.3, x.shape)
    top = lat.positions[:, 1].max()
    R = params.ball.R
    ball = np.array([lat.positions[:, 0].mean() + 0.3, top + R - 0.4])
    dist = np.linalg.norm(x - ball, axis=1) - R
    attached = np.abs(dist) < 0.8
    anchor = x - ball + rng.uniform(-0.3, 0.3, x.shape)
    return lat, x, v, ball, attached, anchor


def engine_for(params: ModelParams, case) -> Simulation:
    lat, x, v, ball, attached, anchor = case
    sim = Simulation(params, lattice=lat, ball_position=ball)
    sim.set_state(x, v)
    sim.set_attachment(attached, anchor)
    return sim


def relative_error(a: np.ndarray, b: np.ndarray, floor: float = 0.0) -> float:
    """max |a − b| / max(max |b|, floor) (0 when both vanish). ``floor`` keeps a term whose
    force is negligible (e.g. Eq. 7 at 8 Radh from the surface, ~1e-28) from dominating."""
    scale = max(np.abs(b).max(), floor)
    diff = np.abs(a - b).max()
    return 0.0 if scale == 0 and diff == 0 else diff / max(scale, 1e-300)


FULL_TERMS = ("repulsion", "attraction", "plate", "bonds", "ball_repulsion", "ball_adhesion",
              "tether", "dissipation")
"""The terms that ``small_params()`` (the tether rule, an attraction, η > 0) switches on: all
eight, written out here rather than read from the engine, so that a term the engine leaves out
of its defaults is missed by the comparison (and named)."""
GLUE_TERMS = tuple(t for t in FULL_TERMS if t != "tether")
"""rule = 'glue': no tether spring."""
NO_ATTRACTION_TERMS = tuple(t for t in FULL_TERMS if t != "attraction")
"""pair.attraction = 'off'."""


def check_terms(sim: Simulation, expected) -> None:
    """The engine's active terms are exactly ``expected`` (an explicit list of the test's)."""
    assert sorted(sim.terms) == sorted(expected), (
        f"active terms {sim.terms}, expected {tuple(expected)}: missing "
        f"{sorted(set(expected) - set(sim.terms))}, extra {sorted(set(sim.terms) - set(expected))}")


def oracle_errors(params: ModelParams, terms, seed: int = 0, floor: float = 0.0) -> dict[str, float]:
    """Relative error of engine vs NumPy oracle: each term's force and energy, totals, ball force.
    ``terms``: the terms these parameters must switch on, the test's explicit list (FULL_TERMS,
    …), not the engine's: the engine's active terms must be exactly these, and the oracle sums
    these. ``floor``: force and energy scales below it count as ``floor`` (see
    ``relative_error``)."""
    case = perturbed_case(params, seed)
    lat, x, v, ball, attached, anchor = case
    sim = engine_for(params, case)
    check_terms(sim, terms)
    x, v = sim.positions, sim.velocities  # the engine's (possibly f32-rounded) state
    ball = sim.ball.position
    args = (params, lat.bonds, x, v, ball, attached, anchor)
    eargs = (params, lat.bonds, x, ball, attached, anchor)
    active = tuple(terms)
    err = {}
    for t in active:
        ref = reference.term_forces(*args, t)
        err[f"force:{t}"] = relative_error(sim.compute_forces([t]), ref, floor)
        if t != "dissipation":
            e_ref = reference.term_energy(*eargs, t)
            e = sim.potential_energy([t])
            err[f"energy:{t}"] = abs(e - e_ref) / max(abs(e_ref), floor, 1e-12)
    err["force:total"] = relative_error(sim.compute_forces(), reference.forces(*args, active))
    err["ball_force"] = relative_error(np.array(sim.ball_force()), reference.ball_force(*args))
    return err


def sigint_default() -> None:
    """``preexec_fn`` for a child that a test interrupts with SIGINT: a test suite started in
    the background without job control inherits SIGINT ignored, and a Python started with it
    ignored never raises KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


STUDY_SCENE = """[scene]
name = "short"
record_every = 10
snapshot_every = 100

[[phase]]
name = "relax"
duration = 0.4

[[phase]]
name = "load"
duration = 2.0
ball = "load"

[[phase]]
name = "pull"
duration = {pull}
ball = "pull"
vx = 1.0
"""
"""A short scene file for studies (`{pull}`: the pull's duration): relax, load, pull at vx = 1."""
