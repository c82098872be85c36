"""Soak test: a long run of the P = 25 paper scene at N = 8000 through the production runner
(guards, records, checkpoints), reporting the energy balance, the peak memory and the
throughput per window; writes a markdown report (default docs/soak.md).

The scene: relax 2, load 10 (P = 25), then pulls at Vx = ±1 of 100 time units each, back and
forth, so that the ball stays over the slab for any number of steps (the paper's single pull
would run off the slab after ~170 units).

Energy balance of the slab (E = kinetic + potential, from the records every 10 steps):
  W_slab = −∫F·dX  (the ball's work on the slab: the pull's −∫Fx dX and −∫Fy dY)
  ΔE     = E(end) − E(start)
  D      = ∫ η Σ_pairs w(r)|v_i − v_j|² dt  (Eqs. 9–10), sampled every --sample-every steps
           from positions and velocities (the engine does not accumulate it)
  L      ≈ (tethers seen to break) × f_crit²/(2k): the spring energy released at a break
           (tether rule; breaks counted from the attachment state every 10 steps)
  residual = W_slab − ΔE − D − L: the sampling errors of D and L and the integration error.
The load's own work −∫P dY splits into W_slab's vertical part and the ball's mobility loss
(Eq. 13), reported beside it.

    python scripts/soak.py                      # 10^6 steps (about 4 h on 2 CPU threads)
    python scripts/soak.py --steps 30000        # shortened
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from taichi_adhesion import runtime
from taichi_adhesion.scene import Phase, paper

ROOT = Path(__file__).resolve().parents[1]


def soak_scene(steps: int, dt: float, load: float = 25.0, leg: float = 100.0):
    """The paper scene's relaxation and loading, then pulls back and forth, cut at ``steps``."""
    base = paper(load)
    head = base.phases[:2]
    n_legs = max(0, int(np.ceil((steps * dt - sum(p.duration for p in head)) / leg)))
    legs = tuple(Phase(f"pull{k}", leg, "pull", vx=1.0 if k % 2 == 0 else -1.0) for k in range(n_legs))
    return dataclasses.replace(base, name="soak", phases=(*head, *legs),
                               snapshot_every=10_000).truncated(steps * dt)


class Monitor:
    """Called by the runner after every guard check: wall time and peak memory per window of
    steps, and samples of the dissipated power."""

    def __init__(self, window: int, sample_every: int) -> None:
        self.window, self.sample_every = window, sample_every
        self.breaks = 0
        self._attached: np.ndarray | None = None
        self.windows: list[tuple[int, float, float]] = []  # (step, wall s, max RSS MiB)
        self.power: list[tuple[float, float]] = []  # (t, dissipated power)
        self.dissipated_power = DissipatedPower()
        self.t0 = time.monotonic()

    def __call__(self, sim) -> None:
        if sim.steps % self.window == 0:
            self.windows.append((sim.steps, time.monotonic() - self.t0, max_rss_mib()))
        if sim.steps % self.sample_every == 0:
            self.power.append((sim.time, self.dissipated_power(sim)))
        attached = sim.attached
        if self._attached is not None:
            self.breaks += int((self._attached & ~attached).sum())
        self._attached = attached


class DissipatedPower:
    """η Σ_pairs w(r)|v_i − v_j|² over pairs within the dissipation cutoff (Eqs. 9–10), from
    the engine's neighbour list (which covers the cutoff; read again only after a rebuild)
    and the current state."""

    def __init__(self) -> None:
        self._pairs, self._builds = np.zeros((0, 2), int), -1

    def __call__(self, sim) -> float:
        d = sim.params.dissipation
        if d.eta == 0:
            return 0.0
        if sim.grid.builds != self._builds:
            pairs = sim.grid.pairs()
            self._pairs, self._builds = pairs[pairs[:, 0] < pairs[:, 1]], sim.grid.builds
        i, j = self._pairs.T
        x, v = sim.positions, sim.velocities
        r2 = ((x[i] - x[j]) ** 2).sum(axis=1)
        near = r2 < d.cutoff ** 2
        dv2 = ((v[i[near]] - v[j[near]]) ** 2).sum(axis=1)
        return float(d.eta * (np.exp(-r2[near] / d.cv ** 2) * dv2).sum())


