"""Frictionless indentation of an elastic layer by a rigid cylinder, the continuum references of
issue 22 item 2 (plane strain; the 2D sheet's equations are those of plane strain with its
Lamé constants λ, μ, analysis/mechanics.py).

- ``hertz_load`` / ``hertz_half_width``: the half-space, P = πE*a²/(4R) per unit length (exact
  for a ≪ h);
- ``Layer``: the finite layer (thickness h, width W, bottom bonded to a rigid base, top and
  sides traction-free) by finite elements (scikit-fem, linear triangles on a mesh graded towards
  the contact). Its surface compliance over the contact window is condensed to an influence
  matrix G (one sparse factorisation, one solve per surface node), and the contact of a rigid
  circle at depth δ is the quadratic programme min ½pᵀGp − gᵀp over nodal forces p ≥ 0, g the
  circle's penetration of each node (frictionless, Signorini): with G = LLᵀ it is the
  non-negative least-squares problem ‖Lᵀp − L⁻¹g‖ (scipy.optimize.nnls).
- ``half_width``: a = 2√⟨x²⟩ of a force profile, exact for Hertz's √(a² − x²) pressure; applied
  alike to the model's Eq. 6 forces and to the layer's nodal forces.
- ``load_at``, ``fit_modulus``: a model's loads read against a layer's curve (at its
  half-widths; as the layer's at a scaled modulus and a shifted surface).

scikit-fem comes with the ``mechanics`` extra; only ``Layer`` needs it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def hertz_load(a, R: float, contact_modulus: float):
    """P = πE*a²/(4R): load per unit length of a rigid cylinder on an elastic half-space."""
    return math.pi * contact_modulus * np.asarray(a, dtype=float) ** 2 / (4.0 * R)


def hertz_half_width(P, R: float, contact_modulus: float):
    """a = √(4RP/(πE*)), the inverse of ``hertz_load``."""
    return np.sqrt(4.0 * R * np.asarray(P, dtype=float) / (math.pi * contact_modulus))


def half_width(x, force, centre: float = 0.0) -> float:
    """a = 2√⟨(x − centre)²⟩ weighted by the normal forces ``force`` (≥ 0); for the Hertz
    pressure p ∝ √(a² − x²), ⟨x²⟩ = a²/4, so this is its half-width. 0 where no force acts."""
    w = np.clip(np.asarray(force, dtype=float), 0.0, None)
    total = w.sum()
    if total <= 0:
        return 0.0
    return 2.0 * math.sqrt(float(np.sum(w * (np.asarray(x, dtype=float) - centre) ** 2)) / total)


def graded(length: float, fine: float, zone: float, growth: float = 1.15) -> np.ndarray:
    """Coordinates 0 … ``length``: spacing ``fine`` on [0, zone], then growing by ``growth``
    per cell to the end (the last cell stretched to land on ``length``)."""
    if not (0 < fine <= zone <= length):
        raise ValueError(f"graded: need 0 < fine ({fine}) <= zone ({zone}) <= length ({length})")
    pts = list(np.arange(0.0, zone + 0.5 * fine, fine))
    step = fine
    while pts[-1] < length:
        step *= growth
        pts.append(pts[-1] + step)
    if len(pts) > 2 and length - pts[-2] < 0.5 * step:
        pts.pop(-2)
    pts[-1] = length
    return np.asarray(pts)


@dataclass(frozen=True)
class Contact:
    """One contact state: depth δ of the circle's bottom below the undeformed surface, load P
    per unit length, half-width a (``half_width`` of the nodal forces), the contact's extent
    (the outermost loaded node) and the nodal forces at the window's nodes ``x``."""

    depth: float
    load: float
    half_width: float
    extent: float
    x: np.ndarray = field(repr=False)
    forces: np.ndarray = field(repr=False)


