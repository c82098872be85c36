"""Taichi fields holding the dynamical state: automata, bonds, adhesion bookkeeping, ball."""

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS, Lattice
from .arena import Arena


@ti.data_oriented
class State:
    """Fields, all of length n = number of automata unless noted.

    x, v, f: positions, velocities, total forces, shape [n] of 2-vectors.
    f_ball: the part of f due to the ball (Eqs. 6, 7 and the tether spring).
    fixed: 1 for automata held in place (glued bottom row).
    attached: 1 for automata attached to the ball by the adhesion rule (Eq. 11).
    anchor: ball-frame offset of an attached automaton (tether anchor or glue position).
    x_attach: lab-frame position at attachment (for the displacement criterion).
    bonds: [n, 6] neighbour table, −1 padded.
    ball_x, ball_v, ball_f: the ball's centre, velocity and the force the slab exerts on it;
    ball_k, ball_w: that force's stiffness −∂F_y/∂Y and damping −∂F_y/∂V_y.
    """

    def __init__(self, lattice: Lattice, real, arena: Arena) -> None:
        n = lattice.n
        self.n = n
        self.real = real
        a = arena
        self.x = a.vector(2, real, n, init=lattice.positions.astype(self.np_dtype))
        self.v = a.vector(2, real, n)
        self.f = a.vector(2, real, n)
        self.f_ball = a.vector(2, real, n)
        self.energy = a.field(real, n)
        self.fixed = a.field(ti.i32, n, init=lattice.fixed.astype(np.int32))
        self.attached = a.field(ti.i32, n)
        self.anchor = a.vector(2, real, n)
        self.x_attach = a.vector(2, real, n)
        self.bonds = a.field(ti.i32, (n, MAX_BONDS), init=lattice.bonds.astype(np.int32))
        self.ball_x = a.vector(2, real)
        self.ball_v = a.vector(2, real)
        self.ball_f = a.vector(2, real)
        self.ball_k = a.field(real)  # −∂F_y/∂Y, for the implicit ball step
        self.ball_w = a.field(real)  # −∂F_y/∂V_y through glued automata

    @property
    def np_dtype(self):
        return np.float64 if self.real == ti.f64 else np.float32
