"""The kinetic preset's speed studies (issue 35; scripts/kinetic_figures.py): their complete
runs, and the mean field of independent Bell bonds (analysis/bond_kinetics.py), each in series
with the slab's measured surface stiffness, to set beside them."""
from __future__ import annotations

import numpy as np

from taichi_adhesion.analysis import bond_kinetics as bk
from taichi_adhesion.analysis import speeds
from taichi_adhesion.analysis.kinetic_speeds import Found
from taichi_adhesion.params import ModelParams
from taichi_adhesion.simulate.equilibrium import relaxed_slab
from taichi_adhesion.studies.kinetics import surface_stiffness
from taichi_adhesion.studies.study import Study


def runs(study: Study) -> tuple[list[Found], int]:
    """(load, speed, seed, run file, Span) of the study's complete runs, and how many are not."""
    complete, missing = study.complete_runs()
    return [(p.scene.load, p.scene.phases[-1].vx, p.params.adhesion.seed, study.path(p),
             speeds.span(run, study.slide_skip)) for p, run in complete], missing


def mean_field(params: ModelParams, grid: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """τ of the mean field per top-row site over the speeds ``grid``, with κ, k_s and the site
    spacing."""
    a = params.adhesion
    k_s = surface_stiffness(params)
    kappa = 1.0 / (1.0 / a.k + 1.0 / k_s)
    top = np.sort(relaxed_slab(params)[-params.slab.columns:, 0])   # the top row, row-major
    spacing = float(np.median(np.diff(top)))
    tau = np.array([bk.mean_field(v, kappa, a.k_on, a.k_off, a.f_beta, f_crit=a.f_crit).friction
                    for v in grid]) / spacing
    return tau, kappa, k_s, spacing
