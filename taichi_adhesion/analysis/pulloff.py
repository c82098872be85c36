"""A ball's approach and retreat (studies/adhesive_contact.py's ``Trace``) read against JKR and
Maugis–Dugdale (issue 22 items 3–4): the theories at one branch's interface law (``Theory``:
analysis/adhesive_contact.py's closed forms and Baney & Hui), the contact's half-widths c
(bonded) and a (compressed) per sample, the agreement of the load with a theory, the pull-off
(the retreat's least load) and whether it was reached, the quasi-static check of two speeds,
and where the model departs: the two branches' hysteresis, the bonded edge pinned on the
retreat, the load's steps of one automaton, the pull-off's exponent in R.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import adhesive_contact as ac


@dataclass(frozen=True)
class Theory:
    """The references of one branch: modulus E*, the branch's law (w, and σ0 its peak or, with
    ``mean``, w/range), R."""

    E: float
    law: ac.Law
    R: float
    mean: bool = False

    @property
    def sigma0(self) -> float:
        return self.law.dugdale_stress if self.mean else self.law.peak

    @property
    def lam(self) -> float:
        return ac.maugis_parameter(self.R, self.E, self.law.w, self.sigma0)

    def md(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return ac.maugis_dugdale(a, self.R, self.E, self.law.w, self.sigma0)

    def md_of_c(self, c: np.ndarray) -> np.ndarray:
        """Maugis–Dugdale's P at the cohesive zone's edge c (its (P, c) curve interpolated; NaN
        below its smallest c, that of a → 0)."""
        P, cc = self.md(np.geomspace(1e-3, 100.0, 600))
        return np.interp(c, cc, P, left=np.nan, right=np.nan)

    def jkr(self, a: np.ndarray) -> np.ndarray:
        return ac.jkr_load(a, self.R, self.E, self.law.w)

    @property
    def jkr_pulloff(self) -> float:
        return ac.jkr_pulloff(self.R, self.E, self.law.w)

    @property
    def md_pulloff(self) -> float:
        return ac.md_pulloff(self.R, self.E, self.law.w, self.sigma0)[0]


BRANCHES = ("loading", "unloading")


def adhesive(law: ac.Law) -> bool:
    """Whether a branch's law is an adhesive one the theories take: w, peak and range > 0 (a
    branch that never pulls has w = 0; a glued flat's may have w < 0, its work in the slab)."""
    return law.w > 0 and law.peak > 0 and law.range > 0


def branches(trace) -> dict[str, np.ndarray]:
    """The samples in contact (c > 0) of each pass: 'loading' (approach), 'unloading'."""
    c = trace.bonded()
    return {"loading": (~trace.retreating) & (c > 0), "unloading": trace.retreating & (c > 0)}


def half_widths(trace, laws: dict) -> tuple[np.ndarray, np.ndarray]:
    """(c, a) per sample: the bonded zone's half-width, and the compressed one (the surface
    automata at most at the zero-traction opening Δ0 of the sample's branch)."""
    a = np.where(trace.retreating, trace.closed(laws["unloading"].opening0),
                 trace.closed(laws["loading"].opening0))
    return trace.bonded(), a


def score(x: np.ndarray, P: np.ndarray, theory, scale: float) -> float:
    """``ac.agreement`` over the samples where the theory has a value (Maugis–Dugdale's P(c)
    starts at the c of a → 0)."""
    y = theory(x)
    ok = np.isfinite(y)
    return ac.agreement(x[ok], P[ok], lambda _x, y=y[ok]: y, scale) if ok.any() else math.nan


def pulloff(trace) -> int:
    """The sample of the retreat's least load (the pull-off under fixed load: the retreat is
    displacement-controlled, stable past it)."""
    return int(np.argmin(np.where(trace.retreating, trace.load, np.inf)))


def reached(trace) -> bool:
    """Whether the retreat passed its least load: else the load was still falling at its end
    and the pull-off lies beyond it."""
    return pulloff(trace) < np.flatnonzero(trace.retreating)[-1]


def unreached(slowest: dict) -> list[float]:
    """The radii (ascending) whose run, of ``slowest`` (R → trace), reached no pull-off
    (``reached``): there the retreat's least load is its last sample's, a bound."""
    return [R for R in sorted(slowest) if not reached(slowest[R])]


