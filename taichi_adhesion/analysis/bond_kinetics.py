"""Rate ("Bell") kinetics of adhesive bonds and the mean-field friction of independent bonds
(plain NumPy): the references for the engine's ``Adhesion.kinetics = "bell"``.

A bond at force f breaks at rate k(f) = k_off·e^{f/f_beta} (Bell, Science 200, 618, 1978), a
free site binds at rate k_on. The engine's step of length dt (after the ball moved by V·dt):
a bond bound before the step, at its force f_j after any slip, breaks iff E < k(f_j)·dt (E an
Exp(1) draw: survival e^{−k(f_j)·dt}) or f_j > f_crit; a site free before the step binds iff
E < k_on·dt (p_on = 1 − e^{−k_on·dt}) with zero stretch; a bond made in a step is not checked
in it and a bond broken in a step cannot rebind in it; then the force is sampled. ``dt = 0``
gives the continuum (ordinary differential) laws, ``dt > 0`` the engine's discrete ones exactly.

Dragged at speed V over a rigid surface, the j-th check after a bond formed is at force
f_j = min(kappa·V·j·dt, f_shear) (slip caps the force at f_shear). Each site is a renewal
process (Schallamach, Wear 6, 375, 1963; Chernyak & Leonov, Wear 108, 105, 1986; Filippov,
Klafter & Urbakh, PRL 92, 135503, 2004): a bound period of survival S_j = Π_{i≤j} e^{−k(f_i)dt}
(S = 0 from the first f_i > f_crit) spans J steps, J the breaking check, E[J] = Σ_{j≥0} S_j; then
a free period of G steps, G geometric with mean 1/p_on. Per site (renewal–reward theorem):

    friction  F = Σ_{j≥1} f_j·S_j / (E[J] + 1/p_on),   bound fraction φ = E[J] / (E[J] + 1/p_on),

and their dt → 0 limit F = ∫ f(t)S(t)dt / (T_b + 1/k_on), S(t) = exp(−∫₀ᵗ k(f(s))ds),
T_b = ∫ S dt. Regimes (continuum, no caps, r = kappa·V, a = k_off·f_beta/r):
viscous (a ≫ 1) F → r/(k_off·(1 + k_off/k_on)) (:func:`viscous_friction`); activated (a ≪ 1)
the rupture force ≈ f_beta·(ln(1/a) − γ) (Evans & Ritchie, Biophys. J. 72, 1541, 1997) and
F ≈ φ·(f_beta/2)·(L + π²/(6L)), L = ln(1/a) − γ (:func:`logarithmic_friction`), falling as
ln²(V)/V (φ ≈ k_on·T_b) once r ≳ k_on·f_beta·L; the maximum (:func:`friction_maximum`) is near
r* = k_on·f_beta·(L² − π²/6)/(L² − 2L + π²/6) → k_on·f_beta (L at r*; needs k_on ≫ k_off).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HAZARD_CUTOFF = 60.0
"""Sums and integrals over a bond's life stop where its cumulative hazard passes this: the
survival left, e^{−60} ≈ 10⁻²⁶, is below double precision relative to the sums."""

MAX_CHECKS = 10_000_000
"""The most checks the discrete sums hold (~80 MB per array); beyond, use the continuum."""

_GAUSS = np.polynomial.legendre.leggauss(16)
_PANELS = 256
"""Composite 16-point Gauss–Legendre on 256 panels over [0, F]: F is at most ~60 (a ≫ 1) or
ln(60/a) (a ≪ 1) scales of the survival's variation, so a panel is ≲ 1/3 of one."""


@dataclass(frozen=True)
class MeanField:
    """Stationary per-site values of independent bonds: the friction (mean force per site), the
    bound fraction, the mean bound time and the mean force at rupture (at the breaking check)."""

    friction: float
    bound_fraction: float
    lifetime: float
    rupture_force: float


@dataclass(frozen=True)
class MonteCarlo:
    """Time averages per site after the transient, means over sites and their standard errors
    (std over sites / √sites; the sites are independent)."""

    friction: float
    friction_error: float
    bound_fraction: float
    bound_fraction_error: float


