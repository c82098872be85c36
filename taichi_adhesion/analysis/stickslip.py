"""Stick–slip in a friction signal F(t) (plain NumPy; docs/friction.md): slip events (falls of the
force above the noise), their intervals, period and coefficient of variation, the drop sizes,
the sharpness of the spectrum's peak, the lattice's washboard (the lines at f = k·V/a) reported
apart, and a classification steady / periodic / irregular, also at ×0.5 and ×2 the thresholds.

An event is a fall of the force by more than ``h`` from a running maximum, ended when the force
rises by more than ``h`` again (a zigzag with hysteresis ``h``: noise smaller than ``h`` neither
makes an event nor splits one); its time is the maximum's, refined by a parabola through the
three samples there. The interval before an event times the speed is its slip b = V·Δt. The
lattice's washboard repeats every spacing a, with one fall or several in it: an interval is the
lattice's when its slip is within ``lattice_tolerance``·a of n·a, n = 1 … LATTICE_MULTIPLES (a
fall every n spacings), or when it lies in a run of 2 … LATTICE_EVENTS consecutive slips that
add up to a within that tolerance (several falls per spacing); the other intervals are
stick–slip. Classes: *steady* — fewer than ``min_events`` stick–slip intervals; *periodic*
— their coefficient of variation below ``cv_periodic``; *irregular* — otherwise.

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
"""An event's fall exceeds this many noise standard deviations. White Gaussian noise passes
±4σ about once in 3·10⁴ samples, so a record of 10⁴–10⁵ samples of a steady signal gives at
most one or two alternating swings of 8σ (fewer than MIN_EVENTS); at 4σ (×0.5) it gives tens,
and the sensitivity report shows that."""

DROP_FLOOR = 0.02
"""An event's fall also exceeds this fraction of the signal's robust range (1st to 99th
percentile): for a noiseless signal (σ = 0) rounding and the sampling's ripples are no events."""

CV_PERIODIC = 0.25
"""Intervals with a coefficient of variation below this are periodic. The issue's scale: ≈ 0
periodic, ≳ 0.5 irregular (a Poisson process has 1). Sampling alone jitters a period of ≥ 10
samples by up to one sample (CV ≲ 0.06), well below it even at ×0.5; ×2 is the irregular edge."""

MIN_EVENTS = 5
"""Fewer stick–slip intervals than this is steady sliding: no period or CV is estimated from
fewer. A count for the statistics, not a level of the signal: not scaled by the sensitivity."""

LATTICE_TOLERANCE = 0.1
"""A slip within this many spacings of n·a is the lattice's: sampling at the issue's 10 records
per a/V times an event to ≲ 0.05 a after the parabola, and the surface's strain under the ball
shifts its spacing by a few per cent."""

LATTICE_MULTIPLES = 3
"""Slips of 1 … 3 spacings can be the washboard's; beyond that any slip lies within ±0.1 a of
some multiple one time in five, so a multiple says nothing of the lattice."""

