"""Wave speeds from a pulse in the engine (issue 22, item 1): a Gaussian velocity pulse at a
slab's middle, its arrival recorded at probes along x, the speeds read by
analysis/mechanics.py's ``front_speed``. On the central-spring lattice (``springs``) the test of
the method against the Born speeds; in a preset's minimised slab a first reading of the slab's
own response (docs/mechanics.md, scripts/mechanics.py).
"""
from __future__ import annotations

import numpy as np

from ..analysis.mechanics import front_speed
from ..params import ModelParams

PULSE_SLAB = {"columns": 100, "rows": 116, "anchor": "free"}
"""The central-spring lattice's slab: its edges' reflections reach the probes after the peaks."""
RADII = (12.0, 24.0)
"""The probes' distances from the source, along x, on the central-spring lattice."""
SLAB_RADII = (8.0, 16.0)
"""The same in a preset's slab: a P wave reflected at the sliding slab's top (18.6 above the
source) reaches 16 after the S peak there; nearer the source the S wave's near field shifts its
peak (+3 % on the central-spring lattice at these radii, −0.2 % at RADII)."""
WIDTH = 3.0
"""The source's Gaussian width."""
AMPLITUDE = 1e-2
"""The source's speed: its displacements, ~AMPLITUDE·WIDTH/c ≲ 0.02, stay linear."""


def springs(k: float, eta: float = 0.0) -> ModelParams:
    """The central-spring lattice of the method's test: bonds K0 = k on PULSE_SLAB, no Eq. 2."""
    return ModelParams().replace(pair={"C": 0.0, "attraction": "off"}, bonds={"K0": k},
                                 slab=PULSE_SLAB, dissipation={"eta": eta})


def relaxed(params: ModelParams, threads: int) -> np.ndarray:
    """The preset's minimised slab (simulate/equilibrium.py, its cache where present)."""
    from .. import runtime
    from ..simulate.equilibrium import relaxed_slab

    runtime.init(threads=threads)
    return relaxed_slab(params)


def pulse_speeds(params: ModelParams, terms: tuple[str, ...], positions=None,
                 radii: tuple[float, ...] = RADII, duration: float = 18.0,
                 threads: int = 2) -> tuple[float, float]:
    """(c_l, c_s) from a pulse in the engine: at t = 0 the automata near the slab's middle x0
    move at v = AMPLITUDE·exp(−|x − x0|²/WIDTH²)·(1, 1); along +x the v_x part arrives as the
    longitudinal wave and the v_y part as the shear wave (front_speed over ``radii``). The slab
    starts at ``positions`` (default: as built) and feels ``terms`` only; the same run without
    the pulse is subtracted (a minimised slab's residual forces move it too)."""
    from .. import runtime
    from ..engine.simulation import Simulation

    runtime.init(threads=threads)
    with Simulation(params) as sim:
        sim.set_terms(terms)
        x = sim.positions if positions is None else positions
        middle = 0.5 * (x.min(axis=0) + x.max(axis=0))
        x0 = x[np.argmin(np.hypot(*(x - middle).T))]
        pulse = AMPLITUDE * np.exp(-np.sum((x - x0) ** 2, axis=1) / WIDTH**2)[:, None] * np.ones(2)
        probes = [int(np.argmin(np.hypot(*(x - x0 - (r, 0.0)).T))) for r in radii]
        steps = int(duration / sim.dt)
        times, record = sim.dt * np.arange(1, steps + 1), np.zeros((steps, len(radii), 2))
        for sign, v in ((1.0, pulse), (-1.0, 0.0 * pulse)):
            sim.set_state(x, v)
            for n in range(steps):
                sim.step(1)
                record[n] += sign * sim.velocities[probes]
    at = np.hypot(*(x[probes] - x0).T)
    return tuple(front_speed(times, at, record[:, :, axis]) for axis in (0, 1))
