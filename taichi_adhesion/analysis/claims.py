"""The framework of the paper's claims: what a claim tests (``Spec``), what it measured and by
how much it passes or fails (``Claim``), and the total over many (``total_margin``).

Every check returns a ``Claim``: what it tests (its ``Spec``: the text with its tolerances, the
sentences of the paper it rests on, quoted verbatim, and where the claim comes from, ``SOURCES``),
the measured numbers, and a ``margin``: > 0 passes by that much, < 0 fails by that much, in the
unit the spec states — the distance from the claim's threshold in units of its tolerance (or
another stated scale), so that margins of different claims are comparable and ``total_margin``
can add them up (each clipped to ±``CLIP``). A claim whose loads or run file are not there is
"not evaluated" (``margin`` None): neither passed nor failed, so that a screening on a subset
of the loads still scores what it ran.

A sanity check (a ``Spec`` with its ``sanity`` reason) is measured and reported like a claim but
left out of ``total_margin``: what it tests no parameter of the searches can make fail (the
scene's own symmetry gives it), so it checks the simulation, not the model's calibration, and
it would only add the same margin to every point's score (docs/validation.md says which and
why). ``sanity_report`` lists their verdicts beside the score.

The claims themselves: ``scalar_claims`` (regimes 1–5, the far field of Fig. 3, the starting
slab), ``field_claims`` (regime 6, the fields of Figures 3–5); ``validation`` evaluates them all.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from ..io.h5md import Run, open_run

SOURCES = ("model text", "experiment", "ours")
"""Where a claim comes from: the paper's text about its model and its results; the experiment
the paper models (Sections 1–3, ref. [36]); ours (the paper says nothing of it, the project
demands it)."""
CLIP = 1.0
"""``total_margin`` counts each claim's margin clipped to [−CLIP, CLIP]: a claim failing by more
than its tolerance counts as one full failure, not more."""


@dataclass(frozen=True)
class Spec:
    """What a claim tests. ``claim``: the test with its tolerances; ``unit``: what a margin of
    1 means; ``source``: one of SOURCES; ``quote``: the paper's sentences it rests on,
    verbatim (tests/test_validation.py finds each in the paper file); ``sanity``: why it is a
    sanity check, reported beside the score and not counted in it ('' for a scored claim)."""

    key: str
    regime: str
    claim: str
    unit: str
    source: str
    quote: tuple[str, ...]
    sanity: str = ""

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"Spec {self.key!r}: source = {self.source!r} is invalid: allowed "
                             f"values are {', '.join(SOURCES)}")

    def result(self, measured: str, margin: float) -> "Claim":
        """The claim measured; a NaN margin (nothing measurable) is a failure, −inf."""
        m = float(margin)
        return Claim(self, measured, -math.inf if math.isnan(m) else m)

    def not_evaluated(self, why: str) -> "Claim":
        return Claim(self, f"not evaluated: {why}", None)


@dataclass(frozen=True)
class Claim:
    spec: Spec
    measured: str
    margin: float | None  # None: not evaluated

    key = property(lambda self: self.spec.key)
    regime = property(lambda self: self.spec.regime)
    claim = property(lambda self: self.spec.claim)
    unit = property(lambda self: self.spec.unit)
    source = property(lambda self: self.spec.source)
    quote = property(lambda self: self.spec.quote)
    scored = property(lambda self: not self.spec.sanity)

    @property
    def evaluated(self) -> bool:
        return self.margin is not None

    @property
    def passed(self) -> bool:
        return self.margin is not None and self.margin > 0

    @property
    def status(self) -> str:
        return "not evaluated" if self.margin is None else ("pass" if self.passed else "fail")


def total_margin(claims: Iterable[Claim]) -> float:
    """The sum of the evaluated scored claims' margins (sanity checks left out), each clipped
    to [−CLIP, CLIP]."""
    return float(sum(min(max(c.margin, -CLIP), CLIP) for c in claims
                     if c.margin is not None and c.scored))


def sanity_report(claims: Iterable[Claim]) -> str:
    """The evaluated sanity checks among ``claims`` and their verdicts, to stand beside the
    score ('' when there are none): "sanity checks, not scored: `fig4_pair` pass"."""
    checks = [f"`{c.key}` {c.status}" for c in claims if not c.scored and c.evaluated]
    return f"sanity checks, not scored: {', '.join(checks)}" if checks else ""



def complete_by_load(paths: Iterable[Path]) -> dict[float, Run]:
    """The complete runs among ``paths`` (unreadable ones left out), keyed by load."""
    runs = {}
    for path in paths:
        try:
            run = open_run(path)
        except (OSError, ValueError):
            continue
        if run.complete:
            runs[float(run.parameters["scene"]["load"])] = run
    return runs
