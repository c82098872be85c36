"""What a cosmic-ray session database holds once run (scripts/mutation_session.py): the counts
of its mutants by outcome, the survivors by the lines they change, and how many were not run."""
from __future__ import annotations

from pathlib import Path


def changed_lines(diff: str) -> tuple[str, str]:
    """The first removed and added source lines of a mutant's diff that are not blank (its
    stable name; a removed decorator takes the blank lines above it along)."""
    old = next((ln[1:].strip() for ln in diff.splitlines()
                if ln.startswith("-") and not ln.startswith("---") and ln[1:].strip()), "")
    new = next((ln[1:].strip() for ln in diff.splitlines()
                if ln.startswith("+") and not ln.startswith("+++") and ln[1:].strip()), "")
    return old, new


def session_outcome(db: Path) -> tuple[dict[str, int], list[dict], int]:
    """The session's counts (killed, survived, timeout, skipped, error), its survivors (line,
    operator, old and new line) and the number of mutants it has not run."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    counts = {"killed": 0, "survived": 0, "timeout": 0, "skipped": 0, "error": 0}
    survivors = []
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        for item, result in wdb.completed_work_items:
            if result.worker_outcome in (WorkerOutcome.SKIPPED, WorkerOutcome.NO_TEST):
                counts["skipped"] += 1
            elif result.worker_outcome != WorkerOutcome.NORMAL:
                counts["error"] += 1  # the mutation machinery failed: neither killed nor survived
            elif result.output == "timeout":
                counts["timeout"] += 1
            elif result.test_outcome == TestOutcome.SURVIVED:
                counts["survived"] += 1
                mutation = item.mutations[0]
                old, new = changed_lines(result.diff)
                survivors.append({"line": mutation.start_pos[0], "operator":
                                  mutation.operator_name, "old": old, "new": new})
            else:
                counts["killed"] += 1
        pending = wdb.num_work_items - wdb.num_results
    return counts, survivors, pending
