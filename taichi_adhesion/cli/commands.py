"""`taichi-adhesion`: run scenes, resume them, sweep loads, inspect, export and repair run files.

Every subcommand's parser is built here or, for the studies' subcommands (study, calibrate,
bench), in ``cli.studies``; each sets its handler (``set_defaults(handler=...)``;
``args.dispatch`` runs it), which calls the plain functions of the layers below.

Bad input exits with status 2 and a one-line message naming the value and what to do; a run
that blows up exits with 3 (its file keeps what it had, its last good checkpoint and the
diagnosis); a run file the file system refuses to write (a full disk, the file-size limit) exits
with 4, the file keeping every record it committed (`run --resume` goes on once there is space);
Ctrl-C exits with 130 after marking the file interrupted (`run --resume` goes on).
The reading commands (`info`, `export`, `repair`) never import Taichi and print only their
output on stdout.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Sequence

from .args import (EXIT_WRITE, PROG, Parser, UsageError, count, dispatch, grouped, load_list,
                   number, output_dir, setting, writable)
from .studies import REGISTER

def _add_model_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", default=None,
                   help="built-in scene (paper, indent, lift, hold, still) or a scene .toml file (default: paper)")
    from ..presets import DEFAULT, PRESETS
    p.add_argument("--preset", default=None,
                   help=f"parameter set: {', '.join(PRESETS)} (default: {DEFAULT}, presets.DEFAULT; "
                        f"paper: the published values; docs/model.md)")
    p.add_argument("--vx", type=number("--vx"), default=None,
                   help="pull speed of every pull phase (non-zero; default: the scene's, "
                        "1 in paper)")
    p.add_argument("--drive", choices=("rigid", "spring"), default=None,
                   help="how every pull phase moves the ball: rigid (at exactly --vx) or spring "
                        "(through a spring of stiffness --k-drive from a stage at --vx; "
                        "docs/model.md, 'The spring drive'; default: the scene's)")
    p.add_argument("--k-drive", type=number("--k-drive"), default=None,
                   help="the spring drive's stiffness (> 0; with --drive spring)")
    p.add_argument("--ball-mass", type=number("--ball-mass"), default=None,
                   help="the ball's mass under the spring drive (default 0: overdamped)")
    p.add_argument("--mobility", type=number("--mobility"), default=None,
                   help="the ball's horizontal mobility under the spring drive (default: "
                        "Eq. 13's ball.gamma)")
    p.add_argument("--t-end", type=number("--t-end"), default=None,
                   help="stop at this simulated time (default: the scene's duration)")
    p.add_argument("--dt", type=number("--dt"), default=None, help="time step (default 0.02)")
    p.add_argument("--set", dest="settings", type=setting, action="append", default=[],
                   metavar="GROUP.FIELD=VALUE",
                   help="override a model parameter, e.g. --set bonds.K0=10 --set adhesion.rule=glue "
                        "(repeatable; groups: slab, pair, plate, bonds, ball, dissipation, adhesion, numerics)")
    p.add_argument("--arch", default=None, help="cpu (default), gpu, cuda, vulkan or metal")
    p.add_argument("--precision", default=None, help="f64 (default) or f32")
    p.add_argument("--threads", type=count("--threads"), default=None, help="CPU threads (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


_MODEL_FLAGS = {"scene": "--scene", "preset": "--preset", "vx": "--vx", "t_end": "--t-end",
                "dt": "--dt", "settings": "--set", "load": "--load", "drive": "--drive",
                "k_drive": "--k-drive", "ball_mass": "--ball-mass", "mobility": "--mobility"}
"""Flags that define a run (which ``run --resume`` takes from the file instead)."""


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="taichi-adhesion", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scene at one load into an H5MD file")
    r.add_argument("--load", type=number("--load"), default=None,
                   help="normal load P (positive presses the ball down; default: the scene's)")
    target = r.add_mutually_exclusive_group(required=True)
    target.add_argument("--out", help="output .h5 file")
    target.add_argument("--resume", metavar="FILE",
                        help="continue a killed or interrupted run from its last checkpoint (the "
                             "model and scene come from FILE)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace an existing --out file (without it, an existing file is refused)")
    r.add_argument("--guard-every", type=count("--guard-every"), default=None,
                   help="steps between stability checks (default 10)")
    r.add_argument("--checkpoint-every", type=count("--checkpoint-every"), default=None,
                   help="steps between checkpoints for --resume (default 500)")
    _add_model_args(r)
    r.set_defaults(handler=cmd_run)
    s = sub.add_parser("sweep", help="run a scene at several loads (resumes: complete runs are skipped)")
    s.add_argument("--loads", type=load_list, default=[-50, -45, -10, -5, 0, 25, 50, 75, 100],
                   help="comma-separated loads (default: the paper's nine)")
    s.add_argument("--out-dir", required=True, help="directory for the run files")
    s.add_argument("--jobs", type=count("--jobs"), default=1, help="runs in parallel processes (default 1)")
    s.add_argument("--ensemble", action="store_true",
                   help="step the loads as one batched ensemble (one process, one set of kernel "
                        "launches; each load still gets its own file)")
    _add_model_args(s)
    s.set_defaults(handler=cmd_sweep)
    c = sub.add_parser("pcrit", help="find the critical negative load P_crit by bisection")
    c.add_argument("--lo", type=number("--lo"), default=-50.0, help="a load that detaches (default -50)")
    c.add_argument("--hi", type=number("--hi"), default=-5.0, help="a load that keeps contact (default -5)")
    c.add_argument("--tol", type=number("--tol"), default=1.0, help="half-width of the result (default 1)")
    c.add_argument("--out-dir", required=True, help="directory for the probe runs (reused: resumes)")
    _add_model_args(c)
    c.set_defaults(handler=cmd_pcrit)
    i = sub.add_parser("info", help="print what a run file holds")
    i.add_argument("file", help="a run file (.h5)")
    i.add_argument("--energy", action="store_true",
                   help="also print the energy balance term by term from the run's energy "
                        "ledger (docs/model.md, \"The energy ledger\")")
    i.set_defaults(handler=cmd_info)
    e = sub.add_parser("export", help="export a run's snapshots for OVITO and ASE (xyz), ParaView "
                                      "(xdmf) or MDAnalysis (h5md)")
    e.add_argument("file", help="the run file (.h5) to export")
    e.add_argument("--format", choices=tuple(EXPORTS), required=True,
                   help="; ".join(f"{k}: {v[1]}" for k, v in EXPORTS.items()))
    e.add_argument("--out", default=None,
                   help="output path (default: beside the run file, suffix .xyz, .xdmf or .h5md); "
                        "never the run file or another run file")
    e.add_argument("--every", type=count("--every"), default=1,
                   help="xyz, h5md: every k-th snapshot (default 1)")
    e.set_defaults(handler=cmd_export)
    p = sub.add_parser("repair", help="make a run whose writer was killed open in any HDF5 reader "
                                      "(h5py, pyh5md, ParaView), keeping every committed record")
    p.add_argument("file", help="the run file (.h5) to repair in place")
    p.add_argument("--force", action="store_true",
                   help="repair even if the process that wrote the file seems alive (a reused id)")
    p.set_defaults(handler=cmd_repair)
    for register in REGISTER.values():  # study, calibrate, bench (cli/studies.py)
        register(sub)
    return ap


EXPORTS = {"xyz": (".xyz", "extended XYZ, full precision, for OVITO and ASE"),
           "xdmf": (".xdmf", "XDMF 3 over the run file, for ParaView and VTK"),
           "h5md": (".h5md", "3D H5MD with units and times, for MDAnalysis")}
"""The export formats: output suffix and what reads them."""


def _runtime(args, arch: str = "cpu", precision: str = "f64", threads: int | None = None) -> None:
    """Initialise Taichi from the flags; the keyword values stand for flags not given."""
    from .. import runtime

    try:
        runtime.init(arch=args.arch or arch, precision=args.precision or precision,
                     threads=args.threads if args.threads is not None else threads)
    except (ValueError, RuntimeError) as e:
        raise UsageError(str(e)) from None


def _model(args) -> tuple:
    from ..params import setting_problem
    from ..scene import SceneError, resolve

    for group, name, value in args.settings:
        problem = setting_problem(group, name)
        if problem:
            raise UsageError(f"--set {group}.{name}={value!r}: {problem}")
    _runtime(args)
    load = getattr(args, "load", None)
    try:
        scene, overrides = resolve(args.scene or "paper", load)
        if args.vx is not None:
            scene = scene.with_vx(args.vx)
        scene = _drive(args, scene)
    except SceneError as e:
        raise UsageError(str(e)) from None
    from .. import presets
    try:
        groups = grouped(args.settings, overrides)
        if args.dt is not None:
            groups.setdefault("numerics", {})["dt"] = args.dt
        params = presets.preset(args.preset or presets.DEFAULT).replace(**groups)
        if args.t_end is not None:
            scene = scene.truncated(args.t_end)
    except (ValueError, TypeError) as e:
        raise UsageError(str(e)) from None
    return params, scene


def _drive(args, scene):
    """``scene`` with the pull phases' drive of --drive, --k-drive, --ball-mass, --mobility."""
    spring = {"--k-drive": args.k_drive, "--ball-mass": args.ball_mass,
              "--mobility": args.mobility}
    given = [flag for flag, value in spring.items() if value is not None]
    if args.drive != "spring":
        if given:
            raise UsageError(f"{given[0]} is a setting of the spring drive: give --drive spring")
        return scene if args.drive is None else scene.with_drive(math.inf)
    if args.k_drive is None:
        raise UsageError("--drive spring needs --k-drive K (the spring's stiffness, > 0)")
    return scene.with_drive(args.k_drive, args.ball_mass or 0.0, args.mobility)


