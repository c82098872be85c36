"""Quasi-static indentation of the model's slab without adhesion (issue 22 item 2): the ball
held at a sequence of depths above the slab's middle, the slab minimised (FIRE, the engine's
``Simulation.minimise``) at each, and the load and contact half-width read from the Eq. 6
forces. Compared with the continuum layer of analysis/layer.py by scripts/indentation.py.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..analysis.layer import half_width
from ..params import Adhesion, ModelParams

TERMS = ("repulsion", "attraction", "plate", "bonds", "ball_repulsion")
"""The slab's own terms and the ball's Eq. 6 wall: no adhesion (Eq. 7, Eq. 11), no dissipation
(a minimisation)."""


def without_adhesion(params: ModelParams, **ball) -> ModelParams:
    """``params`` with no adhesion rule (Section 3's other adhesion values as they are) and
    U0adh = 0, and the ball's ``ball`` changes (e.g. Rrep)."""
    return dataclasses.replace(params.replace(ball={"U0adh": 0.0, **ball}),
                               adhesion=Adhesion(rule="off"))


@dataclass(frozen=True)
class Indentation:
    """The slab's response at each depth δ (the ball's bottom below the undeformed surface at
    the middle): load P (the slab's vertical force on the ball), half-width a (analysis/layer.py's
    ``half_width`` of the automata's Eq. 6 forces), the automata the wall loads (force above
    1 % of the largest), FIRE's steps (since the last depth) and residual force. ``surface``:
    the undeformed surface's height (the mean top-row y within R of the middle), ``profiles``:
    (x − X, f_y) of the loaded automata at each depth."""

    depth: np.ndarray
    load: np.ndarray
    half_width: np.ndarray
    loaded: np.ndarray
    steps: np.ndarray
    residual: np.ndarray
    surface: float
    profiles: list = field(repr=False)


SUBSTEP = 2.0
"""The ball moves between depths in steps of at most SUBSTEP·Rrep, each minimised to ftol·100:
a step much deeper than the wall's decay length Rrep (Eq. 6) would start FIRE against forces
of U0rep/Rrep·exp(step/Rrep)."""


def indent(params: ModelParams, depths, ftol: float = 1e-4, max_steps: int = 200_000,
           start: np.ndarray | None = None, progress: bool = False) -> Indentation:
    """Hold the ball above the middle at each depth in ``depths`` (increasing) and minimise the
    slab there, each from the last (through steps of at most SUBSTEP·Rrep). ``params`` should
    have no adhesion (``without_adhesion``); ``start``: the slab's starting positions (default:
    its minimised state, simulate/equilibrium.py). ftol: FIRE's largest residual force (1e-4:
    ≲ 1e-5 of the loads compared). Raises ``RuntimeError`` if a minimisation does not
    converge."""
    from ..simulate.driver import _simulation
    from ..simulate.equilibrium import relaxed_slab

    depths = np.asarray(depths, dtype=float)
    if depths.ndim != 1 or depths.size == 0 or np.any(np.diff(depths) <= 0):
        raise ValueError(f"depths = {depths!r} is invalid: must be increasing numbers")
    x0 = relaxed_slab(params) if start is None else np.asarray(start, dtype=float)
    R = params.ball.R
    middle = 0.5 * (x0[:, 0].min() + x0[:, 0].max())
    top = x0[:, 1] > x0[:, 1].max() - 0.5 * params.slab.spacing
    surface = float(x0[top & (np.abs(x0[:, 0] - middle) < R), 1].mean())
    out = {k: [] for k in ("load", "half_width", "loaded", "steps", "residual")}
    profiles = []
    sim = _simulation(params, x0)
    with sim:
        sim.set_terms(TERMS)
        at, steps = None, 0
        for d in depths:
            n = 1 if at is None else max(1, int(np.ceil((d - at) / (SUBSTEP * params.ball.Rrep))))
            for k, level in enumerate(np.linspace(d if at is None else at, d, n + 1)[1:]):
                tol = ftol if k == n - 1 else 100.0 * ftol
                sim.set_ball((middle, surface + R - level))
                result = sim.minimise(ftol=tol, max_steps=max_steps)
                steps += result.steps
                if not result.converged:
                    raise RuntimeError(f"indentation at depth {level:g}: FIRE did not reach "
                                       f"ftol = {tol:g} in {result.steps} steps (max force "
                                       f"{result.max_force:.3g})")
            at = d
            f = -sim.compute_forces(["ball_repulsion"])[:, 1]  # the wall pushes the slab down
            x = sim.positions[:, 0] - middle
            on = f > 1e-2 * max(f.max(), 1e-300)
            out["load"].append(sim.ball_force()[1])
            out["half_width"].append(half_width(x, f))
            out["loaded"].append(int(on.sum()))
            out["steps"].append(steps)
            steps = 0
            out["residual"].append(result.max_force)
            profiles.append(np.stack([x[on], f[on]]))
            if progress:
                print(f"  depth {d:.3g}: P = {out['load'][-1]:.4g}, a = "
                      f"{out['half_width'][-1]:.3g} ({out['steps'][-1]} FIRE steps)", flush=True)
    return Indentation(depth=depths, surface=surface, profiles=profiles,
                       **{k: np.asarray(v) for k, v in out.items()})
