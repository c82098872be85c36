"""Named parameter sets.

- ``paper``: the published numbers with the documented readings (harmonic bonds for Eq. 5,
  U0adh < 0, the tether reading of Eq. 11) — ``ModelParams()``.
- ``calibrated``: the glue reading of Eq. 11 ("shifts this elastic segment together with the
  ball"), detachment by the displacement since attachment at f_crit/K0 = 3 (Section 3's last
  paragraph), thresholds spread ±50 % per attachment, and δv_crit = 1.5 — the best of the glue
  readings (docs/model.md, "Calibration"); its contact never slips, so it drags the slab.
- ``sliding``: the bond that slides (docs/model.md, "A bond that slides"): a tether captured
  within δR_crit onto an anchor just inside the ball surface, which slips tangentially at
  f_shear, breaks at k·|stretch| > f_crit and is re-captured only after leaving the belt, on a slab
  stiff enough (K0) to keep the paper's Lx = 200, Ly = 35. Its values are the best confirmed
  point of the calibration searches (trial 6 of ``examples/calibrate_sliding.toml``,
  docs/calibration_readings.md; confirmed best again among the 20 points of issue 21's wider
  search, docs/calibration_paper_rule.md), rounded to 3 significant digits and confirmed again
  beside each value at ±10 % (``examples/sensitivity_sliding.toml``, docs/sensitivity_sliding.md).
- ``kinetic``: bonds with a lifetime (docs/kinetics.md): ``sliding``'s tether captured onto the
  surface anchor, with Bell kinetics in place of the slip (bound at rate k_on in the belt,
  released at k_off·exp(|f|/f_β), f_crit a deterministic cap), re-captured at once. Its rates,
  cap and anchor are the best confirmed point of ``examples/calibrate_kinetic.toml`` (trial 18,
  docs/calibration_kinetic.md: 10 of 22 claims, 7 of 13 at the held-out loads against
  ``sliding``'s 9, so ``sliding`` stays the default), unrounded.
"""
from __future__ import annotations

from .params import ModelParams

PRESETS = ("paper", "calibrated", "sliding", "kinetic")
DEFAULT = "sliding"
"""The preset of every user-facing entry point (CLI, scripts, studies): the best found so far."""

SLIDING = {
    "bonds": {"K0": 30.0},
    "adhesion": {"rule": "tether", "anchor": "surface", "rest": -0.401,
                 "slip": "tangential", "detach": "stretch", "rearm": "leave", "contact": "kept",
                 "k": 3.0, "f_crit": 4.85, "f_shear": 0.155, "dv_crit": float("inf"),
                 "dR_crit": 1.0, "spread": 0.0},
}
"""The ``sliding`` preset's changes to ``ModelParams()``."""

KINETIC = {
    "bonds": SLIDING["bonds"],
    "adhesion": {**SLIDING["adhesion"], "kinetics": "bell", "slip": "none", "rearm": "immediate",
                 "seed": 0, "k_on": 4.038359990791279, "k_off": 0.04316095470302199,
                 "f_beta": 1.9569212961565328, "f_crit": 6.947844456097138,
                 "rest": -0.20865722990242264},
}
"""The ``kinetic`` preset's changes to ``ModelParams()``."""


def preset(name: str) -> ModelParams:
    if name == "paper":
        return ModelParams()
    if name == "calibrated":
        return ModelParams().replace(adhesion={"rule": "glue", "detach": "displacement",
                                               "k": 1.0, "spread": 0.5, "dv_crit": 1.5})
    if name == "sliding":
        return ModelParams().replace(**SLIDING)
    if name == "kinetic":
        return ModelParams().replace(**KINETIC)
    raise ValueError(f"preset = {name!r} is invalid: allowed values are {', '.join(PRESETS)}")
