"""The optuna search of a calibration: the study in its journal (``optuna_study``, created or
resumed and checked against the space), screening trials in batches (``search``), and the
confirmation of the chosen points (``chosen_values``, ``confirm``).
"""
from __future__ import annotations

import json
import signal
import sys
import threading
import time
from typing import Any, Callable

from ...analysis import validation
from .execution import Point, Runner, make_point, point_runs, run_reusable
from .space import LISTED, Space
from . import records
from .table import describe_values, point_notes, write_table

def optuna_study(space: Space):
    """The optuna study in the out directory (created, or loaded and checked)."""
    try:
        import optuna
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend
    except ImportError:
        raise ValueError("the search needs optuna >= 4: pip install 'taichi_adhesion[calibrate]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space.out.mkdir(parents=True, exist_ok=True)
    journal = space.journal or space.out / "optuna.journal"
    journal.parent.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(journal)))
    study = optuna.create_study(study_name="calibrate", storage=storage, direction="maximize",
                                load_if_exists=True)
    mark = study.user_attrs.get("fingerprint")
    if mark is None:
        study.set_user_attr("space", space.text)
    elif mark != space.fingerprint() and mark != space.named_fingerprint():
        was = study.user_attrs.get("base", {})
        changed = [f"{k} = {was[k]!r} then, {v!r} now" for k, v in space.base().items()
                   if k in was and was[k] != v]
        raise ValueError(f"{journal} holds a search of another space (its [search] preset, "
                         f"sampler or seed, [set], [readings], [space] or [screen] differ from "
                         f"{space.source}'s" + (f"; the base's values changed: {'; '.join(changed)}"
                                                f" — pin the old ones in [set] to resume it"
                                                if changed else "")
                         + f"): choose another --out or journal, or delete {journal}")
    if mark != space.fingerprint():
        study.set_user_attr("fingerprint", space.fingerprint())
        study.set_user_attr("base", space.base())
    n = len(study.get_trials(deepcopy=False))
    # Seeded by the history's length: a resumed search does not repeat its first proposals.
    seed = space.seed + n
    study.sampler = optuna.samplers.TPESampler(seed=seed) if space.sampler == "tpe" else \
        optuna.samplers.RandomSampler(seed=seed)
    return study


def _requeue_stale(study, log: Callable[[str], None]) -> None:
    """Trials left running by a killed search: closed as failed (the table calls them
    interrupted) and their values asked again (their finished runs are reused)."""
    from optuna.trial import TrialState

    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.enqueue_trial(t.params, user_attrs={k: v for k, v in t.user_attrs.items()
                                                  if k == LISTED})
        study.tell(t.number, state=TrialState.FAIL)
        log(f"trial {t.number} was interrupted: asked again with the same values")


def _enqueue_points(space: Space, study, log: Callable[[str], None]) -> None:
    """Queue each [[points]] point not queued before (they are screened first)."""
    queued = {t.user_attrs.get(LISTED) for t in study.get_trials(deepcopy=False)}
    for name, values in space.points:
        if name not in queued:
            study.enqueue_trial(values, user_attrs={LISTED: name})
            log(f"listed point {name!r} queued")


def _record(trial, point: Point) -> None:
    trial.set_user_attr("status", point.status)
    trial.set_user_attr("margins", {c.key: c.margin for c in point.claims})
    trial.set_user_attr("dir", str(point.directory or ""))
    trial.set_user_attr("run_s", round(point.run_s, 1))
    trial.set_user_attr("cpu_s", round(point.cpu_s, 1))
    if point.claims:
        trial.set_user_attr("thresholds", validation.thresholds(
            validation.paper_runs(point.directory, point.protocol.loads)))


def _listed_waiting(study) -> int:
    """Listed points still queued: they count among ``trials``, but each is screened even
    where that makes more than ``trials``."""
    from optuna.trial import TrialState

    return sum(LISTED in t.user_attrs
               for t in study.get_trials(deepcopy=False, states=(TrialState.WAITING,)))


