"""Mutation testing on demand (not in CI): score modules with cosmic-ray, write docs/testing.md.

    git worktree add --detach /tmp/mut HEAD        # mutants are written into this copy only
    nice -n 10 python scripts/mutation_scores.py --tree /tmp/mut taichi_adhesion/analysis/fronts.py
    python scripts/mutation_scores.py --render     # docs/testing.md from the stored results

cosmic-ray rewrites the module on disk per mutant, so a Taichi kernel is compiled from the
mutated source. The configuration is [tool.cosmic-ray] in pyproject.toml: the operators it
leaves out, and per module the test files that exercise it. Each module's result (commit,
date, machine, counts, every survivor) is kept in docs/mutation_results.json; a survivor
counts as equivalent when docs/mutation_equivalents.toml explains it.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "mutation_results.json"
EQUIVALENTS = ROOT / "docs" / "mutation_equivalents.toml"
DOC = ROOT / "docs" / "testing.md"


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


def changed_lines(diff: str) -> tuple[str, str]:
    """The first removed and added source lines of a mutant's diff (its stable name)."""
    old = next((ln[1:].strip() for ln in diff.splitlines()
                if ln.startswith("-") and not ln.startswith("---")), "")
    new = next((ln[1:].strip() for ln in diff.splitlines()
                if ln.startswith("+") and not ln.startswith("+++")), "")
    return old, new


def sentinel_killed(tree: Path, module: str, sentinel: dict, env: dict) -> None:
    """Apply the module's known mutant by hand and require its test to fail: the proof that the
    tests run the mutated file (Taichi compiles a kernel from its source; a cached kernel or
    another copy of the package would let every mutant survive)."""
    path = tree / module
    source = path.read_text()
    if source.count(sentinel["old"]) != 1:
        raise SystemExit(f"the sentinel {sentinel['old']!r} is not once in {module}: update it")
    path.write_text(source.replace(sentinel["old"], sentinel["new"]))
    try:
        rc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                             sentinel["test"]], cwd=tree, env=env, capture_output=True).returncode
    finally:
        path.write_text(source)
    if rc == 0:
        raise SystemExit(f"{sentinel['test']} passes with {sentinel['new']!r} in {module}: "
                         "the tests do not run the mutated source, a score would mean nothing")


def score(module: str, tree: Path, settings: dict, work: Path) -> dict:
    """Run every mutant of `module` in `tree`; its counts and survivors."""
    import toml  # cosmic-ray's own dependency; its config is TOML with a [cosmic-ray] table
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    if git(tree, "status", "--porcelain", "--", module):
        raise SystemExit(f"{tree / module} differs from its commit: restore it before scoring")
    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")
    found = subprocess.run([sys.executable, "-c", "import taichi_adhesion as t; print(t.__file__)"],
                           cwd=tree, env=env, capture_output=True, text=True).stdout.strip()
    if not found.startswith(str(tree.resolve())):
        raise SystemExit(f"taichi_adhesion imports from {found!r}, not from the tree {tree}")
    for pyc in (tree / module).parent.glob(f"__pycache__/{Path(module).stem}.*.pyc"):
        pyc.unlink()  # no stale bytecode: each mutant is compiled from its source
    commit = git(tree, "rev-parse", "--short", "HEAD")
    work.mkdir(parents=True, exist_ok=True)
    name = module.replace("/", "_")
    config, db = work / f"{name}.toml", work / f"{name}.sqlite"
    config.write_text(toml.dumps({"cosmic-ray": cosmic_config(module, settings)}))
    db.unlink(missing_ok=True)
    baseline = subprocess.run(shlex.split(cosmic_config(module, settings)["test-command"]), cwd=tree,
                              env=env, capture_output=True, text=True)
    if baseline.returncode:
        raise SystemExit(f"the tests of {module} fail unmutated:\n{baseline.stdout[-2000:]}")
    if module in settings.get("sentinels", {}):
        sentinel_killed(tree, module, settings["sentinels"][module], env)
    for cmd in (["cosmic-ray", "init", config, db], ["cr-filter-operators", db, config],
                ["cosmic-ray", "exec", config, db]):
        subprocess.run([str(c) for c in cmd], cwd=tree, env=env, check=True)
    if git(tree, "status", "--porcelain", "--", module):
        raise SystemExit(f"a mutant is left in {tree / module}")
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
    if pending:
        raise SystemExit(f"{pending} mutants of {module} were not run")
    return {"commit": commit,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "tests": settings["modules"][module], "counts": counts,
            "survivors": sorted(survivors, key=lambda s: (s["line"], s["operator"]))}


