"""Stick–slip in a friction signal F(t) (plain NumPy; docs/friction.md): slip events (falls of the
force above the noise), their intervals, period and coefficient of variation, the drop sizes,
the sharpness of the spectrum's peak, the lattice's washboard (the lines at f = k·V/a) reported
apart, and a classification steady / periodic / irregular, also at ×0.5 and ×2 the thresholds.

An event is a fall of the force by more than ``h`` from a running maximum, ended when the force
rises by more than ``h`` again (a zigzag with hysteresis ``h``: noise smaller than ``h`` neither
makes an event nor splits one); its time is the maximum's, refined by a parabola through the
three samples there. h = ``drop_sigmas``·σ (σ the white noise's, :func:`noise_level`) or
``drop_floor`` of the signal's range, the larger.

The lattice's washboard repeats every spacing a, with one fall or several in it, each the same
every spacing: an event is the washboard's when one spacing before or after it (within
``lattice_tolerance``·a, at most LATTICE_EVENTS events away) lies a fall of at least its drop
less h and twice the signal's median change per sample (the noise, and where the samples fall
on a sharp fall's top and bottom): its twin, or its twin with a slip in it; or when it lies
between two twins a spacing apart and falls by no more than they do, plus that tolerance (a
washboard's falls merge and split from one spacing to the next). The other events are slips,
and a stick–slip interval runs from one slip to the next, b = V·Δt: the washboard's falls
between two slips do not cut it. Intervals between consecutive events would be its
pieces: slips of b = 4.7 a on a washboard falling by 4–9 h every spacing gave intervals of
0.1–1 a, read periodic at ≈ a/V or steady, whatever filter of lattice multiples sorted them. A
slip at the moment the washboard falls makes one event with that fall, told from the
washboard's by its drop, larger by the slip's (a slip adding less than that tolerance is taken
for the washboard's, and its stick–slip interval spans two). A stick–slip interval within
``lattice_tolerance``·a of n·a, n = 1 … LATTICE_MULTIPLES, is the lattice's too (a fall every n
spacings); and so is the interval before the record's first slip, which no slip opens. Within a
spacing of the record's end a washboard fall whose earlier twin a slip hid reads as a slip: one
short interval (b = 3.7–9.2 a on ripples at f = V/a, 600 records of 200 a/V: the period within
3 %; 0 of them before).

Correlated noise: its σ from second differences is far below its marginal σ (AR(1) of
φ = 0.9: 0.27 of it; φ = 0.95: 0.18), so it swings by h all the time (about 150 intervals in
10⁴ samples, irregular). A slip falls within a sample or a few; a correlated noise swings over
its correlation time, no faster at any lag than its own spread there. So where the events have
``min_events`` stick–slip intervals or more, the noise test keeps only the falls within which
the force falls by more than ``drop_sigmas`` σ_L at some lag L — over 1, 2, 4, … samples or
over the whole fall — σ_L being the signal's (less its washboard lines) spread at lag L: 1/√2
the robust standard deviation of f[i] − f[i+L] (white noise's σ at every lag, a correlated
noise's growing to its marginal σ; ramps and rare slips do not count). It is undone where it
would leave regular intervals (CV below NOISE_CV, which no noise's are) irregular: a smooth
periodic signal's falls are no faster than its own spread either. AR(1), 50 records each of
10⁴ and of 10⁵ samples: steady at φ = 0.9 and 0.95, all of them (before: all irregular), at
×2 too (×0.5: irregular); the same AR(1) with a sawtooth of 10 marginal σ at b = 2.5 a:
periodic in 50 of 50 at ×0.5, ×1 and ×2; white noise of 10⁵ samples: 49 of 50 steady, as
before.

Classes: *steady* — fewer than ``min_events`` stick–slip intervals; *periodic* — their
coefficient of variation below ``cv_periodic``; *irregular* — otherwise.

The mean friction's standard error (:func:`standard_error`) is the blocking transformation of
Flyvbjerg & Petersen (J. Chem. Phys. 91, 461, 1989): the means of blocks of B = 1, 2, 4, …
consecutive samples and, at each B, the naive standard error of those means, s_B =
std(block means)/√(blocks). s_B grows with B until the blocks are longer than the correlation,
then stays on a plateau, (s_B/s_1)² → 2τ_int. It is read at the optimal block of Lee, Drummond
& Needs (Phys. Rev. B 83, 245105, 2011): the smallest B with B³ > 2N·(s_B/s_1)⁴, which balances
the blocks' bias (∝ τ_int/B) against the scatter of s_B (relative 1/√(2(N/B − 1))); only B
with at least MIN_BLOCKS blocks count. A series too short or too correlated for any of them to
meet it has no standard error: NaN.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..io.h5md import Run
from .runs import PhaseSpan, phases

DROP_SIGMAS = 8.0
"""An event's fall exceeds this many noise standard deviations (σ at lag 1 for h, at each lag
in the noise test). White Gaussian noise passes ±4σ about once in 3·10⁴ samples, so a record
of 10⁴–10⁵ samples of a steady signal gives at most one or two alternating swings of 8σ (fewer
than MIN_EVENTS); at 4σ (×0.5) it gives tens, and the sensitivity report shows that."""

DROP_FLOOR = 0.02
"""An event's fall also exceeds this fraction of the signal's robust range (1st to 99th
percentile): for a noiseless signal (σ = 0) rounding and the sampling's ripples are no events."""

