"""simulate/provenance: the commit and the tree's state of a checkout, read once at import."""
from __future__ import annotations

import subprocess

import pytest

from taichi_adhesion.simulate import provenance


def _git(where, *args):
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=where,
                   check=True, capture_output=True)


@pytest.fixture
def checkout(tmp_path):
    """A git checkout with one committed file, pkg/code.py."""
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "code.py").write_text("x = 1\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "pkg/code.py")
    _git(tmp_path, "commit", "-q", "-m", "one")
    return tmp_path


def test_commit_and_tree_of_a_checkout(checkout):
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=checkout, capture_output=True,
                          text=True, check=True).stdout.strip()
    assert provenance.read_commit(checkout / "pkg") == head
    assert provenance.read_tree(checkout / "pkg") == "clean"
    (checkout / "untracked.py").write_text("y = 2\n")  # untracked files are not the code
    assert provenance.read_tree(checkout / "pkg") == "clean"
    (checkout / "pkg" / "code.py").write_text("x = 2\n")
    assert provenance.read_tree(checkout / "pkg") == "modified"
    assert provenance.read_commit(checkout / "pkg") == head


def test_tree_outside_the_package_is_not_its_state(checkout):
    (checkout / "other.py").write_text("z = 0\n")
    _git(checkout, "add", "other.py")
    _git(checkout, "commit", "-q", "-m", "two")
    (checkout / "other.py").write_text("z = 1\n")
    assert provenance.read_tree(checkout / "pkg") == "clean"
    assert provenance.read_tree(checkout) == "modified"


def test_not_a_checkout_is_unknown(tmp_path):
    assert provenance.read_commit(tmp_path) == "unknown"
    assert provenance.read_tree(tmp_path) == "unknown"


def test_read_once_at_import(monkeypatch):
    """A long-lived process records the code it imported: git is not asked again."""
    commit, tree = provenance.git_commit(), provenance.git_tree()

    def no_git(*args, **kwargs):
        raise AssertionError("git asked again after import")
    monkeypatch.setattr(provenance.subprocess, "run", no_git)
    assert (provenance.git_commit(), provenance.git_tree()) == (commit, tree)
    assert tree in ("clean", "modified", "unknown")
    assert commit == "unknown" or len(commit) == 40
