"""taichi_adhesion: the movable-automata model of an adhesive sliding contact (Section 3 of
Computation 12, 107, 2024) on CPU and GPU with Taichi.

Names are imported lazily, so that reading and plotting runs (``io``, ``analysis``, ``plot``)
does not load Taichi. The layout and the one-way flow between its subpackages:
docs/architecture.md.
"""
from importlib import import_module
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "runtime": ("runtime", None),
    "engine": ("engine", None),
    "Simulation": ("engine", "Simulation"),
    "BallState": ("engine", "BallState"),
    "GridEscape": ("engine", "GridEscape"),
    "NeighbourOverflow": ("engine", "NeighbourOverflow"),
    "TERMS": ("engine", "TERMS"),
    "Lattice": ("lattice", "Lattice"),
    "triangular": ("lattice", "triangular"),
    "ModelParams": ("params", "ModelParams"),
    "Slab": ("params", "Slab"),
    "Pair": ("params", "Pair"),
    "Plate": ("params", "Plate"),
    "Bonds": ("params", "Bonds"),
    "Ball": ("params", "Ball"),
    "Dissipation": ("params", "Dissipation"),
    "Adhesion": ("params", "Adhesion"),
    "Numerics": ("params", "Numerics"),
    "Scene": ("scene", "Scene"),
    "Phase": ("scene", "Phase"),
    "open_run": ("io.h5md", "open_run"),
    "run": ("simulate.driver", "run"),
    "sweep": ("simulate.sweep", "sweep"),
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'taichi_adhesion' has no attribute {name!r}")
    module, attr = _LAZY[name]
    mod = import_module(f".{module}", __name__)
    value = mod if attr is None else getattr(mod, attr)
    globals()[name] = value
    return value
