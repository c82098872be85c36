"""Every validation rule of the parameter dataclasses raises a ValueError naming the field."""
import math
import re

import pytest

from taichi_adhesion import (Adhesion, Ball, Bonds, Dissipation, ModelParams, Numerics, Pair,
                             Plate, Slab)

BAD = [
    (Slab, "columns", 1), (Slab, "rows", 2.5), (Slab, "rows", True), (Slab, "spacing", 0.0),
    (Slab, "mass", -0.1), (Slab, "bottom_y", math.nan), (Slab, "anchor", "nailed"),
    (Pair, "C", -1.0), (Pair, "D", math.inf), (Pair, "c", 0.0), (Pair, "d", -10.0),
    (Pair, "repulsion_cutoff", 0.0), (Pair, "attraction_cutoff", math.inf),
    (Pair, "attraction", "fft"), (Pair, "pm_spacing", 0.0),
    (Plate, "C", -10.0), (Plate, "c", 0.0),
    (Bonds, "model", "spring"), (Bonds, "K0", -1.0), (Bonds, "K0", True), (Bonds, "a", 0.0),
    (Bonds, "R0", -1e-5),
    (Ball, "R", 0.0), (Ball, "U0rep", -1.0), (Ball, "Rrep", 0.0), (Ball, "U0adh", 0.1),
    (Ball, "Radh", -0.1), (Ball, "gamma", 0.0), (Ball, "cutoff", math.nan),
    (Dissipation, "eta", -0.25), (Dissipation, "cv", 0.0), (Dissipation, "cutoff", -1.0),
    (Adhesion, "rule", "velcro"), (Adhesion, "detach", "never"), (Adhesion, "dR_crit", 0.0),
    (Adhesion, "dv_crit", 0.0), (Adhesion, "k", -3.0), (Adhesion, "f_crit", 0.0),
    (Adhesion, "spread", 1.0), (Adhesion, "spread", -0.1), (Adhesion, "seed", -1),
    (Adhesion, "seed", 1.5), (Adhesion, "f_shear", 0.0), (Adhesion, "f_shear", -1.0),
    (Adhesion, "f_shear", math.inf), (Adhesion, "f_shear", "1"),
    (Numerics, "dt", 0.0), (Numerics, "dt", -0.01), (Numerics, "skin", 0.0),
    (Numerics, "margin", -1.0), (Numerics, "neighbour_capacity", -5),
    (Numerics, "neighbour_capacity", 2.5),
    (Slab, "bottom_y", 0.0), (Slab, "columns", 10**7), (Pair, "c", 1e-300), (Ball, "R", 1e200),
    (Numerics, "margin", 1e13), (Adhesion, "dv_crit", 1e200),
]


@pytest.mark.parametrize("cls,name,value", BAD, ids=[f"{c.__name__}.{n}={v!r}" for c, n, v in BAD])
def test_bad_value_raises_naming_the_field(cls, name, value):
    with pytest.raises(ValueError, match=rf"{cls.__name__}\.{name} = "):
        cls(**{name: value})


def test_pm_spacing_must_resolve_the_attraction():
    with pytest.raises(ValueError, match=r"Pair.pm_spacing = 6.0 .*d/2 = 5"):
        Pair(attraction="pm", pm_spacing=6.0)
    Pair(attraction="direct", d=2.0)  # irrelevant without the particle-mesh method


def test_glue_rule_rejects_the_stretch_criterion():
    with pytest.raises(ValueError, match="Adhesion.detach = 'stretch'.*rule='tether'"):
        Adhesion(rule="glue", detach="stretch")


def test_shear_criterion_needs_the_glue_rule():
    with pytest.raises(ValueError, match="Adhesion.detach = 'shear'.*rule='glue'"):
        Adhesion(rule="tether", detach="shear")
    a = Adhesion(rule="glue", detach="shear", f_shear=0.5)
    assert (a.f_shear, a.f_crit) == (0.5, 3.0)
    assert ModelParams().replace(adhesion={"rule": "glue", "detach": "shear",
                                           "f_shear": 2.0}).adhesion.f_shear == 2.0


def test_model_params_rejects_a_wrong_group_type():
    with pytest.raises(ValueError, match="ModelParams.ball = "):
        ModelParams(ball=Slab())


def test_replace_rejects_unknown_groups_and_fields():
    with pytest.raises(ValueError, match="ModelParams.balls"):
        ModelParams().replace(balls={"R": 1.0})
    with pytest.raises(ValueError, match="Ball.radius = 1.0 is invalid: unknown field"):
        ModelParams().replace(ball={"radius": 1.0})


