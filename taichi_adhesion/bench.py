"""Moved to :mod:`taichi_adhesion.studies.bench`.

This name stays for imports written before: it is the same module object, so that attributes
set on it reach the code that uses them."""
import sys

from .studies import bench

if __name__ == "__main__":
    sys.exit(bench.main())
sys.modules[__name__] = bench
