"""Names of the physics terms and their bit flags (a run-time mask: no recompilation)."""
from __future__ import annotations

from typing import Iterable

TERMS = ("repulsion", "attraction", "plate", "bonds", "ball_repulsion", "ball_adhesion", "tether",
         "dissipation")
"""Eq. 2 (two parts), Eq. 4, Eq. 5 / Hooke, Eq. 6, Eq. 7, Eq. 11 tether spring, Eq. 9."""

BIT = {name: 1 << k for k, name in enumerate(TERMS)}
REP, ATT, PLATE, BONDS, BALL_REP, BALL_ADH, TETHER, DISS = (BIT[t] for t in TERMS)
BALL_TERMS = ("ball_repulsion", "ball_adhesion", "tether")

LEDGER = (*TERMS, "glue", "events", "drive")
"""The energy ledger's columns (engine/ledger.py, the ``energy_ledger`` observable): each term's
work on the free automata, the kinetic energy the glue gives, the potential energy the adhesion
rule's events change, and the drive's work through the ball."""
KINETIC = (*TERMS, "glue")
"""The ledger's columns that change the kinetic energy: ΔKE is their sum, to round-off."""
CONSERVATIVE = tuple(t for t in TERMS if t != "dissipation")


def mask(terms: Iterable[str]) -> int:
    """Bit mask of the named terms; unknown names raise ``ValueError``."""
    m = 0
    for t in terms:
        if t not in BIT:
            raise ValueError(f"unknown physics term {t!r}: allowed terms are {', '.join(TERMS)}")
        m |= BIT[t]
    return m


def names(m: int) -> tuple[str, ...]:
    """The term names in a mask, in canonical order."""
    return tuple(t for t in TERMS if m & BIT[t])