def _check(name: str, value: float, positive: bool = False) -> float:
    value = float(value)
    if math.isnan(value) or value < 0 or (positive and value == 0):
        sign = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} must be {sign}, got {value!r}")
    return value


def _rate(force: np.ndarray | float, k_off: float, f_beta: float) -> np.ndarray:
    k_off, f_beta = _check("k_off", k_off), _check("f_beta", f_beta, True)
    return k_off * np.exp(np.asarray(force, float) / f_beta)


def bound_fraction(k_on: float, k_off: float, dt: float = 0.0) -> float:
    """Bound fraction at rest (f = 0): k_on/(k_on + k_off); for dt > 0 the engine's two-state
    chain sampled after the rule, P(free→bound) = p_on = 1 − e^{−k_on·dt}, P(bound→free) =
    p_off = 1 − e^{−k_off·dt}, whose stationary bound probability is p_on/(p_on + p_off)."""
    k_on, k_off, dt = _check("k_on", k_on), _check("k_off", k_off), _check("dt", dt)
    if k_on + k_off == 0:
        raise ValueError("k_on + k_off must be > 0, got 0")
    if dt == 0:
        return k_on / (k_on + k_off)
    p_on, p_off = -math.expm1(-k_on * dt), -math.expm1(-k_off * dt)
    return p_on / (p_on + p_off)


def survival(n: np.ndarray | float, force: np.ndarray | float, k_off: float, f_beta: float,
             dt: float) -> np.ndarray:
    """Probability that a bond at constant force survives n checks of step dt: e^{−n·k(f)·dt},
    exact for the engine (Bell's rate; the continuum survival at time t = n·dt)."""
    return np.exp(-np.asarray(n, float) * _rate(force, k_off, f_beta) * _check("dt", dt))


def mean_lifetime(force: np.ndarray | float, k_off: float, f_beta: float,
                  dt: float = 0.0) -> np.ndarray:
    """Mean bound time at constant force: 1/k(f) = e^{−f/f_beta}/k_off (Bell); for dt > 0,
    dt·E[J] = dt/(1 − e^{−k·dt}) with J the check that breaks it (the steps it is sampled
    bound, its formation step included), i.e. 1/k + dt/2 + O(dt²)."""
    k, dt = _rate(force, k_off, f_beta), _check("dt", dt)
    return 1.0 / k if dt == 0 else dt / -np.expm1(-k * dt)


def _ramp(k_off: float, f_beta: float, rate: float) -> float:
    """a = k_off·f_beta/r: the ramp's survival is S(f) = exp[a(1 − e^{f/f_beta})]."""
    return _check("k_off", k_off) * _check("f_beta", f_beta, True) / _check("rate", rate, True)


def rupture_density(f: np.ndarray | float, k_off: float, f_beta: float,
                    rate: float) -> np.ndarray:
    """Density of the rupture force of a bond loaded at rate r (f = r·t, no rebinding; Evans &
    Ritchie 1997, eq. 5): p(f) = (k_off/r)·e^{f/f_beta}·exp[a(1 − e^{f/f_beta})]."""
    a = _ramp(k_off, f_beta, rate)
    x = np.asarray(f, float) / f_beta
    return a / f_beta * np.exp(x - a * np.expm1(x))


def rupture_probability(f: np.ndarray | float, k_off: float, f_beta: float,
                        rate: float) -> np.ndarray:
    """The continuous law's CDF, P(rupture force ≤ f) = 1 − exp[a(1 − e^{f/f_beta})]: the
    limit of :func:`rupture_cdf` as dt → 0 (its error is O(r·dt))."""
    a = _ramp(k_off, f_beta, rate)
    return -np.expm1(-a * np.expm1(np.asarray(f, float) / f_beta))


def rupture_mode(k_off: float, f_beta: float, rate: float) -> float:
    """The most probable rupture force (the density's maximum): f_beta·ln(r/(k_off·f_beta)) for
    r > k_off·f_beta, else 0 (Evans & Ritchie 1997)."""
    a = _ramp(k_off, f_beta, rate)
    return f_beta * math.log(1.0 / a) if a < 1 else 0.0


