"""Mutation testing on demand (not in CI): score modules with cosmic-ray, write docs/testing.md.

    git worktree add --detach /tmp/mut HEAD        # mutants are written into this copy only
    nice -n 10 python scripts/mutation_scores.py --tree /tmp/mut taichi_adhesion/analysis/fronts.py
    nice -n 10 python scripts/mutation_scores.py --tree /tmp/mut --recheck <module>  # survivors
    nice -n 10 python scripts/mutation_scores.py --tree /tmp/mut --resume <module>   # after a stop
    python scripts/mutation_scores.py --render     # docs/testing.md from the stored results

cosmic-ray rewrites the module on disk per mutant, so a Taichi kernel is compiled from the
mutated source. The configuration is [tool.cosmic-ray] in pyproject.toml: the operators it
leaves out, and per module the tests that exercise it. Each module's result (commit, date,
machine, counts, every survivor) is kept in docs/mutation_results.json; a survivor counts as
equivalent when docs/mutation_equivalents.toml explains it. An interrupted run can leave a
mutant in the worktree: `git -C <tree> checkout -- <module>` before the next.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import tomllib
from pathlib import Path

from mutation_session import recheck, score

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "mutation_results.json"
EQUIVALENTS = ROOT / "docs" / "mutation_equivalents.toml"
DOC = ROOT / "docs" / "testing.md"
BEGIN, END = "<!-- mutation_scores.py: begin -->", "<!-- mutation_scores.py: end -->"


def render(results: dict, equivalents: dict, configured: list[str]) -> str:
    """docs/testing.md: the score per module and every survivor, killed later or equivalent."""
    why = {(e["module"], e["old"], e["new"]): e["why"] for e in equivalents["equivalent"]}
    left = {(e["module"], e["old"], e["new"]): e["why"] for e in equivalents.get("unkilled", [])}
    rows, lists = [], []
    for module, r in sorted(results.items()):
        c, later = r["counts"], r.get("rechecked", {"killed": []})
        survivors = [s for s in r["survivors"] if s not in later["killed"]]
        equiv = [s for s in survivors if (module, s["old"], s["new"]) in why]
        run = c["killed"] + c["survived"] + c["timeout"]
        killed = c["killed"] + c["timeout"] + len(later["killed"])
        pct = 100.0 * killed / max(run - len(equiv), 1)
        commit = r["commit"] + (f", survivors rechecked at {later['commit']}" if "commit" in later
                                else "")
        rows.append(f"| `{module}` | {commit} | {r['date']} | {run} | {killed} | "
                    f"{len(survivors) - len(equiv)} | {len(equiv)} | {pct:.1f} % |")
        before = (f"; {r['first']['survived']} survived its first pass, at {r['first']['commit']}"
                  if "first" in r else "")
        tests = " ".join(r["tests"]) + (f"; rechecked with {' '.join(later['tests'])}"
                                        if later.get("tests", r["tests"]) != r["tests"] else "")
        lists.append(f"\n#### `{module}` (commit {commit}; tests: {tests}{before})\n")
        lists += [f"- L{s['line']} `{s['operator']}`: `{s['old']}` → `{s['new']}` — "
                  + (f"equivalent: {why[(module, s['old'], s['new'])]}"
                     if (module, s["old"], s["new"]) in why else "**survives**"
                     + (f": {left[(module, s['old'], s['new'])]}"
                        if (module, s["old"], s["new"]) in left else ""))
                  for s in survivors]
        lists += [f"- L{s['line']} `{s['operator']}`: `{s['old']}` → `{s['new']}` — killed by "
                  f"the tests at {later['commit']}" for s in later["killed"]]
        lists += [] if r["survivors"] else ["- none"]
    rows += [f"| `{m}` | not scored yet | | | | | | |" for m in configured if m not in results]
    machines = sorted({r["machine"] for r in results.values()})
    return "\n".join([
        "## Mutation testing", "",
        "Written by `python scripts/mutation_scores.py` (docstring: how to run it; never in CI).",
        "cosmic-ray rewrites each module on disk per mutant (so Taichi compiles the mutated",
        "kernels) and runs the module's tests from `[tool.cosmic-ray.modules]` in pyproject.toml;",
        "a mutant is killed when they fail or time out. The operators left out are listed there",
        "(`exclude-operators`): an arithmetic operator is swapped only for its inverse, a",
        "comparison only for its negation. Score = killed / (run − equivalent); an equivalent",
        "mutant cannot change behaviour, and why is in docs/mutation_equivalents.toml (which",
        "also says why a survivor that can change it is not killed yet).",
        "Targets: >= 90 % on analysis/, >= 80 % on engine/adhesion.py and potentials.py.", "",
        "    nice -n 10 python scripts/mutation_scores.py --tree /tmp/mut <module> ...", "",
        f"Machine: {'; '.join(machines)}. Each module is scored at the commit in its row.", "",
        "| module | commit | date | mutants run | killed | surviving | equivalent | score |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |", *rows, "",
        "### Survivors", *lists, ""])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help="module paths, as in [tool.cosmic-ray.modules]")
    ap.add_argument("--tree", type=Path, help="the worktree mutants are written into")
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "mutation_scores",
                    help="where the cosmic-ray sessions are kept")
    ap.add_argument("--render", action="store_true", help="only write docs/testing.md")
    ap.add_argument("--recheck", action="store_true",
                    help="run only the stored survivors again (the module unchanged since)")
    ap.add_argument("--resume", action="store_true",
                    help="finish a stopped session (killed, or the machine gone) of the same "
                         "commit: only the mutants it had not run")
    args = ap.parse_args()
    settings = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["cosmic-ray"]
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    if not args.render:
        if args.tree is None or args.tree.resolve() == ROOT:
            raise SystemExit("--tree must name a separate worktree: mutants are written there")
        for module in args.modules or list(results if args.recheck else settings["modules"]):
            new = (recheck(module, args.tree, settings, results[module], args.work) if args.recheck
                   else score(module, args.tree, settings, args.work, args.resume))
            results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}  # others' since
            first, results[module] = results.get(module, {}), new
            if first and not args.recheck:  # the first pass, kept: what the tests since were for
                results[module]["first"] = first.get("first") or {
                    "commit": first["commit"], "survived": first["counts"]["survived"]}
            RESULTS.write_text(json.dumps(results, indent=1, ensure_ascii=False) + "\n")
    equivalents = (tomllib.loads(EQUIVALENTS.read_text()) if EQUIVALENTS.exists()
                   else {"equivalent": []})
    section = f"{BEGIN}\n{render(results, equivalents, list(settings['modules']))}{END}\n"
    text = DOC.read_text() if DOC.exists() else "# Testing\n"
    if BEGIN in text:  # the rest of docs/testing.md is others' prose: only this part is rewritten
        text = text[:text.index(BEGIN)] + section + text[text.index(END) + len(END) + 1:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    DOC.write_text(text)


if __name__ == "__main__":
    main()
