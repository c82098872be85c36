"""Moved to :mod:`taichi_adhesion.simulate.observables`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .simulate import observables

sys.modules[__name__] = observables
