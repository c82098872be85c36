"""One-line summaries of runs (read from files only): the state at the end of loading, and the
means over the sliding window. Used by calibration sweeps, validation and studies."""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..io.h5md import Run
from .runs import phases


@dataclass(frozen=True)
class RunSummary:
    load: float
    status: str
    t_end: float
    D_load: float        # indentation at the end of the load phase
    A_load: float        # contact length there
    Fz_load: float
    D_rate_load: float   # dD_ind/dt over the last 2 time units of loading (settled: ~0)
    A_slide: float       # means over the last `window` of the run
    Fx_slide: float
    Fz_slide: float
    D_slide: float
    D_rate_slide: float  # dD_ind/dt over that window (detaching: ≈ −γ·|P|)
    contact_lost_at: float  # first time without contact after the first contact (nan: kept)

    @property
    def detached(self) -> bool:
        """No automaton in contact during the whole final window."""
        return self.A_slide == 0.0

    def as_dict(self) -> dict:
        return {**asdict(self), "detached": self.detached}


def _phase_end(run: Run, name: str) -> float:
    for p in phases(run):
        if p.name == name:
            return p.end
    raise KeyError(f"run has no phase {name!r}")


def slope(t: np.ndarray, y: np.ndarray) -> float:
    """Least-squares dy/dt (nan for fewer than two samples)."""
    return float(np.polyfit(t, y, 1)[0]) if len(t) >= 2 else float("nan")


def summarise(run: Run, window: float = 10.0, load_phase: str = "load") -> RunSummary:
    obs = run.observables
    t = obs["indentation"].time
    D, A = obs["indentation"].value, obs["contact_length"].value
    Fx, Fz = obs["Fx"].value, obs["Fz"].value
    t_load = min(_phase_end(run, load_phase), t[-1])
    k = int(np.argmin(np.abs(t - t_load)))
    settle = (t >= t_load - 2.0) & (t <= t_load)
    slide = t >= t[-1] - window
    # Lost: the first record without contact after the first one with it (during the load
    # too: a contact lost while loading is not "lost when the load ended").
    touched = np.flatnonzero(A > 0)
    lost = np.flatnonzero((A == 0) & (np.arange(len(A)) > touched[0])) if len(touched) else []
    return RunSummary(
        load=float(run.parameters["scene"]["load"]), status=run.status, t_end=float(t[-1]),
        D_load=float(D[k]), A_load=float(A[k]), Fz_load=float(Fz[k]),
        D_rate_load=slope(t[settle], D[settle]),
        A_slide=float(A[slide].mean()), Fx_slide=float(Fx[slide].mean()),
        Fz_slide=float(Fz[slide].mean()), D_slide=float(D[slide].mean()),
        D_rate_slide=slope(t[slide], D[slide]),
        contact_lost_at=float(t[lost[0]]) if len(lost) else float("nan"))


HEADER = ("| P | D(load end) | dD/dt | A | Fz | A slide | Fx slide | Fz slide | D slide | dD/dt slide "
          "| contact lost at |\n|---|---|---|---|---|---|---|---|---|---|---|")


def table_row(s: RunSummary) -> str:
    return (f"| {s.load:g} | {s.D_load:.2f} | {s.D_rate_load:.3f} | {s.A_load:.0f} | {s.Fz_load:.1f} | "
            f"{s.A_slide:.1f} | {s.Fx_slide:.1f} | {s.Fz_slide:.1f} | {s.D_slide:.2f} | "
            f"{s.D_rate_slide:.3f} | {s.contact_lost_at:.1f} |")
