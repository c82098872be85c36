"""Videos S1–S3 of the paper from one command: runs (or reuses) their dense runs, then renders.

    python scripts/make_videos.py                  # paper protocol: runs/ -> videos/
    python scripts/make_videos.py --quick          # small slab, short phases: runs/quick ->
                                                   # videos/quick

S1: P = 25; S2: P = -40 (strong negative load: the ball detaches); S3: P = -5 (weak negative
load: the ball stays in contact) — all with the paper scene (relax, load, pull). V1, V2: P = 25
at the speed study's slowest and fastest pull speeds, Vx = 0.1 over 10 spacings and Vx = 5.623
over 40 (issue 23; the study itself: examples/speed_sweep.toml). Each video is
the three panels of Figures 3–5 through every snapshot of its own run file, which is the paper
scene with a snapshot every few steps (about 150 frames; runs/paper_P+25_snap20.h5 and so on).
A complete run file is never simulated again. Offscreen; H.264 MP4 (yuv420p) via imageio-ffmpeg.
The runs: studies/paper_figures.py (video_jobs); the rendering: plot/video.py.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Sequence

from taichi_adhesion.studies.paper_figures import Job, ensure_runs, runs_dir, video_jobs, video_name

from make_figures import check_common, make_parser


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
            ap.error(f"--only: no video(s) {', '.join(sorted(unknown))}; "
                     f"videos are {', '.join(jobs)}")
        names = [n for n in names if n in wanted]
    t0 = time.monotonic()
    print(f"[videos] {'quick' if args.quick else 'full'} protocol: runs in {runs}, "
          f"videos into {out}",
          flush=True)
    ensure_runs([jobs[n] for n in names], n_jobs=args.jobs, arch=args.arch,
                precision=args.precision, threads=args.threads, tag="videos")
    targets = [(jobs[n], out / video_name(n, jobs[n].scene.load)) for n in names]
    if args.jobs > 1 and len(targets) > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(min(args.jobs, len(targets))) as pool:
            pending = [pool.apply_async(_render, (j, path, args.cmap, args.fps))
                       for j, path in targets]
            for p in pending:
                print(f"[videos] {p.get()}", flush=True)
    else:
        for j, path in targets:
            print(f"[videos] {_render(j, path, args.cmap, args.fps)}", flush=True)
    print(f"[videos] done in {time.monotonic() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
