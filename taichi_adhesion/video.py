"""Moved to :mod:`taichi_adhesion.plot.video`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .plot import video

sys.modules[__name__] = video
