"""The contact map of a run (the slab's top row under the ball, recorded by ``scene.contact_every``;
docs/friction.md): the space–time maps of the attached state and of the surface's tangential
velocity in the ball's frame, the edges of the attached zone, and the speed, frequency and
wavelength of what travels through it (plain NumPy).

The map is built on a regular grid ξ = x − X_ball of the ball's frame: each record's top-row
values are interpolated linearly between neighbouring automata (an attached automaton beside a
free one puts the 0.5 crossing half-way between them). In that frame the slab's material moves
at −V: a pattern fixed in the slab (the lattice's washboard) runs at c = −V, a pattern carried
by the ball stands (c = 0).

The speed c of travelling patterns comes from the space–time correlation of the map, each
column's time mean removed: for each lag τ the shift s(τ) along ξ that maximises the
correlation of the map with itself τ later (a parabola through the three best shifts), and
c the least-squares slope of s(τ) through the origin over the lags where that correlation
peak keeps at least half its zero-lag height (at least MIN_LAGS of them, else no speed). Independently, the frequency f is the strongest
line of the temporal spectrum of the attached zone's size, the wavelength λ the strongest line
of the spatial spectrum of the map; a travelling wave has c = ±λ·f.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io.h5md import Run
from .fronts import front_positions
from .runs import phases

PEAK_KEEP = 0.5
"""Lags are used for the speed while the correlation peak keeps this share of its zero-lag
height: beyond, the pattern has changed too much to be followed."""
MIN_LAGS = 5
"""A pattern followed over fewer lags than this has no speed: its correlation has gone in a
few records (e.g. an edge that flickers), and two or three shifts fit any line."""
PAD = 8
"""Zero-padding factor of the spectra: their strongest line read to an eighth of a bin."""


@dataclass(frozen=True)
class ContactMap:
    """``attached[k, j]`` and ``vx[k, j]`` (the surface's lab-frame tangential velocity) at time
    ``t[k]`` and ball-frame position ``xi[j]``; ``speed``: the pull's Vx; ``spacing``: the
    slab's a."""

    t: np.ndarray
    xi: np.ndarray
    attached: np.ndarray
    vx: np.ndarray
    speed: float
    spacing: float


@dataclass(frozen=True)
class Travel:
    """What travels through a map: ``speed`` c in the ball's frame (its standard error, the
    lags used), ``frequency`` f and ``wavelength`` λ of the strongest lines."""

    speed: float
    speed_error: float
    lags: int
    frequency: float
    wavelength: float


def contact_map(run: Run, skip: float = 0.0, half_width: float | None = None,
                step: float | None = None) -> ContactMap:
    """The contact map of ``run``'s last pull phase from ``skip`` after its start, on the
    ball-frame grid ξ ∈ [−half_width, half_width] (default: the ball's radius R) at ``step``
    (default: a quarter spacing). A ValueError if the run has no contact map or no pull."""
    if not run.contact:
        raise ValueError(f"{run.path} has no contact map: run its scene with contact_every > 0")
    pulls = [p for p in phases(run) if p.ball == "pull"]
    if not pulls:
        raise ValueError(f"{run.path}: the scene has no pull phase")
    span = pulls[-1]
    model = run.parameters["model"]
    spacing = float(model["slab"]["spacing"])
    half_width = float(model["ball"]["R"]) if half_width is None else half_width
    xi = np.arange(-half_width, half_width + 1e-9, step or spacing / 4)
    c = run.contact
    time = c["ball"].time
    keep = span.covers(time, skip)
    if keep.sum() < 3:
        raise ValueError(f"{run.path}: {keep.sum()} contact-map records after t = "
                         f"{span.start + skip:g}; at least 3 are needed")
    x = c["position"].value[keep, :, 0] - c["ball"].value[keep, None, 0]
    attached = c["attached"].value[keep].astype(np.float64)
    vx = c["velocity"].value[keep, :, 0]
    order = np.argsort(x, axis=1)
    rows = np.arange(len(x))[:, None]
    x, attached, vx = x[rows, order], attached[rows, order], vx[rows, order]
    def on_grid(f: np.ndarray) -> np.ndarray:
        return np.array([np.interp(xi, xk, fk, left=np.nan, right=np.nan) for xk, fk in zip(x, f)])

    return ContactMap(time[keep], xi, on_grid(attached), on_grid(vx), span.vx, spacing)


def edges(m: ContactMap) -> tuple[np.ndarray, np.ndarray]:
    """(rear, front) edge of the attached zone per record, in ξ (NaN where none): the first
    rising and the last falling crossing of 0.5 along ξ; front is the side the ball moves to."""
    rising = front_positions(np.nan_to_num(m.attached), m.xi, edge="rising")
    falling = -front_positions(np.nan_to_num(m.attached)[:, ::-1], -m.xi[::-1], edge="rising")
    return (rising, falling) if m.speed > 0 else (falling, rising)


def travel(field: np.ndarray, t: np.ndarray, xi: np.ndarray, size: np.ndarray | None = None,
           max_lag: int | None = None) -> Travel:
    """The speed, frequency and wavelength of what travels through ``field[k, j]`` (uniform
    ``t`` and ``xi``; NaN cells count as the column's mean). ``size``: the signal whose
    temporal spectrum gives the frequency (default: the field's columns, their power summed).
    The pattern must move less than half its wavelength between records."""
    a = np.asarray(field, dtype=np.float64)
    a = a - np.nanmean(a, axis=0)
    a = np.nan_to_num(a)
    dt, dx = float(np.mean(np.diff(t))), float(np.mean(np.diff(xi)))
    k, n = a.shape
    max_lag = max_lag or k // 4
    spectrum = np.fft.rfft(a, n=2 * n, axis=1)
    zero = np.sum(a * a)
    if zero == 0:
        raise ValueError("the map does not change in time: nothing travels")
    shifts, lags, speed = [], [], 0.0
    for lag in range(1, max_lag + 1):
        corr = np.fft.irfft(np.sum(np.conj(spectrum[:-lag]) * spectrum[lag:], axis=0), n=2 * n)
        corr = np.roll(corr, n)[1:]  # shifts −(n − 1) … n − 1, in grid steps
        peaks = np.flatnonzero((corr[1:-1] >= corr[:-2]) & (corr[1:-1] >= corr[2:])) + 1
        if not len(peaks):
            break
        # the peak followed from the previous lags (a periodic pattern has one per wavelength)
        j = int(peaks[np.argmin(np.abs((peaks - (n - 1)) * dx - speed * lag * dt))])
        if corr[j] < PEAK_KEEP * zero * (k - lag) / k:
            break
        y0, y1, y2 = corr[j - 1], corr[j], corr[j + 1]
        offset = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) if y0 - 2 * y1 + y2 != 0 else 0.0
        shifts.append((j - (n - 1) + offset) * dx)
        lags.append(lag * dt)
        s, tau = np.asarray(shifts), np.asarray(lags)
        speed = float(s @ tau / (tau @ tau))
    if len(lags) < MIN_LAGS:
        raise ValueError(f"the map's pattern is followed over {len(lags)} lag(s), fewer than "
                         f"MIN_LAGS = {MIN_LAGS}: no speed")
    residual = s - speed * tau
    error = float(np.sqrt(residual @ residual / max(1, len(tau) - 1) / (tau @ tau)))
    return Travel(speed, error, len(tau), _strongest(a if size is None else size, dt),
                  1.0 / _strongest(a.T, dx))


def _strongest(signal: np.ndarray, d: float) -> float:
    """The frequency of the strongest line above the lowest bins (zero and the window's main
    lobe) of the detrended, Hann-windowed spectrum of ``signal`` along its first axis, summed
    over the others."""
    x = np.asarray(signal, dtype=np.float64).reshape(len(signal), -1)
    x = x - x.mean(axis=0)
    pad = PAD * len(x)  # zero-padded: the line's position between the record's own bins
    power = (np.abs(np.fft.rfft(x * np.hanning(len(x))[:, None], n=pad, axis=0)) ** 2).sum(axis=1)
    freqs = np.fft.rfftfreq(pad, d)
    low = 2 * PAD  # the Hann window's main lobe around zero
    return float(freqs[low + int(np.argmax(power[low:]))])