def _hazards(forces: np.ndarray, k_off: float, f_beta: float, dt: float) -> np.ndarray:
    """Cumulative hazard H_j = Σ_{i≤j} k(f_i)·dt after checks j = 1, 2, …"""
    forces = np.asarray(forces, float)
    if forces.ndim != 1:
        raise ValueError(f"forces must be one-dimensional, got shape {forces.shape}")
    return np.cumsum(_rate(forces, k_off, f_beta) * _check("dt", dt, True))


def discrete_rupture(forces: np.ndarray, k_off: float, f_beta: float,
                     dt: float) -> tuple[np.ndarray, float]:
    """The engine's rupture law: given the forces f_1, f_2, …, f_n of a bond's checks, the
    probability that it breaks at check j, S_{j−1}·(1 − e^{−k(f_j)·dt}), and the probability
    S_n that it survives all n."""
    s = np.exp(-_hazards(forces, k_off, f_beta, dt))
    return -np.diff(s, prepend=1.0), float(s[-1]) if len(s) else 1.0


def rupture_cdf(forces: np.ndarray, k_off: float, f_beta: float, dt: float) -> np.ndarray:
    """The discrete law's CDF at each check's force: P(break at a check ≤ j) = 1 − S_j."""
    return -np.expm1(-_hazards(forces, k_off, f_beta, dt))


def ks_distance(samples: np.ndarray, forces: np.ndarray, pmf: np.ndarray) -> float:
    """Kolmogorov–Smirnov distance sup|F_n − F| between rupture-force samples taking the discrete
    values f_j (strictly increasing; up to rounding: a sample counts at the f_j nearest to it)
    and the law ``pmf`` on them (:func:`discrete_rupture`; samples past f_n are survivors).
    Both CDFs are steps at the f_j, so the supremum is the largest difference there."""
    forces, samples = np.asarray(forces, float), np.sort(np.asarray(samples, float))
    if len(forces) < 2 or np.any(np.diff(forces) <= 0) or len(pmf) != len(forces):
        raise ValueError("forces must be >= 2 strictly increasing values, one per pmf entry")
    if len(samples) == 0:
        raise ValueError("samples must not be empty")
    gaps = np.diff(forces)
    edges = forces + np.append(gaps, gaps[-1]) / 2  # midway to the next support point
    empirical = np.searchsorted(samples, edges) / len(samples)
    return float(np.max(np.abs(empirical - np.cumsum(pmf))))


def lifetime_ks(lifetimes: np.ndarray, forces: np.ndarray, k_off: float, f_beta: float,
                dt: float) -> float:
    """:func:`ks_distance` of bond lifetimes counted in checks (1, 2, …; past ``len(forces)``:
    held) from the discrete law of the checks' ``forces``, which may repeat (constant force)."""
    pmf, _ = discrete_rupture(forces, k_off, f_beta, dt)
    return ks_distance(lifetimes, np.arange(1, len(pmf) + 1), pmf)


def kernel_mode(forces: np.ndarray, width: float, weights: np.ndarray | None = None) -> float:
    """The mode of a Gaussian kernel density of ``width`` over rupture ``forces`` (optionally
    ``weights``: a law's pmf on its support), on 2000 points from 0 to the largest force. The
    smoothing shifts a skewed law's mode: compare samples with the same kernel over the law."""
    forces = np.asarray(forces, float)
    grid = np.linspace(0.0, forces.max(), 2000)
    kernel = np.exp(-0.5 * ((grid[:, None] - forces[None, :]) / _check("width", width, True)) ** 2)
    return float(grid[np.argmax(kernel @ (np.ones(len(forces)) if weights is None else weights))])


def ks_pvalue(distance: float, n: int) -> float:
    """Asymptotic p-value of a KS distance from n samples: Q(λ) = 2Σ(−1)^{k−1}e^{−2k²λ²} with
    λ = (√n + 0.12 + 0.11/√n)·D (Stephens 1970). Exact for continuous laws; for discrete ones
    (:func:`ks_distance`) the distance is stochastically smaller, so the test is conservative."""
    sq = math.sqrt(_check("n", n, True))
    lam = (sq + 0.12 + 0.11 / sq) * _check("distance", distance)
    if lam < 0.3:
        return 1.0
    k = np.arange(1, 101)
    return float(min(1.0, 2 * np.sum((-1.0) ** (k - 1) * np.exp(-2 * k**2 * lam**2))))


