"""taichi_adhesion: the movable-automata model of an adhesive sliding contact (Section 3 of
Computation 12, 107, 2024) on CPU and GPU with Taichi."""
from . import runtime
from .engine import TERMS, BallState, GridEscape, NeighbourOverflow, Simulation
from .lattice import Lattice, triangular
from .params import (Adhesion, Ball, Bonds, Dissipation, ModelParams, Numerics, Pair, Plate,
                     Slab)

__version__ = "0.1.0"

__all__ = ["runtime", "Simulation", "BallState", "GridEscape", "NeighbourOverflow", "TERMS",
           "Lattice", "triangular", "ModelParams", "Slab", "Pair", "Plate", "Bonds", "Ball",
           "Dissipation", "Adhesion", "Numerics", "__version__"]
