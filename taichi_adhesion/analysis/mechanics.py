"""The slab's 2D elastic constants (issue 22, item 1): NumPy only.

The slab's automata interact by the Eq. 2 pair potential φ(r) = C·exp(−(r/c)²) − D·exp(−(r/d)²)
(each part shifted-force at its cutoff, the attraction uncut where ``Pair.attraction = "pm"``)
and, between first-shell neighbours, the harmonic bond K0/2·(r − a)². On a perfect triangular
lattice of spacing s (a Bravais lattice: a homogeneous strain needs no inner relaxation), two
independent routes give the stiffness tensor C_abcd at the spacing s0 where the 2D pressure
vanishes:

- ``born``: the lattice (Born) sum C_abcd = 1/(2A0)·Σ_j (φ''/r² − φ'/r³)·R_a R_b R_c R_d over the
  lattice vectors R_j, A0 = √3/2·s² the area per automaton;
- ``strained``: the energy per automaton of a patch built by ``lattice.triangular``, its bonds
  from that table, under small uniaxial and pure-shear strains, C from its second differences.

Central forces obey the Cauchy relation λ = μ at zero stress, so every preset has ν_2D = 1/3:
the presets differ in the modulus only. Beyond the long-wave limit: ``phase_speeds`` (plane
waves of any wavenumber, from the dynamical matrix), ``viscosity`` (the Eq. 9–10 damping's
long-wave rate), ``front_speed`` (a pulse's speed from its recorded arrivals) and
``bulk_spacing`` (a minimised slab's spacing).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..lattice import triangular
from ..params import ModelParams, Slab
from ..presets import PRESETS, preset

UNCUT_REACH = 6.0
"""An uncut Gaussian of width w is summed to 6w, where it has fallen to exp(−36) ≈ 2e-16."""

FIRST_SHELL = 1e-6
"""Relative tolerance on |R| = s that marks a lattice vector as a bonded first neighbour."""

STRAIN = 1e-4
"""The strain of the finite differences: truncation O(STRAIN²) ≈ 1e-8 relative; the round-off
of the second difference, ≈ 1e-16·|e|/(STRAIN²·C·A0), stays below 1e-6 for |e| ≲ 100."""

ISOTROPY = 1e-4
"""Relative tolerance on C11 = C12 + 2C66 (exact for the Born sum; the finite differences at
STRAIN meet it to ≲ 1e-6, a wrong sum or strain misses it by O(1))."""


@dataclass(frozen=True)
class Elastic:
    """2D elastic constants of a triangular lattice of spacing ``spacing`` and mass ``mass``."""

    spacing: float
    mass: float
    lam: float
    mu: float

    @property
    def density(self) -> float:
        """ρ: mass per area, m/(√3/2·s²)."""
        return self.mass / area(self.spacing)

    @property
    def contact_modulus(self) -> float:
        """E* = 4μ(λ + μ)/(λ + 2μ): E/(1 − ν²) of the plane-strain slice (Young's 2D modulus)."""
        return 4.0 * self.mu * (self.lam + self.mu) / (self.lam + 2.0 * self.mu)

    @property
    def poisson(self) -> float:
        """ν = λ/(2(λ + μ)), the plane-strain reading."""
        return self.lam / (2.0 * (self.lam + self.mu))

    @property
    def poisson_2d(self) -> float:
        """ν_2D = λ/(λ + 2μ), the 2D sheet's own ratio."""
        return self.lam / (self.lam + 2.0 * self.mu)

    @property
    def shear_speed(self) -> float:
        """c_s = √(μ/ρ)."""
        return math.sqrt(self.mu / self.density)

    @property
    def longitudinal_speed(self) -> float:
        """c_l = √((λ + 2μ)/ρ)."""
        return math.sqrt((self.lam + 2.0 * self.mu) / self.density)


def slabs() -> dict[str, ModelParams]:
    """The presets, those of one slab (slab, Eq. 2, bonds) named together ("paper, calibrated")."""
    out: dict[tuple, tuple[list[str], ModelParams]] = {}
    for name in PRESETS:
        p = preset(name)
        out.setdefault((p.slab, p.pair, p.bonds), ([], p))[0].append(name)
    return {", ".join(names): p for names, p in out.values()}


def area(spacing: float) -> float:
    """A0 = √3/2·s², the area per automaton of the triangular lattice."""
    return 0.5 * math.sqrt(3.0) * spacing**2


def _gaussian(r: np.ndarray, amp: float, w: float, cut: float | None) -> np.ndarray:
    """(U, U', U'') of amp·exp(−(r/w)²), shifted-force at ``cut`` (None: uncut), rows 0–2."""
    def terms(x: np.ndarray) -> np.ndarray:
        g = amp * np.exp(-(x / w) ** 2)
        return np.stack([g, -2.0 * x / w**2 * g, (4.0 * x**2 / w**4 - 2.0 / w**2) * g])
    out = terms(r)
    if cut is not None:
        uc, duc, _ = terms(np.asarray(cut, dtype=np.float64))
        shift = np.stack([uc + (r - cut) * duc, np.full_like(r, duc), np.zeros_like(r)])
        out = np.where(r < cut, out - shift, 0.0)
    return out


def reach(params: ModelParams) -> float:
    """The largest distance a slab term reaches (the attraction uncut: UNCUT_REACH·d)."""
    p = params.pair
    att = {"direct": p.attraction_cutoff, "pm": UNCUT_REACH * p.d, "off": 0.0}[p.attraction]
    return max(p.repulsion_cutoff, att)


def radial(params: ModelParams, r: np.ndarray, bonded: np.ndarray) -> np.ndarray:
    """(φ, φ', φ'') at distances ``r`` (rows 0–2): Eq. 2 plus the harmonic bond where ``bonded``."""
    if params.bonds.model != "harmonic":
        raise ValueError(f"bonds.model = {params.bonds.model!r}: only harmonic bonds have an "
                         f"elastic response (Eq. 5 with R0 = 1e-5 has no force at r ~ 1)")
    p, b = params.pair, params.bonds
    r = np.asarray(r, dtype=np.float64)
    out = _gaussian(r, p.C, p.c, p.repulsion_cutoff)
    if p.attraction != "off":
        out = out + _gaussian(r, -p.D, p.d, p.attraction_cutoff if p.attraction == "direct"
                              else None)
    bond = np.stack([0.5 * b.K0 * (r - b.a) ** 2, b.K0 * (r - b.a), np.full_like(r, b.K0)])
    return out + np.where(bonded, bond, 0.0)


def shells(spacing: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Lattice vectors R (shape [n, 2]) of the triangular lattice with 0 < |R| ≤ radius, and the
    mask of the first shell (the bonded neighbours)."""
    m = int(radius / spacing / (0.5 * math.sqrt(3.0))) + 2
    i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))
    R = spacing * np.stack([i.ravel() + 0.5 * j.ravel(), 0.5 * math.sqrt(3.0) * j.ravel()], 1)
    r = np.hypot(R[:, 0], R[:, 1])
    keep = (r > 0) & (r <= radius)
    return R[keep], np.abs(r[keep] - spacing) < FIRST_SHELL * spacing


def pressure(params: ModelParams, spacing: float) -> float:
    """The 2D pressure P = −(σ_xx + σ_yy)/2 = −1/(4A0)·Σ_j φ'(r_j)·r_j of the lattice."""
    R, first = shells(spacing, reach(params))
    r = np.hypot(R[:, 0], R[:, 1])
    return float(-np.sum(radial(params, r, first)[1] * r) / (4.0 * area(spacing)))


def equilibrium_spacing(params: ModelParams, lo: float = 0.5, hi: float = 3.0,
                        tol: float = 1e-13) -> float:
    """The spacing s0 in [lo, hi] where the lattice's pressure vanishes (bisection)."""
    p_lo, p_hi = pressure(params, lo), pressure(params, hi)
    if not p_lo > 0 > p_hi:
        raise ValueError(f"the pressure does not change sign from compressed to stretched over "
                         f"spacing [{lo:g}, {hi:g}]: P = {p_lo:.3g}, {p_hi:.3g}")
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pressure(params, mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def _from_tensor(c11: float, c12: float, c66: float, spacing: float, mass: float) -> Elastic:
    """λ = C12, μ = C66; the triangular lattice's isotropy (C11 = C12 + 2C66) is checked."""
    if not math.isclose(c11, c12 + 2.0 * c66, rel_tol=ISOTROPY):
        raise ValueError(f"not isotropic: C11 = {c11:.8g}, C12 + 2 C66 = {c12 + 2 * c66:.8g}")
    return Elastic(spacing=spacing, mass=mass, lam=c12, mu=c66)


def born(params: ModelParams, spacing: float) -> Elastic:
    """Method (a): the Born lattice sum C_abcd = 1/(2A0)·Σ_j (φ''/r² − φ'/r³)·R_a R_b R_c R_d."""
    R, first = shells(spacing, reach(params))
    r = np.hypot(R[:, 0], R[:, 1])
    _, d1, d2 = radial(params, r, first)
    w = (d2 / r**2 - d1 / r**3) / (2.0 * area(spacing))
    x, y = R[:, 0], R[:, 1]
    c11, c12 = float(np.sum(w * x**4)), float(np.sum(w * x**2 * y**2))
    return _from_tensor(c11, c12, c12, spacing, params.slab.mass)


def patch(params: ModelParams, spacing: float) -> tuple[np.ndarray, int, np.ndarray]:
    """A slab from ``lattice.triangular`` reaching past ``reach`` round its central automaton:
    positions, the central automaton's index, and its bonded neighbours from the bond table."""
    rows = 2 * int(reach(params) / (0.5 * math.sqrt(3.0) * spacing)) + 5
    slab = Slab(columns=rows, rows=rows, spacing=spacing, mass=params.slab.mass)
    lat = triangular(slab)
    middle = lat.positions.mean(axis=0)
    centre = int(np.argmin(np.hypot(*(lat.positions - middle).T)))
    row = lat.bonds[centre]
    return lat.positions, centre, row[row >= 0]


def site_energy(params: ModelParams, x: np.ndarray, centre: int, bonded: np.ndarray) -> float:
    """The energy per automaton of a uniform slab: ½·Σ_j φ(r_cj) round ``centre`` (each pair's
    energy shared by its two automata), the bonds ``bonded`` included."""
    d = np.delete(x, centre, axis=0) - x[centre]
    r = np.hypot(d[:, 0], d[:, 1])
    mask = np.isin(np.delete(np.arange(len(x)), centre), bonded)
    u = radial(params, r, mask)[0]
    return float(0.5 * np.sum(np.where(r <= reach(params), u, 0.0)))


def strained(params: ModelParams, spacing: float, strain: float = STRAIN) -> Elastic:
    """Method (b): C from the energy of a patch under homogeneous strains ε of ±``strain``:
    uniaxial (W = ½C11·ε²) and pure shear diag(ε, −ε) (W = (C11 − C12)·ε² = 2μ·ε²), and the
    simple shear ε_xy = ε (W = 2C66·ε²) for the isotropy check; W per area A0, second
    differences. Valid at zero pressure only (else the prestress adds its own terms)."""
    x, centre, bonded = patch(params, spacing)
    origin = x[centre]

    def w2(eps: np.ndarray) -> float:
        """Second difference of the energy per area along the strain ``eps``, over strain²."""
        e = [site_energy(params, origin + (x - origin) @ (np.eye(2) + k * eps).T, centre,
                         bonded) for k in (-1.0, 0.0, 1.0)]
        return (e[0] - 2.0 * e[1] + e[2]) / (strain**2 * area(spacing))

    c11 = w2(strain * np.array([[1.0, 0.0], [0.0, 0.0]]))
    pure = w2(strain * np.array([[1.0, 0.0], [0.0, -1.0]])) / 2.0  # C11 − C12
    c66 = w2(strain * np.array([[0.0, 1.0], [1.0, 0.0]])) / 4.0
    return _from_tensor(c11, c11 - pure, c66, spacing, params.slab.mass)


def central_springs(k: float, spacing: float, mass: float) -> Elastic:
    """The analytic central-spring triangular lattice (first neighbours, spring k at rest):
    λ = μ = √3·k/4, so E* = 2k/√3, ν_2D = 1/3, ν = 1/4."""
    return Elastic(spacing=spacing, mass=mass, lam=math.sqrt(3.0) * k / 4.0,
                   mu=math.sqrt(3.0) * k / 4.0)


def bulk_spacing(positions: np.ndarray, pairs: np.ndarray, inner: float = 0.5) -> float:
    """The median bond length of a slab's bulk: bonds (``pairs``, shape [n, 2]) with both ends in
    the middle ``inner`` fraction of its width and of its height."""
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    margin = 0.5 * (1.0 - inner) * (hi - lo)
    inside = np.all((positions > lo + margin) & (positions < hi - margin), axis=1)
    keep = inside[pairs[:, 0]] & inside[pairs[:, 1]]
    d = positions[pairs[keep, 0]] - positions[pairs[keep, 1]]
    return float(np.median(np.hypot(d[:, 0], d[:, 1])))


def phase_speeds(params: ModelParams, spacing: float, q: float) -> tuple[float, float]:
    """(c_l, c_s) = ω/q of the lattice's plane waves of wavenumber q along x: ω² the eigenvalues
    of the dynamical matrix (1/m)·Σ_j (1 − cos q·x_j)·[φ''·n n + φ'/r·(I − n n)] (diagonal along
    x by the lattice's mirror symmetry). q → 0 at zero pressure gives the Born speeds; where
    q·d ≳ 1 the Eq. 2 attraction no longer acts as a local modulus. NaN where ω² < 0."""
    R, first = shells(spacing, reach(params))
    r = np.hypot(R[:, 0], R[:, 1])
    _, d1, d2 = radial(params, r, first)
    nx2, ny2 = (R[:, 0] / r) ** 2, (R[:, 1] / r) ** 2
    w = 2.0 * np.sin(0.5 * q * R[:, 0]) ** 2 / params.slab.mass  # 1 − cos, without cancellation
    omega2 = [np.sum(w * (d2 * nx2 + d1 / r * ny2)), np.sum(w * (d2 * ny2 + d1 / r * nx2))]
    with np.errstate(invalid="ignore"):
        c = np.sqrt(omega2) / q
    return float(c[0]), float(c[1])


def viscosity(params: ModelParams, spacing: float) -> float:
    """D_v = η/(4m)·Σ_j exp(−(r_j/cv)²)·r_j²: a plane wave of wavenumber q loses velocity at the
    rate D_v·q² under the Eq. 9–10 dissipation (its long-wave limit, averaged over directions),
    so a wave of speed c is overdamped at wavelengths below π·D_v/c."""
    d = params.dissipation
    R, _ = shells(spacing, d.cutoff)
    r2 = np.sum(R * R, axis=1)
    w = np.where(r2 < d.cutoff**2, np.exp(-r2 / d.cv**2), 0.0)  # strictly inside, as Eq. 9's cut
    return float(d.eta / (4.0 * params.slab.mass) * np.sum(w * r2))


def arrival_time(times: np.ndarray, signal: np.ndarray) -> float:
    """The time of a recorded pulse's peak: the largest sample and a parabola through it and its
    neighbours (uniform ``times``; a peak at either end is refused)."""
    j = int(np.argmax(signal))
    if not 0 < j < len(signal) - 1:
        raise ValueError(f"the pulse peaks at the record's {'start' if j == 0 else 'end'}: "
                         f"record longer or from farther away")
    a, b, c = signal[j - 1:j + 2]
    return float(times[j] + 0.5 * (a - c) / (a - 2.0 * b + c) * (times[j + 1] - times[j]))


def front_speed(times: np.ndarray, radii: np.ndarray, signals: np.ndarray) -> float:
    """The speed of a pulse from its arrival at several distances from the source: the slope of
    distance against arrival time (least squares; ``signals`` shape [len(times), len(radii)]).
    Slopes, not r/t, so that the source's width and the 2D wave's lagging peak cancel."""
    arrivals = [arrival_time(times, signals[:, q]) for q in range(len(radii))]
    return float(np.polyfit(arrivals, radii, 1)[0])


WAVELENGTHS = (math.inf, 100.0, 30.0, 10.0)
"""The plane waves' wavelengths of docs/mechanics.md's dispersion table."""


def wave_speeds(params: ModelParams, spacing: float, wavelength: float) -> tuple[float, float]:
    """``phase_speeds`` of plane waves of ``wavelength`` (inf: the long-wave limit, q = 1e-5)."""
    return phase_speeds(params, spacing,
                        1e-5 if math.isinf(wavelength) else 2 * math.pi / wavelength)
