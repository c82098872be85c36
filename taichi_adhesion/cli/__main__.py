"""``python -m taichi_adhesion.cli``: the same as ``taichi-adhesion``."""
import sys

from .commands import main

sys.exit(main())