def render(results: dict, equivalents: list[dict]) -> str:
    """docs/testing.md: the score per module and every survivor, killed later or equivalent."""
    why = {(e["module"], e["old"], e["new"]): e["why"] for e in equivalents}
    rows, lists = [], []
    for module, r in sorted(results.items()):
        c = r["counts"]
        equiv = [s for s in r["survivors"] if (module, s["old"], s["new"]) in why]
        run = c["killed"] + c["survived"] + c["timeout"]
        killed = c["killed"] + c["timeout"]
        pct = 100.0 * killed / max(run - len(equiv), 1)
        rows.append(f"| `{module}` | {r['commit']} | {r['date']} | {run} | {killed} | "
                    f"{c['survived'] - len(equiv)} | {len(equiv)} | {pct:.1f} % |")
        lists.append(f"\n### `{module}` (commit {r['commit']}; tests: "
                     f"{' '.join(r['tests'])})\n")
        lists += [f"- L{s['line']} `{s['operator']}`: `{s['old']}` → `{s['new']}` — "
                  + (f"equivalent: {why[(module, s['old'], s['new'])]}"
                     if (module, s["old"], s["new"]) in why else "**survives**")
                  for s in r["survivors"]] or ["- none"]
    machines = sorted({r["machine"] for r in results.values()})
    return "\n".join([
        "# Mutation testing", "",
        "Written by `python scripts/mutation_scores.py` (docstring: how to run it; never in CI).",
        "cosmic-ray rewrites each module on disk per mutant (so Taichi compiles the mutated",
        "kernels) and runs the module's tests from `[tool.cosmic-ray.modules]` in pyproject.toml;",
        "a mutant is killed when they fail or time out. The operators left out are listed there",
        "(`exclude-operators`): an arithmetic operator is swapped only for its inverse, a",
        "comparison only for its negation. Score = killed / (run − equivalent); an equivalent",
        "mutant cannot change behaviour, and why is in docs/mutation_equivalents.toml.",
        f"Machine: {'; '.join(machines)}.", "",
        "| module | commit | date | mutants run | killed | surviving | equivalent | score |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |", *rows, "",
        "## Survivors", *lists, ""])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help="module paths, as in [tool.cosmic-ray.modules]")
    ap.add_argument("--tree", type=Path, help="the worktree mutants are written into")
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "mutation_scores",
                    help="where the cosmic-ray sessions are kept")
    ap.add_argument("--render", action="store_true", help="only write docs/testing.md")
    args = ap.parse_args()
    settings = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["cosmic-ray"]
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    if not args.render:
        if args.tree is None or args.tree.resolve() == ROOT:
            raise SystemExit("--tree must name a separate worktree: mutants are written there")
        for module in args.modules or list(settings["modules"]):
            results[module] = score(module, args.tree, settings, args.work)
            RESULTS.write_text(json.dumps(results, indent=1, ensure_ascii=False) + "\n")
    equivalents = (tomllib.loads(EQUIVALENTS.read_text())["equivalent"]
                   if EQUIVALENTS.exists() else [])
    DOC.write_text(render(results, equivalents))


if __name__ == "__main__":
    main()
