"""The command line, ``taichi-adhesion`` (``commands``; the studies' subcommands in ``studies``),
and its vocabulary (``args``: exit codes, one-line errors, argument types), which both use.

Names are resolved lazily, so that ``cli.args`` is imported without the commands.
"""
from importlib import import_module
from typing import Any

_LAZY = {"main": "commands", "build_parser": "commands", "EXPORTS": "commands",
         "UsageError": "args", "EXIT_USAGE": "args", "EXIT_FAILED": "args",
         "EXIT_WRITE": "args", "EXIT_INTERRUPTED": "args"}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_LAZY[name]}", __name__), name)
