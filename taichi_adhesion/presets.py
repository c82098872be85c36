"""Named parameter sets.

- ``paper``: the published numbers with the documented readings (harmonic bonds for Eq. 5,
  U0adh < 0, the tether reading of Eq. 11) — ``ModelParams()``.
- ``calibrated``: the fewest changes found so far that keep the paper's regimes under negative
  load while sliding (docs/model.md, "Calibration"): the glue reading of Eq. 11 ("shifts this
  elastic segment together with the ball"), detachment by the displacement since attachment at
  f_crit/K0 = 3 (Section 3's last paragraph), thresholds spread ±50 % per attachment, and
  δv_crit = 1.5. Work in progress: see docs/model.md for what it does and does not reproduce.
"""
from __future__ import annotations

from .params import ModelParams

PRESETS = ("paper", "calibrated")
DEFAULT = "calibrated"
"""The preset of every user-facing entry point (CLI, scripts, studies): the best found so far."""


def preset(name: str) -> ModelParams:
    if name == "paper":
        return ModelParams()
    if name == "calibrated":
        return ModelParams().replace(adhesion={"rule": "glue", "detach": "displacement",
                                               "k": 1.0, "spread": 0.5, "dv_crit": 1.5})
    raise ValueError(f"preset = {name!r} is invalid: allowed values are {', '.join(PRESETS)}")