def _discrete(r: float, k_off: float, f_beta: float, f_crit: float, f_shear: float,
              dt: float) -> tuple[float, float, float]:
    """Σ_{j≥0} S_j, Σ_j f_j·S_j and the mean rupture force Σ_j f_j·(S_{j−1} − S_j) over checks j
    at forces f_j = min(r·dt·j, f_shear): a ramp of n checks, then a plateau summed in closed
    form (geometric) or a deterministic break there (f_shear > f_crit)."""
    step = r * dt
    plateau = f_shear if step > 0 else 0.0  # at rest the force is 0 from the first check
    n_ramp = 0 if step == 0 else math.inf if f_shear == math.inf else math.ceil(f_shear / step)
    b = step / f_beta  # checks j with Σ_{i≤j} k_off·dt·e^{b·i} < HAZARD_CUTOFF
    n_cut = (math.inf if k_off == 0 else math.ceil(
        math.log1p(HAZARD_CUTOFF * -math.expm1(-b) / (k_off * dt)) / b if b > 0
        else HAZARD_CUTOFF / (k_off * dt)))
    n_crit = math.floor(f_crit / step) + 2 if step > 0 and f_crit < math.inf else math.inf
    n = min(n_ramp, n_cut, n_crit)
    if n > MAX_CHECKS:
        raise ValueError(f"dt = {dt!r} needs over {MAX_CHECKS} checks per bond: use dt = 0")
    f = np.minimum(step * np.arange(1, n + 1), f_shear)
    broken = np.flatnonzero(f > f_crit)
    s = np.exp(-np.cumsum(k_off * dt * np.exp(f / f_beta)))
    if len(broken):  # deterministic break at the first check over f_crit
        c = broken[0]
        s, f_break = s[:c], f[c]
        return (1 + s.sum(), float(f[:c] @ s),
                float(f[:c] @ -np.diff(s, prepend=1.0)) + f_break * (s[-1] if c else 1.0))
    times, load = 1 + s.sum(), float(f @ s)
    rupture = float(f @ -np.diff(s, prepend=1.0))
    if n == n_ramp:  # the plateau, from check n + 1 on, starting at survival s_n
        s_n = s[-1] if n else 1.0
        if plateau > f_crit:
            return times, load, rupture + plateau * s_n
        tail = s_n / math.expm1(k_off * dt * math.exp(plateau / f_beta))  # Σ_{i≥1} s_n·q^i
        times, load, rupture = times + tail, load + plateau * tail, rupture + plateau * s_n
    return times, load, rupture


def _continuum(r: float, k_off: float, f_beta: float, f_crit: float,
               f_shear: float) -> tuple[float, float, float]:
    """T_b = ∫S dt, ∫f·S dt and the mean rupture force for f(t) = min(r·t, f_shear), S cut to 0
    at f_crit: the ramp by quadrature in f (dt = df/r), the plateau in closed form; the rupture
    force is r·E[min(τ, f_shear/r)] = r·(ramp's part of T_b)."""
    if r == 0:
        return 1.0 / k_off, 0.0, 0.0
    a = k_off * f_beta / r
    end = min(f_shear, f_crit, f_beta * math.log1p(HAZARD_CUTOFF / a) if a > 0 else math.inf)
    x, w = _GAUSS
    edges = np.linspace(0.0, end, _PANELS + 1)
    half = (edges[1] - edges[0]) / 2
    f = ((edges[:-1] + edges[1:]) / 2)[:, None] + half * x
    s = np.exp(-a * np.expm1(f / f_beta)) * (half * w)
    time, load = s.sum() / r, float((f * s).sum()) / r
    rupture = r * time
    if f_shear == end and f_shear <= f_crit:  # plateau at rate k(f_shear) from S(f_shear)
        tail = math.exp(-a * math.expm1(f_shear / f_beta)) / (k_off * math.exp(f_shear / f_beta))
        time, load = time + tail, load + f_shear * tail
    return time, load, rupture


