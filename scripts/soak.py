"""Soak test: a long run of the P = 25 paper scene at N = 8000 through the production runner
(guards, records, checkpoints), reporting the energy balance, the peak memory and the
throughput per window; writes a markdown report (default docs/soak.md).

The scene: relax 2, load 10 (P = 25), then pulls at Vx = ±1 of 100 time units each, back and
forth, so that the ball stays over the slab for any number of steps (the paper's single pull
would run off the slab after ~170 units). The protocol and its observer: studies/soak.py; the
energy balance of the slab (W_slab = ΔE + D + L + residual): analysis/soak.py.

    python scripts/soak.py                      # 10^6 steps (about 4 h on 2 CPU threads)
    python scripts/soak.py --steps 30000        # shortened
"""
from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from taichi_adhesion import runtime
from taichi_adhesion.analysis.soak import balance
from taichi_adhesion.studies.soak import Monitor, cpu_name, soak_scene

ROOT = Path(__file__).resolve().parents[1]


def report(args, steps_done: int, wall: float, monitor: Monitor, terms: dict, status: str,
           params) -> str:
    a = params.adhesion
    released = monitor.breaks * a.f_crit ** 2 / (2 * a.k) if a.rule == "tether" else 0.0
    w_slab = terms["W_pull"] + terms["W_vertical"]
    stored = terms["dE_kinetic"] + terms["dE_potential"]
    residual = w_slab - stored - terms["dissipated"] - released
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    cpu = cpu_name()
    shortened = "" if args.steps >= 10 ** 6 else (
        f"\n**Shortened run**: {args.steps} steps instead of the default 10^6 (which takes about "
        f"{10 ** 6 / max(steps_done / wall, 1e-9) / 3600:.1f} h at this throughput).\n")
    lines = [
        "# Soak test", "",
        f"Command: `python scripts/soak.py {' '.join(sys.argv[1:])}` — "
        f"{time.strftime('%Y-%m-%d')}, "
        f"{platform.machine()} ({cpu}, {os.cpu_count()} cores), {args.threads} threads, "
        f"{args.precision}, commit {commit}. N = 8000 (paper preset), P = {args.load:g}, "
        "dt = 0.02; "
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
        f"| dissipated by Eqs. 9–10 (sampled every {args.sample_every} steps) | "
        f"{terms['dissipated']:.4g} |",
        f"| released at {monitor.breaks} tether breaks, ≈ breaks × f_crit²/(2k) | {released:.4g} |",
        f"| **residual** W_slab − ΔE − D − L | **{residual:.4g}** "
        f"({100 * residual / max(abs(w_slab), 1e-300):.1f} % of W_slab) |",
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
    ap.add_argument("--run-file", default=None,
                    help="the run's H5MD file (default: a temporary one)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "soak.md"),
                    help="the report (default docs/soak.md)")
    args = ap.parse_args(argv)
    if args.steps < 10 or args.sample_every % 10 or (args.window or 10) % 10:
        ap.error("--steps must be >= 10; --window and --sample-every multiples of 10 "
                 "(the guard's interval)")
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