def test_defaults_are_the_paper_values():
    p = ModelParams()
    assert p.slab.n == 8000 and p.slab.mass == 0.1
    assert (p.pair.C, p.pair.c, p.pair.D, p.pair.d) == (10.0, 1.0, 0.1, 10.0)
    assert (p.bonds.K0, p.bonds.a, p.bonds.R0) == (1.0, 1.0, 1e-5)
    assert (p.ball.R, p.ball.Rrep, p.ball.U0rep, p.ball.Radh, p.ball.U0adh, p.ball.gamma) == \
        (30.0, 1.0, 1.0, 0.1, -0.1, 0.1)
    assert (p.dissipation.cv, p.dissipation.eta) == (2.0, 0.25)
    assert (p.adhesion.dR_crit, p.adhesion.f_crit, p.adhesion.k, p.adhesion.dv_crit) == (1.0, 3.0, 3.0, 1.0)


@pytest.mark.parametrize("groups,match", [
    ({"numerics": {"margin": 1e6}}, r"a neighbour grid of .* cells .*Numerics.margin = 1000000.0"),
    ({"slab": {"columns": 4000, "rows": 2000}}, r"a neighbour list of .* slots .*Slab.columns = 4000"),
    ({"pair": {"attraction": "direct", "attraction_cutoff": 1e10}},
     r"a direct attraction reaching .* cells .*Pair.attraction_cutoff = 10000000000.0"),
    ({"pair": {"pm_spacing": 0.01}}, r"Pair.pm_spacing = 0.01 is invalid: with Pair.d = 10.0 the kernel"),
    ({"pair": {"d": 1.0}}, r"Pair.pm_spacing = 2.0 is invalid: must be <= d/2 = 0.5 with Pair.d = 1.0"),
    ({"adhesion": {"rule": "glue"}}, r"Adhesion.detach = 'stretch' .*not Adhesion.rule = 'glue'"),
])
def test_combinations_that_cannot_run_name_every_field_involved(groups, match):
    with pytest.raises(ValueError, match=match):
        ModelParams().replace(**groups)


def test_short_cutoff_ignores_the_dissipation_when_it_is_off():
    """η = 0 switches Eq. 9 off, so its (longer) cutoff must not widen the neighbour list."""
    p = ModelParams().replace(pair={"repulsion_cutoff": 3.0}, dissipation={"cutoff": 6.0})
    assert p.short_cutoff == 6.0
    assert p.replace(dissipation={"eta": 0.0}).short_cutoff == 3.0


def test_settings_are_read_one_way():
    """GROUP.FIELD settings as --set, study files and space files give them (params.with_settings)."""
    from taichi_adhesion.params import flat_settings, read_value, setting_groups

    assert [read_value(t) for t in ("inf", "-inf", "10", "0.5", "True", "glue")] == \
        [math.inf, -math.inf, 10, 0.5, True, "glue"]
    p = ModelParams().with_settings({"adhesion.dv_crit": math.inf, "bonds.K0": 2.0})
    assert p.adhesion.dv_crit == math.inf and p == ModelParams().replace(
        adhesion={"dv_crit": math.inf}, bonds={"K0": 2.0})
    assert setting_groups({"ball.R": 9}, groups={"ball": {"R": 8, "Radh": 1.0}}) == \
        {"ball": {"R": 9, "Radh": 1.0}}
    assert flat_settings({"ball": {"R": 8}, "bonds.K0": 2}) == {"ball.R": 8, "bonds.K0": 2}
    assert flat_settings({"ball": {"R": 8}, "x.y": {"low": 1}}, {"ball"}) == \
        {"ball.R": 8, "x.y": {"low": 1}}
    for key in ("x", "ball.", ".R", "ball.R.x"):
        with pytest.raises(ValueError, match=rf"{re.escape(key)} = 1 is invalid: keys are GROUP.FIELD"):
            ModelParams().with_settings({key: 1})
    with pytest.raises(ValueError, match="ball.R9 = 1 is invalid: unknown field of ball; fields: R, U0rep, "):
        ModelParams().with_settings({"ball.R9": 1})
    with pytest.raises(ValueError, match="bond.K0 = 1 is invalid: 'bond' is no parameter group; groups: slab, "):
        ModelParams().with_settings({"bond.K0": 1})
