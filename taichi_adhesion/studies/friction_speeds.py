"""The speed study's points read and measured (issue 23; analysis/friction_speeds.py measures
each, scripts/friction_figures.py reports them)."""
from __future__ import annotations

from typing import Any

from taichi_adhesion.analysis.friction_speeds import measure
from taichi_adhesion.studies.study import Study, summary_rows


def measured(study: Study, shear_speed: float) -> list[dict[str, Any]]:
    """The summary rows of a complete study with the contact map's numbers (ValueError naming
    the first point that is not complete)."""
    rows = summary_rows(study)
    missing = [r["file"] for r in rows if r["status"] != "complete"]
    if missing:
        raise ValueError(f"{len(missing)} points of {study.source} are not complete "
                         f"(first: {missing[0]}): run `taichi-adhesion study {study.source}` first")
    for r in rows:
        r.update(measure(study.out / r["file"], r, study.slide_skip, shear_speed))
    return rows
