"""The soak test's measures (scripts/soak.py; issue 36 item 2), from its windows of steps and its
run file: throughput and its trend, the memory's slope, the file's bytes per record, the
friction of each pull leg and the energy books per window (the ledger's balance,
analysis/energy.py)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .energy import Balance

BEGIN, END = "<!-- soak:begin -->", "<!-- soak:end -->"
"""The markers around the part of docs/soak.md that scripts/soak.py writes (the rest of the
page is kept by hand; analysis/validation_report.py copies only this part)."""


def rates(steps: np.ndarray, wall: np.ndarray) -> np.ndarray:
    """Steps per second in each window between consecutive (step, wall time) readings."""
    return np.diff(np.asarray(steps, dtype=float)) / np.diff(np.asarray(wall, dtype=float))


def trend(values: np.ndarray, fraction: float = 0.1) -> float:
    """The relative change of the mean from the first ``fraction`` of ``values`` to the last
    (at least one value each): mean(last) / mean(first) − 1."""
    values = np.asarray(values, dtype=float)
    if not 0 < fraction <= 0.5 or len(values) < 2:
        raise ValueError(f"trend needs >= 2 values and a fraction in (0, 0.5]; got "
                         f"{len(values)} values, fraction = {fraction!r}")
    n = max(1, int(len(values) * fraction))
    return float(values[-n:].mean() / values[:n].mean() - 1.0)


def slope(x: np.ndarray, y: np.ndarray) -> float:
    """The least-squares slope dy/dx of the line through the points (x, y)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 2 or np.ptp(x) == 0:
        raise ValueError(f"a slope needs >= 2 distinct x; got {len(x)} points")
    return float(np.polyfit(x, y, 1)[0])


def records_at(record_steps: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """How many of the records (at ``record_steps``, sorted) a file holds at each of
    ``steps``."""
    return np.searchsorted(np.asarray(record_steps), np.asarray(steps), side="right")


def bytes_per_record(file_bytes: np.ndarray, records: np.ndarray) -> tuple[np.ndarray, float]:
    """The file's size per record at each reading, and the least-squares bytes per added
    record over them (a file linear in its records has the two converging)."""
    file_bytes, records = np.asarray(file_bytes, dtype=float), np.asarray(records, dtype=float)
    return file_bytes / records, slope(records, file_bytes)


@dataclass(frozen=True)
class Leg:
    """One pull leg: its phase's name, its Vx, the records in it and their mean Fx."""

    name: str
    vx: float
    records: int
    mean_fx: float


def leg_friction(phase: np.ndarray, fx: np.ndarray, legs: list[tuple[int, str, float]]
                 ) -> list[Leg]:
    """The mean Fx over the records of each leg ``(phase index, name, vx)``: the friction of
    each pull, whose direction alternates (a leg without records is left out)."""
    phase, fx = np.asarray(phase).astype(int), np.asarray(fx, dtype=float)
    out = []
    for k, name, vx in legs:
        mine = phase == k
        if mine.any():
            out.append(Leg(name, vx, int(mine.sum()), float(fx[mine].mean())))
    return out


@dataclass(frozen=True)
class Books:
    """The energy books over one window of steps ``(start, end]``: the identity's largest
    |ΔKE − Σ W| / Σ|W| over its records, ε at its end and its change over the window, and the
    energy dissipated in it."""

    start: int
    end: int
    identity: float
    mismatch: float
    mismatch_change: float
    dissipated: float


def books_per_window(b: Balance, record_steps: np.ndarray, bounds: np.ndarray) -> list[Books]:
    """The Books of each window between consecutive ``bounds`` (steps), from the run's Balance
    and its records' steps; a window without records is left out."""
    record_steps = np.asarray(record_steps)
    relative = b.relative_residual
    eps, dissipated = b.mismatch, -b.columns["dissipation"]
    out = []
    for s0, s1 in zip(bounds[:-1], bounds[1:]):
        lo, hi = records_at(record_steps, [s0, s1])
        if hi <= lo:
            continue
        before = max(lo - 1, 0)  # the window's opening record (the first, if none before)
        out.append(Books(int(s0), int(s1), float(relative[lo:hi].max()), float(eps[hi - 1]),
                         float(eps[hi - 1] - eps[before]),
                         float(dissipated[hi - 1] - dissipated[before])))
    return out
