"""P_crit: the load below which adhesion cannot hold the ball (Section 3, "critical negative
load"), found by bisection on the load between a run that detaches and one that keeps contact.

Each probe is a complete run file in ``out_dir`` (reused when complete and of the same model
and scene, else an error naming the first difference; an interrupted probe is resumed, so an
interrupted search resumes); "detached" means no automaton in contact during the final window
of the run
(``summary.RunSummary.detached``).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from ..analysis.summary import summarise
from ..io.h5md import open_run
from ..params import ModelParams
from ..scene import Scene
from ..simulate.sweep import reusable, run_or_resume, run_path


@dataclass(frozen=True)
class PcritResult:
    detaching: float   # the highest load found that detaches
    holding: float     # the lowest load found that keeps contact
    probes: tuple[tuple[float, bool], ...]  # (load, detached) in the order run

    @property
    def estimate(self) -> float:
        return 0.5 * (self.detaching + self.holding)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.holding - self.detaching)


def _detached(load: float, out_dir: Path, params: ModelParams, scene: Scene, window: float,
              progress: bool) -> bool:
    path = run_path(out_dir, scene, load)
    if not reusable(path, params, scene.with_load(load)):  # a complete run of other inputs: ValueError
        run_or_resume(path, params, scene.with_load(load), progress=progress, label=f"pcrit P={load:g}")
    return summarise(open_run(path), window).detached


def find_pcrit(params: ModelParams, scene: Scene, out_dir: str | Path, lo: float = -50.0,
               hi: float = -5.0, tol: float = 1.0, window: float = 5.0,
               progress: bool = True) -> PcritResult:
    """Bisect until the bracket [detaching, holding] has half-width <= tol.

    lo must detach and hi must keep contact; otherwise ``ValueError`` says which end failed.
    """
    if not lo < hi:
        raise ValueError(f"lo = {lo:g} must be below hi = {hi:g}")
    if not tol > 0:
        raise ValueError(f"tol = {tol!r} is invalid: must be > 0")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    probes = []
    for load, want in ((lo, True), (hi, False)):
        d = _detached(load, out_dir, params, scene, window, progress)
        probes.append((load, d))
        if d != want:
            raise ValueError(f"the load {load:g} {'keeps contact' if want else 'detaches'}: "
                             f"it does not bracket P_crit; choose a {'lower' if want else 'higher'} "
                             f"{'--lo' if want else '--hi'}")
    while 0.5 * (hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        d = _detached(mid, out_dir, params, scene, window, progress)
        probes.append((mid, d))
        if progress:
            print(f"[pcrit] P = {mid:g}: {'detaches' if d else 'keeps contact'}", file=sys.stderr)
        lo, hi = (mid, hi) if d else (lo, mid)
    return PcritResult(detaching=lo, holding=hi, probes=tuple(probes))
