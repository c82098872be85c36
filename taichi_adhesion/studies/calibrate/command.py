"""A calibration search as one call, ``calibrate``: what ``taichi-adhesion calibrate`` does
(its parser is ``cli.studies.register_calibrate``)."""
from __future__ import annotations

from pathlib import Path

from .optuna_search import confirm, optuna_study, search
from .space import load_space
from .table import write_table


def confirmed_rows(table: Path) -> int:
    """The rows of the "Confirmed" section of an existing table (0: none, or no table)."""
    if not table.exists():
        return 0
    section = table.read_text().split("\n## Confirmed", 1)
    if len(section) < 2:
        return 0
    body = section[1].split("\n## ", 1)[0]
    return sum(1 for line in body.splitlines() if line.startswith("| ") and line[2:3].isdigit())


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
        confirmed = confirm(space, study, print, run=False)
        kept = confirmed_rows(space.table)
        if len(confirmed) < kept:
            raise ValueError(
                f"{space.table} lists {kept} confirmed points and only {len(confirmed)} have "
                f"complete runs under {space.out} or results in the journal (a journal from "
                f"before the confirmations were recorded in it has none): rewriting it would "
                f"drop the others; run the confirmations (the same command without "
                f"--table-only) or write the table elsewhere (--table OTHER.md)")
        return write_table(space, study, confirmed, command)
    search(space, command=command, progress=progress)
    return space.table