def max_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def balance(run, power: list[tuple[float, float]]) -> dict[str, float]:
    """The energy terms of the module docstring, from a run file and the power samples."""
    t = run.observables["Fx"].time
    F = np.stack([run["Fx"], run["Fz"]], axis=1)
    X = run["ball_position"]
    step_work = -0.5 * (F[1:] + F[:-1]) * np.diff(X, axis=0)  # trapezoid, per component
    E = run["kinetic_energy"] + run["potential_energy"]
    phase = run["phase"].astype(int)
    load = np.where(phase[1:] >= 1, float(run.parameters["scene"]["load"]), 0.0)
    pt, pw = np.array(power).T if power else (np.zeros(1), np.zeros(1))
    return {"W_pull": float(step_work[:, 0].sum()), "W_vertical": float(step_work[:, 1].sum()),
            "W_load": float((-load * np.diff(X[:, 1])).sum()),
            "dE_kinetic": float(run["kinetic_energy"][-1] - run["kinetic_energy"][0]),
            "dE_potential": float(run["potential_energy"][-1] - run["potential_energy"][0]),
            "dissipated": float(np.trapezoid(pw, pt)) if len(pt) > 1 else 0.0,
            "E_start": float(E[0]), "t_end": float(t[-1])}


def report(args, steps_done: int, wall: float, monitor: Monitor, terms: dict, status: str,
           params) -> str:
    a = params.adhesion
    released = monitor.breaks * a.f_crit ** 2 / (2 * a.k) if a.rule == "tether" else 0.0
    w_slab = terms["W_pull"] + terms["W_vertical"]
    stored = terms["dE_kinetic"] + terms["dE_potential"]
    residual = w_slab - stored - terms["dissipated"] - released
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() \
        else platform.processor()
    shortened = "" if args.steps >= 10 ** 6 else (
        f"\n**Shortened run**: {args.steps} steps instead of the default 10^6 (which takes about "
        f"{10 ** 6 / max(steps_done / wall, 1e-9) / 3600:.1f} h at this throughput).\n")
    lines = [
        "# Soak test", "",
        f"Command: `python scripts/soak.py {' '.join(sys.argv[1:])}` — {time.strftime('%Y-%m-%d')}, "
        f"{platform.machine()} ({cpu}, {os.cpu_count()} cores), {args.threads} threads, "
        f"{args.precision}, commit {commit}. N = 8000 (paper preset), P = {args.load:g}, dt = 0.02; "
        f"the paper scene's relaxation and loading, then pulls at Vx = ±1 of 100 time units "
        f"back and forth (scripts/soak.py).", shortened,
        f"Status: **{status}** after {steps_done} steps (t = {terms['t_end']:.1f}) in {wall:.0f} s "
        f"({steps_done / wall:.1f} steps/s overall).", "",
        "## Throughput and memory per window", "",
        "| steps | steps/s in the window | peak RSS (MiB) |", "|---|---|---|"]
    for (s0, w0, _), (s1, w1, rss) in zip(monitor.windows, monitor.windows[1:]):
        lines.append(f"| {s0}–{s1} | {(s1 - s0) / max(w1 - w0, 1e-9):.1f} | {rss:.0f} |")
    rates = [(s1 - s0) / max(w1 - w0, 1e-9) for (s0, w0, _), (s1, w1, _) in
             zip(monitor.windows, monitor.windows[1:])]
    if len(rates) >= 4:
        half = len(rates) // 2
        slope = np.polyfit(np.arange(len(rates)), rates, 1)[0]
        lines += ["", f"Throughput drift: the second half of the windows runs "
                      f"{100 * (np.mean(rates[half:]) / np.mean(rates[:half]) - 1):+.1f} % against "
                      f"the first; least-squares trend {100 * slope / np.mean(rates):+.2f} % per "
                      f"window; spread (max/min) {max(rates) / min(rates):.2f}. The machine is "
                      f"shared with other jobs, so part of the spread is theirs."]
    lines += [
        "", "## Energy balance of the slab", "",
        "| term | value |", "|---|---|",
        f"| work of the pull on the slab, −∫Fx dX | {terms['W_pull']:.4g} |",
        f"| vertical work of the ball on the slab, −∫Fy dY | {terms['W_vertical']:.4g} |",
        f"| **W_slab** | **{w_slab:.4g}** |",
        f"| ΔKE | {terms['dE_kinetic']:.4g} |",
        f"| ΔPE | {terms['dE_potential']:.4g} |",
        f"| dissipated by Eqs. 9–10 (sampled every {args.sample_every} steps) | {terms['dissipated']:.4g} |",
        f"| released at {monitor.breaks} tether breaks, ≈ breaks × f_crit²/(2k) | {released:.4g} |",
        f"| **residual** W_slab − ΔE − D − L | **{residual:.4g}** ({100 * residual / max(abs(w_slab), 1e-300):.1f} % of W_slab) |",
        f"| work of the load on the ball, −∫P dY | {terms['W_load']:.4g} |",
        "",
        "Of the load's work, −∫Fy dY reaches the slab; the rest, −∫(P − Fy) dY, is the ball's "
        "mobility loss (Eq. 13's overdamping).", "",
        "L takes each break at the threshold stretch f_crit/k (1.5 with the paper's k = f_crit "
        "= 3; the stretch overshoots it by up to a step's motion) and misses tethers that attach "
        "and break between two checks. D is sampled at the full-step velocities, the integrator "
        "uses the half-step ones. An exact balance needs engine support: accumulators of the "
        "dissipated energy, of the energy released at detachments and of the ball's work, "
        "updated every step."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10 ** 6, help="steps to run (default 10^6)")
    ap.add_argument("--load", type=float, default=25.0, help="the load P (default 25)")
    ap.add_argument("--threads", type=int, default=2, help="CPU threads (default 2)")
    ap.add_argument("--precision", default="f64", help="f64 (default) or f32")
    ap.add_argument("--window", type=int, default=None,
                    help="steps per throughput window (default: steps/10, a multiple of 10)")
    ap.add_argument("--sample-every", type=int, default=10,
                    help="steps between samples of the dissipated power (default 10, every guard "
                         "check; each sample costs about half of those 10 steps at N = 8000)")
    ap.add_argument("--run-file", default=None, help="the run's H5MD file (default: a temporary one)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "soak.md"), help="the report (default docs/soak.md)")
    args = ap.parse_args(argv)
    if args.steps < 10 or args.sample_every % 10 or (args.window or 10) % 10:
        ap.error("--steps must be >= 10; --window and --sample-every multiples of 10 (the guard's interval)")
    runtime.init("cpu", args.precision, threads=args.threads)
    from taichi_adhesion.io.h5md import open_run
    from taichi_adhesion.params import ModelParams
    from taichi_adhesion.simulate.driver import RunFailed, run

    params = ModelParams()
    window = args.window or max(10, args.steps // 100 * 10)
    monitor = Monitor(window, args.sample_every)
    path = Path(args.run_file or Path(tempfile.mkdtemp()) / "soak.h5")
    t0 = time.monotonic()
    status = "complete"
    try:
        run(path, params, soak_scene(args.steps, params.numerics.dt, args.load), observer=monitor)
    except RunFailed as e:
        status = f"failed: {e}"
    wall = time.monotonic() - t0
    r = open_run(path)
    terms = balance(r, monitor.power)
    text = report(args, int(r.observables["Fx"].step[-1]), wall, monitor, terms, status, params)
    Path(args.out).write_text(text)
    print(text)
    return 0 if status == "complete" else 3


if __name__ == "__main__":
    sys.exit(main())
