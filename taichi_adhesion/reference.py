"""Plain-NumPy reference implementation of every force and energy term of the model.

This module is the test oracle for the fast Taichi kernels. It is deliberately simple: every
term is evaluated over *all* pairs with an (N, N) distance matrix (O(N²), fine for N up to a few
thousand), and every force is the analytic derivative ``-dU/dx_i`` written out by hand.

Conventions (``p`` is a :class:`~taichi_adhesion.params.ModelParams`):

- ``x``, ``v``: ndarray(shape=[N, 2], float64) positions and velocities of the automata.
- ``bonds``: ndarray(shape=[N, 6], int32) neighbour table from :func:`lattice.triangular`
  (−1 pads, each bond listed in both rows); every bond is used once.
- ``ball``: ndarray(shape=[2]) the ball centre.
- ``attached``: ndarray(shape=[N], bool); ``anchor``: ndarray(shape=[N, 2]) the anchor offset
  relative to the ball centre (only read where ``attached``).
- An automaton is *glued* when ``attached`` and ``p.adhesion.rule == "glue"``; glued automata
  feel no ball terms (they move rigidly with the ball), nor do tethered ones whose bond
  replaces Eqs. 6–7 (``p.adhesion.contact == "replaced"``).
- Pair energies count every pair once. Forces are returned for every automaton, fixed or not.
"""
from __future__ import annotations

from typing import Callable, Iterable

import numpy as np

from .params import ModelParams

TERMS = ("repulsion", "attraction", "plate", "bonds", "ball_repulsion", "ball_adhesion",
         "tether", "dissipation")
"""Every force term of the model."""

SLAB_TERMS = ("repulsion", "attraction", "plate", "bonds", "dissipation")
"""Forces the slab (and the plate) exert on an automaton."""

BALL_TERMS = ("ball_repulsion", "ball_adhesion", "tether")
"""Forces the ball exerts on an automaton."""


# --------------------------------------------------------------------------------------------
# Geometry helpers
# --------------------------------------------------------------------------------------------

