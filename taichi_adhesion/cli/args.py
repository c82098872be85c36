"""The command line's vocabulary: its exit codes, its one-line errors, the argument types of its
flags, and the dispatch of a parsed command to its handler, for ``cli.commands`` and
``cli.studies``. Imports only the core layer (``params``: the reading of settings), so the
reading commands never load Taichi.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, Callable, Iterable

from ..params import read_value, setting_groups

PROG = "taichi-adhesion"

EXIT_USAGE, EXIT_FAILED, EXIT_WRITE, EXIT_INTERRUPTED = 2, 3, 4, 130
"""Bad input; a run that blew up (or a study with a failed point); a run file that the file
system refused to write (a full disk, the file-size limit: the file keeps what it committed);
Ctrl-C."""


class UsageError(Exception):
    """Bad command-line input: printed as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump): `taichi-adhesion: error: ...`, exit 2."""

    def error(self, message: str):
        print(f"{PROG}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def number(name: str) -> Callable[[str], float]:
    """The argument type of a number flag ``name``."""
    def parse(text: str) -> float:
        try:
            return float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
    return parse


def load_list(text: str) -> list[float]:
    """The argument type of ``--loads``: comma-separated numbers."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--loads must be comma-separated numbers (e.g. -50,-45,0,25), got {text!r}") from None


def setting(text: str) -> tuple[str, str, Any]:
    """The argument type of ``--set GROUP.FIELD=VALUE``: (group, field, value), the value read
    by ``params.read_value`` (a Python literal, ``inf``/``-inf`` as TOML reads them, or else the
    bare word)."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise argparse.ArgumentTypeError(f"--set expects GROUP.FIELD=VALUE (e.g. bonds.K0=10), got {text!r}")
    key, value = text.split("=", 1)
    group, name = key.split(".", 1)
    return group.strip(), name.strip(), read_value(value)


def grouped(settings: Iterable[tuple[str, str, Any]],
            groups: dict[str, dict[str, Any]] | None = None) -> dict[str, dict[str, Any]]:
    """``--set`` settings (group, field, value) as ``ModelParams.replace`` groups, on top of a
    copy of ``groups`` (``params.setting_groups``: ValueError naming a key that is not
    GROUP.FIELD)."""
    return setting_groups({f"{group}.{name}": value for group, name, value in settings}, groups=groups)


def count(name: str) -> Callable[[str], int]:
    """The argument type of a whole-number flag ``name`` (>= 1)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number >= 1, got {text!r}")
        return value
    return parse


def writable(path: Path) -> None:
    """Refuse (UsageError) a ``path`` this process cannot write."""
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"cannot write {path}: directory {parent} does not exist (create it "
                         f"or choose another path)")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UsageError(f"cannot write {path}: permission denied (choose a writable path)")
    existed = path.exists()
    try:  # the real test (root passes os.access everywhere, /proc refuses even root)
        with open(path, "ab"):
            pass
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror}") from None
    if not existed:
        path.unlink()


def output_dir(text: str) -> Path:
    """An output directory for run files: created if needed, and writable."""
    out_dir = Path(text)
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"--out-dir {out_dir} is not a directory: choose a directory or a new path")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"cannot create {out_dir}: {e.strerror}") from None
    writable(out_dir / "x.h5")
    return out_dir


_DRIVER = __name__.rsplit(".", 2)[0] + ".simulate.driver"
"""The module of RunFailed; looked up among the loaded modules, not imported (it loads Taichi,
which the reading commands never need; a run failure implies that it is loaded)."""
_WRITER = __name__.rsplit(".", 2)[0] + ".io.writer"
"""The module of WriteError, looked up the same way."""


def dispatch(args: argparse.Namespace) -> int:
    """Run ``args.handler(args)`` (each subcommand sets its handler with ``set_defaults``) and
    turn its errors into one line on stderr and an exit status: bad input 2, a failed run 3,
    a run file that cannot be written 4, Ctrl-C 130."""
    try:
        return args.handler(args)
    except UsageError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as e:
        writer = sys.modules.get(_WRITER)
        if writer is not None and isinstance(e, writer.WriteError):
            print(f"{PROG}: run stopped: {e}", file=sys.stderr)
            return EXIT_WRITE
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as e:  # noqa: BLE001 - only RunFailed is handled
        driver = sys.modules.get(_DRIVER)
        if driver is None or not isinstance(e, driver.RunFailed):
            raise
        print(f"{PROG}: run failed: {e}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"\n{PROG}: interrupted (a run file is marked so and goes on with "
              f"`{PROG} run --resume FILE`; a sweep resumes when run again)", file=sys.stderr)
        return EXIT_INTERRUPTED
