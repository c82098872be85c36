"""Taichi fields holding the dynamical state: automata, bonds, adhesion bookkeeping, ball."""

import numpy as np
import taichi as ti

from ..lattice import MAX_BONDS, Lattice
from ..terms import TERMS
from .arena import Arena
from .ledger import COLUMNS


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
    x_origin: the starting place, the loaded slab's position (for the origin criterion; not a
    checkpoint row: a resumed run loads the same slab).
    bonds: [n, 6] neighbour table, −1 padded.
    factor, captures, wait, armed: the adhesion rule's bookkeeping (adhesion.py): this
    attachment's threshold factor, the attachments so far (the hash counter), the time left
    before it may attach again, 0 while released and not yet out of the belt.
    ball_x, ball_v, ball_f: the ball's centre, velocity and the force the slab exerts on it;
    ball_k, ball_w: that force's stiffness −∂F_y/∂Y and damping −∂F_y/∂V_y; ball_kx: its
    stiffness −∂F_x/∂X (kept only under the spring drive); stage: the x of the drive's stage
    (the spring drive, integrate.py); made: the spring energy put in by captures; n_attached:
    the automata attached; shape [members].

    The energy ledger (ledger.py), in f64: work [n, len(COLUMNS)], each automaton's work per
    term and its jumps since the start; f_dot_v, f_dot_f [n, len(TERMS)], each term's force
    dotted with the velocity and with the total force at the last evaluation; drag: the
    dissipation's force on a glued automaton there. Per member: drive_work, the work the drive
    did on the conservative terms through the ball; ball_step, the ball's displacement whose
    trapezoid awaits the next evaluation; ball_fc, the conservative force on the ball at the last
    evaluation; kicked, the half kicks' time since it.

    A checkpoint is these fields (``rows``/``restore``) and the Simulation's clock and drive.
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
        self.energy = a.field(real, n, scratch=True)
        self.fixed = a.field(ti.i32, n)
        self.attached = a.field(ti.i32, n)
        self.anchor = a.vector(2, real, n)
        self.x_attach = a.vector(2, real, n)
        self.x_origin = a.vector(2, real, n)
        self.bonds = a.field(ti.i32, (n, MAX_BONDS))
        self.factor = a.field(real, n, init=1.0)
        self.captures = a.field(ti.i32, n)
        self.wait = a.field(real, n)
        self.armed = a.field(ti.i32, n, init=1)
        self.ball_x = a.vector(2, real, members)
        self.ball_v = a.vector(2, real, members)
        self.ball_f = a.vector(2, real, members)
        self.ball_k = a.field(real, members)  # −∂F_y/∂Y, for the implicit ball step
        self.ball_w = a.field(real, members)  # −∂F_y/∂V_y through glued automata
        self.ball_kx = a.field(real, members)  # −∂F_x/∂X, for the spring drive
        self.stage = a.field(real, members)
        self.made = a.field(real, members)
        self.n_attached = a.field(ti.i32, members)
        self.work = a.field(ti.f64, (n, len(COLUMNS)))
        self.f_dot_v = a.field(ti.f64, (n, len(TERMS)))
        self.f_dot_f = a.field(ti.f64, (n, len(TERMS)))
        self.drag = a.vector(2, ti.f64, n)
        self.drive_work = a.field(ti.f64, members)
        self.ball_step = a.vector(2, ti.f64, members)
        self.ball_fc = a.vector(2, ti.f64, members)
        self.kicked = a.field(ti.f64, members)

    def load(self, lattice: Lattice) -> None:
        """Write the slab of ``lattice`` (positions, glued row, bonds) into every member."""
        if lattice.n != self.per:
            raise ValueError(f"the lattice has {lattice.n} automata; this state holds {self.per}")
        members = self.members
        offset = np.repeat(np.arange(members) * self.per, self.per)[:, None]
        bonds = np.tile(lattice.bonds, (members, 1))
        start = np.tile(lattice.positions, (members, 1)).astype(self.np_dtype)
        self.x.from_numpy(start)
        self.x_origin.from_numpy(start)
        self.fixed.from_numpy(np.tile(lattice.fixed, members).astype(np.int32))
        self.bonds.from_numpy(np.where(bonds >= 0, bonds + offset, -1).astype(np.int32))

    def rows(self) -> list[dict[str, np.ndarray]]:
        """Each member's checkpoint rows: its slice of every per-automaton field and its entry
        of every per-member one, under the rows' names in run files."""
        automata = {row: getattr(self, name).to_numpy() for name, row in AUTOMATON_ROWS.items()}
        members = {row: getattr(self, name).to_numpy() for name, row in MEMBER_ROWS.items()}
        out = []
        for m in range(self.members):
            part = slice(m * self.per, (m + 1) * self.per)
            rows = {row: value[part] for row, value in automata.items()}
            rows.update({row: np.array(value[m]) for row, value in members.items()})
            out.append(rows)
        return out

    def restore(self, rows: dict[str, np.ndarray]) -> None:
        """Write one member's ``rows`` into this one-member state; rows that checkpoints
        written before their field existed lack take the field's initial value."""
        missing = [row for row in (*AUTOMATON_ROWS.values(), *MEMBER_ROWS.values())
                   if row not in rows and row not in OPTIONAL_ROWS]
        if missing:
            raise ValueError(f"checkpoint lacks {', '.join(missing)}")
        for table, per_member in ((AUTOMATON_ROWS, False), (MEMBER_ROWS, True)):
            for name, row in table.items():
                field = getattr(self, name)
                like = field.to_numpy()
                like = like[0] if per_member else like
                value = (np.asarray(rows[row]) if row in rows
                         else np.full(like.shape, OPTIONAL_ROWS[row]))
                if value.shape != like.shape:
                    raise ValueError(f"checkpoint field {row} has shape {value.shape}; this "
                                     f"simulation needs {like.shape}")
                field.from_numpy((value[None] if per_member else value).astype(like.dtype))

    @ti.func
    def member(self, i):
        """The member (ensemble run) automaton i belongs to; 0 in a single run."""
        return member_of(i, self.per, self.members)

    @property
    def np_dtype(self):
        return np.float64 if self.real == ti.f64 else np.float32


