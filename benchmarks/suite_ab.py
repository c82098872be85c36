"""The default suite's time in two trees, alternated module by module (docs/performance.md, "The
suite before and after issue 24's reorganisation"):

    python benchmarks/suite_ab.py before=/path/to/old after=/path/to/new --out ab.csv \\
        [--env before:TI_OFFLINE_CACHE_FILE_PATH=/tmp/ticache_before …] [--modules test_a.py,…]
    python benchmarks/suite_ab.py --summary ab.csv

Two whole suites run one after the other differ by the machine's drift over ten minutes as much
as by their code. Here each test module runs four times, A B B A (B A A B for every other
module), with only the test ids both trees collect, in the tree's own directory with the tree
first on PYTHONPATH (an editable install's finders are dropped, so one interpreter imports
either tree). Each run's wall time and CPU time (user + system, which a neighbour's load on
the host changes less) is appended to the CSV as it ends, so an interrupted comparison goes on
where it stopped. The summary gives each tree's suite (the sum over modules) for each of its
two runs, the ratio of their medians, and the paired estimate: the ratio of the module means'
sums with ± one standard error from each module's two runs per tree."""
from __future__ import annotations

import argparse
import csv
import math
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FIELDS = ["module", "tree", "path", "rep", "wall_s", "cpu_s", "rc", "tests", "result", "end"]
DROP_EDITABLE = '''"""suite_ab.py: drop an editable install's finders so that PYTHONPATH's tree is imported."""
import sys

sys.meta_path[:] = [f for f in sys.meta_path if "__editable__" not in type(f).__module__
                    and "__editable__" not in getattr(f, "__name__", "")]
'''


def environment(tree: Path, shadow: Path, extra: dict[str, str]) -> dict[str, str]:
    """The child's environment: the tree first on PYTHONPATH, behind the finder-dropping
    sitecustomize, plus the tree's own variables (its caches)."""
    env = dict(os.environ, **extra)
    env["PYTHONPATH"] = os.pathsep.join([str(shadow), str(tree)] + ([os.environ["PYTHONPATH"]]
                                                                   if os.environ.get("PYTHONPATH") else []))
    return env


def collect(tree: Path, env: dict[str, str]) -> list[str]:
    """The test ids the tree's default suite selects, after checking that its package is the
    one imported."""
    where = subprocess.run([sys.executable, "-c", "import taichi_adhesion; print(taichi_adhesion.__file__)"],
                           cwd=tree, env=env, capture_output=True, text=True)
    if where.returncode != 0 or not Path(where.stdout.strip()).resolve().is_relative_to(tree.resolve()):
        sys.exit(f"suite_ab: {tree} does not import its own taichi_adhesion "
                 f"(got {where.stdout.strip() or where.stderr.strip()[-300:]!r})")
    res = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
                         cwd=tree, env=env, capture_output=True, text=True)
    ids = [line.strip() for line in res.stdout.splitlines() if "::" in line and not line.startswith(" ")]
    if res.returncode != 0 or not ids:
        sys.exit(f"suite_ab: collecting the tests of {tree} failed (rc {res.returncode}):\n{res.stdout[-2000:]}")
    return ids


def by_module(ids: list[str]) -> dict[str, list[str]]:
    """Test ids grouped by their file, in collection order."""
    modules: dict[str, list[str]] = {}
    for i in ids:
        modules.setdefault(i.split("::")[0], []).append(i)
    return modules


def schedule(modules: list[str], a: str, b: str) -> list[tuple[str, str, int]]:
    """(module, tree, rep) in run order: A B B A for even modules, B A A B for odd ones, so that
    a drift of the machine's speed over a module's four runs cancels in each tree's mean."""
    order = []
    for k, module in enumerate(modules):
        first, second = (a, b) if k % 2 == 0 else (b, a)
        order += [(module, first, 1), (module, second, 1), (module, second, 2), (module, first, 2)]
    return order


