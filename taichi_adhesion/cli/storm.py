"""``python -m taichi_adhesion.cli.storm FD ARM POINT ARGS...``: one run of a kill storm, the
command line ``taichi-adhesion ARGS`` under the storm's checkpoint hook (simulate/killstorm.py,
whose ``run_segment`` starts it as ``HOOK_PROGRAM``). Not a subcommand: only the storm starts it.
"""
import sys

from ..simulate.killstorm import hooked
from .commands import main

if __name__ == "__main__":
    sys.exit(hooked(sys.argv[1:], main))
