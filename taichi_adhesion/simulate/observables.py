"""Observables of a run (Figure 2): contact length A, friction Fx, normal force Fz, indentation
depth D_ind, ball state, attachment counts and energies (kinetic, potential, the energy the
adhesion rule put in by capturing onto stretched bonds, and the energy ledger: the columns of
``terms.LEDGER``, docs/model.md "The energy ledger"). Definitions in docs/model.md.

Contact: an automaton is *in contact* when the adhesion rule holds it (attached) or it lies
within δR_crit of the ball surface, |r − R| ≤ δR_crit. A = (number in contact) × lattice spacing.
Indentation: D_ind = y_surface − (Y − R), the depth of the ball's lowest point below the
undeformed top surface y_surface (the mean height of the top row of the starting slab);
negative when the ball levitates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..terms import LEDGER

OBSERVABLES: dict[str, tuple[int, ...]] = {
    "contact_length": (),
    "n_contact": (),
    "n_attached": (),
    "Fx": (),
    "Fz": (),
    "indentation": (),
    "ball_position": (2,),
    "ball_velocity": (2,),
    "kinetic_energy": (),
    "potential_energy": (),
    "bond_energy": (),
    "energy_ledger": (len(LEDGER),),
    "phase": (),
}
"""Name → per-record shape of everything a run records."""

DRIVE_OBSERVABLES: dict[str, tuple[int, ...]] = {"drive_stage": (), "drive_extension": ()}
"""What a run whose scene pulls through a spring records besides (Scene.spring): the stage's x
and the spring's extension S − X (under a rigid drive, the ball's x and 0)."""


def declared(scene) -> dict[str, tuple[int, ...]]:
    """The observables a run of ``scene`` records."""
    return {**OBSERVABLES, **DRIVE_OBSERVABLES} if scene.spring else OBSERVABLES


@dataclass(frozen=True)
class Reference:
    """What observables are measured against: the undeformed surface of the starting slab."""

    surface_y: float
    spacing: float
    R: float
    dR_crit: float


def in_contact(positions: np.ndarray, attached: np.ndarray, ball: np.ndarray, R: float,
               dR_crit: float) -> np.ndarray:
    """ndarray(shape=[n], bool): attached, or within dR_crit of the ball surface."""
    s = np.linalg.norm(positions - ball, axis=1) - R
    return attached | (np.abs(s) <= dR_crit)


def indentation(ball_y: float, ref: Reference) -> float:
    """D_ind = y_surface − (Y − R)."""
    return ref.surface_y - (ball_y - ref.R)


def measure_members(sim, ref: Reference, phase: int, with_energy: bool = True,
                    drive: bool = False) -> list[dict[str, float | np.ndarray]]:
    """One record of every observable in OBSERVABLES (and with ``drive`` DRIVE_OBSERVABLES)
    per member of a Simulation (one read of the state and one energy evaluation for all
    members)."""
    x, attached, per = sim.positions, sim.attached, sim.per
    ball = sim.ball
    position = np.reshape(ball.position, (-1, 2))
    velocity = np.reshape(ball.velocity, (-1, 2))
    forces = sim.ball_forces()
    kinetic = sim.kinetic_energies()
    potential = sim.potential_energies() if with_energy else np.full(sim.members, np.nan)
    bond = sim.bond_energies()
    books = sim.ledgers()
    if drive:
        stage = sim.stages() if sim.spring else position[:, 0]
    out = []
    for m in range(sim.members):
        rows = slice(m * per, (m + 1) * per)
        contact = in_contact(x[rows], attached[rows], position[m], ref.R, ref.dR_crit)
        out.append({
            "contact_length": float(contact.sum() * ref.spacing),
            "n_contact": float(contact.sum()),
            "n_attached": float(attached[rows].sum()),
            "Fx": float(forces[m, 0]),
            "Fz": float(forces[m, 1]),
            "indentation": indentation(float(position[m, 1]), ref),
            "ball_position": position[m],
            "ball_velocity": velocity[m],
            "kinetic_energy": float(kinetic[m]),
            "potential_energy": float(potential[m]),
            "bond_energy": float(bond[m]),
            "energy_ledger": books[m],
            "phase": float(phase),
        })
        if drive:
            out[-1].update(drive_stage=float(stage[m]),
                           drive_extension=float(stage[m] - position[m, 0]))
    return out
