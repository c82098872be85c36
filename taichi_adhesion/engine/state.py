"""Taichi fields holding the dynamical state: automata, bonds, adhesion bookkeeping, ball."""

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS, Lattice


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

    def __init__(self, lattice: Lattice, real) -> None:
        n = lattice.n
        self.n = n
        self.real = real
        self.x = ti.Vector.field(2, real, n)
        self.v = ti.Vector.field(2, real, n)
        self.f = ti.Vector.field(2, real, n)
        self.f_ball = ti.Vector.field(2, real, n)
        self.energy = ti.field(real, n)
        self.fixed = ti.field(ti.i32, n)
        self.attached = ti.field(ti.i32, n)
        self.anchor = ti.Vector.field(2, real, n)
        self.x_attach = ti.Vector.field(2, real, n)
        self.bonds = ti.field(ti.i32, (n, MAX_BONDS))
        self.ball_x = ti.Vector.field(2, real, ())
        self.ball_v = ti.Vector.field(2, real, ())
        self.ball_f = ti.Vector.field(2, real, ())
        self.ball_k = ti.field(real, ())  # −∂F_y/∂Y, for the implicit ball step
        self.ball_w = ti.field(real, ())  # −∂F_y/∂V_y through glued automata
        self.x.from_numpy(lattice.positions.astype(self.np_dtype))
        self.bonds.from_numpy(lattice.bonds.astype(np.int32))
        self.fixed.from_numpy(lattice.fixed.astype(np.int32))

    @property
    def np_dtype(self):
        return np.float64 if self.real == ti.f64 else np.float32