def cmd_run(args) -> int:
    if args.resume is not None:
        return _resume(args)
    out = Path(args.out)
    if os.path.lexists(out) and not args.overwrite:
        from ..io.h5md import is_run_file
        what = f"is a run file (status {_status(out)})" if is_run_file(out) else "exists"
        raise UsageError(f"--out {out} {what}: choose another path, or add --overwrite to replace it")
    writable(out)
    from ..simulate.driver import run
    params, scene = _model(args)
    every = {k: v for k, v in (("guard_every", args.guard_every),
                               ("checkpoint_every", args.checkpoint_every)) if v is not None}
    from ..io.writer import WriteError
    try:
        result = run(out, params, scene, progress=not args.quiet, overwrite=args.overwrite, **every)
    except ValueError as e:  # inputs only the run can check (e.g. a ball started inside the slab)
        raise UsageError(str(e)) from None
    except WriteError as e:
        return _stopped(e, out)
    if not args.quiet:
        print(f"{result.path}: {result.status}, {result.steps} steps in {result.wall_s:.1f} s")
    return 0


def _resume(args) -> int:
    """``run --resume FILE``: the run's own model, scene, settings and (unless given) runtime."""
    from ..io.h5md import open_run
    from ..simulate.driver import resume

    given = [flag for name, flag in _MODEL_FLAGS.items() if getattr(args, name) not in (None, [])]
    given += [flag for flag in ("--guard-every", "--checkpoint-every")
              if getattr(args, flag[2:].replace("-", "_")) is not None]
    given += ["--overwrite"] if args.overwrite else []
    if given:
        raise UsageError(f"{', '.join(given)} cannot change a resumed run (--resume takes the model, "
                         f"scene and settings from {args.resume}): drop them, or start a new run with --out")
    path = Path(args.resume)
    try:
        old = open_run(path)
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot resume {path}: {e}") from None
    writable(path)
    meta = old.metadata
    need, free, where = os.path.getsize(path), *_free_space(path)
    if free < need and not old.complete:
        print(f"{PROG}: run stopped: cannot resume {path}: resume writes a copy of the file "
              f"({_mb(need)}) beside it before replacing it, and {where} allows {_mb(free)}: free "
              f"at least {_mb(need)} (and more for the run to go on), then resume again; "
              f"{path} is left as it was", file=sys.stderr)
        return EXIT_WRITE
    threads = meta.get("threads")
    _runtime(args, arch=meta.get("arch", "cpu"), precision=meta.get("precision", "f64"),
             threads=threads if isinstance(threads, int) else None)
    from ..io.writer import WriteError
    try:
        result = resume(path, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    except WriteError as e:
        return _stopped(e, path)
    if not args.quiet:
        print(f"{result.path}: {result.status}, at step {result.steps} after {result.wall_s:.1f} s")
    return 0


def _stopped(e: OSError, path: Path) -> int:
    """A run (or resume) of ``path`` stopped by a write the file system refused (``e``, a
    WriteError): one line saying what the file keeps and what resume needs; exit 4."""
    scratch = path.with_name(path.name + ".resuming")
    if e.path == str(scratch):  # resume's copy: the file itself is as it was
        scratch.unlink(missing_ok=True)
        print(f"{PROG}: run stopped: cannot resume {path}: writing its copy failed ({e}); the "
              f"copy is removed and {path} is left as it was: resume writes a copy of the file "
              f"({_mb(os.path.getsize(path))}) before replacing it; free at least that much "
              f"beside it, then resume again", file=sys.stderr)
    elif not path.exists():  # the file could not be created: nothing was run
        print(f"{PROG}: run stopped: {e}", file=sys.stderr)
    else:
        print(f"{PROG}: run stopped: {e} (open_run reads them); continue it with "
              f"`{PROG} run --resume {path}` once there is space: resume writes a copy of the "
              f"file ({_mb(os.path.getsize(path))}) before replacing it, so it needs that much "
              f"free beside it, and more for the run to go on", file=sys.stderr)
    return EXIT_WRITE


def _free_space(path: Path) -> tuple[int, str]:
    """The bytes a new file beside ``path`` may take, and what bounds them: the free space of
    its file system, or this process's file-size limit (RLIMIT_FSIZE) if smaller."""
    st = os.statvfs(path.parent if str(path.parent) else ".")
    free, where = st.f_bavail * st.f_frsize, f"the file system of {path.parent or '.'}"
    try:
        import resource
        limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    except (ImportError, OSError, ValueError):
        return free, where
    if limit != resource.RLIM_INFINITY and limit < free:
        return limit, "the process's file-size limit (ulimit -f)"
    return free, where


def _mb(n: int) -> str:
    return f"{n / 1e6:.2f} MB"


def cmd_sweep(args) -> int:
    from ..simulate.sweep import sweep

    out_dir = output_dir(args.out_dir)
    params, scene = _model(args)
    try:
        if args.ensemble and args.jobs > 1:
            raise UsageError(f"--jobs {args.jobs} with --ensemble: an ensemble is one process "
                             f"(set its threads with --threads); choose one of the two")
        paths = sweep(args.loads, out_dir, params, scene, jobs=args.jobs, progress=not args.quiet,
                      ensemble=args.ensemble)
    except ValueError as e:  # inputs only a run can check (e.g. a ball started inside the slab)
        raise UsageError(str(e)) from None
    if not args.quiet:
        for p in paths:
            print(p)
    return 0


def cmd_pcrit(args) -> int:
    from ..studies.pcrit import find_pcrit

    out_dir = output_dir(args.out_dir)
    params, scene = _model(args)
    try:
        res = find_pcrit(params, scene, out_dir, args.lo, args.hi, args.tol, progress=not args.quiet)
    except ValueError as e:
        raise UsageError(str(e)) from None
    print(f"P_crit = {res.estimate:g} ± {res.half_width:g} (detaches at {res.detaching:g}, "
          f"keeps contact at {res.holding:g}; {len(res.probes)} runs)")
    return 0


def _status(path: Path) -> str:
    from ..io.h5md import open_run
    try:
        return open_run(path).status
    except (OSError, ValueError, KeyError):
        return "unreadable"


def cmd_info(args) -> int:
    from ..io.h5md import open_run, plain_readable

    try:
        run = open_run(args.file)
    except (OSError, ValueError) as e:
        raise UsageError(str(e)) from None
    if args.energy:
        from ..analysis.energy import balance, report
        try:
            books = balance(run)
        except ValueError as e:
            raise UsageError(f"{args.file}: {e}") from None
    scene = run.parameters.get("scene", {})
    print(f"{args.file}: status {run.status}{' — ' + run.message if run.message else ''}")
    print(f"  scene {scene.get('name', '?')}, load P = {scene.get('load', '?')}, "
          f"creator {run.metadata.get('creator_version', '?')} ({run.metadata.get('git_commit', '?')[:10]}), "
          f"{run.metadata.get('arch', '?')}/{run.metadata.get('precision', '?')}")
    for name, series in run.observables.items():
        t = series.time
        span = f"t = {t[0]:.4g} … {t[-1]:.4g}" if len(t) else "empty"
        last = series.value[-1] if len(t) else None
        print(f"  observable {name:18s} {len(t):6d} records, {span}, last = {last}")
    for name, series in run.snapshots.items():
        t = series.time
        span = f", t = {t[0]:.4g} … {t[-1]:.4g}" if len(t) else ""
        print(f"  snapshot   {name:18s} {len(t):6d} frames, shape {series.value.shape[1:]}{span}")
    for name, series in run.contact.items():
        t = series.time
        span = f", t = {t[0]:.4g} … {t[-1]:.4g}" if len(t) else ""
        print(f"  contact    {name:18s} {len(t):6d} records, shape {series.value.shape[1:]}{span} "
              f"(the top row's {len(run.contact_automata)} automata and the ball)")
    if args.energy:
        print("\n".join(f"  {line}" for line in report(books)))
    resumable = run.status in ("running", "interrupted")
    if run.checkpoint_step is not None and resumable:  # a complete or failed run is not continued
        print(f"  checkpoint at step {run.checkpoint_step} "
              f"(continue with: taichi-adhesion run --resume {args.file})")
    if not plain_readable(args.file):
        print(f"  open for writing, or its writer was killed: HDF5 readers other than SWMR ones "
              f"(h5py's default, pyh5md, ParaView) open it after: taichi-adhesion repair {args.file}")
    return 0


def cmd_export(args) -> int:
    from ..io.h5md import check_output

    path = Path(args.file)
    if not path.exists():
        raise UsageError(f"no such run file: {path}")
    out = Path(args.out) if args.out else _beside(path, EXPORTS[args.format][0])
    try:
        check_output(out, (path,), "--out")
    except ValueError as e:
        raise UsageError(str(e)) from None
    writable(out)
    try:
        if args.format == "xyz":
            from ..io.xyz import export_xyz
            written = export_xyz(path, out, every=args.every)
        elif args.format == "h5md":
            from ..io.h5md3d import export_h5md3d
            written = export_h5md3d(path, out, every=args.every)
        else:
            if args.every != 1:
                raise UsageError("--every applies to xyz and h5md: the XDMF file describes every snapshot")
            from ..io.h5md import write_xdmf
            written = write_xdmf(path, out)
    except ValueError as e:  # not a run file, no snapshots
        raise UsageError(f"cannot export {path}: {e}") from None
    print(written)
    return 0


def _beside(path: Path, suffix: str) -> Path:
    """``path`` with ``suffix``, or with it appended where that would be ``path`` itself."""
    return path.with_suffix(suffix) if path.suffix != suffix else path.with_name(path.name + suffix)


def cmd_repair(args) -> int:
    from ..io.h5md import repair

    try:
        print(repair(args.file, force=args.force))
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot repair {args.file}: {e}") from None
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``taichi-adhesion ARGS``: parse, run the subcommand's handler, return the exit status."""
    return dispatch(build_parser().parse_args(list(sys.argv[1:] if argv is None else argv)))
