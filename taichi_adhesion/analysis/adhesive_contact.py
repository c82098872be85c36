"""Adhesive normal contact of a rigid cylinder on an elastic half-space, the continuum references
of issue 22 item 3 (per unit length, plane strain), and the model's interface law read from a
flat's approach and retreat (studies/adhesive_contact.py).

- ``jkr_load``, ``jkr_pulloff``, ``jkr_critical_half_width``: JKR for the cylinder,
  P = πE*a²/(4R) − √(2πE*w·a), pull-off at fixed load −¾(4πE*w²R)^(1/3) at
  a_c = (2wR²/(πE*))^(1/3) (closed forms; ``tests`` check them against the library's λ → ∞).
- ``maugis_parameter``, ``maugis_dugdale``, ``md_pulloff``: the Maugis–Dugdale cylinder of Baney
  & Hui (J. Adhesion Sci. Technol. 11, 393, 1997) from ContactEngineering's ``Adhesion`` package
  (``Adhesion.ReferenceSolutions.BaneyHui``, the ``mechanics`` extra): cohesive stress σ0 over a
  range h0 = w/σ0, contact half-width a, cohesive zone to c ≥ a.
- ``law``: w, the peak traction and the range of one branch (approach: loading; retreat:
  unloading) of the per-automaton force against opening that the model's Eqs. 6–7 and its
  adhesion rule (Eqs. 11–12) produce.
- ``separation_work``: the work per unit length a retreat does from zero load to its end.
- ``zone_half_width``: the half-width of a zone of automata (bonded, compressed).
- ``agreement``: a model curve P(a) against a theory, as one number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np


def jkr_load(a, R: float, E: float, w: float):
    """P(a) = πE*a²/(4R) − √(2πE*w·a): JKR for a cylinder, per unit length."""
    a = np.asarray(a, dtype=float)
    return math.pi * E * a**2 / (4.0 * R) - np.sqrt(2.0 * math.pi * E * w * a)


def jkr_critical_half_width(R: float, E: float, w: float) -> float:
    """a_c = (2wR²/(πE*))^(1/3), where dP/da = 0: the last stable contact at fixed load."""
    return (2.0 * w * R**2 / (math.pi * E)) ** (1.0 / 3.0)


def jkr_pulloff(R: float, E: float, w: float) -> float:
    """The pull-off load at fixed load, −¾(4πE*w²R)^(1/3) = P(a_c)."""
    return -0.75 * (4.0 * math.pi * E * w**2 * R) ** (1.0 / 3.0)


def _units(R: float, E: float, w: float) -> tuple[float, float]:
    """Baney & Hui's half-width and load units: 2(wR²/(πE*))^(1/3), (πE*w²R)^(1/3)."""
    return 2.0 * (w * R**2 / (math.pi * E)) ** (1.0 / 3.0), (math.pi * E * w**2 * R) ** (1.0 / 3.0)


def maugis_parameter(R: float, E: float, w: float, sigma0: float) -> float:
    """λ = 4σ0/(π²E*²w/R)^(1/3) (the cylinder's; JKR as λ → ∞, DMT as λ → 0)."""
    from Adhesion.ReferenceSolutions import BaneyHui

    return float(BaneyHui.maugis_parameter(R, E, w, sigma0))


def maugis_dugdale(a, R: float, E: float, w: float, sigma0: float) -> tuple[np.ndarray, np.ndarray]:
    """(P, c) at contact half-width(s) a: the Maugis–Dugdale cylinder (BaneyHui's Eq. 23 for the
    cohesive zone's edge c, its load P = a² − λ·a·√(m² − 1) in its units, m = c/a)."""
    from Adhesion.ReferenceSolutions import BaneyHui

    lam = maugis_parameter(R, E, w, sigma0)
    length, force = _units(R, E, w)
    P, m = BaneyHui._load(np.atleast_1d(np.asarray(a, dtype=float)) / length, lam, return_m=True)
    return np.asarray(P) * force, np.asarray(m) * np.atleast_1d(a)


def md_pulloff(R: float, E: float, w: float, sigma0: float) -> tuple[float, float]:
    """(P, a): the Maugis–Dugdale load's minimum over a (pull-off at fixed load) and where."""
    from scipy.optimize import minimize_scalar

    length = _units(R, E, w)[0]
    res = minimize_scalar(lambda s: float(maugis_dugdale(length * math.exp(s), R, E, w, sigma0)[0][0]),
                          bounds=(math.log(1e-3), math.log(10.0)), method="bounded",
                          options={"xatol": 1e-8})
    return float(res.fun), length * math.exp(res.x)


@dataclass(frozen=True)
class Law:
    """One branch of the interface law, per unit length of surface: w = Σ_i ∫t_i dΔ_i (each
    automaton's traction against its own opening) from the surface's opening Δ0 where the
    total traction σ vanishes (in contact) outwards; the peak σ_max (the band's largest mean
    pull: on a flat with free sides, where their peel reaches the band, so a lower bound of
    the law's strength); the range (the surface automata's mean opening where their bonds
    break, on unloading, or where they are captured, on loading, less Δ0). ``w_bound``: how
    far w could move with each capture or break placed anywhere in its sampling interval (the
    sum over those intervals of |Δt|·|ΔΔ|)."""

    w: float
    peak: float
    opening0: float
    range: float
    w_bound: float

    @property
    def dugdale_range(self) -> float:
        """h0 = w/σ_max: the Dugdale law of the same w and peak."""
        return self.w / self.peak

    @property
    def dugdale_stress(self) -> float:
        """σ0 = w/range: the Dugdale law of the same w and range (the law's mean traction)."""
        return self.w / self.range