def _pairs(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All-pairs geometry: ``dx[i, j] = x_i - x_j``, ``r[i, j] = |dx|`` and the i ≠ j mask."""
    dx = x[:, None, :] - x[None, :, :]
    r = np.sqrt(np.sum(dx * dx, axis=-1))
    off_diagonal = ~np.eye(len(x), dtype=bool)
    return dx, r, off_diagonal


def bond_pairs(bonds: np.ndarray) -> np.ndarray:
    """Each bond of the table once, as ndarray(shape=[n_bonds, 2]) with i < j."""
    bonds = np.asarray(bonds)
    i = np.repeat(np.arange(len(bonds)), bonds.shape[1])
    j = bonds.ravel().astype(np.int64)
    keep = j >= 0
    i, j = i[keep], j[keep]
    pairs = np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    return np.unique(pairs, axis=0).reshape(-1, 2)


def glued(params: ModelParams, attached: np.ndarray) -> np.ndarray:
    """Automata that move rigidly with the ball: attached under the ``"glue"`` rule."""
    attached = np.asarray(attached, dtype=bool)
    if params.adhesion.rule == "glue":
        return attached.copy()
    return np.zeros_like(attached)


def _ball_geometry(params: ModelParams, x: np.ndarray, ball: np.ndarray,
                   attached: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Surface distance ``s = |x_i - ball| - R``, the outward unit normal, and the mask of
    automata that feel the ball terms (not glued, no bond standing in for them, ``s < cutoff``)."""
    d = x - np.asarray(ball, dtype=np.float64)[None, :]
    dist = np.sqrt(np.sum(d * d, axis=1))
    s = dist - params.ball.R
    bonded = np.asarray(attached, dtype=bool) & (params.adhesion.rule == "tether"
                                                  and params.adhesion.contact == "replaced")
    active = (~glued(params, attached)) & ~bonded & (s < params.ball.cutoff)
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = np.where(dist[:, None] > 0, d / dist[:, None], 0.0)
    return s, normal, active


# --------------------------------------------------------------------------------------------
# Eq. 2: U(r) = A exp(-(r/w)²) with A = C, w = c (repulsion) or A = -D, w = d (attraction),
# shifted-force at the cutoff rc: U_sf = U(r) - U(rc) - (r - rc) U'(rc) for r < rc, else 0.
# --------------------------------------------------------------------------------------------

def _gaussian_sf(r: np.ndarray, A: float, w: float, rc: float) -> tuple[np.ndarray, np.ndarray]:
    """Shifted-force Gaussian: (U_sf(r), -dU_sf/dr) for r < rc, zero beyond."""
    u = A * np.exp(-(r / w) ** 2)
    du = -2.0 * A * r / w**2 * np.exp(-(r / w) ** 2)
    u_c = A * np.exp(-(rc / w) ** 2)
    du_c = -2.0 * A * rc / w**2 * np.exp(-(rc / w) ** 2)
    inside = r < rc
    return (np.where(inside, u - u_c - (r - rc) * du_c, 0.0),
            np.where(inside, -(du - du_c), 0.0))


def _pair_energy(x, A, w, rc) -> float:
    _, r, off = _pairs(x)
    u, _ = _gaussian_sf(r, A, w, rc)
    return float(0.5 * np.sum(np.where(off, u, 0.0)))


def _pair_forces(x, A, w, rc) -> np.ndarray:
    """f_i = Σ_j (-dU_sf/dr)(r_ij) (x_i - x_j)/r_ij."""
    dx, r, off = _pairs(x)
    _, f = _gaussian_sf(r, A, w, rc)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(off & (r > 0), f / r, 0.0)
    return np.sum(scale[:, :, None] * dx, axis=1)


def _repulsion_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Eq. 2 repulsive Gaussian C exp(-(r/c)²), shifted-force at ``pair.repulsion_cutoff``."""
    return _pair_energy(x, p.pair.C, p.pair.c, p.pair.repulsion_cutoff)


def _repulsion_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    return _pair_forces(x, p.pair.C, p.pair.c, p.pair.repulsion_cutoff)


def _attraction_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Eq. 2 attractive Gaussian -D exp(-(r/d)²), shifted-force at ``pair.attraction_cutoff``."""
    if p.pair.attraction == "off":
        return 0.0
    return _pair_energy(x, -p.pair.D, p.pair.d, p.pair.attraction_cutoff)


def _attraction_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    if p.pair.attraction == "off":
        return np.zeros_like(x, dtype=np.float64)
    return _pair_forces(x, -p.pair.D, p.pair.d, p.pair.attraction_cutoff)


# --------------------------------------------------------------------------------------------
# Eq. 4: plate U = C exp(-y/c) on every automaton
# --------------------------------------------------------------------------------------------

def _plate_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Eq. 4: Σ_i C exp(-y_i/c)."""
    return float(np.sum(p.plate.C * np.exp(-x[:, 1] / p.plate.c)))


def _plate_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    """-dU/dy_i of Eq. 4: f_i = (0, C/c exp(-y_i/c)), pushing up off the plate."""
    f = np.zeros_like(x, dtype=np.float64)
    f[:, 1] = p.plate.C / p.plate.c * np.exp(-x[:, 1] / p.plate.c)
    return f


# --------------------------------------------------------------------------------------------
# Bonds: harmonic U = K0/2 (r - a)², or Eq. 5 U = K0 [1 - (r/a)²] exp(-(r/R0)²)
# --------------------------------------------------------------------------------------------

def _bond_geometry(bonds: np.ndarray, x: np.ndarray):
    pairs = bond_pairs(bonds)
    i, j = pairs[:, 0], pairs[:, 1]
    dx = x[i] - x[j]
    r = np.sqrt(np.sum(dx * dx, axis=1))
    return i, j, dx, r


def _bonds_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Bond energy, each bond once: harmonic, or Eq. 5 taken literally."""
    K0, a, R0 = p.bonds.K0, p.bonds.a, p.bonds.R0
    _, _, _, r = _bond_geometry(bonds, x)
    if p.bonds.model == "harmonic":
        u = 0.5 * K0 * (r - a) ** 2
    elif p.bonds.model == "eq5":
        u = K0 * (1.0 - (r / a) ** 2) * np.exp(-(r / R0) ** 2)
    else:  # pragma: no cover - params.py validates the choice
        raise ValueError(f"unknown bond model {p.bonds.model!r}")
    return float(np.sum(u))


def _bonds_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    """-dU/dx_i of the bond energy, f_i = -(dU/dr) (x_i - x_j)/r, and the opposite on j.

    harmonic: dU/dr = K0 (r - a).
    Eq. 5:    dU/dr = -2 K0 r exp(-(r/R0)²) [1/a² + (1 - (r/a)²)/R0²].
    """
    K0, a, R0 = p.bonds.K0, p.bonds.a, p.bonds.R0
    i, j, dx, r = _bond_geometry(bonds, x)
    if p.bonds.model == "harmonic":
        # f_ij = -K0 (r - a)/r · dx  (r > 0 for any sane configuration)
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(r > 0, -K0 * (r - a) / r, 0.0)
    elif p.bonds.model == "eq5":
        # f_ij = -(dU/dr)/r · dx = 2 K0 exp(-(r/R0)²) [1/a² + (1 - (r/a)²)/R0²] · dx
        w = 2.0 * K0 * np.exp(-(r / R0) ** 2) * (1.0 / a**2 + (1.0 - (r / a) ** 2) / R0**2)
    else:  # pragma: no cover - params.py validates the choice
        raise ValueError(f"unknown bond model {p.bonds.model!r}")
    f_ij = w[:, None] * dx
    f = np.zeros_like(x, dtype=np.float64)
    np.add.at(f, i, f_ij)
    np.add.at(f, j, -f_ij)
    return f


# --------------------------------------------------------------------------------------------
# Eqs. 6-7: ball terms U(s), s = |x - ball| - R, shifted-force at s = cut:
# U_sf = U(s) - U(cut) - (s - cut) U'(cut) for s < cut, on non-glued automata.
# --------------------------------------------------------------------------------------------

def _ball_sf(p: ModelParams, x, ball, attached, U, dU) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U_sf, -dU_sf/ds, outward normal) per automaton for a ball potential U(s) with derivative dU."""
    cut = p.ball.cutoff
    s, n, active = _ball_geometry(p, x, ball, attached)
    u = U(s) - U(cut) - (s - cut) * dU(cut)
    f = -(dU(s) - dU(cut))
    return np.where(active, u, 0.0), np.where(active, f, 0.0), n


def _eq6(p: ModelParams):
    U0, Rr = p.ball.U0rep, p.ball.Rrep
    return (lambda s: U0 * np.exp(-s / Rr)), (lambda s: -U0 / Rr * np.exp(-s / Rr))


def _eq7(p: ModelParams):
    U0, Ra = p.ball.U0adh, p.ball.Radh
    return ((lambda s: U0 * np.exp(-(s / Ra) ** 2)),
            (lambda s: -2.0 * U0 * s / Ra**2 * np.exp(-(s / Ra) ** 2)))


def _ball_repulsion_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Eq. 6: U0rep exp(-s/Rrep), shifted-force at ``ball.cutoff``."""
    u, _, _ = _ball_sf(p, x, ball, attached, *_eq6(p))
    return float(np.sum(u))