def _done(study) -> int:
    from optuna.trial import TrialState

    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def search(space: Space, *, command: str = "", progress: bool = True) -> list[Point]:
    """Screen until ``space.trials`` trials are complete, then confirm the ``space.top`` best;
    returns the confirmed points. The table is rewritten after every batch."""
    def log(text: str) -> None:
        if progress:
            print(f"[calibrate] {text}", file=sys.stderr, flush=True)

    def on_term(signum, frame):  # SIGTERM: stop like Ctrl-C (the processes' runs are resumable)
        raise KeyboardInterrupt

    study = optuna_study(space)
    _requeue_stale(study, log)
    _enqueue_points(space, study, log)
    old_term = signal.signal(signal.SIGTERM, on_term) \
        if threading.current_thread() is threading.main_thread() else None
    log(f"{space.source}: {_done(study)} of {space.trials} screening trials done; runs in "
        f"{space.out}; table {space.table}")
    started = time.monotonic()
    try:
        runner = Runner(space.screen)
        try:
            while (done := _done(study)) < space.trials or _listed_waiting(study):
                t0 = time.monotonic()
                left = max(space.trials - done, _listed_waiting(study))
                trials = [study.ask(space.distributions()) for _ in range(min(space.batch, left))]
                points = [make_point(space, t.params, space.screen) for t in trials]
                runner.run(points)
                for t, p in zip(trials, points):
                    _record(t, p)
                    study.tell(t, p.total)
                wall = time.monotonic() - t0
                best = study.best_trial
                for t, p in zip(trials, points):
                    done += 1
                    log(f"trial {t.number} ({done}/{space.trials}) {describe_values(p.values)}: total "
                        f"{p.total:+.2f}, {p.status} ({wall:.0f} s for the batch); best so far "
                        f"#{best.number} {best.value:+.2f}")
                write_table(space, study, [], command, time.monotonic() - started)
        except KeyboardInterrupt:
            runner.stop()
            raise
        finally:
            runner.close()
        confirmed = confirm(space, study, log)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
    write_table(space, study, confirmed, command, time.monotonic() - started)
    log(f"wrote {space.table}")
    return confirmed


def best_values(study, k: int) -> list[tuple[int, dict[str, Any]]]:
    """The ``k`` best complete, successful screening trials with distinct values: (number, values)."""
    from optuna.trial import TrialState

    ranked = sorted((t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
                     if str(t.user_attrs.get("status", "")).startswith("complete")),
                    key=lambda t: -t.value)
    out, seen = [], set()
    for t in ranked:
        key = json.dumps(t.params, sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append((t.number, dict(t.params)))
    return out[:k]


def chosen_values(space: Space, study) -> list[tuple[int, dict[str, Any]]]:
    """What is confirmed: the ``space.top`` best screened points, then each [[points]] point
    (whatever its rank) and the best of each ``confirm_each`` choice, without repeats; each
    value set carries ``why`` (for the table)."""
    from optuna.trial import TrialState

    chosen = [(n, {**v, "why": f"top {k + 1}"}) for k, (n, v) in enumerate(best_values(study, space.top))]
    trials = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
              if str(t.user_attrs.get("status", "")).startswith("complete")]
    for name, _ in space.points:
        mine = [t for t in trials if t.user_attrs.get(LISTED) == name]
        if mine:
            chosen.append((mine[0].number, {**mine[0].params, "why": f"listed: {name}"}))
    if space.confirm_each:
        for choice in next(d.choices for d in space.dimensions if d.key == space.confirm_each):
            mine = sorted((t for t in trials if t.params.get(space.confirm_each) == choice),
                          key=lambda t: -t.value)
            if mine:
                chosen.append((mine[0].number, {**mine[0].params,
                                                "why": f"best {space.confirm_each} = {choice}"}))
    out, seen = [], {}
    for number, values in chosen:
        key = json.dumps({k: v for k, v in values.items() if k != "why"}, sort_keys=True)
        if key in seen:
            seen[key]["why"] += f"; {values['why']}"
            continue
        seen[key] = values
        out.append((number, values))
    return out


def confirm(space: Space, study, log: Callable[[str], None], run: bool = True) -> list[Point]:
    """The chosen points (``chosen_values``) on the confirmation protocol (runs reused when
    complete), each one's results recorded in the journal (``records``); ``run`` False: nothing
    run, those whose runs are all complete scored from them (with the recorded times), the
    others given their journal records, the rest left out."""
    chosen = chosen_values(space, study)
    points = [make_point(space, {k: v for k, v in values.items() if k != "why"}, space.confirm)
              for _, values in chosen]
    if not run:
        def complete(p: Point) -> bool:
            try:
                return all(run_reusable(path, p, scene) for path, scene in point_runs(p))
            except ValueError:
                return False

        kept = []
        for k, p in enumerate(points):
            record = records.recorded(study, p)
            if p.ok and complete(p):
                p.claims = validation.evaluate_directory(p.directory, p.protocol.loads)
                p.notes = point_notes(space, p)
                p.run_s, p.cpu_s = (record["run_s"], record["cpu_s"]) if record else (0.0, 0.0)
            elif record is not None:
                records.recall(record, p)
            else:
                continue
            kept.append(k)
        chosen, points = [chosen[k] for k in kept], [points[k] for k in kept]
    elif points:
        log(f"confirming {len(points)} points on {space.confirm.describe()}")
        runner = Runner(space.confirm)
        try:
            runner.run(points)
        except KeyboardInterrupt:
            runner.stop()
            raise
        finally:
            runner.close()
        for p in points:
            p.notes = point_notes(space, p) if p.ok else ""
            records.remember(study, p)
    for (number, values), p in zip(chosen, points):
        p.values = {**p.values, "trial": number, "why": values["why"]}
        if run:
            log(f"confirmed trial {number} {describe_values(p.values)}: total {p.total:+.2f}, "
                f"{p.status}")
    return list(points)