LATTICE_EVENTS = 4
"""Up to 4 falls in one spacing are the washboard's: the default preset's Fx at P = 25,
Vx = 1 (a slab of 80 × 14, docs/friction.md) falls 3–4 times per spacing, slips of 0.08–0.6 a
adding up to a. A periodic stick–slip of b = 1.5 a is no run of slips adding up to a."""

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
    ``slips`` (V·interval) and ``lattice`` (the lattice's) per interval before events 1…."""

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
        """The drops of the events whose slip is not the lattice's."""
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
    over a few samples do not count. Correlated noise is underestimated: pass a steady run's σ
    instead."""
    d = np.diff(np.asarray(force, dtype=np.float64), 2)
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(6.0))


def _detrended(force: np.ndarray) -> np.ndarray:
    n = np.arange(len(force), dtype=np.float64)
    return force - np.polyval(np.polyfit(n, force, 1), n)


def _falls(f: np.ndarray, h: float) -> list[tuple[int, int]]:
    """(index of the maximum, of the minimum) of every fall of more than ``h`` (a zigzag with
    hysteresis h); a fall from the record's first sample, whose maximum is unseen, is left out."""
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
    if falling:
        out.append((hi, lo))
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


def _lattice(slips: np.ndarray, tolerance: float) -> np.ndarray:
    """Which slips (in spacings) are the lattice's: n = 1 … LATTICE_MULTIPLES spacings, or one
    of a run of up to LATTICE_EVENTS consecutive slips adding up to one spacing."""
    n = np.rint(slips)
    out = (n >= 1) & (n <= LATTICE_MULTIPLES) & (np.abs(slips - n) <= tolerance)
    ends = np.concatenate([[0.0], np.cumsum(slips)])
    for m in range(2, LATTICE_EVENTS + 1):
        for j in np.flatnonzero(np.abs(ends[m:] - ends[:-m] - 1.0) <= tolerance):
            out[j:j + m] = True
    return out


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


def _uniform(t: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t, force = np.asarray(t, dtype=np.float64), np.asarray(force, dtype=np.float64)
    if t.ndim != 1 or t.shape != force.shape or len(t) < MIN_RECORDS:
        raise ValueError(f"t and force must be 1-D of one length >= {MIN_RECORDS}, got "
                         f"{t.shape}, {force.shape}")
    dt = np.diff(t)
    if not (np.all(dt > 0) and np.ptp(dt) <= 1e-6 * np.median(dt)):
        raise ValueError("t must be uniformly sampled (one record interval)")
    return t, force


def analyse(t: np.ndarray, force: np.ndarray, v: float, spacing: float,
            thresholds: Thresholds = Thresholds(), noise: float | None = None) -> StickSlip:
    """Stick–slip of the friction ``force`` (its magnitude: falls are slips) sampled at the
    uniform times ``t``, sliding at speed ``v`` over a lattice of ``spacing``. ``noise``: the
    noise's σ (default :func:`noise_level` of the signal; give a steady run's for correlated
    noise)."""
    t, force = _uniform(t, force)
    if not (np.isfinite(v) and v != 0 and spacing > 0):
        raise ValueError(f"v = {v!r} must be finite and non-zero, spacing = {spacing!r} > 0")
    f = _detrended(force)
    sigma = noise_level(f) if noise is None else float(noise)
    spread = float(np.subtract(*np.percentile(f, [99, 1])))
    h = max(thresholds.drop_sigmas * sigma, thresholds.drop_floor * spread)
    falls = _falls(f, h)
    times = np.array([_peak_time(t, f, i) for i, _ in falls])
    drops = np.array([f[i] - f[j] for i, j in falls])
    intervals = np.diff(times)
    slips = abs(v) * intervals
    lattice = _lattice(slips / spacing, thresholds.lattice_tolerance)
    spectrum = _spectrum(f, t[1] - t[0])
    freqs, power, _ = spectrum
    peak = float(freqs[np.argmax(power)])
    counted = intervals[~lattice]
    if len(counted) < thresholds.min_events:
        kind = "steady"
    else:
        kind = "periodic" if _cv(counted) < thresholds.cv_periodic else "irregular"
    return StickSlip(kind, sigma, h, times, drops, intervals, slips, lattice, peak,
                     _line_fraction(freqs, power, peak), _washboard(t, f, v, spacing, spectrum),
                     spacing / (abs(v) * (t[1] - t[0])))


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
    inside = (series.time >= span.start + skip - 1e-9) & (series.time <= span.end + 1e-9)
    regular = inside & (series.step % int(run.parameters["scene"]["record_every"]) == 0)
    t, fx = series.time[regular], series.value[regular]
    spacing = float(run.parameters["model"]["slab"]["spacing"])
    return t, -np.sign(span.vx) * fx, abs(span.vx), spacing