def quasi_static(slow, fast) -> dict:
    """The same R at two speeds: the pull-offs, and per branch the RMS over the ball's height of
    P_fast − P_slow (each interpolated on the slow run's heights), over |the slow pull-off|."""
    out = {"pulloff": (float(slow.load[pulloff(slow)]), float(fast.load[pulloff(fast)]))}
    scale = abs(out["pulloff"][0])
    for branch, ret in (("loading", False), ("unloading", True)):
        s, f = slow.retreating == ret, fast.retreating == ret
        hs, hf = slow.height[s], fast.height[f]
        order = np.argsort(hf)
        Pf = np.interp(hs, hf[order], fast.load[f][order], left=np.nan, right=np.nan)
        ok = np.isfinite(Pf)
        out[branch] = float(np.sqrt(np.mean(((Pf[ok] - slow.load[s][ok]) / scale) ** 2)))
    return out


def hysteresis(trace, laws: dict) -> float:
    """The mean of P_unloading − P_loading at the same bonded half-width c, over the c both
    branches cover, over |the pull-off|."""
    c, _ = half_widths(trace, laws)
    sel = branches(trace)
    cl, Pl = c[sel["loading"]], trace.load[sel["loading"]]
    cu, Pu = c[sel["unloading"]], trace.load[sel["unloading"]]
    grid = np.linspace(max(cl.min(), cu.min()), min(cl.max(), cu.max()), 50)

    def mean(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """y's mean within 0.5 of each grid point of c (NaN where none is)."""
        return np.array([y[np.abs(x - g) <= 0.5].mean() if np.any(np.abs(x - g) <= 0.5)
                         else np.nan for g in grid])

    d = mean(cu, Pu) - mean(cl, Pl)
    return float(np.nanmean(d) / abs(trace.load[pulloff(trace)]))


def receding(trace, laws: dict) -> np.ndarray:
    """The retreat's samples from where the bonded zone recedes (c below its largest by half a
    spacing) on: before, its edge is pinned while the load falls (the rule's hysteresis)."""
    c, _ = half_widths(trace, laws)
    ret = np.flatnonzero(trace.retreating)
    out = np.zeros(trace.load.size, bool)
    out[ret[np.argmax(c[ret] < c[ret].max() - 0.5 * trace.spacing):]] = True
    return out


def pinned(trace, laws: dict, E: float, R: float) -> tuple[float, float, float, float]:
    """The pinned edge: the bonded half-width c_max the retreat starts from, the load at which
    it recedes, and where Maugis–Dugdale (σ0 = w/range) and JKR at the unloading law put the
    load at c_max (a contact of that c on the unloading branch)."""
    c, _ = half_widths(trace, laws)
    k = int(np.argmax(receding(trace, laws)))
    cmax = float(c[trace.retreating].max())
    if not adhesive(laws["unloading"]):
        return cmax, float(trace.load[k]), math.nan, math.nan
    th = Theory(E, laws["unloading"], R, mean=True)
    return cmax, float(trace.load[k]), float(th.md_of_c(np.array([cmax]))[0]), float(th.jkr(cmax))


def steps(trace, laws: dict) -> float:
    """The lattice's discreteness on the receding retreat: the median, over the numbers of
    automata held it passes through (one break after another), of how far the load moves while
    that number holds, over |the pull-off|."""
    rec = receding(trace, laws) & (trace.n_attached > 0)
    spans = [np.ptp(trace.load[rec & (trace.n_attached == v)])
             for v in np.unique(trace.n_attached[rec])]
    return float(np.median(spans) / abs(trace.load[pulloff(trace)]))


def exponent(R: list[float], P: list[float]) -> float:
    """The slope of log|P| against log R (least squares)."""
    return float(np.polyfit(np.log(R), np.log(np.abs(P)), 1)[0])


def fall(trace, laws: dict) -> float:
    """How far the load falls on the retreat before the bonded zone recedes, over |the
    pull-off|."""
    k = int(np.argmax(receding(trace, laws)))
    start = trace.load[trace.retreating][0]
    return float((start - trace.load[k]) / abs(trace.load[pulloff(trace)]))
