"""Measure each preset's slab elastic constants and write docs/mechanics.md (issue 22, item 1).

    python scripts/mechanics.py [--out docs/mechanics.md] [--no-slab] [--threads 2]

Per distinct slab (presets sharing slab, Eq. 2 and bonds share a row): the zero-pressure spacing
s0 of the infinite triangular lattice, λ, μ by the Born sum and by the strained patch
(taichi_adhesion/analysis/mechanics.py), their relative difference, and the derived E*, ν, ν_2D,
ρ, c_s, c_l. Unless --no-slab, also the bulk spacing of the minimised slab (the engine's FIRE,
cached by simulate/equilibrium.py) and the lattice's pressure at that spacing, and the wave
speeds of a central-spring lattice measured from a pulse in the engine (pulse_speeds).
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import time
from pathlib import Path

from taichi_adhesion.analysis import mechanics as m
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import ModelParams

ROOT = Path(__file__).resolve().parent.parent


def relaxed(params: ModelParams, threads: int):
    """The preset's minimised slab (simulate/equilibrium.py; Taichi: imported here only)."""
    import taichi_adhesion as ta
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    ta.runtime.init(threads=threads)
    return relaxed_slab(params)


PULSE_SLAB = {"columns": 100, "rows": 116, "anchor": "free"}
"""The central-spring lattice's slab: its edges' reflections reach the probes after the peaks."""
RADII = (12.0, 24.0)
"""The probes' distances from the source, along x, on the central-spring lattice."""
SLAB_RADII = (8.0, 16.0)
"""The same in a preset's slab: a P wave reflected at the sliding slab's top (18.6 above the
source) reaches 16 after the S peak there; nearer the source the S wave's near field shifts its
peak (+3 % on the central-spring lattice at these radii, −0.2 % at RADII)."""
WIDTH = 3.0
"""The source's Gaussian width."""
AMPLITUDE = 1e-2
"""The source's speed: its displacements, ~AMPLITUDE·WIDTH/c ≲ 0.02, stay linear."""


def springs(k: float, eta: float = 0.0) -> ModelParams:
    """The central-spring lattice of the method's test: bonds K0 = k on PULSE_SLAB, no Eq. 2."""
    return ModelParams().replace(pair={"C": 0.0, "attraction": "off"}, bonds={"K0": k},
                                 slab=PULSE_SLAB, dissipation={"eta": eta})


def pulse_speeds(params: ModelParams, terms: tuple[str, ...], positions=None,
                 radii: tuple[float, ...] = RADII, duration: float = 18.0,
                 threads: int = 2) -> tuple[float, float]:
    """(c_l, c_s) from a pulse in the engine: at t = 0 the automata near the slab's middle x0
    move at v = AMPLITUDE·exp(−|x − x0|²/WIDTH²)·(1, 1); along +x the v_x part arrives as the
    longitudinal wave and the v_y part as the shear wave (front_speed over ``radii``). The slab
    starts at ``positions`` (default: as built) and feels ``terms`` only; the same run without
    the pulse is subtracted (a minimised slab's residual forces move it too)."""
    import numpy as np

    import taichi_adhesion as ta

    ta.runtime.init(threads=threads)
    with ta.Simulation(params) as sim:
        sim.set_terms(terms)
        x = sim.positions if positions is None else positions
        middle = 0.5 * (x.min(axis=0) + x.max(axis=0))
        x0 = x[np.argmin(np.hypot(*(x - middle).T))]
        pulse = AMPLITUDE * np.exp(-np.sum((x - x0) ** 2, axis=1) / WIDTH**2)[:, None] * np.ones(2)
        probes = [int(np.argmin(np.hypot(*(x - x0 - (r, 0.0)).T))) for r in radii]
        steps = int(duration / sim.dt)
        times, record = sim.dt * np.arange(1, steps + 1), np.zeros((steps, len(radii), 2))
        for sign, v in ((1.0, pulse), (-1.0, 0.0 * pulse)):
            sim.set_state(x, v)
            for n in range(steps):
                sim.step(1)
                record[n] += sign * sim.velocities[probes]
    at = np.hypot(*(x[probes] - x0).T)
    return tuple(m.front_speed(times, at, record[:, :, axis]) for axis in (0, 1))


