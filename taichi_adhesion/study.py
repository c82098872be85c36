"""Moved to :mod:`taichi_adhesion.studies.study`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .studies import study

if __name__ == "__main__":
    sys.exit(study.main())
sys.modules[__name__] = study