def _ball_repulsion_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    _, f, n = _ball_sf(p, x, ball, attached, *_eq6(p))
    return f[:, None] * n


def _ball_adhesion_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Eq. 7: U0adh exp(-(s/Radh)²) (U0adh < 0), shifted-force at ``ball.cutoff``."""
    u, _, _ = _ball_sf(p, x, ball, attached, *_eq7(p))
    return float(np.sum(u))


def _ball_adhesion_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    _, f, n = _ball_sf(p, x, ball, attached, *_eq7(p))
    return f[:, None] * n


# --------------------------------------------------------------------------------------------
# Tether (adhesion rule "tether", Eqs. 11-12 reading): U = k/2 |x_i - (ball + anchor_i)|²
# --------------------------------------------------------------------------------------------

def _tether_stretch(p: ModelParams, x, ball, attached, anchor) -> tuple[np.ndarray, np.ndarray]:
    """``x_i - (ball + anchor_i)`` (zero where not tethered) and the tethered mask."""
    on = np.asarray(attached, dtype=bool) & (p.adhesion.rule == "tether")
    target = np.asarray(ball, dtype=np.float64)[None, :] + np.asarray(anchor, dtype=np.float64)
    stretch = np.where(on[:, None], x - np.where(on[:, None], target, 0.0), 0.0)
    return stretch, on


def _tether_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Σ_{attached} k/2 |x_i - (ball + anchor_i)|² under the ``"tether"`` rule, else 0."""
    stretch, _ = _tether_stretch(p, x, ball, attached, anchor)
    return float(0.5 * p.adhesion.k * np.sum(stretch * stretch))


def _tether_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    """-dU/dx_i of the tether: f_i = -k (x_i - (ball + anchor_i))."""
    stretch, _ = _tether_stretch(p, x, ball, attached, anchor)
    return -p.adhesion.k * stretch


# --------------------------------------------------------------------------------------------
# Eqs. 9-10: dissipation f_i = -eta Σ_{j≠i, r<cut} (v_i - v_j) exp(-(r_ij/cv)²)
# --------------------------------------------------------------------------------------------

def _dissipation_energy(p: ModelParams, bonds, x, ball, attached, anchor) -> float:
    """Dissipation is not conservative: no energy."""
    return 0.0


def _dissipation_forces(p: ModelParams, bonds, x, v, ball, attached, anchor) -> np.ndarray:
    """Eqs. 9-10: f_i = -eta Σ_j w_ij (v_i - v_j), w_ij = exp(-(r_ij/cv)²) for r_ij < cutoff."""
    eta, cv, cut = p.dissipation.eta, p.dissipation.cv, p.dissipation.cutoff
    _, r, off = _pairs(x)
    w = np.where(off & (r < cut), np.exp(-(r / cv) ** 2), 0.0)
    dv = v[:, None, :] - v[None, :, :]
    return -eta * np.sum(w[:, :, None] * dv, axis=1)


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------

