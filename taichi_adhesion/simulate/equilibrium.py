"""The slab at mechanical equilibrium, found once by FIRE minimisation and cached on disk.

The paper relaxes for t ∈ [0, 2] only; with the published parameters the slab swells by tens
of percent and breathes slowly, so the protocol starts from a minimised slab instead
(docs/model.md). The cache key is a hash of every parameter that shapes the equilibrium and of
the code that computes it (the lattice and the engine's sources), so a slab minimised by older
code is never read back as today's.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from ..params import ModelParams

SLAB_TERMS = ("repulsion", "attraction", "plate", "bonds")
SLAB_FTOL = 1e-3
"""The starting slab's FIRE force tolerance: ``relaxed_slab``'s default and every caller's
(``simulate.driver.run``, the study, calibrate and bench subcommands). It is part of the slab
cache key, so it is written here only."""


def cache_dir() -> Path:
    """``$TAICHI_ADHESION_CACHE`` or ``~/.cache/taichi_adhesion``."""
    root = os.environ.get("TAICHI_ADHESION_CACHE") or Path.home() / ".cache" / "taichi_adhesion"
    return Path(root)


PACKAGE = Path(__file__).resolve().parents[1]


def source_digest(package: Path) -> str:
    """sha256 of the sources under ``package`` that compute the equilibrium: ``lattice.py``
    (the initial lattice) and every module of ``engine/`` (forces, FIRE, the neighbour grid,
    the PM attraction). Any change there, even one that leaves the slab as it was, makes a new
    key: a needless minimisation is cheap; a stale slab read as today's is not."""
    h = hashlib.sha256()
    for path in sorted([package / "lattice.py", *(package / "engine").glob("*.py")]):
        h.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


@functools.cache
def code_digest() -> str:
    """``source_digest`` of this package, read once per process."""
    return source_digest(PACKAGE)


def cache_key(params: ModelParams, ftol: float, precision: str) -> str:
    """Hash of what the equilibrium depends on (slab, Eq. 2, Eq. 4, bonds, tolerance, precision)
    and of the code that computes it (``code_digest``)."""
    d = params.to_dict()
    relevant = {k: d[k] for k in ("slab", "pair", "plate", "bonds")}
    relevant["numerics"] = {"skin": d["numerics"]["skin"], "margin": d["numerics"]["margin"]}
    relevant["ftol"] = ftol
    relevant["precision"] = precision
    relevant["code"] = code_digest()
    blob = json.dumps(relevant, sort_keys=True).encode()
    return hashlib.sha256(blob).hexdigest()[:20]


def relaxed_slab(params: ModelParams, ftol: float = SLAB_FTOL, max_steps: int = 50_000,
                 use_cache: bool = True, verbose: bool = False) -> np.ndarray:
    """Positions, ndarray(shape=[n, 2]), of the slab minimised without the ball.

    ftol: the largest residual force on a free automaton (default SLAB_FTOL = 1e-3:
    accelerations of 1e-2 with m = 0.1, far below those of the protocol). Raises
    ``RuntimeError`` if FIRE does not reach it within ``max_steps``.
    """
    from .. import runtime
    from ..engine import Simulation

    precision = runtime.current().precision
    path = cache_dir() / f"slab-{cache_key(params, ftol, precision)}.npy"
    if use_cache and path.exists():
        return np.load(path)
    report = (lambda step, f: print(f"  relaxing slab: step {step}, max force {f:.3g}", flush=True)) \
        if verbose else None
    with Simulation(params) as sim:
        sim.set_terms(t for t in SLAB_TERMS if t != "attraction" or params.pair.attraction != "off")
        result = sim.minimise(ftol=ftol, max_steps=max_steps, progress=report)
        positions = sim.positions
    if not result.converged:
        raise RuntimeError(
            f"slab minimisation did not converge: max force {result.max_force:.3g} > ftol = {ftol:g} "
            f"after {result.steps} FIRE steps; raise max_steps or ftol")
    if use_cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp.npy")  # one per process: no write race
        np.save(tmp, positions)
        tmp.replace(path)
    return positions
