"""Imports run one way (docs/architecture.md): cli → studies → simulate → engine, with io below
them all and analysis, plot beside them reading files only. Every import of every module of the
package is walked with ``ast``, function-local ones and those of an ``if __name__ ==
"__main__":`` guard included, with no exceptions. The package's programs are the cli's
(``taichi-adhesion``, ``python -m taichi_adhesion.cli``): no module below it is one."""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import taichi_adhesion

ROOT = Path(taichi_adhesion.__file__).parent
PACKAGE = "taichi_adhesion"

CORE = {"params", "presets", "terms", "scene", "lattice", "reference"}
"""Modules every layer may import: plain data and NumPy."""

MAY_IMPORT = {
    "core": {"core"},
    "io": {"core", "io"},
    "analysis": {"core", "io", "analysis"},
    "plot": {"core", "io", "analysis", "plot"},
    "engine": {"core", "engine"},
    "simulate": {"core", "io", "engine", "simulate"},
    "studies": {"core", "io", "analysis", "plot", "engine", "simulate", "studies"},
    "cli": {"core", "io", "analysis", "plot", "engine", "simulate", "studies", "cli"},
}


def layer(module: str) -> str:
    """The layer of ``module`` (dotted, without the package name; '' is the package itself)."""
    if module in CORE or module == "":
        return "core"
    if module == "runtime":
        return "engine"
    top = module.split(".")[0]
    if top in MAY_IMPORT:
        return top
    raise AssertionError(f"{module} is in no layer: add it to tests/test_layering.py and "
                         f"docs/architecture.md")


def modules() -> dict[str, Path]:
    """Every module of the package, dotted without the package name ('' for its __init__)."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] in ("__init__", "__main__"):
            parts = parts[:-1] + ([] if path.stem == "__init__" else ["__main__"])
        out[".".join(parts)] = path
    return out


def _exists(module: str) -> bool:
    base = ROOT.joinpath(*module.split(".")) if module else ROOT
    return base.with_suffix(".py").exists() or (base / "__init__.py").exists()


def _is_main_guard(node: ast.AST) -> bool:
    """``if __name__ == "__main__":``."""
    test = getattr(node, "test", None)
    return (isinstance(node, ast.If) and isinstance(test, ast.Compare)
            and isinstance(test.left, ast.Name) and test.left.id == "__name__"
            and len(test.comparators) == 1 and isinstance(test.comparators[0], ast.Constant)
            and test.comparators[0].value == "__main__")


def imports(module: str, path: Path) -> set[str]:
    """The package's modules that ``module`` imports anywhere in its body, a ``__main__``
    guard's included (dotted, without the package name); ``from X import name`` counts X.name
    when that is a module."""
    is_package = path.stem == "__init__"
    tree = ast.parse(path.read_text(), str(path))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names if a.name.split(".")[0] == PACKAGE]
            found.update(n[len(PACKAGE) + 1:] for n in names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = module.split(".") if module else []
                anchor = parts if is_package else parts[:-1]
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([node.module] if node.module else []))
            elif (node.module or "").split(".")[0] == PACKAGE:
                base = node.module[len(PACKAGE) + 1:]
            else:
                continue
            subs = [f"{base}.{a.name}" if base else a.name for a in node.names]
            found.update(s for s in subs if _exists(s))
            if base or not any(_exists(s) for s in subs):
                found.add(base)
    return {m for m in found if _exists(m)}


ALL = modules()


def test_every_module_is_in_a_layer():
    for module in ALL:
        layer(module.removesuffix(".__main__"))


@pytest.mark.parametrize("module", sorted(ALL))
def test_no_module_imports_one_above_it(module):
    own = layer(module.removesuffix(".__main__"))
    bad = sorted(m for m in imports(module, ALL[module])
                 if m != "" and layer(m) not in MAY_IMPORT[own])
    assert not bad, f"{module} ({own}) imports {', '.join(f'{m} ({layer(m)})' for m in bad)}"


def test_only_the_cli_is_a_program():
    """No ``__main__.py`` and no ``if __name__ == "__main__":`` guard below the cli: a study's
    program is its subcommand (``taichi-adhesion study|calibrate|bench``), a kill storm's run
    is ``python -m taichi_adhesion.cli.storm``."""
    programs = sorted(module for module, path in ALL.items()
                      if module.endswith("__main__")
                      or any(_is_main_guard(n) for n in ast.parse(path.read_text()).body))
    assert programs == ["cli.__main__", "cli.storm"], programs


def test_no_argparse_below_the_cli():
    """Every subcommand's parser is built in cli/; the layers below take plain arguments."""
    for module, path in ALL.items():
        if layer(module.removesuffix(".__main__")) != "cli":
            assert "argparse" not in path.read_text(), module


