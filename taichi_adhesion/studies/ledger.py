"""The energy ledger on the paper scene (issue 36 item 1; docs/energy_ledger.md): per preset,
a run at P = 25 at the preset's dt and at dt/2, its identity and its mismatch ε."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..analysis.energy import balance
from ..io.h5md import open_run
from ..params import Adhesion
from ..presets import preset
from ..scene import paper
from ..simulate.driver import run


@dataclasses.dataclass(frozen=True)
class Row:
    """One run's books at its end: the preset, its slab, dt, Σ|W|, the identity's residual
    relative to it (largest over the records), ε at the end, the records' largest |ε|, and the
    energy dissipated."""

    preset: str
    slab: str
    dt: float
    scale: float
    identity: float
    mismatch: float
    largest_mismatch: float
    dissipated: float


def measure(name: str, out: Path, *, dt: float | None = None, t_end: float = 20.0,
            columns: int | None = None, rows: int | None = None, load: float = 25.0,
            rule_off: bool = False) -> Row:
    """Run the paper scene at ``load`` to ``t_end`` with the preset ``name`` (its slab resized
    to ``columns`` x ``rows`` if given, its dt replaced if given, its adhesion rule off if
    ``rule_off``: no event switches a force) into ``out`` and read its balance."""
    params = preset(name)
    slab = dataclasses.replace(params.slab, **{k: v for k, v in (("columns", columns),
                                                                   ("rows", rows)) if v})
    numerics = dataclasses.replace(params.numerics, dt=dt or params.numerics.dt)
    params = dataclasses.replace(params, slab=slab, numerics=numerics)
    if rule_off:
        params = dataclasses.replace(params, adhesion=Adhesion(rule="off"))
        name = f"{name}, rule off"
    run(out, params, paper(load).truncated(t_end), progress=False, overwrite=True)
    b = balance(open_run(out))
    scale = float(b.scale[-1])
    return Row(name, f"{slab.columns} x {slab.rows}", params.numerics.dt, scale,
               float(np.max(b.relative_residual)),
               float(b.mismatch[-1]), float(np.max(np.abs(b.mismatch))),
               -float(b.columns["dissipation"][-1]))


def table(rows: list[Row]) -> list[str]:
    """Markdown: each run's books, ε against the dissipated energy D, and per preset
    ε(dt)/ε(dt/2)."""
    out = ["| preset | slab | dt | Σ\\|W\\| | identity: max \\|ΔKE − ΣW\\| / Σ\\|W\\| "
           "| ε at the end | max \\|ε\\| | D | max \\|ε\\| / D | ε(dt)/ε(dt/2) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    by = {(r.preset, r.slab, r.dt): r for r in rows}
    for r in rows:
        half = by.get((r.preset, r.slab, r.dt / 2))
        ratio = f"{r.mismatch / half.mismatch:.3g}" if half and half.mismatch else ""
        out.append(f"| {r.preset} | {r.slab} | {r.dt:g} | {r.scale:.5g} | {r.identity:.2e} | "
                   f"{r.mismatch:.4g} | {r.largest_mismatch:.4g} | {r.dissipated:.5g} | "
                   f"{r.largest_mismatch / r.dissipated:.2%} | {ratio} |")
    return out
