"""What of the parameters an engine's kernels are compiled for: its ``Structure``.

Every other value of ``ModelParams`` is a run-time value of the engine (0-D fields written when
an engine is loaded, arena.py), so that a Simulation with other values of the same structure
reuses a pooled engine and compiles nothing (pool.py). What stays compile-time, and why
(docs/architecture.md, "Engine"):

- the readings (bond model, attraction method, adhesion rule, detachment criterion, anchor,
  slip, re-arming, contact, kinetics): each selects code, and a branch taken per automaton and
  step on a run-time choice would cost what a compile saves only once per process;
- the shapes of fields: the neighbour list's radius (short cutoff + skin: it sets the cell
  side and so the number of cells), its slots per automaton, the particle-mesh spacing and its
  kernel's half-width in nodes, the tables' intervals; whether there is a dissipation table
  (η > 0, which also decides the list radius);
- loop bounds and integer powers that unroll or size a loop: the cells a direct attraction
  looks across, the integer power that gives the repulsion from the dissipation weight when
  there is no table.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..params import STENCIL, ModelParams
from .pm import corrected_kernels
from .potentials import exp_power


@dataclass(frozen=True)
class Structure:
    bonds: str
    attraction: str
    pm_spacing: float        # 0 unless attraction = "pm"
    pm_taps: int             # half-width of the particle-mesh kernel in nodes (0: no PM)
    att_reach: int           # cells a direct attraction looks across (0: not direct)
    list_cutoff: float       # neighbour-list radius: short cutoff + skin
    neighbour_slots: int
    dissipative: bool        # η > 0
    table: int               # Numerics.gaussian_table
    rep_power: int           # exp(−r²/c²) = w^k without tables (0: none)
    rule: str
    detach: str
    anchor: str
    slip: str
    rearm: str
    contact: str
    kinetics: str

    @classmethod
    def of(cls, params: ModelParams) -> "Structure":
        p = params
        list_cutoff = p.short_cutoff + p.numerics.skin
        pm = p.pair.attraction == "pm"
        taps = (len(corrected_kernels(p.pair.d, p.pair.pm_spacing)[1]) - 1) // 2 if pm else 0
        reach = 0
        if p.pair.attraction == "direct":
            # Automata move < skin/2 since binning.
            cell = list_cutoff / STENCIL
            reach = int(math.ceil((p.pair.attraction_cutoff + p.numerics.skin) / cell))
        dissipative = p.dissipation.eta > 0
        inside = dissipative and p.pair.repulsion_cutoff <= p.dissipation.cutoff
        power = exp_power(p.dissipation.cv, p.pair.c) if inside and not p.numerics.gaussian_table else 0
        a = p.adhesion
        return cls(bonds=p.bonds.model, attraction=p.pair.attraction,
                   pm_spacing=float(p.pair.pm_spacing) if pm else 0.0, pm_taps=taps,
                   att_reach=reach, list_cutoff=float(list_cutoff),
                   neighbour_slots=p.neighbour_slots, dissipative=dissipative,
                   table=p.numerics.gaussian_table, rep_power=power, rule=a.rule,
                   detach=a.detach, anchor=a.anchor, slip=a.slip, rearm=a.rearm,
                   contact=a.contact, kinetics=a.kinetics)