def test_cli_args_imports_only_the_core():
    """The CLI's vocabulary loads no Taichi (the reading commands never import it)."""
    assert imports("cli.args", ALL["cli.args"]) <= CORE


def test_the_walk_sees_function_local_and_relative_imports(tmp_path):
    """The walker itself: a function-local relative import of a higher layer is found."""
    path = tmp_path / "probe.py"
    path.write_text("def f():\n    from ..simulate.driver import run\n    from .. import runtime\n")
    assert imports("io.probe", path) == {"simulate.driver", "runtime"}


def test_the_walk_counts_a_main_guard_and_a_main_module(tmp_path):
    """A ``__main__`` guard's imports are the module's own; so are a ``__main__.py``'s."""
    path = tmp_path / "probe.py"
    path.write_text("from .driver import run\n\nif __name__ == '__main__':\n"
                    "    from ..cli.commands import main\n")
    assert imports("simulate.probe", path) == {"simulate.driver", "cli.commands"}
    assert _is_main_guard(ast.parse(path.read_text()).body[1])
    main = tmp_path / "__main__.py"
    main.write_text("from ...cli.studies import main\n")
    assert imports("studies.calibrate.__main__", main) == {"cli.studies"}


def _readme_rows() -> list[str]:
    """The first cells of the README's module table."""
    text = (ROOT.parent / "README.md").read_text()
    table = text[text.index("| module | job |"):].split("\n\n")[0].splitlines()[2:]
    return [row.split(" | ")[0].lstrip("| ") for row in table]


def test_the_readme_module_table_covers_the_package():
    """Every module has its row, and every row names a module."""
    named = {name.strip("`") for row in _readme_rows() for name in row.split(", ")}
    files = {str(p.relative_to(ROOT)) for p in ROOT.rglob("*.py")
             if p.stem not in ("__init__", "__main__") or p.parent == ROOT and p.stem == "__init__"}
    assert named == files, \
        f"missing rows: {sorted(files - named)}; no such module: {sorted(named - files)}"


def _outside_parentheses(text: str) -> str:
    out, depth = [], 0
    for ch in text:
        depth += ch == "("
        if depth == 0:
            out.append(ch)
        depth -= ch == ")" and depth > 0
    return "".join(out)


def layout_sections(layout: str) -> dict[str, set[str]]:
    """The names docs/architecture.md's layout lists per package, dotted without the package
    name ('' for the top level: its ``name.py`` files): each sub-package's line and its
    continuation lines, the words outside parentheses (not the descriptions'); a nested
    ``name/ (…)`` is a package of its own, its names inside those parentheses."""
    text: dict[str, str] = {}
    current = None
    for line in layout.splitlines()[2:]:  # the fence, then taichi_adhesion/
        head = re.match(r"^  (\w+)/\s+(.*)$", line)
        if head:
            current = head.group(1)
            text[current] = head.group(2)
        elif re.match(r"^  \S", line):
            current = ""
            text[""] = text.get("", "") + " " + line
        elif current is not None:
            text[current] += " " + line.strip()
    sections: dict[str, set[str]] = {}
    for package, body in text.items():
        for nested in re.finditer(r"(\w+)/\s*\(", body):  # name/ (its modules)
            start, depth = nested.end(), 1
            end = start
            while depth:
                depth += {"(": 1, ")": -1}.get(body[end], 0)
                end += 1
            inner = _outside_parentheses(body[start:end - 1])
            sections[f"{package}.{nested.group(1)}"] = set(re.findall(r"\w+", inner))
        words = _outside_parentheses(body)
        if package == "":
            sections[""] = set(re.findall(r"(\w+)\.py\b", words))
        else:
            sections[package] = set(re.findall(r"\w+", words.replace("/", " ")))
    return sections


def test_the_architecture_layout_names_every_module():
    """Each module by its whole name, in its own package's part of the layout (a name that is
    only part of a word, or only in another package's line or a description, does not count)."""
    text = (ROOT.parent / "docs" / "architecture.md").read_text()
    layout = text[text.index("```"):text.index("```", text.index("```") + 3)]
    sections = layout_sections(layout)
    for module in ALL:
        if module and not module.endswith("__main__"):
            if ROOT.joinpath(*module.split(".")).is_dir():  # a package: its own line
                assert module in sections, f"{module}/: no line of its own"
                continue
            package, _, name = module.rpartition(".")
            assert name in sections.get(package, set()), (module, sorted(sections.get(package, ())))
