"""Moved to :mod:`taichi_adhesion.analysis.fields`; this name stays for imports written before (the same
module object, so that attributes set on it reach the code that uses them)."""
import sys

from .analysis import fields

sys.modules[__name__] = fields
