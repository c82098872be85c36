"""``python -m taichi_adhesion.studies.calibrate``: the same as ``taichi-adhesion calibrate``."""
import sys

from .command import main

sys.exit(main())