WAVELENGTHS = (math.inf, 100.0, 30.0, 10.0)
"""The plane waves' wavelengths of the dispersion table."""


def speeds(p: ModelParams, spacing: float, wavelength: float) -> tuple[float, float]:
    """(c_l, c_s) of plane waves of ``wavelength`` (inf: the long-wave limit, q = 1e-5)."""
    return m.phase_speeds(p, spacing, 1e-5 if math.isinf(wavelength) else 2 * math.pi / wavelength)


def preset_rows(names: str, p: ModelParams, slab: bool, threads: int) -> list[str]:
    """The presets' rows of the constants, dispersion, damping, minimised-slab and pulse tables."""
    s0 = m.equilibrium_spacing(p)
    a, b = m.born(p, s0), m.strained(p, s0)
    diff = max(abs(b.lam / a.lam - 1), abs(b.mu / a.mu - 1))
    constants = (f"| {names} | {p.bonds.K0:g} | {s0:.6f} | {a.lam:.6g} | {a.mu:.6g} | "
                 f"{diff:.1e} | {a.contact_modulus:.6g} | {a.poisson:.4f} | {a.poisson_2d:.4f} | "
                 f"{a.density:.6g} | {a.shear_speed:.5g} | {a.longitudinal_speed:.5g} |")
    dispersion = f"| {names} | " + " | ".join(
        "{:.4g} / {:.4g}".format(*speeds(p, s0, w)) for w in WAVELENGTHS) + " |"
    dv = m.viscosity(p, s0)
    damping = (f"| {names} | {p.dissipation.eta:g} | {p.dissipation.cv:g} | {dv:.4g} | "
               f"{math.pi * dv / a.longitudinal_speed:.3g} | {math.pi * dv / a.shear_speed:.3g} |")
    if not slab:
        return [constants, dispersion, damping, "| (not measured: --no-slab) | | | | |",
                "| (not measured: --no-slab) | | | |"]
    x = relaxed(p, threads)
    s = m.bulk_spacing(x, triangular(p.slab).bond_pairs())
    spacing = (f"| {names} | {s0:.4f} | {s:.4f} ({100 * (s / s0 - 1):+.1f} %) | "
               f"{m.pressure(p, s):.4g} | {m.born(p, s).mu:.4g} |")
    from taichi_adhesion.simulate.equilibrium import SLAB_TERMS
    try:
        measured = "{:.4g} / {:.4g}".format(*pulse_speeds(
            p, SLAB_TERMS, x, SLAB_RADII, 2.0 * SLAB_RADII[-1] / a.shear_speed, threads))
    except ValueError as e:  # a probe's record without an inner peak
        measured = f"no arrival ({e})"
    pulse = (f"| {names} | {measured} | " + "{:.4g} / {:.4g}".format(*speeds(p, s0, math.inf))
             + " | " + "{:.4g} / {:.4g}".format(*m.phase_speeds(p, s, 1.0 / WIDTH)) + " |")
    return [constants, dispersion, damping, spacing, pulse]


