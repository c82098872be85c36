"""Print the measured facts about the published parameters quoted in docs/model.md.

    python scripts/model_facts.py

Each number is computed here with the engine or from the formulas; nothing is typed in by hand.
"""
from __future__ import annotations

import math
import platform
import datetime

import numpy as np

import taichi_adhesion as ta
from taichi_adhesion.lattice import MAX_BONDS, Lattice


def two_automata(params: ta.ModelParams, r: float, term: str) -> float:
    """Force on automaton 0 along the pair axis (positive = repulsive): two bonded automata
    at separation r, far above the plate."""
    x = np.array([[0.0, 100.0], [r, 100.0]])
    bonds = -np.ones((2, MAX_BONDS), np.int32)
    bonds[0, 0], bonds[1, 0] = 1, 0
    lat = Lattice(positions=x, bonds=bonds, row=np.zeros(2, np.int32), fixed=np.zeros(2, bool))
    sim = ta.Simulation(params, lattice=lat)
    return float(-sim.compute_forces([term])[0, 0])


def main() -> None:
    ta.runtime.init(threads=2)
    print(f"# model facts — {datetime.date.today()}, {platform.machine()}, taichi_adhesion {ta.__version__}")
    p = ta.ModelParams()
    tiny = p.replace(pair={"attraction": "direct"})
    eq5 = tiny.replace(bonds={"model": "eq5"})
    print(f"Eq. 5 literal (R0 = {p.bonds.R0:g}): bond force at r = 1.1: "
          f"{two_automata(eq5, 1.1, 'bonds'):.3g}, at r = 0.9: {two_automata(eq5, 0.9, 'bonds'):.3g}")
    harmonic = two_automata(tiny, 1.1, "bonds")
    print(f"harmonic K0 = {p.bonds.K0:g}: bond force at r = 1.1: {harmonic:.6g} (expected -0.1)")
    s = np.linspace(0.0, 1.0, 100001)
    b = p.ball
    f_rep = b.U0rep / b.Rrep * np.exp(-s / b.Rrep)
    f_adh = 2.0 * b.U0adh * s / b.Radh ** 2 * np.exp(-(s / b.Radh) ** 2)
    k = np.argmin(f_adh)
    print(f"Eq. 7 peak attraction {-f_adh[k]:.4g} at s = {s[k]:.4g}; Eq. 6 repulsion there {f_rep[k]:.4g}; "
          f"min over s in [0, 1] of the net ball force {np.min(f_rep + f_adh):.4g} (> 0: never attracts)")
    print(f"C c^2 = {p.pair.C * p.pair.c ** 2:g}, D d^2 = {p.pair.D * p.pair.d ** 2:g}")
    rc = p.pair.repulsion_cutoff
    f_nn = 2 * p.pair.C / p.pair.c ** 2 * 1.0 * math.exp(-1.0)
    f_rc = 2 * p.pair.C / p.pair.c ** 2 * rc * math.exp(-(rc / p.pair.c) ** 2)
    print(f"Eq. 2 repulsion force at r = 1: {f_nn:.4g}; at the cutoff {rc:g} (unshifted): {f_rc:.3g}")
    print(f"Eq. 2 attraction force at r = 30 (unshifted): "
          f"{2 * p.pair.D / p.pair.d ** 2 * 30 * math.exp(-9.0):.3g}")
    cv, cut = p.dissipation.cv, p.dissipation.cutoff
    print(f"Eq. 9 weight at r = 4: {math.exp(-(4 / cv) ** 2):.3g}; at the cutoff {cut:g}: "
          f"{math.exp(-(cut / cv) ** 2):.3g}")
    print(f"Eq. 13 free rise at P = -10: dY/dt = gamma*|P| = {p.ball.gamma * 10:g}")


if __name__ == "__main__":
    main()