def law(opening: np.ndarray, traction: np.ndarray, attached: np.ndarray, surface: np.ndarray,
        length: float, unloading: bool) -> Law:
    """The branch of the samples, arrays [sample, automaton] in time order over one pass, of
    the automata of a band of the slab under a flat: ``opening`` Δ (each one's distance to the
    flat's surface), ``traction`` t (its pull on the flat, > 0 adhesive) and ``attached``;
    ``surface`` marks the band's top row (the surface whose opening the law is read against),
    ``length`` the surface the band covers. The retreat when ``unloading`` (read from where
    the total traction turns tensile), else the approach (read up to where it turns
    compressive, its sign reversed: the work released on closing). Each automaton's work
    ∫t dΔ (the rule may hold several rows) by the trapezoid rule where the rule's state holds
    over an interval and, where it changes (a capture, a break), with the new state's traction
    over the whole interval (the jump at the interval's start, the automaton then moving
    under its new force); w = Σ/length, σ = Σt/length. A branch that never pulls has w = 0,
    no range, and Δ0 where its total traction first (loading) or last (unloading) is
    compressive."""
    d = np.asarray(opening, dtype=float)
    t = np.asarray(traction, dtype=float)
    held = np.asarray(attached, dtype=bool)
    top = np.asarray(surface, dtype=bool)
    total = t.sum(axis=1)
    tensile = np.flatnonzero(total > 0)
    if tensile.size == 0:  # no adhesion on this branch: w = 0, Δ0 where the contact closes/opens
        pressed = np.flatnonzero(total < 0)
        if pressed.size == 0:
            raise ValueError("law: the branch never touches (no traction at all)")
        k = pressed[-1] if unloading else pressed[0]
        return Law(w=0.0, peak=0.0, opening0=float(d[k, top].mean()), range=math.nan, w_bound=0.0)
    if unloading:
        before = np.flatnonzero(total[: tensile[0] + 1] <= 0)
        if before.size == 0:
            raise ValueError("law: the retreat starts in tension (the flat never pressed the "
                             "surface to zero traction: approach deeper)")
        window = slice(before[-1], None)
    else:
        if tensile[-1] + 1 >= total.size:
            raise ValueError("law: the approach ends in tension (it never pressed the surface "
                             "to zero traction: approach deeper)")
        window = slice(0, tensile[-1] + 2)
    d, t, held, total = d[window], t[window], held[window], total[window]
    same = held[1:] == held[:-1]
    step = np.diff(d, axis=0)
    work = np.sum(np.where(same, 0.5 * (t[1:] + t[:-1]), t[1:]) * step) * (1.0 if unloading else -1.0)
    bound = np.sum(np.where(same, 0.0, np.abs((t[1:] - t[:-1]) * step)))
    d0 = float(d[0 if unloading else -1, top].mean())
    # each surface automaton's opening at its break (last held sample) or capture (last free one)
    ever = held[:, top].any(axis=0)
    k = held.shape[0] - 1 - np.argmax(held[::-1, top], axis=0) if unloading else \
        np.argmax(held[:, top], axis=0) - 1
    reach = d[np.clip(k, 0, None), np.flatnonzero(top)][ever]
    return Law(w=float(work) / length, peak=float(total.max()) / length, opening0=d0,
               range=float(reach.mean()) - d0 if reach.size else math.nan,
               w_bound=float(bound) / length)


def separation_work(height: np.ndarray, load: np.ndarray, length: float) -> float:
    """A retreat's work of separation per unit length: −∫P dh (the trapezoid rule over the
    samples, in time order, of the ball's height h and load P, > 0 compressive) from its last
    sample at P ≥ 0 before the pull to its end, over ``length``. For a flat it is the law's
    work plus what the slab stored and lost at the breaks; with a glued interface, whose
    automata keep their opening while held, the only work the pull does."""
    h, P = np.asarray(height, dtype=float), np.asarray(load, dtype=float)
    tensile = np.flatnonzero(P < 0)
    if tensile.size == 0:
        raise ValueError("separation_work: the retreat never pulls (no tensile load)")
    before = np.flatnonzero(P[: tensile[0]] >= 0)
    if before.size == 0:
        raise ValueError("separation_work: the retreat starts in tension (no compressive sample "
                         "before the pull)")
    h, P = h[before[-1]:], P[before[-1]:]
    return float(-np.sum(0.5 * (P[1:] + P[:-1]) * np.diff(h)) / length)


def zone_half_width(x: np.ndarray, inside: np.ndarray, spacing: float) -> float:
    """Half the width of the zone the automata at offsets ``x`` with ``inside`` cover, each
    standing for one ``spacing`` of surface: (max x − min x + spacing)/2; 0 where none is."""
    x = np.asarray(x, dtype=float)[np.asarray(inside, dtype=bool)]
    return 0.0 if x.size == 0 else 0.5 * (float(x.max() - x.min()) + spacing)


def agreement(a: np.ndarray, P: np.ndarray, theory: Callable[[np.ndarray], np.ndarray],
              scale: float) -> float:
    """RMS of (P − theory(a))/|scale| over the model's points (scale: e.g. the theory's
    pull-off load), NaN where no point is given."""
    a, P = np.asarray(a, dtype=float), np.asarray(P, dtype=float)
    if a.size == 0:
        return math.nan
    return float(np.sqrt(np.mean(((P - theory(a)) / abs(scale)) ** 2)))