def wave_rows(default: ModelParams, threads: int) -> list[str]:
    """The pulse's speeds on the central-spring lattice without and with the default
    dissipation, against the Born speeds."""
    want = m.central_springs(1.0, 1.0, default.slab.mass)
    rows = []
    for eta in (0.0, default.dissipation.eta):
        terms = ("bonds", "dissipation") if eta else ("bonds",)
        cl, cs = pulse_speeds(springs(1.0, eta), terms, threads=threads)
        rows.append(f"| {eta:g} | {cl:.4f} ({100 * (cl / want.longitudinal_speed - 1):+.2f} %) "
                    f"| {cs:.4f} ({100 * (cs / want.shear_speed - 1):+.2f} %) |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "mechanics.md")
    ap.add_argument("--no-slab", action="store_true",
                    help="skip what needs Taichi: the minimised slabs and the pulse")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    t0 = time.time()
    rows = [preset_rows(names, p, not args.no_slab, args.threads)
            for names, p in m.slabs().items()]
    default = ModelParams()
    waves = ["| (not measured: --no-slab) | | |"] if args.no_slab else wave_rows(default,
                                                                               args.threads)
    springs = m.central_springs(1.0, 1.0, default.slab.mass)
    text = TEMPLATE.format(
        command="python scripts/mechanics.py" + (" --no-slab" if args.no_slab else ""),
        date=datetime.date.today(), machine=platform.machine(), cores=os.cpu_count(),
        wall=time.time() - t0, strain=m.STRAIN, reach=m.UNCUT_REACH,
        constants="\n".join(r[0] for r in rows), dispersion="\n".join(r[1] for r in rows),
        damping="\n".join(r[2] for r in rows), slabs="\n".join(r[3] for r in rows),
        pulses="\n".join(r[4] for r in rows), waves="\n".join(waves),
        slab_radii=" and ".join(f"{r:g}" for r in SLAB_RADII),
        wavelengths=" | ".join(f"ℓ = {'∞' if math.isinf(w) else f'{w:g}'}" for w in WAVELENGTHS),
        wave_dashes="|---" * len(WAVELENGTHS),
        cl=springs.longitudinal_speed, cs=springs.shear_speed,
        springs_dv=m.viscosity(default, 1.0), mass=default.slab.mass, dt=default.numerics.dt,
        eta=default.dissipation.eta, cv=default.dissipation.cv, width=WIDTH,
        radii=" and ".join(f"{r:g}" for r in RADII), **PULSE_SLAB)
    args.out.write_text(text)
    print(text)


TEMPLATE = """\
# The slab's elastic constants

Issue 22, item 1. Generated by `{command}` on {date}, {machine}, {cores} cores, in {wall:.0f} s:
edit the script, not this file. The slab indented against its continuum layer (item 2):
docs/indentation.md; its adhesive contact and pull-off against JKR and Maugis–Dugdale, with
these moduli (items 3–4): docs/adhesive_contact.md.

## Method

The slab's automata interact by the Eq. 2 pair potential (repulsion shifted-force at its cutoff;
the attraction as the preset evaluates it: uncut under `attraction = "pm"`, summed here to
{reach:g}·d where it is below 2e-16 of D) and, between first neighbours, the harmonic bond
K0/2·(r − a)². On the infinite triangular lattice two independent routes give the 2D stiffness
(`taichi_adhesion/analysis/mechanics.py`):

- **Born sum** (the numbers below): C_abcd = 1/(2A0)·Σ_j (φ''/r² − φ'/r³)·R_a R_b R_c R_d over
  the lattice vectors, A0 = √3/2·s²;
- **strained patch**: the energy per automaton of a patch built by `lattice.triangular` (its bonds
  from the bond table) under uniaxial, pure-shear and simple-shear strains of ±{strain:g}, C from
  second differences.

Both at s0, the spacing where the lattice's 2D pressure vanishes (bisection), which is where the
two must agree: off it the patch's second difference also carries the prestress (tested in
tests/test_mechanics.py). "Uncertainty" is the larger relative difference of λ and μ between
the two methods. λ = μ in every row: the Cauchy relation of central forces on a Bravais lattice
at zero stress, hence ν_2D = 1/3 and ν = 1/4 for every preset; the presets differ in modulus
only. E* = 4μ(λ + μ)/(λ + 2μ) (plane-strain contact modulus, = 2D Young's modulus), ν =
λ/(2(λ + μ)) (plane strain), ν_2D = λ/(λ + 2μ), shear modulus G = μ, ρ = Slab.mass/A0,
c_s = √(μ/ρ), c_l = √((λ + 2μ)/ρ). Model units throughout.

| presets | K0 | s0 | λ | μ = G | uncertainty | E* | ν | ν_2D | ρ | c_s | c_l |
|---|---|---|---|---|---|---|---|---|---|---|---|
{constants}

## Plane waves: the attraction is not a local modulus

The Born constants are the long-wave limit. The lattice's dynamical matrix
(1/m)·Σ_j (1 − cos q·x_j)·[φ''·n n + φ'/r·(I − n n)] (`mechanics.phase_speeds`) gives the
speeds c_l / c_s of plane waves of wavelength ℓ along x at s0. The Eq. 2 attraction (d = 10)
softens the longitudinal wave only where ℓ ≫ d: a deformation on a shorter scale (a contact a
few spacings wide, the pulse below) meets the longitudinal stiffness of the short-wave columns,
not λ + 2μ above — so E* holds for indentation only on scales ≫ d (issue 22 item 2 must test
which). The shear speed hardly changes.

| presets | {wavelengths} |
|---{wave_dashes}|
{dispersion}

## Damping (Eqs. 9–10)

The pairwise dissipation f_i = −η·Σ_j (v_i − v_j)·exp(−(r_ij/cv)²) slows a plane wave of
wavenumber q at the rate D_v·q², D_v = η/(4m)·Σ_j exp(−(r_j/cv)²)·r_j² over the lattice (its
long-wave limit: `mechanics.viscosity`, tested against reference.py's force), while it oscillates
at c·q: a wave of speed c is overdamped (rate above 2cq) at wavelengths below π·D_v/c.

| presets | η | cv | D_v | overdamped below (longitudinal) | overdamped below (shear) |
|---|---|---|---|---|---|
{damping}

With each preset's η, no wave shorter than these wavelengths propagates: it diffuses.

## The minimised slab is not the bulk lattice

The constants above are those of an infinite lattice at zero stress. The preset's slab (its own
columns × rows, bottom row glued, minimised by FIRE with the engine:
`simulate/equilibrium.py`, read from its cache where a run has made it) settles at another
spacing: its bulk spacing is the median bond length of the middle half of its width and height. At that spacing the infinite lattice would be under the pressure P below
(< 0: tension), and its Born μ is as listed — a reading only, not the slab's tangent modulus
(which carries the prestress and the slab's inhomogeneity). A likely cause, not measured here:
the attraction's range d = 10 is a third of the slab's thickness, so an automaton of the slab
feels less cohesion than one of the infinite lattice. Read the first table as the bulk
material's constants; the pulse below is a first reading of the slab's own response, issue 22
item 2's indentation the test of it.

| presets | s0 (lattice, P = 0) | minimised slab's bulk spacing | lattice P there | Born μ there |
|---|---|---|---|---|
{slabs}

A pulse in the minimised slab itself (the same pulse as below, dissipation off; the slab's
Eq. 2, plate and bonds; probes at {slab_radii} along x, within the reach of the surfaces'
reflections) against the lattice's speeds: its long-wave limit at s0, and its plane waves of
q = 1/{width:g} (the pulse's width) at the slab's bulk spacing. The longitudinal arrival follows
the short-wave speed, not the long-wave one. The shear reading in the slab is not understood
yet (the y-push's near field and the surfaces both shift the v_y peak at these short radii):
take it as unmeasured.

| presets | c_l / c_s, pulse | lattice, ℓ = ∞, s0 | lattice, q = 1/{width:g}, slab spacing |
|---|---|---|---|
{pulses}

## Wave speeds from a pulse (central-spring lattice)

The engine against the elastic speeds, on the test lattice of the method: first-neighbour springs
K0 = 1 only (no Eq. 2, no plate), m = {mass:g}, a free {columns} × {rows} slab, dt = {dt:g}. At
t = 0 a Gaussian velocity pulse v ∝ exp(−|x − x0|²/{width:g}²)·(1, 1) at the slab's centre; the
speed is the slope of distance against the arrival time of the peak at {radii} from it along x:
of v_x (longitudinal) and of v_y (shear); the same run without the pulse is subtracted.
Reflections from the edges arrive after the record's peaks. Expected (Born): c_l = {cl:.4f},
c_s = {cs:.4f}. Without dissipation (η = 0) the residual is that of the 2D pulse's changing
shape between the two distances (and of lattice dispersion, ~(q·s)²/24 at the pulse's width).
With the paper's η = {eta:g} (cv = {cv:g}; D_v = {springs_dv:.4g} on this lattice) the pulse, a few
spacings wide, lies far below the overdamped wavelength π·D_v/c: its peak spreads
by diffusion, and the "speed" read from it, listed as measured, is not a wave speed.

| η | c_l measured | c_s measured |
|---|---|---|
{waves}
"""


if __name__ == "__main__":
    main()
