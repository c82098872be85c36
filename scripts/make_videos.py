"""Videos S1–S3 of the paper from one command: runs (or reuses) their dense runs, then renders.

    python scripts/make_videos.py                  # paper protocol: runs/ -> videos/
    python scripts/make_videos.py --quick          # small slab, short phases: runs/quick -> videos/quick

S1: P = 25; S2: P = -40 (strong negative load: the ball detaches); S3: P = -5 (weak negative
load: the ball stays in contact) — all with the paper scene (relax, load, pull). V1, V2: P = 25
at the speed study's slowest and fastest pull speeds, Vx = 0.1 over 10 spacings and Vx = 5.623
over 40 (issue 23; the study itself: examples/speed_sweep.toml). Each video is
the three panels of Figures 3–5 through every snapshot of its own run file, which is the paper
scene with a snapshot every few steps (about 150 frames; runs/paper_P+25_snap20.h5 and so on).
A complete run file is never simulated again. Offscreen; H.264 MP4 (yuv420p) via imageio-ffmpeg.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path
from typing import Sequence

from taichi_adhesion.presets import DEFAULT

from make_figures import (DENSE_FRAMES, Job, check_common, dense, ensure_runs, make_parser, protocol,
                          run_file, runs_dir)

VIDEOS = (("S1", 25.0), ("S2", -40.0), ("S3", -5.0))
"""Supplementary Videos S1–S3: name and load P."""
SPEED_VIDEOS = (("V1", 0.1, 10.0, DENSE_FRAMES), ("V2", 5.623, 40.0, 3 * DENSE_FRAMES))
"""The speed study's videos (issue 23, docs/friction.md) at P = 25: name, Vx, the sliding
distance (the slowest speed of examples/speed_sweep.toml over 10 spacings; the fastest over its
40, with three times the snapshots, the pull being a third of that run) and the snapshots."""


def video_jobs(runs: Path, quick: bool, frames: int = DENSE_FRAMES,
               preset_name: str = DEFAULT) -> dict[str, Job]:
    """The dense paper-scene run of each video, by video name: S1–S3 at Vx = 1, V1–V2 at the
    speed study's slowest and fastest speeds (--quick: its short pull at that speed)."""
    params, scenes = protocol(quick, preset_name)
    scene = dense(scenes["paper"], params, frames)
    jobs = {name: Job(run_file(runs, scene, load, True), params, scene.with_load(load),
                      f"{name} P={load:g}") for name, load in VIDEOS}
    for name, vx, distance, snapshots in SPEED_VIDEOS:
        base = scenes["paper"].with_vx(vx)
        if not quick:
            base = base.truncated(sum(p.duration for p in base.phases if p.ball != "pull") + distance / vx)
        fast = dense(dataclasses.replace(base, name=f"paper_vx{vx:g}"), params,
                     snapshots * frames // DENSE_FRAMES)
        jobs[name] = Job(run_file(runs, fast, 25.0, True), params, fast.with_load(25.0),
                         f"{name} P=25 Vx={vx:g}")
    return jobs


def video_name(name: str, load: float) -> str:
    """S1_P25.mp4, S2_P-40.mp4, S3_P-5.mp4, V1_P25.mp4, V2_P25.mp4."""
    return f"{name}_P{load:g}.mp4"


def _render(job: Job, out: Path, cmap: str, fps: float) -> str:
    from taichi_adhesion.plot.video import write_video

    info = write_video(job.path, out, title=f"Video {job.label.split()[0]}", cmap=cmap, fps=fps)
    return (f"{info.path} ({info.frames} frames, {info.width}x{info.height}, "
            f"{info.frames / info.fps:.1f} s of video, {info.wall_s:.0f} s to render)")


def main(argv: Sequence[str] | None = None) -> int:
    ap = make_parser("videos", __doc__)
    ap.add_argument("--fps", type=float, default=15.0, help="frames per second (default 15)")
    ap.add_argument("--only", default=None, help="comma-separated videos, e.g. S1,S3")
    args = ap.parse_args(argv)
    check_common(ap, args)
    if not args.fps > 0:
        ap.error(f"--fps = {args.fps} is invalid: must be > 0")
    runs = runs_dir(args.runs, args.quick, args.preset)
    out = Path(args.out) if args.out else Path("videos") / ("quick" if args.quick else "")
    jobs = video_jobs(runs, args.quick, preset_name=args.preset)
    names = list(jobs)
    if args.only:
        wanted = {n.strip() for n in args.only.split(",") if n.strip()}
        unknown = wanted - set(jobs)
        if unknown:
            ap.error(f"--only: no video(s) {', '.join(sorted(unknown))}; videos are {', '.join(jobs)}")
        names = [n for n in names if n in wanted]
    t0 = time.monotonic()
    print(f"[videos] {'quick' if args.quick else 'full'} protocol: runs in {runs}, videos into {out}",
          flush=True)
    ensure_runs([jobs[n] for n in names], n_jobs=args.jobs, arch=args.arch,
                precision=args.precision, threads=args.threads, tag="videos")
    targets = [(jobs[n], out / video_name(n, jobs[n].scene.load)) for n in names]
    if args.jobs > 1 and len(targets) > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(min(args.jobs, len(targets))) as pool:
            pending = [pool.apply_async(_render, (j, path, args.cmap, args.fps)) for j, path in targets]
            for p in pending:
                print(f"[videos] {p.get()}", flush=True)
    else:
        for j, path in targets:
            print(f"[videos] {_render(j, path, args.cmap, args.fps)}", flush=True)
    print(f"[videos] done in {time.monotonic() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
