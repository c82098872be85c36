"""Taichi fields holding the dynamical state: automata, bonds, adhesion bookkeeping, ball."""

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS, Lattice
from .arena import Arena


@ti.func
def member_of(i, per: ti.template(), members: ti.template()):
    """The member of automaton i in an ensemble of ``members`` of ``per`` automata each."""
    m = 0
    if ti.static(members > 1):
        m = i // per
    return m


@ti.data_oriented
class State:
    """Fields, all of length n = number of automata unless noted.

    An ensemble of ``members`` independent runs (``Simulation(members=M)``) holds M copies of
    the lattice one after the other: automaton i belongs to member i // per (``member``), in
    the same coordinates as the others; every spatial structure (cell grid, mesh) is kept per
    member, so members never interact. The ball fields have one entry per member.

    x, v, f: positions, velocities, total forces, shape [n] of 2-vectors.
    f_ball: the part of f due to the ball (Eqs. 6, 7 and the tether spring).
    fixed: 1 for automata held in place (glued bottom row).
    attached: 1 for automata attached to the ball by the adhesion rule (Eq. 11).
    anchor: ball-frame offset of an attached automaton (tether anchor or glue position).
    x_attach: lab-frame position at attachment (for the displacement criterion).
    bonds: [n, 6] neighbour table, −1 padded.
    ball_x, ball_v, ball_f: the ball's centre, velocity and the force the slab exerts on it;
    ball_k, ball_w: that force's stiffness −∂F_y/∂Y and damping −∂F_y/∂V_y; shape [members].
    """

    def __init__(self, per: int, real, arena: Arena, members: int = 1) -> None:
        self.per = per
        self.members = members
        n = self.n = members * self.per
        self.real = real
        a = arena
        self.x = a.vector(2, real, n)
        self.v = a.vector(2, real, n)
        self.f = a.vector(2, real, n)
        self.f_ball = a.vector(2, real, n)
        self.energy = a.field(real, n)
        self.fixed = a.field(ti.i32, n)
        self.attached = a.field(ti.i32, n)
        self.anchor = a.vector(2, real, n)
        self.x_attach = a.vector(2, real, n)
        self.bonds = a.field(ti.i32, (n, MAX_BONDS))
        self.ball_x = a.vector(2, real, members)
        self.ball_v = a.vector(2, real, members)
        self.ball_f = a.vector(2, real, members)
        self.ball_k = a.field(real, members)  # −∂F_y/∂Y, for the implicit ball step
        self.ball_w = a.field(real, members)  # −∂F_y/∂V_y through glued automata

    def load(self, lattice: Lattice) -> None:
        """Write the slab of ``lattice`` (positions, glued row, bonds) into every member."""
        if lattice.n != self.per:
            raise ValueError(f"the lattice has {lattice.n} automata; this state holds {self.per}")
        members = self.members
        offset = np.repeat(np.arange(members) * self.per, self.per)[:, None]
        bonds = np.tile(lattice.bonds, (members, 1))
        self.x.from_numpy(np.tile(lattice.positions, (members, 1)).astype(self.np_dtype))
        self.fixed.from_numpy(np.tile(lattice.fixed, members).astype(np.int32))
        self.bonds.from_numpy(np.where(bonds >= 0, bonds + offset, -1).astype(np.int32))

    @ti.func
    def member(self, i):
        """The member (ensemble run) automaton i belongs to; 0 in a single run."""
        return member_of(i, self.per, self.members)

    @property
    def np_dtype(self):
        return np.float64 if self.real == ti.f64 else np.float32
