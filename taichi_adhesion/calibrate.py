"""Moved to :mod:`taichi_adhesion.studies.calibrate`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .studies import calibrate

if __name__ == "__main__":
    sys.exit(calibrate.main())
sys.modules[__name__] = calibrate