_ENERGY: dict[str, Callable[..., float]] = {
    "repulsion": _repulsion_energy,
    "attraction": _attraction_energy,
    "plate": _plate_energy,
    "bonds": _bonds_energy,
    "ball_repulsion": _ball_repulsion_energy,
    "ball_adhesion": _ball_adhesion_energy,
    "tether": _tether_energy,
    "dissipation": _dissipation_energy,
}

_FORCES: dict[str, Callable[..., np.ndarray]] = {
    "repulsion": _repulsion_forces,
    "attraction": _attraction_forces,
    "plate": _plate_forces,
    "bonds": _bonds_forces,
    "ball_repulsion": _ball_repulsion_forces,
    "ball_adhesion": _ball_adhesion_forces,
    "tether": _tether_forces,
    "dissipation": _dissipation_forces,
}


def _check_term(term: str) -> None:
    if term not in TERMS:
        raise ValueError(f"unknown term {term!r}: allowed terms are {', '.join(TERMS)}")


def _as_arrays(x, ball, attached, anchor, v=None):
    x = np.asarray(x, dtype=np.float64)
    ball = np.asarray(ball, dtype=np.float64).reshape(2)
    attached = np.asarray(attached, dtype=bool).reshape(len(x))
    anchor = np.asarray(anchor, dtype=np.float64).reshape(len(x), 2)
    if v is None:
        return x, ball, attached, anchor
    return x, np.asarray(v, dtype=np.float64).reshape(len(x), 2), ball, attached, anchor


def term_forces(params: ModelParams, bonds: np.ndarray, x: np.ndarray, v: np.ndarray,
                ball: np.ndarray, attached: np.ndarray, anchor: np.ndarray,
                term: str) -> np.ndarray:
    """Force ON each automaton from one term, ndarray(shape=[N, 2]) = -dU_term/dx_i
    (for ``"dissipation"``, Eqs. 9-10 directly)."""
    _check_term(term)
    x, v, ball, attached, anchor = _as_arrays(x, ball, attached, anchor, v)
    return _FORCES[term](params, np.asarray(bonds), x, v, ball, attached, anchor)


def term_energy(params: ModelParams, bonds: np.ndarray, x: np.ndarray, ball: np.ndarray,
                attached: np.ndarray, anchor: np.ndarray, term: str) -> float:
    """Energy of one term (pairs counted once); 0.0 for ``"dissipation"``."""
    _check_term(term)
    x, ball, attached, anchor = _as_arrays(x, ball, attached, anchor)
    return _ENERGY[term](params, np.asarray(bonds), x, ball, attached, anchor)


def forces(params: ModelParams, bonds: np.ndarray, x: np.ndarray, v: np.ndarray,
           ball: np.ndarray, attached: np.ndarray, anchor: np.ndarray,
           terms: Iterable[str] = TERMS) -> np.ndarray:
    """Sum of :func:`term_forces` over ``terms``, ndarray(shape=[N, 2])."""
    terms = tuple(terms)
    for t in terms:
        _check_term(t)
    total = np.zeros((len(x), 2), dtype=np.float64)
    for t in terms:
        total += term_forces(params, bonds, x, v, ball, attached, anchor, t)
    return total


def energy(params: ModelParams, bonds: np.ndarray, x: np.ndarray, ball: np.ndarray,
           attached: np.ndarray, anchor: np.ndarray, terms: Iterable[str] = TERMS) -> float:
    """Sum of :func:`term_energy` over ``terms``."""
    terms = tuple(terms)
    for t in terms:
        _check_term(t)
    return float(sum(term_energy(params, bonds, x, ball, attached, anchor, t) for t in terms))


def ball_force(params: ModelParams, bonds: np.ndarray, x: np.ndarray, v: np.ndarray,
               ball: np.ndarray, attached: np.ndarray, anchor: np.ndarray) -> np.ndarray:
    """Total force ON the ball, ndarray(shape=[2]).

    - Non-glued automata: minus the sum of their ball-term forces (Eqs. 6, 7 and the tether),
      by Newton's third law (each term depends on x_i - ball only).
    - Glued automata (rule ``"glue"`` and attached): plus the sum of the slab forces on them
      (:data:`SLAB_TERMS`), since they move rigidly with the ball.
    """
    x, v, ball, attached, anchor = _as_arrays(x, ball, attached, anchor, v)
    g = glued(params, attached)
    on_ball = -forces(params, bonds, x, v, ball, attached, anchor, BALL_TERMS)[~g].sum(axis=0)
    if g.any():
        on_ball = on_ball + forces(params, bonds, x, v, ball, attached, anchor,
                                   SLAB_TERMS)[g].sum(axis=0)
    return np.asarray(on_ball, dtype=np.float64).reshape(2)
