"""A run's energy balance from its energy ledger (engine/ledger.py; docs/soak.md).

From the first record on, with every quantity a change since then:
- the identity ΔKE = Σ_t W_t + W_glue, the integrator's discrete work–kinetic-energy theorem,
  which holds to round-off; its residual is reported against Σ|W| (the books' scale);
- the mismatch ε = ΔU + Σ_conservative W_t − W_drive − W_events: velocity Verlet's energy
  error (O(dt²) where no force switches; a force that switches inside a step, at an adhesion
  event, adds an error of O(dt) per event).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..terms import CONSERVATIVE, KINETIC, LEDGER


@dataclass(frozen=True)
class Balance:
    """A run's books at each record, as changes since the first: ``time``, ``kinetic`` (ΔKE),
    ``potential`` (ΔU), ``columns`` (each ledger column's change, by name)."""

    time: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    columns: dict[str, np.ndarray]

    def summed(self, names) -> np.ndarray:
        return np.sum([self.columns[c] for c in names], axis=0)

    @property
    def scale(self) -> np.ndarray:
        """Σ|W| over the columns: what the residuals are measured against."""
        return np.sum([np.abs(v) for v in self.columns.values()], axis=0)

    @property
    def residual(self) -> np.ndarray:
        """ΔKE − Σ W over the kinetic columns: round-off only."""
        return self.kinetic - self.summed(KINETIC)

    @property
    def relative_residual(self) -> np.ndarray:
        """|ΔKE − Σ W| against Σ|W| at each record (0 where nothing was booked and ΔKE is 0)."""
        return np.abs(self.residual) / np.maximum(self.scale, np.finfo(float).tiny)

    @property
    def mismatch(self) -> np.ndarray:
        """ε = ΔU + Σ_conservative W − W_drive − W_events (the integration error)."""
        return (self.potential + self.summed(CONSERVATIVE) - self.columns["drive"]
                - self.columns["events"])


def balance(run) -> Balance:
    """The Balance of a run file opened with ``io.h5md.open_run``. ValueError if the run
    records no energy ledger (a file written before it) or no record yet."""
    obs = run.observables
    if "energy_ledger" not in obs:
        raise ValueError("this run records no energy ledger (written before the ledger, "
                         "engine/ledger.py, existed): run it anew to get its balance")
    books = np.asarray(obs["energy_ledger"].value, dtype=np.float64)
    if not len(books):
        raise ValueError("this run has no record yet")
    if books.shape[1] != len(LEDGER):
        raise ValueError(f"the energy ledger has {books.shape[1]} columns; this version reads "
                         f"{len(LEDGER)} ({', '.join(LEDGER)})")
    kinetic = np.asarray(obs["kinetic_energy"].value, dtype=np.float64)
    potential = np.asarray(obs["potential_energy"].value, dtype=np.float64)
    change = books - books[0]
    return Balance(time=np.asarray(obs["energy_ledger"].time, dtype=np.float64),
                   kinetic=kinetic - kinetic[0], potential=potential - potential[0],
                   columns={c: change[:, k] for k, c in enumerate(LEDGER)})


def report(b: Balance) -> list[str]:
    """The balance at the last record, term by term, as lines of text."""
    scale = b.scale[-1]
    lines = [f"energy ledger, t = {b.time[0]:.6g} … {b.time[-1]:.6g} ({len(b.time)} records): "
             "changes since the first record"]
    lines += [f"  {name:16s} {b.columns[name][-1]: .10e}" for name in LEDGER]
    lines.append(f"  {'ΔKE':16s} {b.kinetic[-1]: .10e}")
    lines.append(f"  {'ΔU':16s} {b.potential[-1]: .10e}")
    relative = abs(b.residual[-1]) / scale if scale > 0 else 0.0
    lines.append(f"  identity ΔKE − Σ W (kinetic columns) = {b.residual[-1]:.3e}, "
                 f"{relative:.2e} of Σ|W| = {scale:.6g}; largest over the records "
                 f"{np.max(np.abs(b.residual)):.3e}")
    eps = b.mismatch
    lines.append(f"  mismatch ε = ΔU + Σ W (conservative) − W_drive − W_events = {eps[-1]:.6e} "
                 f"(the integration error); largest |ε| {np.max(np.abs(eps)):.6e}")
    return lines
