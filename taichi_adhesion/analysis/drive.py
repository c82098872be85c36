"""The ball's own motion under the spring drive (issue 38, docs/drive.md): its stick and slip
phases from its velocity, the slip lengths, the friction's memory time, and the linear-stability
(Rice–Ruina) estimate of the stiffness below which steady sliding gives way to stick–slip.

The estimate: a ball of mass M and mobility γ pulled through a spring k, against a friction that
relaxes to its steady value F_ss(V) with one memory time θ (θ·dF/dt = F_ss(V) − F), has
steady sliding linearly unstable when the characteristic polynomial
M·θ·s³ + (M + θ/γ)·s² + (1/γ + k·θ + F′)·s + k of the perturbations fails the Routh–Hurwitz
test, F′ = dF_ss/dV: when 1/γ + F′ < 0 (the friction falls faster than the drag rises) and
k < k_c = −(1/γ + F′)·(1 + γ·M/θ)/θ (Rice & Ruina, J. Appl. Mech. 50, 343, 1983, with the
state's memory θ for their D_c/V). With 1/γ + F′ ≥ 0 no stiffness is unstable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

STICK = 0.5
"""The ball sticks while its speed is below STICK·vx."""
SLIP = 2.0
"""The ball slips while its speed is above SLIP·vx (it jumps ahead of the stage)."""
MIN_SLIPS = 2
"""Slips a stick–slip record needs (each ends in a stick): two."""
STUCK = 0.05
"""The share of the time a stick–slip record sticks at least, and a steady one less."""
MIN_SLIP_LENGTH = 0.5
"""The least advance (in lattice spacings) of a slip: a shorter burst of speed is the ball's
jitter as single bonds let go (at speed γ·Δf), not a slip of the contact."""


@dataclass(frozen=True)
class Motion:
    """The ball's horizontal motion over a record: the mean and standard deviation of its speed
    over vx, the time share it sticks (speed < STICK·vx), and its slips. A burst is a maximal
    run of speed > SLIP·vx, widened to where the speed crosses vx; bursts that advance the ball
    less than MIN_SLIP_LENGTH spacings are jitter and dropped; the rest, merged where the ball
    does not stick between them, are the slips: their lengths (the ball's advance), peak speeds
    over vx, start and end times. The regime: 'stick-slip' (at least MIN_SLIPS slips, and sticking
    at least STUCK of the time), 'steady' (no slip, and sticking less than STUCK of the time) or
    'irregular' (a ball that slips but hardly sticks, or sticks but does not slip)."""

    v_mean: float
    v_sd: float
    stick_fraction: float
    slip_lengths: np.ndarray
    slip_peaks: np.ndarray
    slip_times: np.ndarray
    slip_ends: np.ndarray
    regime: str

    @property
    def slips(self) -> int:
        return len(self.slip_lengths)

    @property
    def interval_cv(self) -> float:
        """The coefficient of variation of the times between slips (0: periodic; NaN with
        fewer than 3 slips)."""
        gaps = np.diff(self.slip_times)
        return float(gaps.std() / gaps.mean()) if len(gaps) >= 2 else math.nan


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The maximal runs of True in ``mask`` as (first, last + 1)."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def _advance(x: np.ndarray, a: int, b: int) -> float:
    """The ball's advance over records a … b − 1: to the position after the last of them."""
    return float(x[min(b, len(x) - 1)] - x[a])


def _slips(x: np.ndarray, u: np.ndarray, spacing: float) -> list[tuple[int, int]]:
    """The slips (module docstring of :class:`Motion`) as (first, last + 1) record indices."""
    bursts = []
    for a, b in _runs(u > SLIP):
        while a > 0 and u[a - 1] > 1.0:
            a -= 1
        while b < len(u) and u[b] > 1.0:
            b += 1
        if _advance(x, a, b) >= MIN_SLIP_LENGTH * spacing and (not bursts or a >= bursts[-1][1]):
            bursts.append((a, b))
    slips: list[tuple[int, int]] = []
    for a, b in bursts:
        if slips and u[slips[-1][1]:a].min(initial=np.inf) >= STICK:
            slips[-1] = (slips[-1][0], b)
        else:
            slips.append((a, b))
    return slips


def motion(t: np.ndarray, x: np.ndarray, v: np.ndarray, vx: float,
           spacing: float = 1.0) -> Motion:
    """The :class:`Motion` of a ball at positions ``x`` and speeds ``v`` at times ``t`` (one
    direction of pull, ``vx`` its stage's speed, ``spacing`` the lattice's; a ValueError for
    fewer than 3 records)."""
    t, x, v = (np.asarray(a, dtype=np.float64) for a in (t, x, v))
    if len(t) < 3 or not (len(t) == len(x) == len(v)):
        raise ValueError(f"motion needs at least 3 records of t, x, v of one length; got "
                         f"{len(t)}, {len(x)}, {len(v)}")
    if not (math.isfinite(vx) and vx != 0):
        raise ValueError(f"vx = {vx!r} is invalid: the stage's speed, finite and non-zero")
    sign = math.copysign(1.0, vx)
    u, x = sign * v / abs(vx), sign * x
    slips = _slips(x, u, spacing)
    stick = float(np.mean(u < STICK))
    if len(slips) >= MIN_SLIPS and stick >= STUCK:
        regime = "stick-slip"
    elif not slips and stick < STUCK:
        regime = "steady"
    else:
        regime = "irregular"
    return Motion(float(u.mean()), float(u.std()), stick,
                  np.array([_advance(x, a, b) for a, b in slips]),
                  np.array([u[a:b].max() for a, b in slips]),
                  np.array([t[a] for a, _ in slips]),
                  np.array([t[min(b, len(t) - 1)] for _, b in slips]), regime)


def loaded(extension: np.ndarray) -> int:
    """The first record at which a spring drive's ``extension`` reaches its median over the
    second half of the records: the end of the spring's first loading (the ball is stuck, or
    creeps, until the spring pulls as hard as the contact holds)."""
    e = np.asarray(extension, dtype=np.float64)
    level = np.median(e[len(e) // 2:])
    return int(np.flatnonzero(e >= level)[0])


def memory_time(t: np.ndarray, force: np.ndarray) -> float:
    """θ: the integral of the normalised autocorrelation of ``force`` (uniform times ``t``) up to
    its first zero: the time over which the friction forgets its fluctuations."""
    f = np.asarray(force, dtype=np.float64)
    f = f - f.mean()
    dt = float(np.median(np.diff(t)))
    n = len(f)
    spectrum = np.fft.rfft(f, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    acf = acf / acf[0]
    first = np.flatnonzero(acf <= 0.0)
    end = int(first[0]) if first.size else n
    return float(dt * (acf[:end].sum() - 0.5))


def critical_stiffness(slope: float, mobility: float, memory: float, mass: float = 0.0) -> float:
    """The Rice–Ruina k_c (module docstring) for a steady friction of slope dF/dV = ``slope``,
    the ball's ``mobility`` γ and ``mass`` M and the friction's ``memory`` time θ; 0 where the
    drag outweighs the fall (no stiffness gives stick–slip)."""
    margin = 1.0 / mobility + slope
    if margin >= 0:
        return 0.0
    return -margin * (1.0 + mobility * mass / memory) / memory


def slope(speeds: np.ndarray, forces: np.ndarray, at: float) -> tuple[float, float]:
    """dF/dV at speed ``at`` from the steady friction ``forces`` measured at ``speeds``: the
    parabola through the three speeds nearest ``at`` in ln V, differentiated there; and the
    chord slope of the two outer ones (their difference says how far the fall is from
    linear)."""
    speeds, forces = np.asarray(speeds, dtype=np.float64), np.asarray(forces, dtype=np.float64)
    if len(speeds) < 3:
        raise ValueError(f"slope needs at least 3 speeds; got {len(speeds)}")
    near = np.sort(np.argsort(np.abs(np.log(speeds / at)))[:3])
    u = np.log(speeds[near])
    c = np.polyfit(u, forces[near], 2)
    d_dlnv = 2 * c[0] * math.log(at) + c[1]
    chord = (forces[near][2] - forces[near][0]) / (speeds[near][2] - speeds[near][0])
    return float(d_dlnv / at), float(chord)
