"""Robustness of a preset (issue 21; reported in docs/validation.md, not scored): the paper scene
at other pull speeds and at twice the size, run into ``<runs>/<preset>/robustness/``.

    python scripts/robustness.py [--preset sliding] [--runs runs] [--jobs 2]
    python scripts/validate.py    # then writes the section "Robustness" from these runs

- Vx = 0.5 and 2 (Scene.with_vx) at P = 25 and −5: steady friction, the far field at rest
  (both forms), `carried`, the bonded contact kept at −5. The paper normalises every velocity
  by Vx and defines δv_crit = |Vx|; the runs keep the preset's δv_crit (a parameter, not tied
  to the scene's speed), and the section says which.
- Twice the size (R = 60, a 400 × 80 slab, N = 32000) at the doubled loads P = 50 and 200:
  τ0 = Fx/A over the final window against the paper-size runs' at P = 25 and 100.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from make_figures import Job, ensure_runs, run_file
from taichi_adhesion.presets import DEFAULT, PRESETS, preset
from taichi_adhesion.scene import paper

SPEEDS = (0.5, 2.0)
SPEED_LOADS = (25.0, -5.0)
LARGE = {"slab": {"columns": 400, "rows": 80}, "ball": {"R": 60.0}}
LARGE_LOADS = (50.0, 200.0)
"""Twice the paper's size: loads doubled (P = 25, 100 of the paper-size runs)."""


def speed_scene(vx: float):
    return dataclasses.replace(paper().with_vx(vx), name=f"paper_vx{vx:g}")


def large_scene():
    return dataclasses.replace(paper(), name="paper_x2")


def jobs(runs: Path, preset_name: str) -> list[Job]:
    params = preset(preset_name)
    out = runs / preset_name / "robustness"
    todo = [Job(run_file(out, speed_scene(v), p), params, speed_scene(v).with_load(p),
                f"robustness Vx={v:g} P={p:g}") for v in SPEEDS for p in SPEED_LOADS]
    large = params.replace(**LARGE)
    todo += [Job(run_file(out, large_scene(), p), large, large_scene().with_load(p),
                 f"robustness 2x P={p:g}") for p in LARGE_LOADS]
    return todo


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default=DEFAULT, choices=PRESETS)
    ap.add_argument("--runs", default="runs", help="runs directory (default: runs)")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {args.jobs}")
    ensure_runs(jobs(Path(args.runs), args.preset), n_jobs=args.jobs,
                threads=1 if args.jobs > 1 else None, tag="robustness")
    return 0


if __name__ == "__main__":
    sys.exit(main())
