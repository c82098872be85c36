"""Moved to :mod:`taichi_adhesion.analysis.summary`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .analysis import summary

sys.modules[__name__] = summary