def run_one(tree: Path, env: dict[str, str], args: list[str]) -> tuple[float, float, int, str]:
    """(wall s, CPU s of the child, return code, pytest's last line) of one pytest run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
                         cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    lines = res.stdout.strip().splitlines()
    return wall, cpu, res.returncode, lines[-1] if lines else res.stderr.strip()[-200:]


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def compare(trees: dict[str, Path], envs: dict[str, dict[str, str]], out: Path, only: set[str] | None) -> None:
    """Run the schedule, appending each run to `out`; runs already there are skipped."""
    a, b = trees
    done = set()
    if out.exists():
        rows = read_rows(out)
        paths = {r["tree"]: r["path"] for r in rows}
        if any(paths.get(k, str(t)) != str(t) for k, t in trees.items()):
            sys.exit(f"suite_ab: {out} holds runs of other trees ({paths}); name another --out")
        done = {(r["module"], r["tree"], int(r["rep"])) for r in rows}
    with tempfile.TemporaryDirectory() as shadow:
        (Path(shadow) / "sitecustomize.py").write_text(DROP_EDITABLE)
        env = {k: environment(t, Path(shadow), envs.get(k, {})) for k, t in trees.items()}
        ids = {k: by_module(collect(t, env[k])) for k, t in trees.items()}
        in_b = {i for v in ids[b].values() for i in v}
        common = {m: [i for i in v if i in in_b] for m, v in ids[a].items()}
        common = {m: v for m, v in common.items() if v and (only is None or Path(m).name in only)}
        if only is not None and (missing := only - {Path(m).name for m in common}):
            sys.exit(f"suite_ab: --modules names {sorted(missing)}, which the two trees do not share")
        shared = sum(len(v) for v in common.values())
        for k in trees:
            total = sum(len(v) for v in ids[k].values())
            print(f"{k} ({trees[k]}): {total} tests, {total - shared} not in both (left out)", flush=True)
        if not out.exists():
            with out.open("w", newline="") as f:
                csv.DictWriter(f, FIELDS).writeheader()
        plan = [s for s in schedule(list(common), a, b) if s not in done]
        print(f"{len(common)} modules, {shared} common tests; "
              f"{len(plan)} runs to go ({len(done)} in {out} already)", flush=True)
        for n, (module, tree, rep) in enumerate(plan, 1):
            # A module whose tests are all common runs as a file, one with some left out by id.
            args = [module] if len(common[module]) == len(ids[tree][module]) else common[module]
            wall, cpu, rc, result = run_one(trees[tree], env[tree], args)
            with out.open("a", newline="") as f:
                csv.DictWriter(f, FIELDS).writerow(dict(
                    module=module, tree=tree, path=str(trees[tree]), rep=rep, wall_s=f"{wall:.3f}",
                    cpu_s=f"{cpu:.3f}", rc=rc, tests=len(common[module]), result=result,
                    end=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
            print(f"[{n}/{len(plan)}] {tree} {rep} {module}: {wall:.1f} s wall, {cpu:.1f} s CPU, {result}",
                  flush=True)


def summary(rows: list[dict[str, str]]) -> str:
    """Each tree's suite per run, the ratio of the medians, and the paired estimate, of wall and
    CPU time; the modules that differ most. Only modules with both runs of both trees count."""
    trees = list(dict.fromkeys(r["tree"] for r in rows))
    if len(trees) != 2:
        sys.exit(f"suite_ab: the runs name {len(trees)} trees ({trees}); a comparison needs two")
    a, b = trees
    t: dict[tuple[str, str, str, int], float] = {}
    for r in rows:
        for kind in ("wall", "cpu"):
            t[kind, r["module"], r["tree"], int(r["rep"])] = float(r[f"{kind}_s"])
    modules = [m for m in dict.fromkeys(r["module"] for r in rows)
               if all(("wall", m, k, rep) in t for k in trees for rep in (1, 2))]
    if not modules:
        sys.exit("suite_ab: no module has both runs of both trees yet")
    lines = [f"{len(modules)} modules with two runs of each tree ({b} against {a})"]
    for kind in ("wall", "cpu"):
        suites = {k: [sum(t[kind, m, k, rep] for m in modules) for rep in (1, 2)] for k in trees}
        # Each module's difference of means; the variance of each mean is (x1 - x2)² / 4.
        diff = [sum(t[kind, m, b, rep] - t[kind, m, a, rep] for rep in (1, 2)) / 2 for m in modules]
        var = [((t[kind, m, a, 1] - t[kind, m, a, 2]) ** 2 + (t[kind, m, b, 1] - t[kind, m, b, 2]) ** 2) / 4
               for m in modules]
        base = statistics.mean(suites[a])
        lines.append(f"{kind}: {a} {suites[a][0]:.1f} and {suites[a][1]:.1f} s, {b} {suites[b][0]:.1f} and "
                     f"{suites[b][1]:.1f} s; {b} / {a} = {statistics.median(suites[b]) / statistics.median(suites[a]):.3f}"
                     f" (paired: {1 + sum(diff) / base:.3f} ± {math.sqrt(sum(var)) / base:.3f})")
        if kind == "wall":
            top = sorted(zip(modules, diff), key=lambda md: -abs(md[1]))[:8]
            lines.append("  largest differences of mean wall time: " +
                         ", ".join(f"{Path(m).name} {d:+.1f} s" for m, d in top))
    failed = sorted({(r["tree"], Path(r["module"]).name) for r in rows if r["rc"] != "0"})
    if failed:
        lines.append("runs that did not pass (timed all the same): " + ", ".join(f"{k} {m}" for k, m in failed))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trees", nargs="*", metavar="NAME=DIR", help="the two trees, e.g. before=/tmp/old after=.")
    p.add_argument("--out", type=Path, help="the CSV the runs are appended to (runs in it are not rerun)")
    p.add_argument("--env", action="append", default=[], metavar="NAME:KEY=VALUE",
                   help="an environment variable of one tree's runs (its Taichi or slab cache)")
    p.add_argument("--modules", help="comma-separated test file names to run (default: every shared one)")
    p.add_argument("--summary", type=Path, metavar="CSV", help="print the comparison of the runs in CSV")
    args = p.parse_args(argv)
    if args.summary:
        if not args.summary.exists():
            sys.exit(f"suite_ab: no file {args.summary}")
        print(summary(read_rows(args.summary)))
        return
    if len(args.trees) != 2 or not all(re.fullmatch(r"\w+=.+", s) for s in args.trees) or not args.out:
        p.error("give two trees as NAME=DIR NAME=DIR and --out CSV (or --summary CSV)")
    trees = {s.split("=", 1)[0]: Path(s.split("=", 1)[1]).resolve() for s in args.trees}
    if len(trees) != 2:
        p.error(f"the two trees need two names, got {args.trees}")
    for k, tree in trees.items():
        if not (tree / "taichi_adhesion").is_dir():
            p.error(f"{k}={tree}: not a taichi_adhesion tree (no taichi_adhesion/ in it)")
    envs: dict[str, dict[str, str]] = {}
    for s in args.env:
        m = re.fullmatch(r"(\w+):(\w+)=(.*)", s)
        if not m or m[1] not in trees:
            p.error(f"--env {s!r}: expected NAME:KEY=VALUE with NAME one of {sorted(trees)}")
        envs.setdefault(m[1], {})[m[2]] = m[3]
    only = set(args.modules.split(",")) if args.modules else None
    compare(trees, envs, args.out, only)
    print(summary(read_rows(args.out)))


if __name__ == "__main__":
    main()
