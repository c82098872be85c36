"""Presets: the published parameter set and the others differ only where documented."""
import pytest

from taichi_adhesion import ModelParams
from taichi_adhesion.presets import preset


def test_paper_preset_is_the_default_model():
    assert preset("paper") == ModelParams()


def test_calibrated_changes_only_the_adhesion_rule():
    p, c = preset("paper"), preset("calibrated")
    changed = {g for g in p.to_dict() if p.to_dict()[g] != c.to_dict()[g]}
    assert changed == {"adhesion"}
    assert (c.adhesion.rule, c.adhesion.detach, c.adhesion.f_crit / c.adhesion.k) == ("glue", "displacement", 3.0)


def test_sliding_changes_only_the_slab_stiffness_and_the_adhesion_rule():
    p, s = preset("paper"), preset("sliding")
    changed = {g for g in p.to_dict() if p.to_dict()[g] != s.to_dict()[g]}
    assert changed == {"bonds", "adhesion"}
    assert (s.adhesion.rule, s.adhesion.anchor, s.adhesion.slip, s.adhesion.rearm) == (
        "tether", "surface", "tangential", "leave")


def test_the_default_preset_is_a_preset():
    from taichi_adhesion.presets import DEFAULT, PRESETS
    assert DEFAULT in PRESETS  # (preset() raises on any other name, it never returns None)


def test_unknown_preset():
    with pytest.raises(ValueError, match="preset = 'x' is invalid"):
        preset("x")


def test_the_parameter_table_of_docs_model_md_is_the_presets_own():
    """docs/model.md's table is generated from the presets (analysis/parameter_table.py, written
    by scripts/parameter_table.py): a preset changed without regenerating it fails here."""
    from pathlib import Path

    from taichi_adhesion.analysis import parameter_table as table

    model_md = (Path(__file__).resolve().parents[1] / "docs" / "model.md").read_text()
    assert table.spliced(model_md) == model_md
    assert "| K0, a, R0 (Eq. 5) | 1, 1, 1e-5 | 1, 1, 1e-05 | 1, 1, 1e-05 | **30**, 1, 1e-05 |" in table.table()
    with pytest.raises(ValueError, match="no parameter table markers"):
        table.spliced("# a page without the table")
