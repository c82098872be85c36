"""The kill storm (issue 36, item 3): a run SIGKILLed at --kills random moments, a quarter of
them forced inside checkpoint writes, resumed each time with `taichi-adhesion run --resume`,
and its final file compared bitwise with the uninterrupted run's (taichi_adhesion/simulate/
killstorm.py says how the moments are drawn and how a checkpoint write is hit).

    python benchmarks/kill_storm.py                      # 20 kills, 10^5 steps (minutes)
    python benchmarks/kill_storm.py --kills 5 --t-end 100
    python benchmarks/kill_storm.py --run-args "--scene paper --t-end 60 --threads 1 --quiet"

The default run: the sliding preset on a 40 x 12 slab (ball.R = 10), relaxed and loaded at
P = 25, then pulled at Vx = +-1 for 20 time units back and forth (a scene file written to
--dir), to --t-end 2000 (10^5 steps at dt 0.02), a checkpoint every 100 steps, one thread.
Prints each kill and a final one-line verdict; exit 0 when the files are bitwise equal.
"""
from __future__ import annotations

import argparse
import platform
import shlex
import sys
import time
from pathlib import Path

from taichi_adhesion.simulate.killstorm import kill_storm, reciprocating_scene

SLAB = "--preset sliding --set slab.columns=40 --set slab.rows=12 --set ball.R=10"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kills", type=int, default=20, help="SIGKILLs (default 20)")
    ap.add_argument("--forced", type=int, default=None,
                    help="of them forced inside checkpoint writes (default a quarter, >= 1)")
    ap.add_argument("--seed", type=int, default=0, help="the moments' seed (default 0)")
    ap.add_argument("--t-end", type=float, default=2000.0,
                    help="the default run's length (default 2000: 10^5 steps)")
    ap.add_argument("--checkpoint-every", type=int, default=100,
                    help="the default run's steps between checkpoints (default 100)")
    ap.add_argument("--run-args", default=None,
                    help="the run's arguments instead of the default run's (quoted; no --out)")
    ap.add_argument("--dir", default="runs/kill_storm",
                    help="where the scene and the two run files go (default runs/kill_storm)")
    args = ap.parse_args(argv)
    where = Path(args.dir)
    where.mkdir(parents=True, exist_ok=True)
    if args.run_args is None:
        scene = where / "scene.toml"
        scene.write_text(reciprocating_scene(args.t_end))
        run_args = [*shlex.split(SLAB), "--scene", str(scene), "--t-end", repr(args.t_end),
                    "--checkpoint-every", str(args.checkpoint_every), "--threads", "1", "--quiet"]
    else:
        run_args = shlex.split(args.run_args)
    print(f"kill storm: {args.kills} kills, seed {args.seed}, on {platform.machine()}; "
          f"taichi-adhesion run {shlex.join(run_args)}", flush=True)
    t0 = time.monotonic()
    result = kill_storm(run_args, where / "storm.h5", where / "reference.h5", kills=args.kills,
                        forced=args.forced, seed=args.seed,
                        say=lambda text: print(text, flush=True))
    for line in result.differences[:20] + result.leftovers:
        print(f"  {line}")
    print(f"{result.verdict()}; {time.monotonic() - t0:.0f} s in all")
    return 0 if result.equal else 1


if __name__ == "__main__":
    sys.exit(main())
