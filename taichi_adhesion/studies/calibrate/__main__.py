"""``python -m taichi_adhesion.studies.calibrate``: the same as ``taichi-adhesion calibrate``."""
import sys

from ...cli.studies import main

sys.exit(main("calibrate"))
