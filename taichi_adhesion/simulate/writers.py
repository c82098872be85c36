"""What a run does on its triggers: record the observables, snapshot the automata, record the
contact map, check its stability, store a checkpoint, and whatever a user adds (``run(..., writers=[...])``).

A writer is any object with a ``trigger`` (:mod:`~taichi_adhesion.simulate.triggers`) and a
``write(moment)`` method; the driver calls it, in the order of the run's list, at every
:class:`Moment` at which its trigger fires, and at the start of a new run (step 0). A writer
reads the simulation and must not change it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from ..io.h5md import RunWriter
from .stability import Guard, Unstable
from .triggers import Trigger

LATTICE = "lattice_positions"
"""The checkpoint array holding the starting slab (the cell grid is laid around it)."""


@dataclass
class Moment:
    """The state of a run that a writer sees: the Simulation ``sim`` (one member per scene),
    its ``step`` and ``time`` (``step * dt``, float64), the running ``phase`` (its name and
    index), whether this step ends the phase or the run, and ``values``: each member's
    observables (a dict of name to value), measured on first use."""

    sim: Any
    step: int
    time: float
    phase: str
    phase_index: int
    phase_end: bool
    run_end: bool
    measure: Callable[[], list[dict[str, Any]]] = field(repr=False)
    _values: list[dict[str, Any]] | None = field(default=None, repr=False)

    @property
    def values(self) -> list[dict[str, Any]]:
        if self._values is None:
            self._values = self.measure()
        return self._values


class Writer(Protocol):
    """Anything the driver calls: ``write(moment)`` whenever ``trigger`` fires."""

    trigger: Trigger

    def write(self, moment: Moment) -> None: ...


@dataclass
class Records:
    """The observables of every member into its run file."""

    files: list[RunWriter]
    trigger: Trigger

    def write(self, moment: Moment) -> None:
        for f, v in zip(self.files, moment.values):
            f.write_observables(moment.step, moment.time, v)


@dataclass
class Snapshots:
    """Positions, velocities and attachment of every member's automata into its run file."""

    files: list[RunWriter]
    trigger: Trigger

    def write(self, moment: Moment) -> None:
        sim = moment.sim
        x, v, attached, per = sim.positions, sim.velocities, sim.attached.astype(np.int8), sim.per
        for m, f in enumerate(self.files):
            rows = slice(m * per, (m + 1) * per)
            f.write_snapshot(moment.step, moment.time, position=x[rows], velocity=v[rows],
                             attached=attached[rows])


@dataclass
class ContactMap:
    """The automata of the contact map (``automata``: indices into one member's slab; the
    driver maps the top row) and the ball centre, of every member into its run file: the
    space–time map of attachment and surface velocity (docs/friction.md)."""

    files: list[RunWriter]
    automata: np.ndarray
    trigger: Trigger

    def write(self, moment: Moment) -> None:
        sim = moment.sim
        x, v, attached, per = sim.positions, sim.velocities, sim.attached.astype(np.int8), sim.per
        balls = np.reshape(sim.ball.position, (-1, 2))
        for m, f in enumerate(self.files):
            rows = m * per + self.automata
            f.write_contact(moment.step, moment.time, position=x[rows], velocity=v[rows],
                            attached=attached[rows], ball=balls[m])


@dataclass
class Checkpoints:
    """Every member's checkpoint (with the starting slab ``x0``) into its run file."""

    files: list[RunWriter]
    x0: np.ndarray
    trigger: Trigger

    def write(self, moment: Moment) -> None:
        for f, cp in zip(self.files, checkpoints(moment.sim, self.x0)):
            f.write_checkpoint(moment.step, cp)


def checkpoints(sim: Any, x0: np.ndarray) -> list[dict[str, np.ndarray]]:
    """Each member's checkpoint, with the starting slab."""
    return [{**cp, LATTICE: x0} for cp in sim.checkpoints()]


@dataclass
class Checks:
    """The stability guards of every member (``stability.Guard``), then ``observer(sim)``.
    An Unstable raised carries the ``member`` it belongs to."""

    guards: list[Guard]
    observer: Callable[[Any], None]
    trigger: Trigger

    def write(self, moment: Moment) -> None:
        sim = moment.sim
        for m, (guard, v) in enumerate(zip(self.guards, moment.values)):
            try:
                guard.check(moment.step, moment.time, v, sim.terms, drive_speed(sim, m))
            except Unstable as e:
                e.member = m
                raise
        self.observer(sim)


def drive_speed(sim: Any, member: int = 0) -> float:
    """The fastest speed the protocol imposes now on a member: the pull, a lift, or the ball's
    free speed under the load (γ·|P|)."""
    free = sim.params.ball.gamma * abs(sim.loads[member]) if sim.vertical else 0.0
    return max(abs(sim.vx), abs(sim.vy), free)
