"""Moved to :mod:`taichi_adhesion.io.h5md`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .io import h5md

sys.modules[__name__] = h5md
