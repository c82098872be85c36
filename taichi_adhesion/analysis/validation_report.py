"""The sections of docs/validation.md (scripts/validate.py writes it): the claims and their
changes, each preset's scores, its robustness at other speeds and sizes, the convergence in dt
and precision from the bench, and the long soak's report. Reads run files and reports only."""
from __future__ import annotations

import json
from pathlib import Path

from taichi_adhesion.analysis.validation import (CLIP, LEVITATION_LOADS, SPECS, Claim, paper_runs,
                                                 thresholds, total_margin)
from taichi_adhesion.analysis.soak import BEGIN as SOAK_BEGIN
from taichi_adhesion.analysis.soak import END as SOAK_END
from taichi_adhesion.io.h5md import Run, open_run

LOADS = (-50.0, -45.0, *LEVITATION_LOADS, -10.0, -5.0, 0.0, 25.0, 50.0, 75.0, 100.0)


def load_runs(directory: Path) -> dict[float, Run]:
    """The paper-scene run of each of LOADS in ``directory`` (FileNotFoundError naming the
    first missing one and the command that makes it)."""
    runs = {}
    for p in LOADS:
        path = directory / f"paper_P{p:+g}.h5"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run `python scripts/make_figures.py "
                                    f"--preset {directory.name}` first")
        runs[p] = open_run(path)
    return runs


def pcrit_bracket(directory: Path) -> str:
    """The saddle P0 and the detachment threshold (``validation.thresholds``) over every
    complete paper-scene run in the directory (the sweep's and the P_crit bisection's)."""
    return thresholds(paper_runs(directory))


def cell(text: str) -> str:
    """Text for a markdown table cell (|Fx| would end the cell)."""
    return text.replace("|", "\\|")


def claims_section(changes: Path) -> list[str]:
    """What each claim tests, the unit of its margin, where it comes from, the paper's words;
    then the table of every change to the claims and the notes after it (``changes``:
    docs/validation_changes.md)."""
    lines = ["## The claims", "",
             "Each claim's margin is > 0 when it passes (by that much) and < 0 when it fails, in "
             "the unit given; the total counts each margin clipped to "
             f"±{CLIP:g}. Source: \"model text\" (the paper's text on its model and results), "
             "\"experiment\" (the experiment the paper models), \"ours\" (the paper says "
             "nothing of it). A claim whose loads or run file are missing is not evaluated.", "",
             "| claim | regime | test | margin unit | source | the paper's words |",
             "|---|---|---|---|---|---|"]
    lines += [f"| `{s.key}` | {s.regime} | {cell(s.claim)} | {cell(s.unit)} | {s.source} | "
              + cell(" … ".join(f"\"{q}\"" for q in s.quote)) + " |" for s in SPECS]
    lines += ["", "### Changes to the claims (issue 14)", "", *changes_table(changes), ""]
    notes = changes_notes(changes)
    return lines + notes + [""] if notes else lines


def changes_table(path: Path) -> list[str]:
    """The table of ``path`` (docs/validation_changes.md, kept by hand: its header row, rule and
    rows), as written."""
    text = path.read_text().splitlines()
    start = text.index("| where | old | new |")
    end = next((k for k in range(start, len(text)) if not text[k].startswith("|")), len(text))
    return text[start:end]


def changes_notes(path: Path) -> list[str]:
    """The sections of ``path`` (docs/validation_changes.md) after its table, each ``## `` one
    heading level down, as written ([] when it has none)."""
    text = path.read_text().splitlines()
    table = changes_table(path)
    after = text[text.index(table[0]) + len(table):]
    start = next((k for k, line in enumerate(after) if line.startswith("## ")), len(after))
    return one_level_down(after[start:])


def one_level_down(lines: list[str]) -> list[str]:
    """Markdown ``lines`` with every heading one level down (a page's sections copied into
    this one's)."""
    return [("#" + line) if line.startswith("#") else line for line in lines]


SANITY_WHY = ("not counted in the total or in the claims evaluated: no parameter of the searches "
              "can make what each tests fail (the scene's own symmetry gives it), so it checks "
              "the simulation, not the calibration (\"Sanity checks, and the claims that could "
              "not fail\" above; `Spec.sanity` in analysis/claims.py)")
"""Why a preset's sanity checks are not scored, and where that is said."""


def margin_cell(claim: Claim) -> str:
    return "—" if claim.margin is None else f"{claim.margin:+.3g}"


def status_cell(claim: Claim) -> str:
    return "pass" if claim.passed else ("**fail**" if claim.evaluated else "not evaluated")


def sanity_line(claims: list[Claim]) -> str:
    """The sanity checks among ``claims``, each with its margin and status, and why they are
    not scored ('' when there are none)."""
    checks = [f"`{c.key}` {margin_cell(c)} {status_cell(c)}" for c in claims if not c.scored]
    return f"Sanity checks: {', '.join(checks)} — {SANITY_WHY}." if checks else ""


