"""Where a run comes from: the package's version and commit, the runtime, the author.

The commit and the state of the working tree are read once, when this module is imported: a
long-lived process (a study's worker, a soak) records the code it imported, not whatever the
checkout holds when a later run of it starts."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

from .. import __version__, runtime

PACKAGE = Path(__file__).resolve().parent.parent
"""The package's directory: the commit and the tree's state are those of its checkout."""


def _git(args: list[str], where: Path) -> str | None:
    """The output of ``git <args>`` run in *where*, or None when git is missing or fails."""
    try:
        out = subprocess.run(["git", *args], cwd=where, capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def read_commit(where: Path = PACKAGE) -> str:
    """The commit checked out at *where*, or 'unknown' (not a git checkout, no git)."""
    return _git(["rev-parse", "HEAD"], where) or "unknown"


def read_tree(where: Path = PACKAGE) -> str:
    """'clean' when no tracked file under *where* differs from the commit, 'modified' when one
    does, 'unknown' when git cannot tell."""
    status = _git(["status", "--porcelain", "--untracked-files=no", "--", "."], where)
    if status is None:
        return "unknown"
    return "modified" if status else "clean"


_COMMIT = read_commit()
_TREE = read_tree()


def git_commit() -> str:
    """The repository commit of the code this process imported, or 'unknown'."""
    return _COMMIT


def git_tree() -> str:
    """Whether the package's tracked files matched that commit when imported (read_tree)."""
    return _TREE


def metadata(loads: list[float]) -> dict:
    """The metadata a run file of one member per load records (``/taichi_adhesion/metadata``):
    creator version, git commit and the tree's state (read at import), arch, backend,
    precision, threads, author; and, for an ensemble, its members."""
    rt = runtime.current()
    meta = {"creator_version": __version__, "git_commit": git_commit(), "git_tree": git_tree(),
            "arch": rt.arch, "backend": rt.backend, "precision": rt.precision,
            "threads": rt.threads if rt.threads is not None else "default",
            "author": os.environ.get("USER", "unknown")}
    if len(loads) > 1:
        meta["ensemble"] = f"{len(loads)} members, loads " + ", ".join(f"{v:g}" for v in loads)
    return meta