def mean_field(V: float, kappa: float, k_on: float, k_off: float, f_beta: float,
               f_crit: float = math.inf, f_shear: float = math.inf,
               dt: float = 0.0) -> MeanField:
    """Stationary friction per site of independent bonds dragged at speed V over a rigid surface
    (the module's renewal formulas): exact for the engine's step for dt > 0 (equal to the
    expectation of :func:`monte_carlo`), the continuum for dt = 0 (its dt → 0 limit)."""
    V, kappa = _check("V", V), _check("kappa", kappa, True)
    k_on, k_off = _check("k_on", k_on, True), _check("k_off", k_off)
    f_beta, dt = _check("f_beta", f_beta, True), _check("dt", dt)
    f_crit, f_shear = _check("f_crit", f_crit, True), _check("f_shear", f_shear, True)
    if k_off == 0 and not (V > 0 and f_crit < f_shear):
        raise ValueError("k_off = 0: bonds never break unless V > 0 and f_crit < f_shear")
    r = kappa * V
    if dt == 0:
        time, load, rupture = _continuum(r, k_off, f_beta, f_crit, f_shear)
        free = 1.0 / k_on
    else:
        checks, load, rupture = _discrete(r, k_off, f_beta, f_crit, f_shear, dt)
        time, load, free = checks * dt, load * dt, dt / -math.expm1(-k_on * dt)
    return MeanField(float(load / (time + free)), float(time / (time + free)), float(time),
                     float(rupture))


def viscous_friction(V: float, kappa: float, k_on: float, k_off: float) -> float:
    """Low-speed limit (kappa·V ≪ k_off·f_beta: bonds break at k_off, force ≪ f_beta):
    F = kappa·V·E[τ²]/2 / (E[τ] + 1/k_on) = kappa·V/(k_off·(1 + k_off/k_on)) per site; the
    mean field is this ×(1 − (3 − φ₀)/a + O(a⁻²)), a = k_off·f_beta/(kappa·V), φ₀ the rest
    bound fraction (the first order in k(f) = k_off·(1 + f/f_beta))."""
    return (_check("kappa", kappa) * _check("V", V)
            / (_check("k_off", k_off, True) * (1 + k_off / _check("k_on", k_on, True))))


def logarithmic_friction(V: float, kappa: float, k_on: float, k_off: float,
                         f_beta: float) -> float:
    """Activated limit (a = k_off·f_beta/(kappa·V) ≪ 1): the rupture force is Gumbel,
    f_beta·(ln(1/a) + ln E), mean f_beta·L with L = ln(1/a) − γ, variance f_beta²·π²/6; the
    force averaged over a bound period is E[f²]/(2E[f]) and T_b = f_beta·L/(kappa·V), so
    F = φ·(f_beta/2)·(L + π²/(6L)), φ = T_b/(T_b + 1/k_on): the logarithmic rise while
    k_on·T_b ≫ 1, the fall F ≈ k_on·f_beta²·(L² + π²/6)/(2·kappa·V) past it, and between them
    a maximum where d ln F/d ln V = 0: kappa·V* = k_on·f_beta·(L² − π²/6)/(L² − 2L + π²/6)."""
    r = _check("kappa", kappa, True) * _check("V", V, True)
    big_l = math.log(1.0 / _ramp(k_off, f_beta, r)) - np.euler_gamma
    if big_l <= 0:
        raise ValueError(f"V = {V!r} is not in the activated regime (ln(1/a) - gamma <= 0)")
    t_bound = f_beta * big_l / r
    phi = t_bound / (t_bound + 1.0 / _check("k_on", k_on, True))
    return phi * f_beta / 2 * (big_l + math.pi**2 / (6 * big_l))


