"""The studies' subcommands: ``study``, ``calibrate`` and ``bench``, their parsers and handlers.

Each ``register_*(subparsers)`` adds its subcommand with its handler (``set_defaults(handler=...)``,
run by ``args.dispatch``); the handler reads the flags and calls the study's plain functions
(``studies.study``, ``studies.calibrate``, ``studies.bench``), turning their ``ValueError`` into a
``UsageError`` (exit 2). These subcommands are the studies' only programs: nothing under
``studies/`` runs as ``python -m``.
"""
from __future__ import annotations

import argparse
import shlex
from pathlib import Path
from typing import Any

from .args import UsageError, count, grouped, output_dir, setting


# ----------------------------------------------------------------------------- study

def register_study(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``study`` subcommand to an argparse subparsers object; its handler is
    ``args.handler`` (``cmd_study``)."""
    p = subparsers.add_parser("study", help="run a parameter study (grid or points) on Dask; resumes")
    p.add_argument("study", metavar="STUDY.toml", help="the study file")
    p.add_argument("--out", default=None,
                   help="directory of the run files and the summary (default: the study's `out`)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="a running Dask scheduler (default: start a LocalCluster)")
    p.add_argument("--workers", type=count("--workers"), default=None,
                   help="LocalCluster worker processes (default: one per core)")
    p.add_argument("--set", dest="settings", type=setting, action="append", default=[],
                   metavar="GROUP.FIELD=VALUE", help="a fixed override on top of the file's [set]")
    p.add_argument("--plot", action="store_true", help="draw the phase diagrams (PNG)")
    p.add_argument("--arch", default="cpu", help="cpu (default), gpu, cuda, vulkan or metal")
    p.add_argument("--precision", default="f64", help="f64 (default) or f32")
    p.add_argument("--threads", type=count("--threads"), default=None,
                   help="Taichi CPU threads per worker (default: cores / workers)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(handler=cmd_study)
    return p


def cmd_study(args: argparse.Namespace) -> int:
    """Bad input raises ``UsageError`` (exit 2); failed points ``RunFailed`` (exit 3) after the
    summary is written."""
    from ..runtime import ARCHS, PRECISIONS
    from ..simulate.driver import RunFailed
    from ..studies.study import load_study, plot_study, run_study

    for flag, value, allowed in (("--arch", args.arch, ARCHS), ("--precision", args.precision, PRECISIONS)):
        if value not in allowed:  # checked here, not once per point on the workers
            raise UsageError(f"{flag} = {value!r} is invalid: allowed values are {', '.join(allowed)}")
    if args.scheduler and args.workers is not None:
        raise UsageError("--workers applies to the LocalCluster only, not with --scheduler")
    try:
        study = load_study(args.study, args.out, args.settings)
        output_dir(str(study.out))
        rows = run_study(study, args.scheduler, args.workers, args.arch, args.precision,
                         args.threads, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    paths = plot_study(study, rows) if args.plot else []
    if not args.quiet:
        for path in (study.out / "summary.csv", study.out / "summary.h5", *paths):
            print(path)
    failed = [r for r in rows if r["status"] != "complete"]
    if failed:
        raise RunFailed(f"{len(failed)} of {len(rows)} points failed (summary: {study.out / 'summary.csv'}): "
                        + "; ".join(f"{r['file']}: {r['error'] or r['status']}" for r in failed))
    return 0


# ----------------------------------------------------------------------------- calibrate

def register_calibrate(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``calibrate`` subcommand to an argparse subparsers object (handler
    ``cmd_calibrate``)."""
    p = subparsers.add_parser("calibrate", help="search readings × parameters for the best total "
                                                "margin of the paper's claims; resumes")
    p.add_argument("space", metavar="SPACE.toml", help="the space file")
    p.add_argument("--out", default=None, help="directory of the search (default: the file's `out`)")
    p.add_argument("--table", default=None, help="the generated table (default: the file's `table`, "
                                                 "docs/calibration.md)")
    p.add_argument("--trials", type=count("--trials"), default=None,
                   help="screening trials in all (default: the file's `trials`)")
    p.add_argument("--confirm", type=int, default=None, help="points to confirm (default: the file's)")
    p.add_argument("--table-only", action="store_true",
                   help="rewrite the table from the search's records; run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(handler=cmd_calibrate)
    return p


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Bad input raises ``UsageError`` (exit 2)."""
    from ..studies.calibrate import calibrate

    if args.confirm is not None and args.confirm < 0:
        raise UsageError(f"--confirm must be a whole number >= 0, got {args.confirm}")
    command = shlex.join(["taichi-adhesion", "calibrate", args.space,
                          *[x for flag, v in (("--out", args.out), ("--table", args.table),
                                              ("--trials", args.trials), ("--confirm", args.confirm))
                            if v is not None for x in (flag, str(v))]])
    try:
        table = calibrate(args.space, args.out, args.table, args.trials, args.confirm,
                          command=command, table_only=args.table_only, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.table_only or not args.quiet:
        print(table)
    return 0


# ----------------------------------------------------------------------------- bench

BENCH_OUT = Path("runs/bench")
BENCH_T_END = 60.0


def register_bench(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``bench`` subcommand to an argparse subparsers object (handler ``cmd_bench``)."""
    from ..studies import bench

    p = subparsers.add_parser("bench", description=bench.__doc__.splitlines()[0],
                              help="speed against error over the paper protocol "
                                   "(taichi-adhesion bench --help)")
    p.add_argument("--out", type=Path, default=BENCH_OUT, help="run files and results.json")
    p.add_argument("--report", type=Path, help="write the table (markdown) here")
    p.add_argument("--plot", type=Path, help="write the Pareto plot (PNG) here")
    p.add_argument("--t-end", type=float, default=BENCH_T_END, help="shorten the protocol (default: whole, t = 60)")
    p.add_argument("--only", nargs="+", metavar="LABEL", help="run only these settings (by label prefix)")
    p.add_argument("--set", dest="overrides", type=setting, action="append", default=[],
                   metavar="GROUP.FIELD=VALUE",
                   help="change the base model for every setting (e.g. slab.columns=60)")
    p.set_defaults(handler=cmd_bench)
    return p


def _bench_command(args: argparse.Namespace) -> str:
    """The command line of ``args``, for the report (the flags that differ from their defaults)."""
    words = ["taichi-adhesion", "bench"]
    for flag, value, default in (("--out", args.out, BENCH_OUT), ("--report", args.report, None),
                                 ("--plot", args.plot, None), ("--t-end", args.t_end, BENCH_T_END)):
        if value != default:
            words += [flag, str(value)]
    words += ["--only", *args.only] if args.only else []
    for group, name, value in args.overrides:
        words += ["--set", f"{group}.{name}={value}"]
    return shlex.join(words)


def cmd_bench(args: argparse.Namespace) -> int:
    from ..studies import bench

    try:
        base = grouped(args.overrides)
    except ValueError as e:
        raise UsageError(str(e)) from None
    bench.run_bench(args.out, bench.selected(args.only), base, args.t_end,
                    report=args.report, plot_path=args.plot, command=_bench_command(args))
    return 0


# ----------------------------------------------------------------------------- the table

REGISTER = {"study": register_study, "calibrate": register_calibrate, "bench": register_bench}
"""The studies' subcommands, in the order of ``taichi-adhesion --help``."""