def preset_section(name: str, claims: list[Claim], directory: Path) -> list[str]:
    """One preset's total margin over its scored claims; its sanity checks in a line after it,
    not counted in it (``sanity_line``); every claim's measurement, margin and status (a sanity
    check's marked so); the thresholds over every paper-scene run in ``directory``."""
    scored = [c for c in claims if c.scored]
    sanity = sanity_line(claims)
    lines = [f"## Preset `{name}`", "",
             f"Total margin {total_margin(scored):+.2f} over {sum(c.evaluated for c in scored)} "
             f"claims evaluated; {sum(c.passed for c in scored)} pass.", "",
             *([sanity, ""] if sanity else []),
             "| claim | regime | measured | margin | status |", "|---|---|---|---|---|"]
    lines += [f"| `{c.key}` | {c.regime} | {cell(c.measured)} | {margin_cell(c)} | "
              f"{status_cell(c)}{'' if c.scored else ' (sanity check, not scored)'} |"
              for c in claims]
    return lines + ["", f"Thresholds (every paper-scene run in {directory}, the P_crit bisection's "
                        f"included): {pcrit_bracket(directory)}; the paper: P_crit ≈ −10, the "
                        "saddle.", ""]


def soak_section(path: Path) -> list[str]:
    """The long soak's report (scripts/soak.py writes its part of docs/soak.md, between the
    markers: only that part), one heading level down."""
    if not path.exists():
        return ["## Long soak", "", f"No {path}: run `python scripts/soak.py`.", ""]
    page = path.read_text()
    if SOAK_BEGIN in page and SOAK_END in page:
        page = page.split(SOAK_BEGIN, 1)[1].split(SOAK_END, 1)[0]
    text = page.strip("\n").splitlines()
    return ["## Long soak (copied from docs/soak.md, written by scripts/soak.py)", "",
            *one_level_down(text[1:]), ""]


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
        "| setting | series Fx | D_ind | A | pull mean Fx | D_ind | A |",
        "|---|---|---|---|---|---|---|"]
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


def robustness_section(directory: Path, name: str) -> list[str]:
    """The preset at Vx = 0.5 and 2 and at twice the size (scripts/robustness.py's runs in
    ``directory/robustness``), reported, not scored."""
    from taichi_adhesion.analysis.scalar_claims import (WINDOW, bonded_fraction, carried, far_field,
                                                        far_field_ratio, mean_abs_fx,
                                                        steady_friction)
    from taichi_adhesion.analysis.summary import summarise

    where = directory / "robustness"
    head = [f"## Robustness of `{name}` (reported, not scored)", ""]
    speeds = {}
    for path in sorted(where.glob("paper_vx*_P*.h5")):
        run = open_run(path)
        if run.complete:
            vx = float(path.name.split("_vx")[1].split("_P")[0])
            speeds.setdefault(vx, {})[float(run.parameters["scene"]["load"])] = run
    large = {float(r.parameters["scene"]["load"]): r for r in
             (open_run(p) for p in sorted(where.glob("paper_x2_P*.h5"))) if r.complete}
    if not speeds and not large:
        return head + [f"No runs in {where}: `python scripts/robustness.py --preset {name}` "
                       "makes them (~15 min on 2 cores).", ""]
    dv = open_run(next(iter(where.glob("*.h5")))).parameters["model"]["adhesion"]["dv_crit"]
    lines = head + [f"From `python scripts/robustness.py --preset {name}` (runs in {where}). "
                    "Velocities in units of each run's own Vx; δv_crit is the preset's "
                    f"{dv:g} at every speed (a parameter, not tied to the scene's Vx; the paper "
                    "sets δv_crit = |Vx| = 1).", ""]
    if speeds:
        base = paper_runs(directory, (25.0, -5.0))
        lines += ["| Vx | mean \\|Fx\\| at P = 25 | steady | far field | far/near | carried | "
                  "bonded at P = −5 |", "|---|---|---|---|---|---|---|"]
        for vx, runs in sorted({1.0: base, **speeds}.items()):
            def status(claim):
                return f"{claim.status} ({claim.margin:+.2g})" if claim.evaluated else claim.status
            fx = f"{mean_abs_fx(runs[25.0]):.2f}" if 25.0 in runs else "—"
            bonded = f"{bonded_fraction(runs[-5.0]):.0%}" if -5.0 in runs else "—"
            lines.append(f"| {vx:g} | {fx} | {status(steady_friction(runs))} | "
                         f"{status(far_field(runs))} | {status(far_field_ratio(runs))} | "
                         f"{status(carried(runs))} | {bonded} |")
        lines.append("")
    if large:
        small = paper_runs(directory, (25.0, 100.0))
        lines += ["| size | P | A | mean Fx | τ0 = \\|Fx\\|/A |", "|---|---|---|---|---|"]
        for label, runs in (("paper (R = 30, N = 8000)", small),
                            ("twice (R = 60, N = 32000)", large)):
            for p, run in sorted(runs.items()):
                s = summarise(run, WINDOW)
                tau = abs(s.Fx_slide) / s.A_slide if s.A_slide > 0 else float("nan")
                lines.append(f"| {label} | {p:g} | {s.A_slide:.1f} | {s.Fx_slide:.2f} | "
                             f"{tau:.3f} |")
        lines += ["", "Negative loads at twice the size are not run: scaling them needs that "
                  "slab's own pull-off force (a bisection of its own).", ""]
    return lines
