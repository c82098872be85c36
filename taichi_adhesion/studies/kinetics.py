"""Bell kinetics in the engine on independent bonds (docs/kinetics.md): the protocols that the
tests and ``scripts/kinetics_report.py`` check against the closed forms of
analysis/bond_kinetics.py.

The bonds are tethers of a slab of heavy automata (mass 1e12: under forces of order one they
move by ~1e-10 over 10³ steps, so every bond's force is what the ball's motion sets) with every
term but the tether off: the engine's own rule (engine/adhesion.py) on bonds that do not
interact. Set by hand at a given force (``independent_bonds``), or captured from a belt that
holds every automaton (δR_crit = 10⁴) and dragged at V over them (``dragged_friction``): the
rigid surface of the mean field.
"""
from __future__ import annotations

import math

import numpy as np

from ..engine.simulation import Simulation
from ..params import ModelParams

HEAVY = 1e12
COLUMNS, ROWS = 100, 34
"""3400 bonds a run: three seeds give the ~10⁴ the closed-form checks need."""
EVERYWHERE = 1e4
"""A capture belt δR_crit that holds every automaton of the slab."""


def independent_bonds(seed: int, dt: float = 0.02, bound: bool = True, force: float = 0.0,
                      **adhesion) -> Simulation:
    """A Simulation of COLUMNS × ROWS independent heavy tethers with Bell kinetics (k_on = 0,
    f_crit = 10⁶, no velocity test unless ``adhesion`` says otherwise), only the tether term on;
    every automaton bound if ``bound``, its anchor ``force``/k behind it along x (its spring
    force ``force``). Close it (or use ``with``)."""
    rates = {"kinetics": "bell", "k_on": 0.0, "f_crit": 1e6, "dv_crit": math.inf, "seed": seed,
             **adhesion}
    params = ModelParams().replace(slab={"columns": COLUMNS, "rows": ROWS, "anchor": "free",
                                         "mass": HEAVY},
                                   pair={"attraction": "off"}, adhesion=rates,
                                   numerics={"dt": dt})
    sim = Simulation(params)
    sim.set_terms(["tether"])
    stretch = [force / params.adhesion.k, 0.0]
    sim.set_attachment(np.full(sim.n, bound), sim.positions - sim.ball.position - stretch)
    return sim


def lifetimes(sim: Simulation, steps: int) -> np.ndarray:
    """Step ``sim`` ``steps`` times: the check at which each bound automaton broke (1 = the
    first step), steps + 1 for one that held; automata free at the start count as at 0."""
    held = sim.attached
    out = np.where(held, steps + 1, 0)
    for j in range(1, steps + 1):
        sim.step()
        now = sim.attached
        out[held & ~now] = j
        held &= now
    return out


def censored_mean_lifetime(lifetimes: np.ndarray, steps: int, rate: float, dt: float) -> float:
    """The mean lifetime (in time) of bonds breaking at ``rate`` observed for ``steps`` checks
    (:func:`lifetimes`; steps + 1: held): the observed checks, and for the bonds still held the
    law's expected checks beyond, e^(−steps·rate·dt)/(1 − e^(−rate·dt)) per bond, exactly."""
    observed = np.minimum(lifetimes, steps).sum() / len(lifetimes)
    return dt * (observed + math.exp(-steps * rate * dt) / -math.expm1(-rate * dt))


def dragged_friction(speed: float, seed: int, dt: float = 0.02, skip: int = 300,
                     steps: int = 700, **adhesion) -> tuple[float, float, float]:
    """Bonds captured at rate k_on from a belt holding every automaton, the ball pulled at
    ``speed``: (friction per site, its standard error over the independent sites, bound
    fraction), averaged over ``steps`` steps after ``skip``. The friction of a site is its
    tether's pull on the ball against the motion, −k·e_x (e = r − X − anchor)."""
    with independent_bonds(seed, dt, bound=False, dR_crit=EVERYWHERE, **adhesion) as sim:
        k = sim.params.adhesion.k
        sim.drive(vx=speed)
        sim.step(skip)
        per_site, bound = np.zeros(sim.n), 0.0
        for _ in range(steps):
            sim.step()
            held = sim.attached
            stretch = sim.positions - sim.ball.position - sim.anchors
            per_site -= k * math.copysign(1.0, speed) * stretch[:, 0] * held / steps
            bound += held.mean() / steps
        return float(per_site.mean()), float(per_site.std() / math.sqrt(sim.n)), float(bound)


def surface_stiffness(params: ModelParams, pull: float = 0.05, ftol: float = 1e-7) -> float:
    """The tangential stiffness k_s of the minimised slab's surface at one automaton: the
    middle automaton of the top row held by a tether of the rule's k whose anchor sits
    ``pull`` ahead of its place along x, the slab minimised with it (FIRE, its conservative
    terms, the ball out of reach), then with the anchor ``pull`` behind; u half the automaton's
    x between the two (a central difference: the minimisations' common drift, ~1e-4 on a small
    slab minimised to SLAB_FTOL, cancels): k·(pull − u) = k_s·u. A bond of the contact loads
    the slab in series with it: κ = 1/(1/k + 1/k_s)."""
    import dataclasses

    from ..lattice import triangular
    from ..simulate.equilibrium import SLAB_TERMS, relaxed_slab

    x0 = relaxed_slab(params)
    lattice = dataclasses.replace(triangular(params.slab), positions=x0)
    with Simulation(params, lattice=lattice) as sim:
        top = lattice.top
        i = top[np.argsort(x0[top, 0])[len(top) // 2]]
        sim.set_terms([t for t in sim.available_terms if t in SLAB_TERMS] + ["tether"])
        attached = np.zeros(sim.n, bool)
        attached[i] = True
        ends = []
        for sign in (1.0, -1.0):
            sim.set_state(x0)
            sim.set_attachment(attached, x0 - sim.ball.position + [sign * pull, 0.0])
            sim.minimise(ftol=ftol, max_steps=200_000)
            ends.append(sim.positions[i, 0])
    u = 0.5 * (ends[0] - ends[1])
    return params.adhesion.k * (pull - u) / u
