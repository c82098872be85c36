"""Particle–mesh evaluation of the long-range attraction of Eq. 2, −D·Σ exp(−r²/d²).

1. Deposit the automata on a grid of spacing h with cubic B-spline weights W (order p = 4).
2. Convolve with the separable kernel K(x, y) = k(x)·k(y) (and its x- and y-derivatives) by
   1-D passes along x then y.
3. Interpolate back to each automaton with the same weights W.

Deposit and interpolation each smooth by the B-spline, whose spectrum is sinc^p(kh/2); the 1-D
kernel is therefore corrected once, in Fourier space, to k̂(κ) = ĝ(κ)/sinc^{2p}(κh/2) with
ĝ the transform of exp(−x²/d²) (band-limited to |κ| ≤ π/h, where ĝ is ~e^{−π²d²/4h²}).
Forces use the analytic derivative kernel k′(x) = d/dx k(x): the kernel is odd, so the self-force
of an automaton and the sum of all forces vanish exactly. The grid is zero outside the slab
(no periodic wrap-around). An ensemble (state.py) has one grid per member, indexed first.
Tested against the uncut direct sum (tests/test_pm.py).
"""
import functools
import math

import numpy as np
import taichi as ti

from .arena import Arena
from .state import State

ORDER = 4  # cubic B-spline
KERNEL_TOLERANCE = 1e-13  # taps below this fraction of the peak are dropped


@functools.lru_cache(maxsize=64)
def corrected_kernels(d: float, h: float, order: int = ORDER, samples: int = 4096):
    """1-D taps (k, k′) at offsets m·h, m = −M…M, of the corrected Gaussian kernel.

    Returns (offsets, k, k_prime) as float64 arrays of length 2M + 1 (cached: not to be
    modified).
    """
    kappa = np.linspace(0.0, math.pi / h, samples)
    g_hat = math.sqrt(math.pi) * d * np.exp(-(kappa * d) ** 2 / 4.0)
    spectrum = g_hat / np.sinc(kappa * h / (2.0 * math.pi)) ** (2 * order)
    weights = np.full(samples, kappa[1] - kappa[0])
    weights[[0, -1]] *= 0.5
    m_max = int(math.ceil(8.0 * d / h))
    x = np.arange(-m_max, m_max + 1) * h
    k = (np.cos(np.outer(x, kappa)) * spectrum * weights).sum(axis=1) / math.pi
    kp = -(np.sin(np.outer(x, kappa)) * (kappa * spectrum) * weights).sum(axis=1) / math.pi
    keep = np.abs(k) > KERNEL_TOLERANCE * np.abs(k).max()
    m = int(np.abs(np.arange(-m_max, m_max + 1)[keep]).max())
    sl = slice(m_max - m, m_max + m + 1)
    return x[sl], k[sl], kp[sl]


