"""The Taichi engine: the only package that owns Taichi fields and kernels."""
from .grid import GridEscape, NeighbourOverflow
from .minimise import MinimiseResult
from .simulation import BallState, Simulation, default_terms
from ..terms import TERMS

__all__ = ["Simulation", "BallState", "MinimiseResult", "GridEscape", "NeighbourOverflow",
           "TERMS", "default_terms"]
