"""Quasi-static adhesive normal contact (issue 22 items 3–4): the ball lowered into the slab's
middle at a small constant speed and raised again through pull-off — a scene of two 'lift'
phases (``protocol``), run by simulate/driver.py with the adhesion rule (Eqs. 11–12) and every
other term of the preset active — sampled every few steps: the load, and per automaton of the
top ROWS rows its offset, opening (distance to the ball's surface), traction (its pull on the
ball along the normal, Eqs. 6–7 and the tether; the slab's force on a glued one) and
attachment. With a flat (a ball of radius FLAT_R over the same slab, ``flat``) the same
samples are the interface law, read by analysis/adhesive_contact.py's ``law`` (``read_law``).
The study's cases per preset (``CASES``, ``DEEP``: radii, speeds, how far each retreat rises)
and ``traced``, one run's samples (run, or read back); compared with JKR and Maugis–Dugdale by
studies/adhesive_contact_report.py, run by scripts/adhesive_contact.py.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.adhesive_contact import Law, law, zone_half_width
from ..params import ModelParams
from ..presets import preset
from ..scene import Phase, Scene

FLAT_R = 1e6
"""The flat's radius: over its slab's width (≈ 62) its surface departs from a plane by
W²/(8R) ≈ 5e-4, against openings of order 1."""
FLAT_COLUMNS = 60
"""The flat's slab: the preset's rows (its thickness sets its swelling, hence the surface's
density of automata, docs/mechanics.md) at a third of the width, the middle half sampled."""
ROWS = 3
"""The top rows a ball's run samples: the capture belt δR_crit = 1 reaches the second row (0.89
below the first) under a pressed contact, never the third."""
FLAT_ROWS = 6
"""The top rows the flat samples: its law's work counts Eq. 6's wall on every row it reaches
(e^(−Δ/Rrep), Rrep = 1: the seventh row, ~5.3 below the surface, feels e^−5 of the top's)."""


def protocol(ball_x: float, depth: float, rise: float, vy: float, gap: float = 1.5,
             sample_every: int = 20) -> Scene:
    """The scene: the ball's bottom from ``gap`` above the undeformed surface (the top row's
    mean height) down to ``depth`` below it at speed ``vy`` ('approach'), then up to ``rise``
    above it ('retreat'); centred at ``ball_x``; observables every ``sample_every`` steps, no
    snapshots."""
    return Scene(name="adhesive_contact", load=0.0, ball_x=ball_x, ball_gap=gap,
                 record_every=sample_every, snapshot_every=0,
                 description="adhesive normal contact: approach and retreat at constant speed",
                 phases=(Phase("approach", (gap + depth) / vy, "lift", vy=-vy),
                         Phase("retreat", (depth + rise) / vy, "lift", vy=vy)))


@dataclass(frozen=True)
class Trace:
    """The samples of one run: time, the ball bottom's height above the undeformed surface
    (< 0: depth), the load P (the slab's vertical force on the ball, > 0 compressive), all
    automata held by the rule, whether the ball was retreating; per automaton of the top ROWS
    rows (arrays [sample, automaton]) its x offset from the ball's centre, opening, traction
    (> 0 adhesive) and attachment. ``surface``: which of them form the top row; ``start``:
    their x in the minimised slab; ``spacing``: the top row's mean spacing there."""

    time: np.ndarray
    height: np.ndarray
    load: np.ndarray
    n_attached: np.ndarray
    retreating: np.ndarray
    x: np.ndarray
    opening: np.ndarray
    traction: np.ndarray
    attached: np.ndarray
    surface: np.ndarray
    start: np.ndarray
    spacing: float

    def bonded(self) -> np.ndarray:
        """c per sample: the half-width of the zone of attached automata (the cohesive zone's
        outer edge; ``zone_half_width``)."""
        return np.array([zone_half_width(x, h, self.spacing)
                         for x, h in zip(self.x, self.attached)])

    def closed(self, opening0: float) -> np.ndarray:
        """a per sample: the half-width of the surface automata whose opening is at most
        ``opening0`` (the interface law's zero-traction opening): the contact proper, where
        the gap is closed, inside the cohesive zone."""
        return np.array([zone_half_width(x, self.surface & (d <= opening0), self.spacing)
                         for x, d in zip(self.x, self.opening)])


class _Sampler:
    """The driver's observer: reads the state (never changes it) of the automata ``band``."""

    def __init__(self, band: np.ndarray, R: float, surface: float, glue: bool) -> None:
        self.band, self.R, self.surface, self.glue = band, R, surface, glue
        self.rows: dict[str, list] = {k: [] for k in ("time", "height", "load", "n_attached", "vy",
                                                    "x", "opening", "traction", "attached")}

    def pull(self, sim) -> np.ndarray:
        """Each band automaton's force on the ball, ndarray [band, 2]: minus the ball's Eqs. 6–7
        and tether on it, or, glued, the slab's force on it (carried to the ball whole: Eq. 14
        as the engine sums it)."""
        on_ball = -sim.state.f_ball.to_numpy()[self.band]
        if self.glue:
            held = sim.attached[self.band]
            on_ball[held] = sim.state.f.to_numpy()[self.band][held]
        return on_ball

    def __call__(self, sim) -> None:
        X = sim.ball.position
        d = sim.positions[self.band] - X
        r = np.linalg.norm(d, axis=1)
        held = sim.attached[self.band]
        on_ball = self.pull(sim)
        row = self.rows
        row["time"].append(sim.time)
        row["height"].append(X[1] - self.R - self.surface)
        row["load"].append(sim.ball_force()[1])
        row["n_attached"].append(sim.n_attached)
        row["vy"].append(sim.vy)
        row["x"].append(d[:, 0])
        row["opening"].append(r - self.R)
        row["traction"].append(np.einsum("ij,ij->i", on_ball, d) / r)
        row["attached"].append(held)


def run(params: ModelParams, depth: float, rise: float, vy: float, out: Path,
        gap: float = 1.5, sample_every: int = 20, rows: int = ROWS) -> Trace:
    """Run ``protocol`` over the middle of the preset's minimised slab into the run file
    ``out`` (overwritten) and return its samples of the top ``rows`` rows."""
    from ..lattice import triangular
    from ..simulate import driver
    from ..simulate.equilibrium import relaxed_slab

    x0 = relaxed_slab(params)
    lattice = triangular(params.slab)
    band = np.flatnonzero(lattice.row > lattice.row.max() - rows)
    top = lattice.top
    middle = 0.5 * (x0[:, 0].min() + x0[:, 0].max())
    sampler = _Sampler(band, params.ball.R, float(x0[top, 1].mean()),
                       params.adhesion.rule == "glue")
    driver.run(out, params, protocol(middle, depth, rise, vy, gap, sample_every), progress=False,
               initial=x0, observer=sampler, guard_every=sample_every, overwrite=True)
    a = {k: np.asarray(v) for k, v in sampler.rows.items()}
    return Trace(retreating=a.pop("vy") > 0, surface=np.isin(band, top), start=x0[band, 0],
                 spacing=float(np.mean(np.diff(x0[top, 0]))), **a)


def flat(params: ModelParams, vy: float, out: Path, depth: float = 1.0, rise: float = 10.0,
         gap: float = 4.0, sample_every: int = 1, columns: int = FLAT_COLUMNS,
         rows: int = FLAT_ROWS) -> tuple[Trace, np.ndarray]:
    """``run`` with a flat (the ball at radius FLAT_R) over the preset's slab cut to
    ``columns``: its approach
    from ``gap`` above the surface to ``depth`` below it and retreat to ``rise`` above it (the
    slab stretches under the flat before its bonds break), sampled every ``sample_every``
    steps (densely: the law's integral crosses each capture and break within one interval).
    Returns the trace and which of its automata lie in the slab's middle half (the band the
    law is read from, away from the free sides)."""
    trace = run(params.replace(ball={"R": FLAT_R}, slab={"columns": columns}), depth, rise,
                vy, out, gap, sample_every, rows)
    lo, hi = trace.start.min(), trace.start.max()
    return trace, np.abs(trace.start - 0.5 * (lo + hi)) < 0.25 * (hi - lo)


def read_law(trace: Trace, band: np.ndarray, spacing: float, unloading: bool) -> Law:
    """``law`` of one pass of a ``flat`` trace over ``band``, per unit length of a surface of
    ``spacing`` per top-row automaton (the contact's slab)."""
    sel = trace.retreating == unloading
    return law(trace.opening[sel][:, band], trace.traction[sel][:, band],
               trace.attached[sel][:, band], trace.surface[band],
               float(np.count_nonzero(trace.surface[band])) * spacing, unloading)


FLAT_VY = 0.05
"""The flat's speed. Its w does not depend on it: each automaton's traction is a function of its
own opening while its state holds (tests/test_adhesive_contact.py), so its work runs between its
end states and the rule's thresholds whatever the path; its peak is where the free sides' peel
reaches the middle."""
RADII_SPEEDS = ((30.0, 0.02), (30.0, 0.01), (60.0, 0.02), (120.0, 0.02))
CASES = {"sliding": RADII_SPEEDS, "paper": RADII_SPEEDS, "calibrated": RADII_SPEEDS}
"""(R, vy) per preset: each at three radii (the pull-off ∝ R^(1/3)), and at R = 30 at half
the speed (the quasi-static check)."""
DEPTH = 2.0
"""The ball's deepest point below the undeformed surface."""
RISE = {"sliding": {30.0: 4.0, 60.0: 5.0, 120.0: 5.0},
        "paper": {30.0: 10.0, 60.0: 10.0, 120.0: 10.0},
        "calibrated": {30.0: 30.0, 60.0: 30.0, 120.0: 30.0}}
"""How far above the undeformed surface the retreat ends, per preset and R: past full
separation (the K0 = 1 slab, 30 times softer, stretches farther before its bonds break;
calibrated's glue, re-glued at once, still holds the ball at 10 and lets go near 17 at R = 30)."""
FLAT_RISE = {"sliding": 10.0, "paper": 30.0, "calibrated": 30.0}
"""How far above the undeformed surface the flat's retreat ends, per preset."""
DEEP = {"sliding": ((30.0, 0.02), (120.0, 0.02)), "paper": ((30.0, 0.02),), "calibrated": ()}
"""(R, vy) per preset on its slab made DEEP_ROWS thick (the finite-thickness check: at R = 120
the contact's c/h as at R = 30 on the preset's slab); paper's at R = 30 only, calibrated's
not run (time: its retreat to 30 on a slab twice as thick is the longest run of all)."""
DEEP_ROWS = {"sliding": 80, "paper": 80}


def traced(kind: str, name: str, R: float, vy: float, runs: Path, reuse: bool,
           threads: int) -> dict:
    """The samples of one run (``flat`` when kind is 'flat', else ``run``), from ``runs`` when
    ``reuse`` and there (refused when their retreat ends elsewhere than RISE or FLAT_RISE now
    asks: the file's name holds no rise), with the run's wall time."""
    samples = samples_path(kind, name, R, vy, runs)
    run_file = samples.with_suffix(".h5")
    rise = FLAT_RISE[name] if kind == "flat" else RISE[name][R]
    if reuse and samples.exists():
        out = dict(np.load(samples))
        end = float(out["height"][-1])
        if abs(end - rise) > 1e-3:
            raise ValueError(f"{samples}: its retreat ends at {end:+.3f} above the surface, not at "
                             f"the {rise:g} this script asks (RISE, FLAT_RISE): run it again "
                             "without --reuse")
        return out
    from .. import runtime

    runtime.init(threads=threads)
    runs.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if kind == "flat":
        trace, band = flat(preset(name), FLAT_VY, run_file, rise=rise)
        extra = {"band": band}
    else:
        trace = run(slab(name, kind).replace(ball={"R": R}), DEPTH, rise, vy, run_file)
        extra = {}
    return save_samples(samples, trace, time.time() - t0, **extra)


def samples_path(kind: str, name: str, R: float, vy: float, runs: Path) -> Path:
    """Where ``traced`` keeps one run's samples (its run file beside them, .h5 for .npz)."""
    stem = {"flat": f"flat_{name}", "ball": f"{name}_R{R:g}_vy{vy:g}",
            "deep": f"{name}_R{R:g}_vy{vy:g}_rows{DEEP_ROWS.get(name)}"}[kind]
    return runs / f"{stem}.npz"


def save_samples(samples: Path, trace: Trace, wall: float, **extra: np.ndarray) -> dict:
    """Write a run's samples as ``traced`` reads them back: the trace's fields, ``extra`` (a
    flat's band) and its wall time; returns them."""
    out = {**dataclasses.asdict(trace), **extra, "wall": wall}
    np.savez(samples, **out)
    return out


def slab(name: str, kind: str) -> ModelParams:
    """The preset, its slab made DEEP_ROWS thick for kind 'deep'."""
    p = preset(name)
    return p.replace(slab={"rows": DEEP_ROWS[name]}) if kind == "deep" else p


def thickness(p: ModelParams) -> float:
    """The minimised slab's thickness, bottom row's centres to the top row's (its cache)."""
    from .. import runtime
    from ..simulate.equilibrium import relaxed_slab

    runtime.init(threads=1)
    x0 = relaxed_slab(p)
    return float(x0[:, 1].max() - x0[:, 1].min())


def as_trace(d: dict) -> Trace:
    """The ``Trace`` of samples read back (``traced``'s dict: its extra keys ignored)."""
    fields = {f.name for f in dataclasses.fields(Trace)}
    return Trace(**{k: (float(v) if k == "spacing" else v) for k, v in d.items() if k in fields})


def jobs(names: list[str]) -> list[tuple[str, str, float, float]]:
    """The runs of the presets ``names``, (kind, preset, R, vy) as ``traced`` takes them: each
    one's flat (R, vy: 0), its CASES on its slab ('ball') and its DEEP ones ('deep')."""
    return ([("flat", n, 0.0, 0.0) for n in names]
            + [("ball", n, R, vy) for n in names for R, vy in CASES[n]]
            + [("deep", n, R, vy) for n in names for R, vy in DEEP[n]])