CV_PERIODIC = 0.25
"""Intervals with a coefficient of variation below this are periodic. The issue's scale: ≈ 0
periodic, ≳ 0.5 irregular (a Poisson process has 1). Sampling alone jitters a period of ≥ 10
samples by up to one sample (CV ≲ 0.06), well below it even at ×0.5; ×2 is the irregular edge."""

NOISE_CV = 0.25
"""Intervals more regular than this (coefficient of variation) are no noise's: the zigzag's
swings of white noise and of AR(1) of φ = 0.5–0.99 have CV 0.37–0.71 at ×0.5, ×1 and ×2 the
thresholds (20 records of 10⁴ samples each, 240 with five intervals or more). A property of
noise, not a level: not scaled by the sensitivity."""

MIN_EVENTS = 5
"""Fewer stick–slip intervals than this is steady sliding: no period or CV is estimated from
fewer. A count for the statistics, not a level of the signal: not scaled by the sensitivity."""

LATTICE_TOLERANCE = 0.1
"""A fall one spacing from the same fall within this many spacings, or a stick–slip interval
as near n·a, is the lattice's: sampling at the issue's 10 records per a/V times an event to
≲ 0.05 a after the parabola, and the surface's strain under the ball shifts its spacing by a
few per cent."""

LATTICE_MULTIPLES = 3
"""Stick–slip intervals of 1 … 3 spacings can be the washboard's; beyond that any lies within
±0.1 a of some multiple one time in five, so a multiple says nothing of the lattice."""

LATTICE_EVENTS = 4
"""Up to 4 falls in one spacing are the washboard's (a fall's twin a spacing on is at most 4
events away): the default preset's Fx at P = 25, Vx = 1 (a slab of 80 × 14, docs/friction.md)
falls 3–4 times per spacing, 0.08–0.6 a apart. A periodic stick–slip of b = 1.5 a has no fall
a spacing from another."""

PEAK_BINS = 2
"""Half-width in bins of a spectral line: the Hann window's main lobe spans ±2 bins."""

WASHBOARD_HARMONICS = 3
"""The washboard lines reported: f = k·V/a for k = 1 … 3 (those below the Nyquist frequency)."""

MIN_SAMPLES_PER_SPACING = 10
"""Records per a/V below which the washboard is not resolved (the issue's density)."""

MIN_RECORDS = 8
"""The fewest records :func:`analyse` takes."""

MIN_BLOCKS = 8
"""The fewest blocks at which :func:`standard_error` reads s_B: with fewer it scatters by more
than 1/√14 ≈ 27 %, and a low draw meets the criterion early in a series too short for its
correlation (AR(1) of τ_int = 9.5, 1000 samples, 300 draws: at 4 blocks as low as 0.35 of the
true error; at 8, NaN in 86 % of the draws and at least 0.49 in the others)."""


