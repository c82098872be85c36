"""Presets: the published parameter set and the calibrated one differ only where documented."""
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


def test_unknown_preset():
    with pytest.raises(ValueError, match="preset = 'x' is invalid"):
        preset("x")
