"""The soak test's protocol (scripts/soak.py; issue 36 item 2): a long run at P = 25 through the
production runner, its scene of pulls back and forth, and the observer that measures, per window
of steps, the wall time, the process's memory, the run file's size and the far slab's drift."""
from __future__ import annotations

import dataclasses
import os
import platform
import resource
import time
from pathlib import Path

import numpy as np

from taichi_adhesion.scene import Phase, Scene, paper

STATM = Path("/proc/self/statm")
"""Linux's page counts of this process: its second field is the resident set, now."""


def soak_scene(steps: int, dt: float, load: float = 25.0, leg: float = 100.0,
               record_every: int = 10) -> Scene:
    """The paper scene's relaxation and loading, then pulls at Vx = ±1 of ``leg`` time units
    back and forth (``pull0`` to +x, ``pull1`` back, ...), cut at ``steps``; an observable
    record every ``record_every`` steps (the paper scene's 10 by default)."""
    if not leg > 0:
        raise ValueError(f"leg = {leg!r} is invalid: a pull's duration must be > 0")
    base = paper(load)
    head = base.phases[:2]
    n_legs = max(0, int(np.ceil((steps * dt - sum(p.duration for p in head)) / leg)))
    legs = tuple(Phase(f"pull{k}", leg, "pull", vx=1.0 if k % 2 == 0 else -1.0)
                 for k in range(n_legs))
    return dataclasses.replace(base, name="soak", phases=(*head, *legs), snapshot_every=10_000,
                               record_every=record_every).truncated(steps * dt)


@dataclasses.dataclass(frozen=True)
class Window:
    """What the Monitor reads at the end of a window: the step, the wall time since the
    Monitor was made (s), the current and the peak resident memory (MiB), the run file's size
    (bytes) and the far slab's mean displacement since step 0, (dx, dy)."""

    step: int
    wall: float
    rss: float
    peak_rss: float
    file_bytes: int
    far_drift: tuple[float, float]


class Monitor:
    """The runner's observer (called after every guard check): a Window every ``window`` steps,
    step 0 included. ``far``: the indices of the far slab's automata (:func:`far_automata`)."""

    def __init__(self, window: int, run_file: Path, far: np.ndarray) -> None:
        if window < 1:
            raise ValueError(f"window = {window!r} is invalid: it must be >= 1 step")
        self.window, self.run_file, self.far = window, Path(run_file), far
        self.windows: list[Window] = []
        self._far0: np.ndarray | None = None
        self.t0 = time.monotonic()

    def __call__(self, sim) -> None:
        if sim.steps % self.window:
            return
        x = sim.positions[self.far]
        if self._far0 is None:
            self._far0 = x.copy()
        dx, dy = (x - self._far0).mean(axis=0)
        self.windows.append(Window(sim.steps, time.monotonic() - self.t0, current_rss_mib(),
                                   peak_rss_mib(), self.run_file.stat().st_size,
                                   (float(dx), float(dy))))


def far_automata(columns: int, rows: int, fixed: np.ndarray, fraction: float = 0.1) -> np.ndarray:
    """The free automata of the outer ``fraction`` of the slab's columns on either side (at
    least one column each; the lattice is row-major, lattice.triangular): the slab far from
    the ball, which the default legs (100 on the paper's Lx = 200, from Lx/4) keep over the
    middle half."""
    if not 0 < fraction < 0.5:
        raise ValueError(f"fraction = {fraction!r} is invalid: it must be in (0, 0.5)")
    edge = max(1, int(columns * fraction))
    column = np.arange(columns * rows) % columns
    return np.flatnonzero(((column < edge) | (column >= columns - edge)) & ~fixed)


def current_rss_mib() -> float:
    """The process's resident memory now in MiB (/proc/self/statm; NaN where there is none)."""
    if not STATM.exists():
        return float("nan")
    return int(STATM.read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def peak_rss_mib() -> float:
    """The process's peak resident memory in MiB (getrusage's ru_maxrss, KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def cpu_name() -> str:
    """The CPU's model name (/proc/cpuinfo; else what ``platform.processor`` says)."""
    cpuinfo = Path("/proc/cpuinfo")
    if not cpuinfo.exists():
        return platform.processor()
    return next((line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
                 if line.startswith("model name")), platform.processor())