@dataclass(frozen=True)
class Thresholds:
    """The detector's and classifier's thresholds (the module constants by default)."""

    drop_sigmas: float = DROP_SIGMAS
    drop_floor: float = DROP_FLOOR
    cv_periodic: float = CV_PERIODIC
    lattice_tolerance: float = LATTICE_TOLERANCE
    min_events: int = MIN_EVENTS

    def __post_init__(self) -> None:
        levels = {"drop_sigmas": self.drop_sigmas, "drop_floor": self.drop_floor}
        for name, value in levels.items():
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"Thresholds.{name} = {value!r} is invalid: must be a finite "
                                 f"number >= 0 (the fall that counts as a slip, h, is the larger "
                                 f"of drop_sigmas·σ and drop_floor·range)")
        if not (np.isfinite(self.cv_periodic) and self.cv_periodic > 0):
            raise ValueError(f"Thresholds.cv_periodic = {self.cv_periodic!r} is invalid: must be "
                             f"a finite number > 0")
        if not 0 < self.lattice_tolerance <= 0.5:
            raise ValueError(f"Thresholds.lattice_tolerance = {self.lattice_tolerance!r} is "
                             f"invalid: must be in (0, 0.5] spacings")
        if not (isinstance(self.min_events, (int, np.integer)) and self.min_events >= 1):
            raise ValueError(f"Thresholds.min_events = {self.min_events!r} is invalid: must be "
                             f"an integer >= 1")

    def scaled(self, factor: float) -> "Thresholds":
        """Every level times ``factor`` (the lattice tolerance at most half a spacing;
        ``min_events``, a count, kept)."""
        return dataclasses.replace(
            self, drop_sigmas=self.drop_sigmas * factor, drop_floor=self.drop_floor * factor,
            cv_periodic=self.cv_periodic * factor,
            lattice_tolerance=min(0.5, self.lattice_tolerance * factor))


@dataclass(frozen=True)
class WashboardLine:
    """The lattice's line k at f = k·V/a: its amplitude and its share of the signal's power."""

    k: int
    frequency: float
    amplitude: float
    power_fraction: float


@dataclass(frozen=True)
class StickSlip:
    """What :func:`analyse` finds. Arrays: ``times`` and ``drops`` per event; ``intervals``,
    ``slips`` (V·interval) and ``lattice`` per event 1 …: the interval before it — a slip's from
    the previous slip, its stick–slip interval, the washboard's from the previous event — and
    whether that is no stick–slip interval (the washboard's, a lattice multiple, or the record's
    first slip's)."""

    classification: str
    noise: float
    threshold: float
    times: np.ndarray
    drops: np.ndarray
    intervals: np.ndarray
    slips: np.ndarray
    lattice: np.ndarray
    peak_frequency: float
    peak_fraction: float
    washboard: tuple[WashboardLine, ...]
    samples_per_spacing: float

    @property
    def stick_slip_intervals(self) -> np.ndarray:
        return self.intervals[~self.lattice]

    @property
    def stick_slip_drops(self) -> np.ndarray:
        """The drops of the slips that end a stick–slip interval."""
        return self.drops[1:][~self.lattice]

    @property
    def period(self) -> float:
        """Mean stick–slip interval (NaN without one)."""
        return _mean(self.stick_slip_intervals)

    @property
    def cv(self) -> float:
        """Coefficient of variation of the stick–slip intervals (NaN with fewer than two)."""
        return _cv(self.stick_slip_intervals)

    @property
    def drop_median(self) -> float:
        d = self.stick_slip_drops
        return float(np.median(d)) if len(d) else float("nan")

    @property
    def drop_cv(self) -> float:
        """Coefficient of variation of the stick–slip drops: the width of their distribution."""
        return _cv(self.stick_slip_drops)

    @property
    def resolved(self) -> bool:
        """At least MIN_SAMPLES_PER_SPACING records per a/V."""
        return self.samples_per_spacing >= MIN_SAMPLES_PER_SPACING


def _mean(x: np.ndarray) -> float:
    return float(np.mean(x)) if len(x) else float("nan")


def _cv(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1) / np.mean(x)) if len(x) >= 2 else float("nan")


def noise_level(force: np.ndarray) -> float:
    """The white noise's standard deviation, from the median absolute deviation of the second
    differences (f[i−1] − 2f[i] + f[i+1] has √6 σ): rare large falls, ramps and a signal smooth
    over a few samples do not count. A correlated noise's is far below its marginal σ: the
    noise test of :func:`analyse` measures it at longer lags (module docstring)."""
    d = np.diff(np.asarray(force, dtype=np.float64), 2)
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(6.0))


def _detrended(force: np.ndarray) -> np.ndarray:
    n = np.arange(len(force), dtype=np.float64)
    return force - np.polyval(np.polyfit(n, force, 1), n)


def _falls(f: np.ndarray, h: float) -> list[tuple[int, int]]:
    """(index of the maximum, of the minimum) of every fall of more than ``h`` (a zigzag with
    hysteresis h); a fall from the record's first sample, whose maximum is unseen, and one the
    record ends in, whose minimum is, are left out."""
    out, hi, lo, falling = [], 0, 0, False
    for i in range(1, len(f)):
        if not falling:
            if f[i] > f[hi]:
                hi = i
            elif f[hi] - f[i] > h:
                falling, lo = True, i
        elif f[i] < f[lo]:
            lo = i
        elif f[i] - f[lo] > h:
            out.append((hi, lo))
            falling, hi = False, i
    return [(a, b) for a, b in out if a > 0]


