"""Moved to :mod:`taichi_adhesion.plot.figures`; this name stays for imports written before (the same
module object, so that attributes set on it reach the code that uses them)."""
import sys

from .plot import figures

sys.modules[__name__] = figures