class Layer:
    """A plane-strain layer of thickness h and width W bonded to a rigid base, its top free but
    for a rigid circle of radius R pressed at x = 0 (the middle). lam, mu: the Lamé constants
    (the 2D sheet's). The mesh: spacing ``fine`` over |x| ≤ ``window`` and the top ``fine_depth``,
    growing by 15 % per cell beyond. The influence matrix covers the top nodes with |x| ≤ window:
    a contact reaching the window's edge raises."""

    def __init__(self, lam: float, mu: float, h: float, width: float, R: float,
                 window: float, fine: float = 0.25, fine_depth: float | None = None) -> None:
        if not (lam > -mu and mu > 0):
            raise ValueError(f"Layer: lam = {lam}, mu = {mu} is not a stable solid (need mu > 0, "
                             f"lam + mu > 0)")
        if not (0 < window < width / 2):
            raise ValueError(f"Layer: window = {window} must lie in (0, width/2 = {width / 2})")
        from scipy.linalg import cholesky
        from scipy.sparse.linalg import splu
        from skfem import Basis, ElementTriP1, ElementVector, MeshTri, asm
        from skfem.models.elasticity import linear_elasticity

        self.lam, self.mu, self.h, self.width, self.R, self.window = lam, mu, h, width, R, window
        half = graded(width / 2, fine, window)
        xs = np.concatenate([-half[:0:-1], half])
        ys = h - graded(h, fine, min(h, fine_depth if fine_depth is not None else window))[::-1]
        mesh = MeshTri.init_tensor(xs, ys)
        basis = Basis(mesh, ElementVector(ElementTriP1()))
        K = asm(linear_elasticity(lam, mu), basis).tocsr()
        px, py = mesh.p
        ux, uy = basis.nodal_dofs  # the x and y degrees of freedom of each node
        base = np.isclose(py, 0.0)
        fixed = np.concatenate([ux[base], uy[base]])
        free = np.setdiff1d(np.arange(basis.N), fixed)
        top = np.flatnonzero(np.isclose(py, h) & (np.abs(px) <= window + 1e-9))
        top = top[np.argsort(px[top])]
        self.nodes = len(mesh.p[0])
        self.x = px[top]
        where = np.searchsorted(free, uy[top])
        lu = splu(K[free][:, free].tocsc())
        rhs = np.zeros((len(free), len(top)))
        rhs[where, np.arange(len(top))] = -1.0  # a unit downward force on each window node
        G = -lu.solve(rhs)[where]  # the downward displacement of node i under force j
        self.G = 0.5 * (G + G.T)
        self._L = cholesky(self.G, lower=True)

    def penetration(self, depth: float) -> np.ndarray:
        """g: how far the circle, its bottom δ below the undeformed surface, overlaps each node."""
        return depth - (self.R - np.sqrt(np.clip(self.R**2 - self.x**2, 0.0, None)))

    def contact(self, depth: float) -> Contact:
        """The frictionless contact at depth δ (nodal forces ≥ 0 where the gap closes)."""
        from scipy.linalg import solve_triangular
        from scipy.optimize import nnls

        g = self.penetration(depth)
        p, _ = nnls(self._L.T, solve_triangular(self._L, g, lower=True), maxiter=50 * len(g))
        loaded = np.flatnonzero(p > 1e-12 * max(p.max(), 1e-300))
        if loaded.size and (loaded[0] == 0 or loaded[-1] == len(p) - 1):
            raise ValueError(f"Layer.contact: at depth {depth} the contact reaches the window's "
                             f"edge |x| = {self.window}; build the Layer with a wider window")
        extent = float(np.abs(self.x[loaded]).max()) if loaded.size else 0.0
        return Contact(depth=depth, load=float(p.sum()), half_width=half_width(self.x, p),
                       extent=extent, x=self.x, forces=p)

    def curve(self, depths) -> list[Contact]:
        """``contact`` at each depth."""
        return [self.contact(float(d)) for d in depths]


def load_at(contacts: list[Contact], a) -> np.ndarray:
    """The layer's load at half-width(s) ``a``, interpolated in log P against log a between the
    contacts of a ``curve`` (NaN outside its range)."""
    aa = np.array([c.half_width for c in contacts if c.load > 0])
    PP = np.array([c.load for c in contacts if c.load > 0])
    order = np.argsort(aa)
    return np.exp(np.interp(np.log(np.asarray(a, dtype=float)), np.log(aa[order]),
                            np.log(PP[order]), left=np.nan, right=np.nan))


def fit_modulus(fe: list[Contact], depth: np.ndarray, load: np.ndarray):
    """The model's loads as the layer's at a scaled modulus and a shifted surface:
    P(δ) = c·P_layer(δ + δ0), fitted by least squares on log P (scipy). The layer's loads scale
    with E* (λ = μ), so c·E* is the contact modulus the model's depth response implies, and δ0
    where its surface sits (> 0: above the top row's centres). Returns (c, δ0, RMS of the
    relative residuals)."""
    from scipy.optimize import least_squares

    fd = np.array([c.depth for c in fe])
    fP = np.array([c.load for c in fe])

    def residual(v):
        return np.log(v[0] * np.interp(depth + v[1], fd, fP)) - np.log(load)

    fit = least_squares(residual, x0=(1.0, 0.0), bounds=((1e-3, -fd[0] - depth.min() + 1e-9),
                                                         (1e3, fd[-1] - depth.max())))
    return float(fit.x[0]), float(fit.x[1]), float(np.sqrt(np.mean(fit.fun**2)))
