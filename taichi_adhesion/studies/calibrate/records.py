"""The confirmations' results in the search's journal: each confirmed point's claims, status,
times and table notes (``remember``), so that its table can be written again from the journal
alone, on a fresh clone without the run files (``recall``).

A record is the optuna study's user attribute ``confirmed <point id>`` (the point's run
directory's name: a hash of its parameters and the confirmation protocol, so that a record
is never read for another protocol). A journal from before the records has none: its
confirmations are read from their run files only.
"""
from __future__ import annotations

from typing import Any

from ...analysis import validation
from .execution import Point

PREFIX = "confirmed "
"""The user attributes' prefix; the rest of the name is the point's id."""


def _name(point: Point) -> str:
    return PREFIX + point.directory.name


def remember(study, point: Point) -> None:
    """Record the confirmed ``point``'s results (a valid point's: an invalid one has no id)."""
    if point.directory is None:
        return
    study.set_user_attr(_name(point), {
        "error": point.error, "run_s": point.run_s, "cpu_s": point.cpu_s, "notes": point.notes,
        "claims": [[c.key, c.measured, c.margin] for c in point.claims]})


def recorded(study, point: Point) -> dict[str, Any] | None:
    """The record of ``point`` in the journal (None: none)."""
    if point.directory is None:
        return None
    return study.user_attrs.get(_name(point))


def recall(record: dict[str, Any], point: Point) -> None:
    """Give ``point`` the recorded results (claims by their keys; a key no claim has now is
    left out, a claim the record lacks is not evaluated)."""
    specs = {s.key: s for s in validation.SPECS}
    got = {key: (measured, margin) for key, measured, margin in record["claims"]}
    point.claims = [validation.Claim(spec, *got[key]) if key in got
                    else spec.not_evaluated("not in the journal's record")
                    for key, spec in specs.items()]
    point.error, point.notes = record["error"], record["notes"]
    point.run_s, point.cpu_s = record["run_s"], record["cpu_s"]