@ti.func
def bspline_weights(t):
    """Cubic B-spline weights of the 4 nodes base..base+3 for fractional offset t ∈ [0, 1)."""
    s = 1.0 - t
    return ti.Vector([s * s * s / 6.0,
                      (3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0,
                      (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0,
                      t * t * t / 6.0])


@ti.data_oriented
class ParticleMesh:
    """Grid fields and kernels for the attraction; covers the rectangle [lo, hi] of the cell
    grid (automata outside it are already an error there). The grid's spacing h and the
    kernel's half-width ``taps`` (in nodes) are compiled in; the kernel's taps, which depend on
    the attraction's width d, are written by ``configure``."""

    def __init__(self, state: State, lo: np.ndarray, hi: np.ndarray, h: float, taps: int,
                 real, deterministic: bool, arena: Arena) -> None:
        self.state = state
        self.h = float(h)
        pad = 3
        self.ox = float(lo[0] - pad * h)
        self.oy = float(lo[1] - pad * h)
        self.gx = int(math.ceil((hi[0] - lo[0]) / h)) + 2 * pad + 1
        self.gy = int(math.ceil((hi[1] - lo[1]) / h)) + 2 * pad + 1
        self.m = int(taps)
        self.k = arena.field(real, 2 * self.m + 1, scratch=True)   # written by configure
        self.kp = arena.field(real, 2 * self.m + 1, scratch=True)
        self.members, self.per = state.members, state.per
        shape = (state.members, self.gx, self.gy)
        self.rho = arena.field(real, shape, scratch=True)
        self.cx_k = arena.field(real, shape, scratch=True)   # rho convolved along x with k
        self.cx_kp = arena.field(real, shape, scratch=True)  # rho convolved along x with k'
        self.phi_x = arena.field(real, shape, scratch=True)  # (k' ⊗ k) * rho
        self.phi_y = arena.field(real, shape, scratch=True)  # (k ⊗ k') * rho
        self.phi = arena.field(real, shape, scratch=True)    # (k ⊗ k) * rho, for the energy
        self.deterministic = deterministic
        # [x0, x1, y0, y1]: the nodes the last deposit touched (inclusive), per member, and
        # their union; all of them at first. Each member's passes run over its own box, so that
        # its sums are those of its run alone.
        whole = np.array([0, self.gx - 1, 0, self.gy - 1], dtype=np.int32)
        self.box = arena.field(ti.i32, (state.members, 4), init=np.tile(whole, (state.members, 1)))
        self.union = arena.field(ti.i32, 4, init=whole)

    def configure(self, d: float) -> None:
        """The kernel's taps for the attraction's width d (its half-width must be ``taps``)."""
        _, k, kp = corrected_kernels(float(d), self.h)
        if len(k) != 2 * self.m + 1:
            raise ValueError(f"Pair.d = {d!r} needs a particle-mesh kernel of {len(k)} taps; "
                             f"this engine was built for {2 * self.m + 1}")
        self.k.from_numpy(k.astype(self.state.np_dtype))
        self.kp.from_numpy(kp.astype(self.state.np_dtype))

    @ti.func
    def stencil(self, p):
        """Base node indices and the x, y weight vectors of position p."""
        ux = (p[0] - self.ox) / self.h
        uy = (p[1] - self.oy) / self.h
        fx = ti.floor(ux)
        fy = ti.floor(uy)
        bx = ti.cast(fx, ti.i32) - 1
        by = ti.cast(fy, ti.i32) - 1
        return bx, by, bspline_weights(ux - fx), bspline_weights(uy - fy)

    @ti.kernel
    def deposit(self):
        """Density of the automata on the nodes; records the box of nodes each member touched."""
        # Clear the boxes the previous deposit used (nodes outside them are zero already).
        u = ti.static(self.union)
        ti.loop_config(serialize=ti.static(self.deterministic))
        for m, ix, iy in ti.ndrange(self.members, (u[0], u[1] + 1), (u[2], u[3] + 1)):
            self.rho[m, ix, iy] = 0.0
        # Serial per member on the CPU (members in parallel, each on its own grid and box): a
        # fixed summation order (bitwise reproducible) and no atomics (plain read-modify-writes;
        # an inner loop of a parallel one would otherwise get atomic adds); for a few 10^4
        # automata it is also cheaper than a parallel launch. Elsewhere: all automata in
        # parallel, with atomics.
        if ti.static(self.deterministic):
            for m in range(self.members):
                x0, x1, y0, y1 = self.gx, -1, self.gy, -1
                for i in range(m * self.per, (m + 1) * self.per):
                    bx, by = self.spread(i, m)
                    x0, x1 = ti.min(x0, bx), ti.max(x1, bx + 3)
                    y0, y1 = ti.min(y0, by), ti.max(y1, by + 3)
                self.box[m, 0], self.box[m, 1], self.box[m, 2], self.box[m, 3] = x0, x1, y0, y1
        else:
            ti.loop_config(serialize=True)
            for m in range(self.members):
                self.box[m, 0], self.box[m, 1] = self.gx, -1
                self.box[m, 2], self.box[m, 3] = self.gy, -1
            for i in range(self.state.n):
                m = self.state.member(i)
                bx, by = self.spread(i, m)
                ti.atomic_min(self.box[m, 0], bx)
                ti.atomic_max(self.box[m, 1], bx + 3)
                ti.atomic_min(self.box[m, 2], by)
                ti.atomic_max(self.box[m, 3], by + 3)
        ti.loop_config(serialize=True)
        for _ in range(1):
            u[0], u[1], u[2], u[3] = self.gx, -1, self.gy, -1
            for m in range(self.members):
                u[0] = ti.min(u[0], self.box[m, 0])
                u[1] = ti.max(u[1], self.box[m, 1])
                u[2] = ti.min(u[2], self.box[m, 2])
                u[3] = ti.max(u[3], self.box[m, 3])

    @ti.func
    def spread(self, i, m):
        """Add automaton i's B-spline weights to member m's density; returns its base node."""
        bx, by, wx, wy = self.stencil(self.state.x[i])
        for a in ti.static(range(4)):
            for b in ti.static(range(4)):
                if ti.static(self.deterministic):
                    self.rho[m, bx + a, by + b] = self.rho[m, bx + a, by + b] + wx[a] * wy[b]
                else:
                    self.rho[m, bx + a, by + b] += wx[a] * wy[b]
        return bx, by

    @ti.kernel
    def convolve(self, energy: ti.i32):
        """The 1-D passes over each member's box of occupied nodes: the density is zero outside
        it, and the fields are read back only inside it (at the same positions)."""
        m = self.m
        u = ti.static(self.union)
        for g, ix, iy in ti.ndrange(self.members, (u[0], u[1] + 1), (u[2], u[3] + 1)):
            x0, x1, y0, y1 = self.box[g, 0], self.box[g, 1] + 1, self.box[g, 2], self.box[g, 3] + 1
            if x0 <= ix < x1 and y0 <= iy < y1:
                sk = 0.0
                skp = 0.0
                for jx in range(ti.max(x0, ix - m), ti.min(x1, ix + m + 1)):
                    r = self.rho[g, jx, iy]
                    sk += self.k[ix - jx + m] * r
                    skp += self.kp[ix - jx + m] * r
                self.cx_k[g, ix, iy] = sk
                self.cx_kp[g, ix, iy] = skp
        for g, ix, iy in ti.ndrange(self.members, (u[0], u[1] + 1), (u[2], u[3] + 1)):
            x0, x1, y0, y1 = self.box[g, 0], self.box[g, 1] + 1, self.box[g, 2], self.box[g, 3] + 1
            if x0 <= ix < x1 and y0 <= iy < y1:
                fx = 0.0
                fy = 0.0
                e = 0.0
                for jy in range(ti.max(y0, iy - m), ti.min(y1, iy + m + 1)):
                    q = iy - jy + m
                    fx += self.k[q] * self.cx_kp[g, ix, jy]
                    fy += self.kp[q] * self.cx_k[g, ix, jy]
                    if energy:
                        e += self.k[q] * self.cx_k[g, ix, jy]
                self.phi_x[g, ix, iy] = fx
                self.phi_y[g, ix, iy] = fy
                if energy:
                    self.phi[g, ix, iy] = e

    def prepare(self, energy: bool) -> None:
        """Deposit and convolve for the current positions (energy=True also fills phi)."""
        self.deposit()
        self.convolve(int(energy))

    @ti.func
    def gradient(self, p, g):
        """Σ_j ∇G(p − x_j) over member g's automata, interpolated at p (includes j = i, whose
        contribution is exactly 0)."""
        bx, by, wx, wy = self.stencil(p)
        gxv = 0.0
        gyv = 0.0
        for a in ti.static(range(4)):
            for b in ti.static(range(4)):
                w = wx[a] * wy[b]
                gxv += w * self.phi_x[g, bx + a, by + b]
                gyv += w * self.phi_y[g, bx + a, by + b]
        return ti.Vector([gxv, gyv])

    @ti.func
    def potential(self, p, g):
        """Σ_j G(p − x_j) over member g's automata, interpolated at p, including the self term
        G(0) = 1."""
        bx, by, wx, wy = self.stencil(p)
        v = 0.0
        for a in ti.static(range(4)):
            for b in ti.static(range(4)):
                v += wx[a] * wy[b] * self.phi[g, bx + a, by + b]
        return v
