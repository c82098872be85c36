"""The progress line of a run on stderr."""
from __future__ import annotations

import math
import sys
import time


class Progress:
    """One status line on stderr: simulated time, phase, steps/s and ETA."""

    def __init__(self, label: str, t_end: float, enabled: bool, t_start: float = 0.0) -> None:
        self.label, self.t_end, self.enabled, self.t_start = label, t_end, enabled, t_start
        self.tty = sys.stderr.isatty()
        self.start = self.last = time.monotonic()
        self.next_fraction = 0.1

    def update(self, t: float, steps: int, phase: str, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        frac = min(t / self.t_end, 1.0) if self.t_end > 0 else 1.0
        if not force and (now - self.last < 1.0 if self.tty else frac < self.next_fraction):
            return
        self.last = now
        while self.next_fraction <= frac:
            self.next_fraction += 0.1
        rate = steps / max(now - self.start, 1e-9)
        span = self.t_end - self.t_start
        done = (t - self.t_start) / span if span > 0 else 1.0
        eta = (now - self.start) * (1.0 - done) / done if done > 0 else float("nan")
        eta_s = _duration(eta) if math.isfinite(eta) else "?"
        line = (f"[{self.label}] t = {t:7.2f}/{self.t_end:g} ({phase}) "
                f"{rate:6.0f} steps/s  ETA {eta_s}")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n",
              file=sys.stderr, flush=True)

    def done(self) -> None:
        if self.enabled and self.tty:
            print(file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    """``3m07s``: whole seconds, rounded, never negative (a run a hair past its end is done)."""
    whole = max(0, int(round(seconds)))
    return f"{whole // 60}m{whole % 60:02d}s"
