"""Moved: the run driver to :mod:`taichi_adhesion.simulate.driver`, sweeps and the runs chosen by
their files to :mod:`taichi_adhesion.simulate.sweep`, the progress line, the provenance and the
parameter tree to their own modules; this name stays for imports written before."""
from .io.tree import first_difference, recorded_inputs as recorded
from .simulate.driver import (DEFAULT_CHECKPOINT_EVERY, DEFAULT_GUARD_EVERY, SNAPSHOT_FIELDS,
                              RunFailed, RunResult, default_params, resume, run, run_ensemble)
from .simulate.progress import Progress
from .simulate.provenance import git_commit
from .simulate.sweep import is_complete, reusable, run_or_resume, run_path, sweep

__all__ = ["DEFAULT_CHECKPOINT_EVERY", "DEFAULT_GUARD_EVERY", "SNAPSHOT_FIELDS", "Progress",
           "RunFailed", "RunResult", "default_params", "first_difference", "git_commit",
           "is_complete", "recorded", "resume", "reusable", "run", "run_ensemble", "run_or_resume",
           "run_path", "sweep"]
