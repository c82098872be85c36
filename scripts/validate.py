"""Check the paper's claims, regime by regime, on the runs of each preset; write
docs/validation.md. Exits non-zero when a claim of the checked preset fails.

    python scripts/validate.py [--runs runs] [--presets calibrated,paper] [--out docs/validation.md]
        [--bench runs/bench/results.json]

It reads what `python scripts/make_figures.py --preset NAME` produced in runs/NAME/ (it simulates
nothing): the paper-scene runs (regimes 1–5), the run files of Figures 3–5 (regime 6, the field
claims; a missing one is reported as not checked) and the P_crit probes of `taichi-adhesion pcrit`
if present; the convergence when dt is halved and f32 replaces f64 comes from the results.json
of `taichi-adhesion bench` (--bench).
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import sys
from pathlib import Path

from taichi_adhesion.h5md import open_run
from taichi_adhesion.summary import summarise
from taichi_adhesion.validation import FIELD_CONVENTIONS, evaluate, evaluate_fields

LOADS = (-50.0, -45.0, -10.0, -5.0, 0.0, 25.0, 50.0, 75.0, 100.0)


def load_runs(directory: Path) -> dict[float, object]:
    runs = {}
    for p in LOADS:
        path = directory / f"paper_P{p:+g}.h5"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run `python scripts/make_figures.py "
                                    f"--preset {directory.name}` first")
        runs[p] = open_run(path)
    return runs


def pcrit_bracket(directory: Path) -> str:
    """The tightest detach/contact bracket among the paper-scene runs in the directory."""
    detach, hold = [], []
    for path in directory.glob("paper_P*.h5"):
        if "_snap" in path.name:
            continue
        run = open_run(path)
        if not run.complete:
            continue
        s = summarise(run, 5.0)
        (detach if s.detached else hold).append(s.load)
    neg_hold = [p for p in hold if p < 0]
    if not detach or not neg_hold:
        return "not bracketed by the runs present"
    lo, hi = max(detach), min(p for p in hold if p > max(detach))
    return f"{0.5 * (lo + hi):g} ± {0.5 * (hi - lo):g} (detaches at {lo:g}, keeps contact at {hi:g})"


def soak_section(path: Path) -> list[str]:
    """The long soak's report (scripts/soak.py writes docs/soak.md), one heading level down."""
    if not path.exists():
        return ["## Long soak", "", f"No {path}: run `python scripts/soak.py`.", ""]
    text = path.read_text().splitlines()
    return ["## Long soak (copied from docs/soak.md, written by scripts/soak.py)", "",
            *[("#" + line) if line.startswith("#") else line for line in text[1:]], ""]


CONVERGENCE_ROWS = (("default (f64, dt 0.02", "dt = 0.02, f64 (the figures' setting)"),
                    ("dt 0.01", "dt = 0.01 (halved), f64"), ("f32", "dt = 0.02, f32"))


def convergence_section(results: Path) -> list[str]:
    """dt halved and f32 for f64, from the speed-against-error bench (``taichi-adhesion bench``
    writes results.json): the errors of the key observables against its reference run."""
    head = ["## Convergence: dt halved, f32 for f64", ""]
    if not results.exists():
        return head + [f"No {results}: run `taichi-adhesion bench --out {results.parent}`.", ""]
    data = json.loads(results.read_text())
    out = head + [
        f"From `taichi-adhesion bench --out {results.parent}` ({results}; the paper protocol at "
        "P = 25, N = 8000, t = 60): relative errors against the bench's reference run (f64, "
        "dt = 0.005, PM h = 1, the pair Gaussians by the exponential). \"series\": RMS over "
        "t ∈ [2, 60]; \"pull mean\": of the mean over the pull. The series of one run decorrelate "
        "from another's after the first attach/detach events (docs/performance.md), so the pull "
        "means are the converging quantities.", "",
        "| setting | series Fx | D_ind | A | pull mean Fx | D_ind | A |", "|---|---|---|---|---|---|---|"]
    for prefix, label in CONVERGENCE_ROWS:
        match = [v for k, v in data.items() if k.startswith(prefix) and "errors" in v]
        if not match:
            out.append(f"| {label} | not in {results} | | | | | |")
            continue
        e = match[0]["errors"]
        cols = [e.get(k, float("nan")) for k in ("Fx", "indentation", "contact_length", "mean Fx",
                                                  "mean indentation", "mean contact_length")]
        out.append(f"| {label} | " + " | ".join(f"{c:.2g}" for c in cols) + " |")
    return out + [""]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--presets", default="calibrated,paper",
                    help="presets to report; the first one decides the exit status")
    ap.add_argument("--out", default="docs/validation.md")
    ap.add_argument("--bench", default="runs/bench/results.json",
                    help="the bench's results.json, for the dt and precision convergence")
    args = ap.parse_args()
    presets = [p.strip() for p in args.presets.split(",") if p.strip()]
    lines = ["# Validation: the paper's claims, regime by regime", "",
             f"Generated by `python scripts/validate.py` on {datetime.date.today()} "
             f"({platform.machine()}) from the runs of `python scripts/make_figures.py --preset NAME` "
             "(N = 8000, f64, dt = 0.02, the paper scene to t = 60; the indent and lift scenes of "
             "Figures 4–5 to t = 20). Regime 6 checks the field claims of Figures 3–5 on the run "
             "files the figures are drawn from.", "", FIELD_CONVENTIONS, ""]
    status = 0
    for k, name in enumerate(presets):
        directory = Path(args.runs) / name
        try:
            runs = load_runs(directory)
        except FileNotFoundError as e:
            print(f"validate: {e}", file=sys.stderr)
            return 2
        claims = evaluate(runs) + evaluate_fields(directory)
        lines += [f"## Preset `{name}`", "", "| regime | the paper's claim | measured | pass |",
                  "|---|---|---|---|"]
        cell = lambda text: text.replace("|", "\\|")  # |Fx| inside a markdown table cell
        lines += [f"| {c.regime} | {cell(c.claim)} | {cell(c.measured)} | "
                  f"{'pass' if c.passed else '**fail**'} |" for c in claims]
        lines += ["", f"P_crit (bisection runs and sweep in {directory}): {pcrit_bracket(directory)}; "
                  "the paper: ≈ −10.", ""]
        failed = [c.regime for c in claims if not c.passed]
        print(f"[validate] {name}: {len(claims) - len(failed)}/{len(claims)} claims pass"
              + (f"; failing: {', '.join(dict.fromkeys(failed))}" if failed else ""))
        if k == 0 and failed:
            status = 1
    lines += convergence_section(Path(args.bench))
    lines += soak_section(Path(args.out).parent / "soak.md")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"[validate] wrote {args.out}")
    return status


if __name__ == "__main__":
    sys.exit(main())
