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
(no periodic wrap-around). Tested against the uncut direct sum (tests/test_pm.py).
"""
import math

import numpy as np
import taichi as ti

from .arena import Arena
from .state import State

ORDER = 4  # cubic B-spline
KERNEL_TOLERANCE = 1e-13  # taps below this fraction of the peak are dropped


def corrected_kernels(d: float, h: float, order: int = ORDER, samples: int = 4096):
    """1-D taps (k, k′) at offsets m·h, m = −M…M, of the corrected Gaussian kernel.

    Returns (offsets, k, k_prime) as float64 arrays of length 2M + 1.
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
    grid (automata outside it are already an error there)."""

    def __init__(self, state: State, lo: np.ndarray, hi: np.ndarray, d: float, h: float,
                 real, deterministic: bool, arena: Arena) -> None:
        self.s = state
        self.h = float(h)
        pad = 3
        self.ox = float(lo[0] - pad * h)
        self.oy = float(lo[1] - pad * h)
        self.gx = int(math.ceil((hi[0] - lo[0]) / h)) + 2 * pad + 1
        self.gy = int(math.ceil((hi[1] - lo[1]) / h)) + 2 * pad + 1
        _, k, kp = corrected_kernels(d, h)
        self.m = (len(k) - 1) // 2
        self.k = arena.field(real, len(k), init=k.astype(state.np_dtype))
        self.kp = arena.field(real, len(k), init=kp.astype(state.np_dtype))
        shape = (self.gx, self.gy)
        self.rho = arena.field(real, shape)
        self.cx_k = arena.field(real, shape)   # rho convolved along x with k
        self.cx_kp = arena.field(real, shape)  # rho convolved along x with k'
        self.phi_x = arena.field(real, shape)  # (k' ⊗ k) * rho
        self.phi_y = arena.field(real, shape)  # (k ⊗ k') * rho
        self.phi = arena.field(real, shape)    # (k ⊗ k) * rho, for the energy
        self.deterministic = deterministic
        # [x0, x1, y0, y1]: the nodes the last deposit touched (inclusive); all of them at first.
        self.box = arena.field(ti.i32, 4,
                               init=np.array([0, self.gx - 1, 0, self.gy - 1], dtype=np.int32))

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
        """Density of the automata on the nodes; records the box of nodes it touched."""
        # Clear the box the previous deposit used (nodes outside it are zero already).
        ti.loop_config(serialize=ti.static(self.deterministic))
        for ix, iy in ti.ndrange((self.box[0], self.box[1] + 1), (self.box[2], self.box[3] + 1)):
            self.rho[ix, iy] = 0.0
        ti.loop_config(serialize=True)
        for _ in range(1):
            self.box[0], self.box[1] = self.gx, -1
            self.box[2], self.box[3] = self.gy, -1
        s = self.s
        # Serial on the CPU: a fixed summation order (bitwise reproducible) and no float atomics;
        # for a few 10^4 automata it is also cheaper than a parallel launch.
        ti.loop_config(serialize=ti.static(self.deterministic))
        for i in range(s.n):
            bx, by, wx, wy = self.stencil(s.x[i])
            for a in ti.static(range(4)):
                for b in ti.static(range(4)):
                    self.rho[bx + a, by + b] += wx[a] * wy[b]
            ti.atomic_min(self.box[0], bx)
            ti.atomic_max(self.box[1], bx + 3)
            ti.atomic_min(self.box[2], by)
            ti.atomic_max(self.box[3], by + 3)

    @ti.kernel
    def convolve(self, energy: ti.i32):
        """The 1-D passes over the box of occupied nodes: the density is zero outside it, and
        the fields are read back only inside it (at the same positions)."""
        m = self.m
        x0, x1, y0, y1 = self.box[0], self.box[1] + 1, self.box[2], self.box[3] + 1
        for ix, iy in ti.ndrange((x0, x1), (y0, y1)):
            sk = 0.0
            skp = 0.0
            for jx in range(ti.max(x0, ix - m), ti.min(x1, ix + m + 1)):
                r = self.rho[jx, iy]
                sk += self.k[ix - jx + m] * r
                skp += self.kp[ix - jx + m] * r
            self.cx_k[ix, iy] = sk
            self.cx_kp[ix, iy] = skp
        for ix, iy in ti.ndrange((x0, x1), (y0, y1)):
            fx = 0.0
            fy = 0.0
            e = 0.0
            for jy in range(ti.max(y0, iy - m), ti.min(y1, iy + m + 1)):
                q = iy - jy + m
                fx += self.k[q] * self.cx_kp[ix, jy]
                fy += self.kp[q] * self.cx_k[ix, jy]
                if energy:
                    e += self.k[q] * self.cx_k[ix, jy]
            self.phi_x[ix, iy] = fx
            self.phi_y[ix, iy] = fy
            if energy:
                self.phi[ix, iy] = e

    def prepare(self, energy: bool) -> None:
        """Deposit and convolve for the current positions (energy=True also fills phi)."""
        self.deposit()
        self.convolve(int(energy))

    @ti.func
    def gradient(self, p):
        """Σ_j ∇G(p − x_j) interpolated at p (includes j = i, whose contribution is exactly 0)."""
        bx, by, wx, wy = self.stencil(p)
        gxv = 0.0
        gyv = 0.0
        for a in ti.static(range(4)):
            for b in ti.static(range(4)):
                w = wx[a] * wy[b]
                gxv += w * self.phi_x[bx + a, by + b]
                gyv += w * self.phi_y[bx + a, by + b]
        return ti.Vector([gxv, gyv])

    @ti.func
    def potential(self, p):
        """Σ_j G(p − x_j) interpolated at p, including the self term G(0) = 1."""
        bx, by, wx, wy = self.stencil(p)
        v = 0.0
        for a in ti.static(range(4)):
            for b in ti.static(range(4)):
                v += wx[a] * wy[b] * self.phi[bx + a, by + b]
        return v
