"""The command line of a calibration search: ``taichi-adhesion calibrate`` (``register``) and
``python -m taichi_adhesion.studies.calibrate`` (``main``)."""
from __future__ import annotations

import argparse
import shlex
from typing import Any, Sequence

from .optuna_search import confirm, optuna_study, search
from .space import load_space
from .table import write_table

def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``calibrate`` subcommand to an argparse subparsers object."""
    from ...cli.args import count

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
    """Bad input raises ``cli.UsageError`` (exit 2)."""
    from ...cli.args import UsageError

    if args.confirm is not None and args.confirm < 0:
        raise UsageError(f"--confirm must be a whole number >= 0, got {args.confirm}")
    command = shlex.join(["taichi-adhesion", "calibrate", args.space,
                          *[x for flag, v in (("--out", args.out), ("--table", args.table),
                                              ("--trials", args.trials), ("--confirm", args.confirm))
                            if v is not None for x in (flag, str(v))]])
    try:
        space = load_space(args.space, args.out, args.table, args.trials, args.confirm)
        if args.table_only:
            study = optuna_study(space)
            print(write_table(space, study, confirm(space, study, print, run=False), command))
            return 0
        search(space, command=command, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if not args.quiet:
        print(space.table)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m taichi_adhesion.studies.calibrate``: the same as ``taichi-adhesion calibrate``."""
    from ...cli.args import standalone
    return standalone(register, "calibrate", argv)