def _peak_time(t: np.ndarray, f: np.ndarray, i: int) -> float:
    """t[i] moved to the vertex of the parabola through samples i−1, i, i+1 (at most half a
    step)."""
    if not 0 < i < len(f) - 1:
        return float(t[i])
    y0, y1, y2 = f[i - 1], f[i], f[i + 1]
    curvature = y0 - 2.0 * y1 + y2
    shift = 0.5 * (y0 - y2) / curvature if curvature < 0 else 0.0
    return float(t[i] + np.clip(shift, -0.5, 0.5) * (t[1] - t[0]))


def _recurring(positions: np.ndarray, drops: np.ndarray, tolerance: float,
               same: float) -> np.ndarray:
    """Which events (at ``positions``, in spacings) are the washboard's: one spacing before or
    after them (within ``tolerance``, at most LATTICE_EVENTS events away) lies a fall of at
    least their drop less ``same`` (their twin, or their twin with a slip in it); or they lie
    between two such twins (drops within ``same``) and fall by no more than those, plus
    ``same``."""
    out = np.zeros(len(positions), dtype=bool)
    for m in range(1, min(LATTICE_EVENTS, len(positions) - 1) + 1):
        apart = np.abs(positions[m:] - positions[:-m] - 1.0) <= tolerance
        out[m:] |= apart & (drops[:-m] >= drops[m:] - same)
        out[:-m] |= apart & (drops[m:] >= drops[:-m] - same)
        for i in np.flatnonzero(apart & (np.abs(drops[m:] - drops[:-m]) <= same)):
            inner = slice(i + 1, i + m)
            out[inner] |= drops[inner] <= max(drops[i], drops[i + m]) + same
    return out


def _multiple(slips: np.ndarray, tolerance: float) -> np.ndarray:
    """Which slips (in spacings) are within ``tolerance`` of n = 1 … LATTICE_MULTIPLES."""
    n = np.rint(slips)
    return (n >= 1) & (n <= LATTICE_MULTIPLES) & (np.abs(slips - n) <= tolerance)


