"""Where a run comes from: the package's version and commit, the runtime, the author."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

from .. import __version__, runtime


def git_commit() -> str:
    """The repository commit of this package, or 'unknown'."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def metadata(loads: list[float]) -> dict:
    """The metadata a run file of one member per load records (``/taichi_adhesion/metadata``):
    creator version, git commit, arch, backend, precision, threads, author; and, for an
    ensemble, its members."""
    rt = runtime.current()
    meta = {"creator_version": __version__, "git_commit": git_commit(), "arch": rt.arch,
            "backend": rt.backend, "precision": rt.precision,
            "threads": rt.threads if rt.threads is not None else "default",
            "author": os.environ.get("USER", "unknown")}
    if len(loads) > 1:
        meta["ensemble"] = f"{len(loads)} members, loads " + ", ".join(f"{v:g}" for v in loads)
    return meta
