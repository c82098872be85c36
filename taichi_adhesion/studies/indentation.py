"""Quasi-static indentation of the model's slab without adhesion (issue 22 item 2): the ball
held at a sequence of depths above the slab's middle, the slab minimised (FIRE, the engine's
``Simulation.minimise``) at each, and the load and contact half-width read from the Eq. 6
forces (``indent``). ``measure``: a slab's curves at each wall with its layer's
(analysis/layer.py) and the moduli it is read against, for each slab of ``cases``; the page:
studies/indentation_report.py, run by scripts/indentation.py.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..analysis import layer
from ..analysis import mechanics as m
from ..analysis.layer import half_width
from ..lattice import triangular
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


DEPTHS = {"sliding, kinetic": (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
          "paper, calibrated": (0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0)}
"""The ball's depths below the undeformed surface per slab: up to P ≈ 100 on `sliding` (the
paper's largest load); the soft slab of `paper` to the same half-widths."""
WALLS = (1.0, 0.1)
"""Rrep of Eq. 6: the presets' soft wall, and a thin one (its force spread √(R·Rrep) ≈ 1.7)."""
DEEP = {"columns": 300, "rows": 120}
"""The deep slab of the Hertz check: h ≈ 103, 10–20 half-widths at its depths."""
DEEP_DEPTHS = (0.25, 0.5, 1.0)
"""The deep slab's depths (a ≤ 0.1 h)."""
LAYER_REACH = 1.6
"""The layer's curve runs to this many times the model's deepest depth, so that it spans the
model's half-widths too (the model's run wider than the layer's at one depth: the wall's
spread)."""
FINE = 0.25
"""The layer's mesh spacing at the contact: P(δ) moves ≤ 0.3 % and a ≤ 1 % from 0.5 to 0.25."""


def slab_layer(p: ModelParams, x0: np.ndarray, constants: m.Elastic,
               window: float) -> layer.Layer:
    """The finite-element layer of the minimised slab ``x0``: thickness from the bottom row's
    centres to the top row's, the slab's width, Lamé constants ``constants``."""
    h = float(x0[:, 1].max() - x0[:, 1].min())
    width = float(x0[:, 0].max() - x0[:, 0].min())
    return layer.Layer(constants.lam, constants.mu, h=h, width=width, R=p.ball.R,
                       window=window, fine=FINE)


def measure(p: ModelParams, depths, walls, threads: int) -> dict:
    """The model's curves (one per wall) and its layer's (Born constants at zero pressure), and
    the constants the comparison reads the model's stiffness against."""
    from .. import runtime
    from ..simulate.equilibrium import relaxed_slab

    runtime.init(threads=threads)
    x0 = relaxed_slab(p)
    model = {rrep: indent(without_adhesion(p, Rrep=rrep), depths) for rrep in walls}
    s0 = m.equilibrium_spacing(p)
    born = m.born(p, s0)
    window = 1.6 * max(float(c.half_width.max()) for c in model.values())
    slab = slab_layer(p, x0, born, window)
    spacing = m.bulk_spacing(x0, triangular(p.slab).bond_pairs())
    fe = slab.curve(np.linspace(0.05, LAYER_REACH * depths[-1], 60))
    return {"model": model, "born": born, "fe": fe, "h": slab.h, "width": slab.width,
            "window": window,
            "moduli": {"Born, zero pressure": born.contact_modulus,
                       "Born, the slab's spacing": m.born(p, spacing).contact_modulus,
                       "no Eq. 2 attraction": m.born(p.replace(pair={"attraction": "off"}),
                                                     s0).contact_modulus}}


def cases(deep: bool) -> dict:
    """What is indented: each distinct slab (its depths, both walls), and unless not ``deep``
    the sliding slab made deep (the thin wall)."""
    from ..presets import preset

    out = {names: (p, DEPTHS[names], WALLS) for names, p in m.slabs().items()}
    if deep:
        out["sliding, deep"] = (preset("sliding").replace(slab=DEEP), DEEP_DEPTHS, WALLS[-1:])
    return out