# Checkpoint rows (state field: row name in run files), per automaton and per member.
AUTOMATON_ROWS = {"x": "x", "v": "v", "f": "f", "f_ball": "f_ball", "attached": "attached",
                  "anchor": "anchor", "x_attach": "x_attach", "factor": "rule_factor",
                  "captures": "rule_count", "wait": "rule_wait", "armed": "rule_armed",
                  "work": "ledger_work", "f_dot_v": "ledger_f_dot_v",
                  "f_dot_f": "ledger_f_dot_f", "drag": "ledger_drag"}
MEMBER_ROWS = {"ball_x": "ball_x", "ball_v": "ball_v", "ball_f": "ball_f", "ball_k": "ball_k",
               "ball_w": "ball_w", "ball_kx": "ball_kx", "stage": "drive_stage",
               "made": "rule_made", "drive_work": "ledger_drive", "ball_step": "ledger_ball_step",
               "ball_fc": "ledger_ball_fc", "kicked": "ledger_kicked"}
# Rows that checkpoints written before Adhesion.refractory, .rearm and .anchor, before the
# spring drive and before the energy ledger lack, and the value they stand for (no countdown,
# every automaton armed, no energy put in; a rigid pull, which reads neither ball_kx nor the
# stage; a ledger that starts at the resume).
OPTIONAL_ROWS = {"rule_wait": 0.0, "rule_armed": 1, "rule_made": 0.0, "ball_kx": 0.0,
                 "drive_stage": 0.0, "ledger_work": 0.0, "ledger_f_dot_v": 0.0,
                 "ledger_f_dot_f": 0.0, "ledger_drag": 0.0, "ledger_drive": 0.0,
                 "ledger_ball_step": 0.0, "ledger_ball_fc": 0.0, "ledger_kicked": 0.0}
