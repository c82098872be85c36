"""The sections of docs/validation.md (analysis/validation_report.py, written by
scripts/validate.py), from a bench results.json and synthetic runs (no simulation)."""
import json
from pathlib import Path

from taichi_adhesion.analysis import validation_report as report

DOCS = Path(__file__).resolve().parents[1] / "docs"
CHANGES = DOCS / "validation_changes.md"


def test_convergence_section_tabulates_dt_halved_and_f32(tmp_path):
    errors = lambda x: {"Fx": x, "indentation": x / 2, "contact_length": x / 4, "mean Fx": x / 8,
                        "mean indentation": x / 16, "mean contact_length": x / 32}
    results = tmp_path / "results.json"
    results.write_text(json.dumps({
        "_config": {}, "reference": {"status": "complete"},
        "default (f64, dt 0.02, PM h 2)": {"errors": errors(0.4)},
        "dt 0.01": {"errors": errors(0.2)}}))
    lines = report.convergence_section(results)
    rows = {line.split(" | ")[0]: line for line in lines if line.startswith("| dt")}
    default = rows["| dt = 0.02, f64 (the figures' setting)"]
    assert default.endswith("| 0.4 | 0.2 | 0.1 | 0.05 | 0.025 | 0.013 |")  # 2 digits
    assert "| 0.2 | 0.1 | 0.05 |" in rows["| dt = 0.01 (halved), f64"]
    assert "not in" in rows["| dt = 0.02, f32"]  # a setting the bench did not run says so


def test_convergence_section_without_a_bench_says_how_to_make_one(tmp_path):
    lines = report.convergence_section(tmp_path / "nothing" / "results.json")
    assert any("taichi-adhesion bench --out" in line for line in lines)