def _intervals(times: np.ndarray, slip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per event 1 …: the interval before it and whether that is a stick–slip interval — from
    the previous slip, for a slip after one; else from the previous event."""
    if not len(times):
        return times, slip
    index = np.arange(len(times))
    last_slip = np.maximum.accumulate(np.where(slip, index, -1))
    before = np.r_[-1, last_slip[:-1]][1:]
    closes = slip[1:] & (before >= 0)
    return times[1:] - times[np.where(closes, before, index[:-1])], closes


def _spectrum(f: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frequencies, Hann-windowed power (DC dropped) and the window."""
    window = np.hanning(len(f))
    power = np.abs(np.fft.rfft(f * window)) ** 2
    return np.fft.rfftfreq(len(f), dt)[1:], power[1:], window


def _line_fraction(freqs: np.ndarray, power: np.ndarray, f0: float) -> float:
    """Share of the power within PEAK_BINS bins of frequency f0."""
    k = int(np.argmin(np.abs(freqs - f0)))
    total = power.sum()
    return float(power[max(0, k - PEAK_BINS):k + PEAK_BINS + 1].sum() / total) if total else 0.0


def _washboard(t: np.ndarray, f: np.ndarray, v: float, spacing: float,
               spectrum: tuple[np.ndarray, np.ndarray, np.ndarray]) -> tuple[WashboardLine, ...]:
    dt = t[1] - t[0]
    freqs, power, window = spectrum
    lines = []
    for k in range(1, WASHBOARD_HARMONICS + 1):
        fk = k * abs(v) / spacing
        if fk >= 0.5 / dt:
            break
        projection = np.sum(window * f * np.exp(-2j * np.pi * fk * (t - t[0])))
        lines.append(WashboardLine(k, fk, float(2.0 * abs(projection) / window.sum()),
                                   _line_fraction(freqs, power, fk)))
    return tuple(lines)


def _washboard_fit(t: np.ndarray, f: np.ndarray, v: float, spacing: float) -> np.ndarray:
    """The least-squares fit to ``f`` of the washboard's lines f = k·V/a, k = 1 …
    WASHBOARD_HARMONICS below the Nyquist frequency (zero where there are none)."""
    lines = np.arange(1, WASHBOARD_HARMONICS + 1) * abs(v) / spacing
    phase = 2.0 * np.pi * np.outer(t - t[0], lines[lines < 0.5 / (t[1] - t[0])])
    if not phase.shape[1]:
        return np.zeros_like(f)
    basis = np.hstack([np.cos(phase), np.sin(phase)])
    return basis @ np.linalg.lstsq(basis, f, rcond=None)[0]


def _uniform(t: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t, force = np.asarray(t, dtype=np.float64), np.asarray(force, dtype=np.float64)
    if t.ndim != 1 or t.shape != force.shape or len(t) < MIN_RECORDS:
        raise ValueError(f"t and force must be 1-D of one length >= {MIN_RECORDS}, got "
                         f"{t.shape}, {force.shape}")
    dt = np.diff(t)
    if not (np.all(dt > 0) and np.ptp(dt) <= 1e-6 * np.median(dt)):
        raise ValueError("t must be uniformly sampled (one record interval)")
    return t, force


@dataclass(frozen=True)
class _Events:
    """Events; per event 1 …, the interval before it and whether that is no stick–slip one."""

    times: np.ndarray
    drops: np.ndarray
    intervals: np.ndarray
    lattice: np.ndarray

    @property
    def counted(self) -> np.ndarray:
        return self.intervals[~self.lattice]


def _events(t: np.ndarray, f: np.ndarray, falls: list[tuple[int, int]], v: float,
            spacing: float, tolerance: float, h: float) -> _Events:
    """The events of ``falls``: the washboard's among them and the intervals (module
    docstring)."""
    times = np.array([_peak_time(t, f, i) for i, _ in falls])
    drops = np.array([f[i] - f[j] for i, j in falls])
    same = h + 2.0 * float(np.median(np.abs(np.diff(f))))
    washboard = _recurring(abs(v) * times / spacing, drops, tolerance, same)
    intervals, closes = _intervals(times, ~washboard)
    return _Events(times, drops, intervals,
                   ~closes | _multiple(abs(v) * intervals / spacing, tolerance))


def _spread(f: np.ndarray, lag: int) -> float:
    """The noise's σ at ``lag`` samples: 1/√2 the robust standard deviation (1.4826 × the
    median absolute deviation) of f[i] − f[i+lag]."""
    d = f[:-lag] - f[lag:]
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(2.0))


def _sudden(f: np.ndarray, noise: np.ndarray, falls: list[tuple[int, int]],
            sigmas: float) -> list[tuple[int, int]]:
    """The falls of ``f`` within which it falls by more than ``sigmas`` × the spread of
    ``noise`` at the lag, over 1, 2, 4, … samples or over the whole fall (at the next power of
    2, at most half the record)."""
    spread: dict[int, float] = {}

    def beyond(i: int, j: int, lag: int) -> bool:
        scale = min(lag, len(f) // 2)
        if scale not in spread:
            spread[scale] = _spread(noise, scale)
        step = min(lag, j - i)
        return bool(np.max(f[i:j + 1 - step] - f[i + step:j + 1]) > sigmas * spread[scale])

    return [(i, j) for i, j in falls
            if any(beyond(i, j, 2 ** e) for e in range(int(np.ceil(np.log2(j - i))) + 1))]


def _regular(counted: np.ndarray, thresholds: Thresholds) -> bool:
    """At least ``min_events`` intervals of a coefficient of variation below NOISE_CV."""
    return len(counted) >= thresholds.min_events and _cv(counted) < NOISE_CV


def _detect(t: np.ndarray, f: np.ndarray, v: float, spacing: float, thresholds: Thresholds,
            h: float) -> _Events:
    """The events of the falls by more than ``h``, after the noise test (module docstring)."""
    falls = _falls(f, h)
    events = _events(t, f, falls, v, spacing, thresholds.lattice_tolerance, h)
    if len(events.counted) < thresholds.min_events:
        return events
    noise = f - _washboard_fit(t, f, v, spacing)
    kept = _events(t, f, _sudden(f, noise, falls, thresholds.drop_sigmas), v, spacing,
                   thresholds.lattice_tolerance, h)
    undone = _regular(events.counted, thresholds) and not _regular(kept.counted, thresholds)
    return events if undone else kept


def _classification(counted: np.ndarray, thresholds: Thresholds) -> str:
    if len(counted) < thresholds.min_events:
        return "steady"
    return "periodic" if _cv(counted) < thresholds.cv_periodic else "irregular"


def analyse(t: np.ndarray, force: np.ndarray, v: float, spacing: float,
            thresholds: Thresholds = Thresholds(), noise: float | None = None) -> StickSlip:
    """Stick–slip of the friction ``force`` (its magnitude: falls are slips) sampled at the
    uniform times ``t``, sliding at speed ``v`` over a lattice of ``spacing``. ``noise``: the
    white noise's σ that sets h (default :func:`noise_level` of the signal); the noise test
    measures the noise at longer lags from the signal itself."""
    t, force = _uniform(t, force)
    if not (np.isfinite(v) and v != 0 and spacing > 0):
        raise ValueError(f"v = {v!r} must be finite and non-zero, spacing = {spacing!r} > 0")
    if noise is not None and not (np.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise = {noise!r} is invalid: must be a finite σ >= 0 (or None: "
                         f"measured from the signal)")
    f = _detrended(force)
    sigma = noise_level(f) if noise is None else float(noise)
    spread = float(np.subtract(*np.percentile(f, [99, 1])))
    h = max(thresholds.drop_sigmas * sigma, thresholds.drop_floor * spread)
    events = _detect(t, f, v, spacing, thresholds, h)
    spectrum = _spectrum(f, t[1] - t[0])
    freqs, power, _ = spectrum
    peak = float(freqs[np.argmax(power)])
    return StickSlip(_classification(events.counted, thresholds), sigma, h, events.times,
                     events.drops, events.intervals, abs(v) * events.intervals,
                     events.lattice, peak, _line_fraction(freqs, power, peak),
                     _washboard(t, f, v, spacing, spectrum), spacing / (abs(v) * (t[1] - t[0])))


SENSITIVITY = (0.5, 1.0, 2.0)
"""The factors of the thresholds at which :func:`sensitivity` classifies."""


def sensitivity(t: np.ndarray, force: np.ndarray, v: float, spacing: float,
                thresholds: Thresholds = Thresholds(), noise: float | None = None,
                factors: tuple[float, ...] = SENSITIVITY) -> dict[float, str]:
    """The classification at each factor of the thresholds: {0.5: ..., 1.0: ..., 2.0: ...}."""
    return {k: analyse(t, force, v, spacing, thresholds.scaled(k), noise).classification
            for k in factors}


def blocked_errors(x: np.ndarray) -> np.ndarray:
    """s_B, the naive standard error of the means of blocks of B samples, for B = 1, 2, 4, …
    while there are at least MIN_BLOCKS blocks (a tail shorter than B is left out)."""
    x = np.asarray(x, dtype=np.float64)
    out, size = [], 1
    while len(x) // size >= MIN_BLOCKS:
        n = len(x) // size
        means = x[:n * size].reshape(n, size).mean(axis=1)
        out.append(np.std(means, ddof=1) / np.sqrt(n))
        size *= 2
    return np.array(out)


def standard_error(x: np.ndarray) -> float:
    """The standard error of the mean of the correlated series ``x`` at the optimal block
    (module docstring); 0 for a constant series, NaN where no block meets the criterion."""
    s = blocked_errors(x)
    if not len(s):
        return float("nan")
    if s[0] == 0:
        return 0.0
    sizes = 2.0 ** np.arange(len(s))
    ok = np.flatnonzero(sizes ** 3 > 2.0 * len(x) * (s / s[0]) ** 4)
    return float(s[ok[0]]) if len(ok) else float("nan")


def last_pull(run: Run) -> PhaseSpan | None:
    """The last pull phase of a run's scene (None if it has none)."""
    pulls = [p for p in phases(run) if p.ball == "pull"]
    return pulls[-1] if pulls else None


def friction_signal(run: Run, skip: float = 0.0) -> tuple[np.ndarray, np.ndarray, float, float]:
    """(t, friction, |V|, a) of a run's last pull phase from ``skip`` after its start: the
    records on the record trigger (phase ends dropped), the friction −sign(V)·Fx (the slab's
    force on the ball opposes the sliding), a the slab's spacing."""
    span = last_pull(run)
    if span is None:
        raise ValueError(f"{run.path}: the scene has no pull phase")
    series = run.observables["Fx"]
    inside = span.covers(series.time, skip)
    regular = inside & (series.step % int(run.parameters["scene"]["record_every"]) == 0)
    t, fx = series.time[regular], series.value[regular]
    spacing = float(run.parameters["model"]["slab"]["spacing"])
    return t, -np.sign(span.vx) * fx, abs(span.vx), spacing
