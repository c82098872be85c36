"""Moved to :mod:`taichi_adhesion.simulate.stability`; this name stays for imports written before (the same
module object, so that attributes set on it reach the code that uses them)."""
import sys

from .simulate import stability

sys.modules[__name__] = stability
