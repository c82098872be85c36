"""Moved to :mod:`taichi_adhesion.studies.pcrit`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .studies import pcrit

sys.modules[__name__] = pcrit
