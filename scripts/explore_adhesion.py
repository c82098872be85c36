"""Run the paper scene at a few loads for one reading of the adhesion rule and print a summary.

    python scripts/explore_adhesion.py --name glue-spread --loads -50,-10,-5,25 --t-end 32 \\
        --set adhesion.rule=glue --set adhesion.detach=displacement --set adhesion.spread=0.5

Runs go to runs/explore/<name>/ and are reused when complete; the table is appended to
runs/explore/<name>/summary.md. Used for calibration (docs/model.md records the outcomes).
"""
from __future__ import annotations

import argparse
import ast
from pathlib import Path

import taichi_adhesion as ta
from taichi_adhesion.h5md import open_run
from taichi_adhesion.runner import sweep
from taichi_adhesion.scene import paper
from taichi_adhesion.summary import HEADER, summarise, table_row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", required=True)
    ap.add_argument("--loads", default="-50,-10,-5,25")
    ap.add_argument("--t-end", type=float, default=32.0)
    ap.add_argument("--set", dest="settings", action="append", default=[])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--window", type=float, default=10.0)
    args = ap.parse_args()
    ta.runtime.init(threads=args.threads)
    groups: dict = {}
    for item in args.settings:
        key, value = item.split("=", 1)
        group, name = key.split(".", 1)
        try:
            value = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            pass
        groups.setdefault(group, {})[name] = value
    params = ta.ModelParams().replace(**groups)
    scene = paper().truncated(args.t_end)
    out = Path("runs/explore") / args.name
    loads = [float(v) for v in args.loads.split(",")]
    paths = sweep(loads, out, params, scene, progress=False)
    lines = [f"## {args.name}: {' '.join(args.settings) or 'defaults'}", HEADER]
    lines += [table_row(summarise(open_run(p), args.window)) for p in paths]
    text = "\n".join(lines)
    print(text, flush=True)
    with open(out / "summary.md", "a") as f:
        f.write(text + "\n\n")


if __name__ == "__main__":
    main()