def friction_maximum(kappa: float, k_on: float, k_off: float, f_beta: float,
                     f_crit: float = math.inf, f_shear: float = math.inf, dt: float = 0.0,
                     speeds: tuple[float, float] | None = None) -> tuple[float, float]:
    """Speed V* and friction F* of the mean field's maximum: the largest of 12 speeds per decade
    over ``speeds`` (default 10⁻³·k_off·f_beta/kappa to 10³·k_on·f_beta/kappa), refined by golden
    section in ln V between its neighbours. ValueError if the largest is at an end."""
    kappa = _check("kappa", kappa, True)
    low, high = speeds or (1e-3 * k_off * f_beta / kappa, 1e3 * k_on * f_beta / kappa)
    if not 0 < _check("speeds[0]", low, True) < high:
        raise ValueError(f"speeds must be 0 < low < high, got {low!r}, {high!r}")
    grid = np.geomspace(low, high, max(3, int(12 * math.log10(high / low)) + 1))

    def friction(log_v: float) -> float:
        return mean_field(math.exp(log_v), kappa, k_on, k_off, f_beta, f_crit, f_shear,
                          dt).friction

    values = [friction(math.log(v)) for v in grid]
    i = int(np.argmax(values))
    if i in (0, len(grid) - 1):
        raise ValueError(f"no maximum inside speeds {low!r}..{high!r} (largest at V = {grid[i]!r})")
    lo, hi = math.log(grid[i - 1]), math.log(grid[i + 1])
    g = (math.sqrt(5) - 1) / 2
    c, d = hi - g * (hi - lo), lo + g * (hi - lo)
    fc, fd = friction(c), friction(d)
    while hi - lo > 1e-6:
        if fc > fd:
            hi, d, fd = d, c, fc
            c = hi - g * (hi - lo)
            fc = friction(c)
        else:
            lo, c, fc = c, d, fd
            d = lo + g * (hi - lo)
            fd = friction(d)
    v = math.exp((lo + hi) / 2)
    return v, friction(math.log(v))


def monte_carlo(V: float, kappa: float, k_on: float, k_off: float, f_beta: float, dt: float,
                sites: int, steps: int, seed: int, f_crit: float = math.inf,
                f_shear: float = math.inf, skip: int | None = None) -> MonteCarlo:
    """``sites`` independent sites, all free at first, stepped as the engine does (one draw
    E = −ln(1 − u) per site per step, numpy.random.default_rng(seed)); friction and bound
    fraction averaged over the steps after ``skip`` (default steps // 2; choose several bond
    lifetimes)."""
    V, kappa = _check("V", V), _check("kappa", kappa, True)
    k_on, k_off = _check("k_on", k_on), _check("k_off", k_off)
    f_beta, dt = _check("f_beta", f_beta, True), _check("dt", dt, True)
    f_crit, f_shear = _check("f_crit", f_crit, True), _check("f_shear", f_shear, True)
    skip = steps // 2 if skip is None else skip
    if not 0 <= skip < steps or sites < 2:
        raise ValueError(f"need 0 <= skip < steps and sites >= 2, got {skip}, {steps}, {sites}")
    rng = np.random.default_rng(seed)
    bound = np.zeros(sites, bool)
    checks = np.zeros(sites, np.int64)  # checks since formation
    step = kappa * V * dt
    load, bound_steps = np.zeros(sites), np.zeros(sites)
    for n in range(steps):
        e = -np.log1p(-rng.random(sites))
        checks += bound
        f = np.minimum(step * checks, f_shear)
        # the clip only avoids overflow: k_off·dt·e^{700} exceeds any draw unless k_off = 0
        unbind = bound & ((e < k_off * dt * np.exp(np.minimum(f / f_beta, 700.0))) | (f > f_crit))
        bind = ~bound & (e < k_on * dt)
        held = bound & ~unbind
        bound = held | bind
        checks[bind] = 0
        if n >= skip:
            load += np.where(held, f, 0.0)
            bound_steps += bound
    load, bound_steps = load / (steps - skip), bound_steps / (steps - skip)
    root = math.sqrt(sites)
    return MonteCarlo(float(load.mean()), float(load.std(ddof=1)) / root,
                      float(bound_steps.mean()), float(bound_steps.std(ddof=1)) / root)
