"""The paper's claims (Section 4, Figures 2–5, Videos S1–S3) as checks on run files, each scored
by a signed margin: the public entry points.

Every check returns a ``Claim`` (``analysis.claims``: what it tests, its ``Spec``; what it
measured; its ``margin``, > 0 passes, < 0 fails, None not evaluated), and ``total_margin`` adds
the margins up, each clipped to ±``CLIP``.

Regimes 1–5, the far field of Fig. 3 and the starting slab (``analysis.scalar_claims``) take
the paper-scene runs of one parameter set, keyed by load (``evaluate``). Regime 6, the fields of
Figures 3–5 (``analysis.field_claims``), reads the run file each figure is drawn from in the
directory (``FIELD_RUNS``; ``evaluate_fields``), each threshold raised to what a null set of
still runs gives. ``evaluate_directory`` does both on a directory of run files; ``SPECS`` lists
every claim in report order.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

from ..io.h5md import Run, open_run
from .claims import CLIP, SOURCES, Claim, Spec, complete_by_load, total_margin
from .field_claims import (FIELD_CHECKS, FIELD_CONVENTIONS, FIELD_RUNS, NULL_QUANTILE, NULL_RUNS,
                           field_claim, field_snapshots, null_snapshots, null_threshold,
                           snapshot_times)
from .scalar_claims import CHECKS, HOLD_LOADS, LEVITATION_LOADS, SETTLED, settled, thresholds

__all__ = ["CLIP", "SOURCES", "Claim", "Spec", "total_margin", "SPECS", "FIELD_CONVENTIONS",
           "FIELD_RUNS", "NULL_RUNS", "HOLD_LOADS", "LEVITATION_LOADS", "thresholds", "evaluate",
           "evaluate_fields", "evaluate_directory", "paper_runs", "hold_runs"]

SPECS: tuple[Spec, ...] = (*(spec for spec, _ in CHECKS), *(c.spec for c in FIELD_CHECKS))
"""Every claim, in report order (``evaluate`` then ``evaluate_fields``)."""


def evaluate(runs: dict[float, Run], holds: dict[float, Run] | None = None) -> list[Claim]:
    """Every claim on one parameter set's paper-scene runs (regimes 1–5, the far field, the
    starting slab), keyed by load, and its hold runs (``settled``'s D_eq); a claim whose loads
    are not among them, or whose runs lack the phase or record it reads (a scene cut before
    the pull), is not evaluated."""
    claims = []
    for spec, check in CHECKS:
        try:
            claims.append(settled(runs, holds) if spec is SETTLED else check(runs))
        except KeyError as e:
            claims.append(spec.not_evaluated(str(e).strip("'\"")))
    return claims


def evaluate_fields(directory: str | Path) -> list[Claim]:
    """Every regime-6 claim (Figures 3–5) on the run files in a directory; a claim whose run
    file is missing or unusable is not evaluated and says why."""
    claims = []
    nulls, source = null_snapshots(directory)
    for fig, (name, select) in FIELD_RUNS.items():
        checks = [c for c in FIELD_CHECKS if c.figure == fig]
        try:
            run = open_run(Path(directory) / name)
            ks = select(run)
            snaps = field_snapshots(run, ks)
        except (OSError, ValueError, KeyError) as e:
            claims += [c.spec.not_evaluated(f"{name}: {e}") for c in checks]
            continue
        for c in checks:
            if nulls:
                at, rate, quantile = null_threshold(c, nulls)
                note = (f" (the null set, {len(nulls)} snapshots of {source}: "
                        f"its {NULL_QUANTILE:.0%} quantile {quantile:.3g}, null rate {rate:.0%} at "
                        f"the written {c.default:g})")
            else:
                at, note = c.default, " (written; no null runs to calibrate it)"
            claims.append(field_claim(c, snaps, snapshot_times(run, ks), at, note))
    return claims


def paper_runs(directory: str | Path, loads: Iterable[float] | None = None) -> dict[float, Run]:
    """The complete paper-scene runs ``paper_P<load>.h5`` in a directory (the sweep's names),
    keyed by load: those of ``loads``, or every one there (dense ``_snap`` runs left out)."""
    directory = Path(directory)
    if loads is None:
        paths = [p for p in directory.glob("paper_P*.h5") if "_snap" not in p.name]
    else:
        paths = [directory / f"paper_P{float(p):+g}.h5" for p in loads]
    return complete_by_load(paths)


def hold_runs(directory: str | Path) -> dict[float, Run]:
    """The complete hold-scene runs ``hold_P<load>.h5`` in a directory, keyed by load."""
    return complete_by_load(Path(directory).glob("hold_P*.h5"))


def evaluate_directory(directory: str | Path, loads: Iterable[float] | None = None) -> list[Claim]:
    """Every claim (``SPECS``) on the run files in a directory: ``evaluate`` on its paper-scene
    runs (``paper_runs``), ``evaluate_fields`` on its field runs."""
    return evaluate(paper_runs(directory, loads), hold_runs(directory)) + evaluate_fields(directory)
