"""One cosmic-ray session per module (scripts/mutation_scores.py): its config from pyproject's
[tool.cosmic-ray], the unmutated and sentinel checks, the run in a separate worktree, and its
counts and survivors read back from the session database."""
from __future__ import annotations

import datetime
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

from mutation_db import session_outcome


def git(tree: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(tree), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def cosmic_config(module: str, settings: dict) -> dict:
    """The cosmic-ray session config of one module, from pyproject's [tool.cosmic-ray]."""
    tests = settings["modules"].get(module)
    if tests is None:
        raise SystemExit(f"{module!r} has no test files in [tool.cosmic-ray.modules]; "
                         f"configured: {', '.join(settings['modules'])}")
    cfg = {k: v for k, v in settings.items() if k not in ("modules", "timeouts")}
    cfg["module-path"] = module
    cfg["timeout"] = float(settings["timeouts"].get(module, settings["timeout"]))
    cfg["test-command"] = f"{settings['test-command']} {' '.join(tests)}"
    return cfg


def mutant_env(tree: Path, work: Path) -> dict[str, str]:
    """The environment of the tests run on mutants: the worktree's package first, no bytecode
    written, and a Taichi kernel cache of the session's own (a test killed at its timeout can
    leave a stale lock in the cache it was writing, which would block the user's cache)."""
    return dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1",
                TI_OFFLINE_CACHE_FILE_PATH=str(work / "ticache"))


def mutant_killed(tree: Path, module: str, old: str, new: str, tests: list[str], env: dict,
                  line: int | None = None) -> bool | None:
    """Write one mutant by hand into the tree's module (the text ``old`` → ``new``: on ``line``,
    which must read ``old``, or where it occurs once; else None), run ``tests`` on it and
    restore the file: whether they fail."""
    path = tree / module
    source = path.read_text()
    lines = source.splitlines(keepends=True)
    if line is not None and lines[line - 1].strip() == old:
        lines[line - 1] = lines[line - 1].replace(old, new)
        mutated = "".join(lines)
    elif line is None and source.count(old) == 1:
        mutated = source.replace(old, new)
    else:
        return None
    path.write_text(mutated)
    try:
        return subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                               *tests], cwd=tree, env=env, capture_output=True).returncode != 0
    finally:
        path.write_text(source)


def sentinel_killed(tree: Path, module: str, sentinel: dict, env: dict) -> None:
    """Require the module's known mutant to fail its test: the proof that the tests run the
    mutated file (Taichi compiles a kernel from its source; a cached kernel or another copy of
    the package would let every mutant survive)."""
    killed = mutant_killed(tree, module, sentinel["old"], sentinel["new"], [sentinel["test"]], env)
    if killed is None:
        raise SystemExit(f"the sentinel {sentinel['old']!r} is not once in {module}: update it")
    if not killed:
        raise SystemExit(f"{sentinel['test']} passes with {sentinel['new']!r} in {module}: "
                         "the tests do not run the mutated source, a score would mean nothing")


def recheck(module: str, tree: Path, settings: dict, result: dict, work: Path) -> dict:
    """Every survivor of the stored full pass run again against the tree's tests (the module
    unchanged since): those now killed, with the commit."""
    if git(tree, "status", "--porcelain", "--", module):
        raise SystemExit(f"{tree / module} differs from its commit: restore it before scoring")
    if git(tree, "diff", "--stat", result["commit"], "HEAD", "--", module):
        raise SystemExit(f"{module} changed since {result['commit']}: score it in full")
    env = mutant_env(tree, work)
    tests = settings["modules"][module]
    killed = [s for s in result["survivors"]
              if mutant_killed(tree, module, s["old"], s["new"], tests, env, s["line"])]
    return {**result, "rechecked": {"commit": git(tree, "rev-parse", "--short", "HEAD"),
                                    "killed": killed, "tests": tests}}


def resumable(db: Path, started: Path, config: Path, text: str, commit: str, tree: Path) -> None:
    """Refuse to resume a session that is not there, was started at another commit or with
    another config ``text`` (its results would mix two versions of the module or its tests)."""
    if not all(p.exists() for p in (db, started, config)):
        raise SystemExit(f"no stopped session to resume: {db}, {started} or {config} is missing; "
                         "score the module without --resume")
    if config.read_text() != text:
        raise SystemExit(f"the session in {db} ran another config ({config}; the tests or "
                         "operators in pyproject.toml changed since): score it without --resume")
    first = started.read_text().strip()
    if first != commit:
        raise SystemExit(f"the session in {db} was started at {first}, the tree is at {commit}: "
                         f"`git -C {tree} checkout -q --detach {first}` to resume it, or score "
                         "the module without --resume")


def score(module: str, tree: Path, settings: dict, work: Path, resume: bool = False) -> dict:
    """Run every mutant of `module` in `tree`; its counts and survivors. With ``resume``, run
    only the mutants a stopped session of the same commit left (its database in ``work``)."""
    import toml  # cosmic-ray's own dependency; its config is TOML with a [cosmic-ray] table

    cfg = cosmic_config(module, settings)
    if git(tree, "status", "--porcelain", "--", module):
        raise SystemExit(f"{tree / module} differs from its commit: restore it before scoring")
    env = mutant_env(tree, work)
    found = subprocess.run([sys.executable, "-c", "import taichi_adhesion as t; print(t.__file__)"],
                           cwd=tree, env=env, capture_output=True, text=True).stdout.strip()
    if not found.startswith(str(tree.resolve())):
        raise SystemExit(f"taichi_adhesion imports from {found!r}, not from the tree {tree}")
    for pyc in (tree / module).parent.glob(f"__pycache__/{Path(module).stem}.*.pyc"):
        pyc.unlink()  # no stale bytecode: each mutant is compiled from its source
    commit = git(tree, "rev-parse", "--short", "HEAD")
    name, text = module.replace("/", "_"), toml.dumps({"cosmic-ray": cfg})
    config, db, started = (work / f"{name}.{ext}" for ext in ("toml", "sqlite", "commit"))
    if resume:
        resumable(db, started, config, text, commit, tree)
    baseline = subprocess.run(shlex.split(cfg["test-command"]), cwd=tree, env=env,
                              capture_output=True, text=True)
    if baseline.returncode:
        raise SystemExit(f"the tests of {module} fail unmutated:\n{baseline.stdout[-2000:]}")
    work.mkdir(parents=True, exist_ok=True)
    config.write_text(text)
    if module in settings.get("sentinels", {}):
        sentinel_killed(tree, module, settings["sentinels"][module], env)
    steps = [["cosmic-ray", "exec", config, db]]
    if not resume:
        db.unlink(missing_ok=True)
        started.write_text(commit + "\n")
        steps = [["cosmic-ray", "init", config, db], ["cr-filter-operators", db, config], *steps]
    for cmd in steps:
        subprocess.run([str(c) for c in cmd], cwd=tree, env=env, check=True)
    if git(tree, "status", "--porcelain", "--", module):
        raise SystemExit(f"a mutant is left in {tree / module}")
    counts, survivors, pending = session_outcome(db)
    if pending:
        raise SystemExit(f"{pending} mutants of {module} were not run")
    return {"commit": commit,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "tests": settings["modules"][module], "counts": counts,
            "survivors": sorted(survivors, key=lambda s: (s["line"], s["operator"]))}
