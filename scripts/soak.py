"""Soak test (issue 36 item 2): a long run at P = 25 through the production runner (guards,
records, checkpoints), reported per window: throughput and its trend, current memory and its
slope, the file's bytes per record, the far slab's drift and the energy ledger's books; and the
friction of each pull leg. Writes its part of a markdown page (default docs/soak.md) between
the markers <!-- soak:begin --> and <!-- soak:end -->, the rest of the page kept byte for byte.

The scene: relax 2, load 10, then pulls at Vx = ±1 of --leg time units back and forth
(studies/soak.py); the measures: analysis/soak.py; the page: studies/soak_report.py.

    python scripts/soak.py                      # 10^6 steps of the default preset (hours)
    python scripts/soak.py --steps 30000 --out /tmp/soak.md    # shortened
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from taichi_adhesion import presets, runtime
from taichi_adhesion.cli.args import grouped, setting
from taichi_adhesion.simulate.provenance import git_commit
from taichi_adhesion.studies.soak import Monitor, cpu_name, far_automata, soak_scene
from taichi_adhesion.studies.soak_report import Context, report, spliced

ROOT = Path(__file__).resolve().parents[1]


def arguments(argv) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10 ** 6, help="steps to run (default 10^6)")
    ap.add_argument("--preset", choices=presets.PRESETS, default=presets.DEFAULT,
                    help=f"the parameter set (default {presets.DEFAULT}, the default preset)")
    ap.add_argument("--set", action="append", type=setting, default=[],
                    metavar="GROUP.FIELD=VALUE", help="change one parameter (repeatable)")
    ap.add_argument("--load", type=float, default=25.0, help="the load P (default 25)")
    ap.add_argument("--leg", type=float, default=100.0,
                    help="time units of each pull leg (default 100)")
    ap.add_argument("--threads", type=int, default=2, help="CPU threads (default 2)")
    ap.add_argument("--precision", choices=("f64", "f32"), default="f64")
    ap.add_argument("--record-every", type=int, default=10,
                    help="steps between observable records (default 10, the paper scene's)")
    ap.add_argument("--window", type=int, default=None,
                    help="steps per window (default: steps/10, a multiple of 10)")
    ap.add_argument("--run-file", default=None,
                    help="the run's H5MD file (default: a temporary one)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "soak.md"),
                    help="the page to write the report into (default docs/soak.md)")
    args = ap.parse_args(argv)
    if args.steps < 10 or (args.window or 10) % 10:
        ap.error(f"--steps must be >= 10 (got {args.steps}) and --window a multiple of 10, the "
                 f"guard's interval (got {args.window})")
    return args


def main(argv=None) -> int:
    args = arguments(argv)
    runtime.init("cpu", args.precision, threads=args.threads)
    from taichi_adhesion.analysis.energy import balance
    from taichi_adhesion.analysis.soak import leg_friction
    from taichi_adhesion.io.h5md import open_run
    from taichi_adhesion.lattice import triangular
    from taichi_adhesion.simulate.driver import RunFailed, run

    params = presets.preset(args.preset).replace(**grouped(args.set))
    slab, dt = params.slab, params.numerics.dt
    scene = soak_scene(args.steps, dt, args.load, args.leg, args.record_every)
    window = args.window or max(10, args.steps // 100 * 10)
    path = Path(args.run_file or Path(tempfile.mkdtemp()) / "soak.h5")
    far = far_automata(slab.columns, slab.rows, triangular(slab).fixed)
    monitor = Monitor(window, path, far)
    status = "complete"
    try:
        run(path, params, scene, observer=monitor)
    except RunFailed as e:
        status = f"failed: {e}"
    r = open_run(path)
    b = balance(r)
    legs = [(k, p.name, p.vx) for k, p in enumerate(scene.phases) if p.ball == "pull"]
    command = " ".join(["python scripts/soak.py", *(argv if argv is not None else sys.argv[1:])])
    provenance = (
        f"Command: `{command}` — {time.strftime('%Y-%m-%d')}, {platform.machine()} "
        f"({cpu_name()}, {os.cpu_count()} cores), threads: {args.threads}, {args.precision}, "
        f"commit {git_commit()[:7]}. Preset `{args.preset}`"
        f"{''.join(f', {g}.{f} = {v}' for g, f, v in args.set)}: N = {slab.columns * slab.rows}"
        f" ({slab.columns} × {slab.rows}), P = {args.load:g}, dt = {dt:g}; the paper scene's "
        f"relaxation and loading, then pulls at Vx = ±1 of {args.leg:g} time units back and "
        f"forth; a record every {args.record_every} steps, a window every {window} steps.")
    ctx = Context(provenance, status, r.observables["energy_ledger"].step)
    part = report(ctx, monitor.windows, b, leg_friction(r["phase"], r["Fx"], legs))
    out = Path(args.out)
    out.write_text(spliced(out.read_text() if out.exists() else "", part))
    print(part)
    return 0 if status == "complete" else 3


if __name__ == "__main__":
    sys.exit(main())
