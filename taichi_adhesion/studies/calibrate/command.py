"""A calibration search as one call, ``calibrate``: what ``taichi-adhesion calibrate`` does
(its parser is ``cli.studies.register_calibrate``)."""
from __future__ import annotations

from pathlib import Path

from .optuna_search import confirm, optuna_study, search
from .space import load_space
from .table import write_table


def calibrate(space_path: str | Path, out: str | Path | None = None, table: str | Path | None = None,
              trials: int | None = None, n_confirm: int | None = None, *, command: str = "",
              table_only: bool = False, progress: bool = True) -> Path:
    """Run or resume the search of the space file ``space_path`` (``out``, ``table``,
    ``trials``, ``n_confirm``: None for the file's), or with ``table_only`` rewrite its table
    from the search's records and run nothing; return the table's path. ``command``: the
    command line the table names. Bad input raises ``ValueError``."""
    space = load_space(space_path, out, table, trials, n_confirm)
    if table_only:
        study = optuna_study(space)
        return write_table(space, study, confirm(space, study, print, run=False), command)
    search(space, command=command, progress=progress)
    return space.table
