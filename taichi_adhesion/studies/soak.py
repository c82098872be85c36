"""The soak test's protocol (scripts/soak.py): a long run of the P = 25 paper scene through the
production runner, its scene of pulls back and forth, and the observer that times each window
of steps, records the peak memory and samples the dissipated power (Eqs. 9–10)."""
from __future__ import annotations

import dataclasses
import platform
import resource
import time
from pathlib import Path

import numpy as np

from taichi_adhesion.scene import Phase, Scene, paper


def soak_scene(steps: int, dt: float, load: float = 25.0, leg: float = 100.0) -> Scene:
    """The paper scene's relaxation and loading, then pulls back and forth, cut at ``steps``."""
    base = paper(load)
    head = base.phases[:2]
    n_legs = max(0, int(np.ceil((steps * dt - sum(p.duration for p in head)) / leg)))
    legs = tuple(Phase(f"pull{k}", leg, "pull", vx=1.0 if k % 2 == 0 else -1.0)
                 for k in range(n_legs))
    return dataclasses.replace(base, name="soak", phases=(*head, *legs),
                               snapshot_every=10_000).truncated(steps * dt)


class Monitor:
    """Called by the runner after every guard check: wall time and peak memory per window of
    steps, and samples of the dissipated power."""

    def __init__(self, window: int, sample_every: int) -> None:
        self.window, self.sample_every = window, sample_every
        self.breaks = 0
        self._attached: np.ndarray | None = None
        self.windows: list[tuple[int, float, float]] = []  # (step, wall s, max RSS MiB)
        self.power: list[tuple[float, float]] = []  # (t, dissipated power)
        self.dissipated_power = DissipatedPower()
        self.t0 = time.monotonic()

    def __call__(self, sim) -> None:
        if sim.steps % self.window == 0:
            self.windows.append((sim.steps, time.monotonic() - self.t0, max_rss_mib()))
        if sim.steps % self.sample_every == 0:
            self.power.append((sim.time, self.dissipated_power(sim)))
        attached = sim.attached
        if self._attached is not None:
            self.breaks += int((self._attached & ~attached).sum())
        self._attached = attached


class DissipatedPower:
    """η Σ_pairs w(r)|v_i − v_j|² over pairs within the dissipation cutoff (Eqs. 9–10), from
    the engine's neighbour list (which covers the cutoff; read again only after a rebuild)
    and the current state."""

    def __init__(self) -> None:
        self._pairs, self._builds = np.zeros((0, 2), int), -1

    def __call__(self, sim) -> float:
        d = sim.params.dissipation
        if d.eta == 0:
            return 0.0
        if sim.grid.builds != self._builds:
            pairs = sim.grid.pairs()
            self._pairs, self._builds = pairs[pairs[:, 0] < pairs[:, 1]], sim.grid.builds
        i, j = self._pairs.T
        x, v = sim.positions, sim.velocities
        r2 = ((x[i] - x[j]) ** 2).sum(axis=1)
        near = r2 < d.cutoff ** 2
        dv2 = ((v[i[near]] - v[j[near]]) ** 2).sum(axis=1)
        return float(d.eta * (np.exp(-r2[near] / d.cv ** 2) * dv2).sum())


def max_rss_mib() -> float:
    """The process's peak resident memory in MiB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def cpu_name() -> str:
    """The CPU's model name (/proc/cpuinfo; else what ``platform.processor`` says)."""
    cpuinfo = Path("/proc/cpuinfo")
    if not cpuinfo.exists():
        return platform.processor()
    return next((line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
                 if line.startswith("model name")), platform.processor())
