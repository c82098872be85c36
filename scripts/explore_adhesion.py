"""Run the paper scene at a few loads for one reading of the adhesion rule and print a summary.

    python scripts/explore_adhesion.py --name glue-spread --loads -50,-10,-5,25 --t-end 32 \\
        --set adhesion.rule=glue --set adhesion.detach=displacement --set adhesion.spread=0.5

Runs go to runs/explore/<name>/ and are reused when complete; the table is appended to
runs/explore/<name>/summary.md. Used for calibration (docs/model.md records the outcomes).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import taichi_adhesion as ta
from taichi_adhesion.cli.args import grouped, setting
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.simulate.sweep import sweep
from taichi_adhesion.scene import paper
from taichi_adhesion.analysis.summary import HEADER, slope, summarise, table_row

FRICTION_HEADER = ("| P | Fx/A slide | Fx slope from t0 | Fx slope last window | attached slide |\n"
                   "|---|---|---|---|---|")


def friction_row(run, window: float, t0: float) -> str:
    """Is the friction steady? Least-squares slopes dFx/dt of the recorded Fx over [t0, end] and
    over the last ``window``, Fx/A (A = contact length) and the attached count, both means over
    the last window (nan where the contact is lost)."""
    obs = run.observables
    t, fx = obs["Fx"].time, obs["Fx"].value
    a, na = obs["contact_length"].value, obs["n_attached"].value
    last = t >= t[-1] - window
    since = t >= t0
    ratio = float(fx[last].mean() / a[last].mean()) if a[last].mean() > 0 else float("nan")
    return (f"| {float(run.parameters['scene']['load']):g} | {ratio:.2f} | "
            f"{slope(t[since], fx[since]):.3f} | {slope(t[last], fx[last]):.3f} | "
            f"{na[last].mean():.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", required=True)
    ap.add_argument("--loads", default="-50,-10,-5,25")
    ap.add_argument("--t-end", type=float, default=32.0)
    ap.add_argument("--set", dest="settings", type=setting, action="append", default=[],
                    metavar="GROUP.FIELD=VALUE")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--window", type=float, default=10.0)
    ap.add_argument("--slope-from", type=float, default=17.0,
                    help="start of the fit of the friction slope dFx/dt (default 17)")
    args = ap.parse_args()
    ta.runtime.init(threads=args.threads)
    params = ta.ModelParams().replace(**grouped(args.settings))
    scene = paper().truncated(args.t_end)
    out = Path("runs/explore") / args.name
    loads = [float(v) for v in args.loads.split(",")]
    paths = sweep(loads, out, params, scene, progress=False)
    given = ' '.join(f"{group}.{name}={value}" for group, name, value in args.settings)
    lines = [f"## {args.name}: {given or 'defaults'}", HEADER]
    runs = [open_run(p) for p in paths]
    lines += [table_row(summarise(r, args.window)) for r in runs]
    lines += ["", f"Friction (slope from t0 = {args.slope_from:g}; last window {args.window:g}):",
              FRICTION_HEADER]
    lines += [friction_row(r, args.window, args.slope_from) for r in runs]
    text = "\n".join(lines)
    print(text, flush=True)
    with open(out / "summary.md", "a") as f:
        f.write(text + "\n\n")


if __name__ == "__main__":
    main()
