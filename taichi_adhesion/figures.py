"""Moved to :mod:`taichi_adhesion.plot.figures`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .plot import figures

sys.modules[__name__] = figures