def test_claims_section_lists_every_claim_its_source_words_and_the_changes():
    from taichi_adhesion.analysis.validation import SPECS

    lines = report.claims_section(CHANGES)
    changes = report.changes_table(CHANGES)[2:]  # docs/validation_changes.md's rows
    rows = [line for line in lines if line.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == [s.key for s in SPECS]
    friction = next(r for r in rows if r.startswith("| `levitation`"))
    assert "| model text |" in friction and "It is very small, but it still exists." in friction
    assert "\\|Fx\\|" in friction  # a bar inside a cell is escaped
    assert len(changes) >= 20 and all(row.count(" | ") >= 2 for row in changes)
    assert all(row in lines for row in changes)
    assert sum(line.startswith("| regime") or line.startswith("| —") for line in lines) >= len(changes)


def test_changes_table_is_the_files_table_alone(tmp_path):
    path = tmp_path / "changes.md"
    path.write_text("# Changes\n\nText | with a bar.\n\n| where | old | new |\n|---|---|---|\n"
                    "| regime 1 | a \\| b | c |\n\nAfter.\n")
    assert report.changes_table(path) == ["| where | old | new |", "|---|---|---|",
                                          "| regime 1 | a \\| b | c |"]


def test_changes_notes_are_the_sections_after_the_table_one_level_down(tmp_path):
    path = tmp_path / "changes.md"
    path.write_text("# Changes\n\n## Not a note: before the table\n\n| where | old | new |\n"
                    "|---|---|---|\n| regime 1 | a | b |\n\nAfter the table.\n\n## A note\n\n"
                    "Its text.\n\n### Its part\n\n- a point\n")
    assert report.changes_notes(path) == ["### A note", "", "Its text.", "", "#### Its part", "",
                                          "- a point"]
    path.write_text("| where | old | new |\n|---|---|---|\n| regime 1 | a | b |\n")
    assert report.changes_notes(path) == []


def test_regenerating_the_claims_keeps_every_line_of_validation_md():
    """docs/validation.md's claims part (its changes table, fig4_pair's row, the sanity checks'
    section) is all in what claims_section makes of docs/validation_changes.md: regenerating the
    page drops none of it."""
    doc = (DOCS / "validation.md").read_text().splitlines()
    part = doc[doc.index("## The claims"):next(k for k, line in enumerate(doc)
                                                 if line.startswith("## Preset"))]
    lines = report.claims_section(CHANGES)
    assert "### Sanity checks, and the claims that could not fail (issue 37)" in part
    assert any(line.startswith("| regime 6 (Fig. 4) | `fig4_pair` scored") for line in part)
    assert [line for line in part if line not in lines] == []


def test_preset_section_reports_the_sanity_checks_beside_the_total_not_in_it(tmp_path):
    """fig4_pair (the one sanity check, docs/validation.md) in a line after the total, with its
    margin and status and why it is not scored, and in the table marked so; the total and the
    counts are the scored claims' alone, whether the sanity check passes or fails."""
    from taichi_adhesion.analysis.validation import SPECS

    scored = [s for s in SPECS if not s.sanity][:2]
    pair = next(s for s in SPECS if s.sanity)
    for margin, status in ((0.75, "pass"), (-3.0, "**fail**")):
        claims = [scored[0].result("m", 0.25), pair.result("ω pair", margin),
                  scored[1].result("m", -0.5)]
        lines = report.preset_section("x", claims, tmp_path)
        total = lines.index("Total margin -0.25 over 2 claims evaluated; 1 pass.")
        assert lines[total + 2] == f"Sanity checks: `fig4_pair` {margin:+.3g} {status} — " \
                                   f"{report.SANITY_WHY}."
        assert "analysis/claims.py" in report.SANITY_WHY and "\"Sanity checks" in report.SANITY_WHY
        rows = [line for line in lines if line.startswith("| `")]
        assert [r.split("`")[1] for r in rows] == [c.key for c in claims]
        assert rows[1].endswith(f"| {margin:+.3g} | {status} (sanity check, not scored) |")
    assert report.sanity_line([scored[0].result("m", 0.25)]) == ""  # none: no line
    assert report.sanity_line([pair.not_evaluated("no run")]).startswith(
        "Sanity checks: `fig4_pair` — not evaluated — ")


def test_preset_section_shows_margins_statuses_and_the_total(tmp_path):
    from taichi_adhesion.analysis.validation import SPECS

    claims = [SPECS[0].result("m", 0.25), SPECS[1].result("m", -3.0), SPECS[2].not_evaluated("no run")]
    lines = report.preset_section("x", claims, tmp_path)
    assert "Total margin -0.75 over 2 claims evaluated; 1 pass." in lines
    body = [line for line in lines if line.startswith("| `")]
    assert body[0].endswith("| +0.25 | pass |") and body[1].endswith("| -3 | **fail** |")
    assert body[2].endswith("| — | not evaluated |")


def test_robustness_section_says_how_to_make_its_runs_and_tabulates_tau(tmp_path):
    from test_summary import synthetic

    assert any("python scripts/robustness.py --preset sliding" in line
               for line in report.robustness_section(tmp_path, "sliding"))
    model = {"adhesion": {"dv_crit": float("inf")}, "ball": {"R": 30.0, "gamma": 0.1}}
    (tmp_path / "robustness").mkdir()
    for p, area in ((25.0, 20.0), (100.0, 40.0)):  # Fx = -A/2: τ0 = 0.5
        synthetic(tmp_path / f"paper_P{p:+g}.h5", p, lambda t: 1.0, lambda t, a=area: a, model=model)
    synthetic(tmp_path / "robustness" / "paper_x2_P+50.h5", 50.0, lambda t: 1.0, lambda t: 30.0,
              Fx_of_t=lambda t: -30.0, model=model)  # τ0 = 1
    lines = report.robustness_section(tmp_path, "sliding")
    assert "| paper (R = 30, N = 8000) | 25 | 20.0 | -10.00 | 0.500 |" in lines
    assert "| twice (R = 60, N = 32000) | 50 | 30.0 | -30.00 | 1.000 |" in lines
    assert any("δv_crit is the preset's inf" in line for line in lines)


def test_the_soak_section_copies_only_the_scripts_part_of_the_soak_page(tmp_path):
    """docs/soak.md: scripts/soak.py's part between the markers, then hand-kept sections (faults,
    the kill storm, the guard) that are not the soak's report and stay out of the page."""
    from taichi_adhesion.analysis.soak import BEGIN, END
    from taichi_adhesion.analysis.validation_report import soak_section

    page = tmp_path / "soak.md"
    page.write_text(f"{BEGIN}\n# Soak test\n\nthroughput\n\n## Energy\n\nbooks\n{END}\n\n"
                    "## Faults\n\nby hand\n")
    section = soak_section(page)
    assert section[2:] == ["", "throughput", "", "### Energy", "", "books", ""]
    assert not any("Faults" in line or "by hand" in line or "<!--" in line for line in section)
    page.write_text("# Soak test\n\nthroughput\n")  # a page without markers: all of it
    assert soak_section(page)[2:] == ["", "throughput", ""]
