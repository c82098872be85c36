"""The soak test's energy balance of the slab (scripts/soak.py reports it), from its run file
and the samples of the dissipated power.

E = kinetic + potential, from the records every 10 steps:

  W_slab = −∫F·dX  (the ball's work on the slab: the pull's −∫Fx dX and −∫Fy dY)
  ΔE     = E(end) − E(start)
  D      = ∫ η Σ_pairs w(r)|v_i − v_j|² dt  (Eqs. 9–10), sampled every --sample-every steps
           from positions and velocities (the engine does not accumulate it)
  L      ≈ (tethers seen to break) × f_crit²/(2k): the spring energy released at a break
           (tether rule; breaks counted from the attachment state every 10 steps)
  residual = W_slab − ΔE − D − L: the sampling errors of D and L and the integration error.

The load's own work −∫P dY splits into W_slab's vertical part and the ball's mobility loss
(Eq. 13), reported beside it.
"""
from __future__ import annotations

import numpy as np

from taichi_adhesion.io.h5md import Run


def balance(run: Run, power: list[tuple[float, float]]) -> dict[str, float]:
    """The energy terms of the module docstring, from a run file and the power samples
    ``(t, power)``."""
    t = run.observables["Fx"].time
    F = np.stack([run["Fx"], run["Fz"]], axis=1)
    X = run["ball_position"]
    step_work = -0.5 * (F[1:] + F[:-1]) * np.diff(X, axis=0)  # trapezoid, per component
    E = run["kinetic_energy"] + run["potential_energy"]
    phase = run["phase"].astype(int)
    load = np.where(phase[1:] >= 1, float(run.parameters["scene"]["load"]), 0.0)
    pt, pw = np.array(power).T if power else (np.zeros(1), np.zeros(1))
    return {"W_pull": float(step_work[:, 0].sum()), "W_vertical": float(step_work[:, 1].sum()),
            "W_load": float((-load * np.diff(X[:, 1])).sum()),
            "dE_kinetic": float(run["kinetic_energy"][-1] - run["kinetic_energy"][0]),
            "dE_potential": float(run["potential_energy"][-1] - run["potential_energy"][0]),
            "dissipated": float(np.trapezoid(pw, pt)) if len(pt) > 1 else 0.0,
            "E_start": float(E[0]), "t_end": float(t[-1])}
