"""``python -m taichi_adhesion.cli.storm FD ARM POINT ARGS...``: one run of a kill storm, the
command line ``taichi-adhesion ARGS`` under the storm's checkpoint hook (simulate/killstorm.py,
whose ``run_segment`` starts it as ``HOOK_PROGRAM``). Not a subcommand: only the storm starts it.
"""
import sys
from typing import Sequence

from ..simulate.killstorm import hook_arguments, hooked
from .args import EXIT_USAGE
from .commands import main as cli_main


def main(argv: Sequence[str]) -> int:
    """The storm's run of ``argv`` (``FD ARM POINT ARGS...``); EXIT_USAGE, with a one-line
    error, when the hook's arguments are bad."""
    try:
        fd, arm, point, cli_args = hook_arguments(argv)
    except ValueError as e:
        print(f"taichi_adhesion.cli.storm: {e}", file=sys.stderr)
        return EXIT_USAGE
    return hooked(fd, arm, point, cli_args, cli_main)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
