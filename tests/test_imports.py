"""Reading and plotting runs never loads Taichi (architecture: plotting code never imports it)."""
import subprocess
import sys


def test_reading_modules_do_not_import_taichi():
    code = ("import sys\n"
            "import taichi_adhesion, taichi_adhesion.io.h5md, taichi_adhesion.analysis.fields, "
            "taichi_adhesion.scene, taichi_adhesion.params, taichi_adhesion.simulate.observables\n"
            "from taichi_adhesion import open_run, ModelParams\n"
            "print('taichi' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def _loaded_after(imports: str) -> set[str]:
    """The top-level packages loaded by a fresh interpreter after ``imports``."""
    code = (f"import sys\n{imports}\n"
            "print(' '.join(sorted({k.split('.')[0] for k in sys.modules})))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return set(out.stdout.split())


def _modules(package: str) -> list[str]:
    from pathlib import Path
    import taichi_adhesion
    root = Path(taichi_adhesion.__file__).parent / package
    return [f"taichi_adhesion.{package}.{p.stem}" for p in sorted(root.glob("*.py"))
            if p.stem != "__init__"]


def test_io_analysis_and_plot_never_load_taichi():
    """Every module of io/, analysis/ and plot/ (they read and draw files only)."""
    names = _modules("io") + _modules("analysis") + _modules("plot")
    assert len(names) >= 10
    assert "taichi" not in _loaded_after("\n".join(f"import {n}" for n in names))


def test_io_and_analysis_never_load_matplotlib():
    """Checking the paper's claims (analysis.validation) needs no plotting library."""
    names = _modules("io") + _modules("analysis")
    loaded = _loaded_after("\n".join(f"import {n}" for n in names))
    assert "taichi" not in loaded and "matplotlib" not in loaded


DOCUMENTS = ("README.md", "docs/architecture.md")
"""The documents whose imports, names and ``python -m`` commands the tests below hold to the
package."""

LAYERS = ("io", "analysis", "plot", "engine", "simulate", "studies", "cli")


def _text(document: str) -> str:
    from pathlib import Path
    return (Path(__file__).resolve().parents[1] / document).read_text()


def documented_imports(text: str) -> list[str]:
    """The statements of ``text``'s Python code blocks that import the package (one per
    statement; a parenthesised one joined onto one line)."""
    import re
    found = []
    for block in re.findall(r"```python\n(.*?)```", text, re.S):
        lines = iter(block.splitlines())
        for line in lines:
            statement = line.split("#")[0].split(";")[0].strip()
            if re.match(r"(from taichi_adhesion(\.\w+)* import |import taichi_adhesion\b)",
                        statement):
                while statement.count("(") > statement.count(")"):
                    statement += " " + next(lines).split("#")[0].strip()
                found.append(statement)
    return found


def documented_names(text: str) -> list[str]:
    """The package's dotted names quoted in ``text`` (`` `simulate.driver.run(...)` ``,
    `` `ta.run` ``, `` `taichi_adhesion.cli.main` ``), without the package's prefix."""
    import re
    prefixes = "|".join(("taichi_adhesion", "ta") + LAYERS)
    names = []
    for name in re.findall(rf"`((?:{prefixes})(?:\.[A-Za-z_]\w*)+)", text):
        head, _, rest = name.partition(".")
        names.append(rest if head in ("taichi_adhesion", "ta") else name)
    return names


def documented_commands(text: str) -> list[str]:
    """The modules ``text`` runs as ``python -m taichi_adhesion.X``."""
    import re
    return re.findall(r"python -m (taichi_adhesion(?:\.\w+)*)", text)


RESOLVE = """
import importlib, importlib.util, json, sys
failed = []
for statement in sys.argv[1].splitlines():
    try:
        exec(statement, {})
    except Exception as e:
        failed.append(f"{statement}: {type(e).__name__}: {e}")
for name in sys.argv[2].split():
    obj = importlib.import_module("taichi_adhesion")
    try:
        for part in name.split("."):
            sub = f"{obj.__name__}.{part}" if hasattr(obj, "__path__") else None
            if sub and importlib.util.find_spec(sub) is not None:
                obj = importlib.import_module(sub)
            else:
                obj = getattr(obj, part)
    except Exception as e:
        failed.append(f"taichi_adhesion.{name}: {type(e).__name__}: {e}")
print(json.dumps(failed))  # the last line (Taichi prints its banner on stdout)
"""


def _resolve(statements: list[str], names: list[str]) -> list[str]:
    """What fails of ``statements`` and ``names`` in a fresh interpreter."""
    import json
    out = subprocess.run([sys.executable, "-c", RESOLVE, "\n".join(statements), " ".join(names)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def test_documented_imports_and_names_exist():
    """Every import in a Python block of README.md and docs/architecture.md runs, and every
    dotted name of the package they quote resolves, in a fresh interpreter."""
    statements, names = [], []
    for document in DOCUMENTS:
        text = _text(document)
        statements += documented_imports(text)
        names += documented_names(text)
    assert any("import" in s and "simulate" in s for s in statements), statements
    assert "simulate.driver.run_ensemble" in names, names
    failed = _resolve(statements, sorted(set(names)))
    assert not failed, "\n".join(failed)


def test_documented_python_m_commands_run_a_main():
    """``python -m taichi_adhesion.X`` in README.md and docs/architecture.md names a package
    with a ``__main__.py`` or a module with a ``__main__`` guard."""
    from pathlib import Path
    import taichi_adhesion
    root = Path(taichi_adhesion.__file__).parent
    commands = [c for d in DOCUMENTS for c in documented_commands(_text(d))]
    assert commands
    for command in commands:
        path = root.joinpath(*command.split(".")[1:])
        if path.is_dir():
            assert (path / "__main__.py").exists(), command
        else:
            assert 'if __name__ == "__main__":' in path.with_suffix(".py").read_text(), command


def test_the_readers_of_the_documents_fail_on_a_wrong_name():
    """The parsers above see what the documents hold: a stale module name is caught."""
    text = ("```python\nimport taichi_adhesion as ta  # the package\n"
            "from taichi_adhesion.study import (load_study,\n    run_study)\n```\n"
            "`runner.run` and `simulate.driver.run(...)`, `ta.run`;\n"
            "`python -m taichi_adhesion.bench`")
    assert documented_imports(text) == [
        "import taichi_adhesion as ta", "from taichi_adhesion.study import (load_study, run_study)"]
    assert documented_names(text) == ["simulate.driver.run", "run"]
    assert documented_commands(text) == ["taichi_adhesion.bench"]
    failed = _resolve(documented_imports(text)[1:], ["simulate.driver.run", "simulate.driver.nothing"])
    assert len(failed) == 2, failed
    assert "taichi_adhesion.study" in failed[0] and "nothing" in failed[1]
