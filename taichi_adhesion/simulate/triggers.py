"""When a writer writes (as HOOMD-blue's triggers): on a period in steps, at the end of every
phase, at the end of the run, or on any of several triggers (``a | b``).

The driver steps to the nearest step at which a trigger may fire (:meth:`Trigger.steps_to_next`;
phase ends bound every chunk anyway) and there asks each trigger whether it fires
(:meth:`Trigger.fires`) at that :class:`~taichi_adhesion.simulate.writers.Moment`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

NEVER = 1 << 62
"""``steps_to_next`` of a trigger that no period brings nearer."""


class Trigger:
    """Whether a writer writes at a moment of the run (its ``step``, ``phase_end``, ``run_end``)."""

    def fires(self, moment: Any) -> bool:
        raise NotImplementedError

    def steps_to_next(self, step: int) -> int:
        """Steps from ``step`` to the next step at which a period fires (NEVER: none)."""
        return NEVER

    def __or__(self, other: Trigger) -> Trigger:
        return AnyOf((self, other))


@dataclass(frozen=True)
class Periodic(Trigger):
    """Every ``every`` steps (the multiples of it, step 0 included); never if ``every`` is 0."""

    every: int

    def __post_init__(self) -> None:
        if isinstance(self.every, bool) or not isinstance(self.every, int) or self.every < 0:
            raise ValueError(f"Periodic(every = {self.every!r}) is invalid: must be an integer "
                             f">= 0 (steps; 0: never)")

    def fires(self, moment: Any) -> bool:
        return self.every > 0 and moment.step % self.every == 0

    def steps_to_next(self, step: int) -> int:
        return self.every - step % self.every if self.every else NEVER


@dataclass(frozen=True)
class PhaseEnds(Trigger):
    """At the last step of every phase of the scene."""

    def fires(self, moment: Any) -> bool:
        return moment.phase_end


@dataclass(frozen=True)
class RunEnd(Trigger):
    """At the last step of the run (the final state)."""

    def fires(self, moment: Any) -> bool:
        return moment.run_end


@dataclass(frozen=True)
class AnyOf(Trigger):
    """When any of ``triggers`` fires."""

    triggers: tuple[Trigger, ...]

    def fires(self, moment: Any) -> bool:
        return any(t.fires(moment) for t in self.triggers)

    def steps_to_next(self, step: int) -> int:
        return min(t.steps_to_next(step) for t in self.triggers)
