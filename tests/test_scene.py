"""Scenes as data: built-ins, truncation, TOML files with errors naming key and line."""
import textwrap

import pytest

from taichi_adhesion.scene import Phase, Scene, SceneError, builtin, load_toml, paper, resolve


def test_paper_scene_is_the_published_protocol():
    s = paper(25.0)
    assert [p.name for p in s.phases] == ["relax", "load", "pull"]
    assert s.boundaries[:2] == [2.0, 12.0]
    assert s.phases[2].ball == "pull" and s.phases[2].vx == 1.0
    assert builtin("indent").load == 100.0 and builtin("lift").load == -40.0
    assert all(p.ball != "pull" for p in builtin("indent").phases + builtin("lift").phases)


def test_truncated_cuts_and_extends():
    s = paper().truncated(20.0)
    assert s.duration == pytest.approx(20.0) and s.boundaries == [2.0, 12.0, 20.0]
    s = paper().truncated(1.0)
    assert [p.name for p in s.phases] == ["relax"] and s.duration == 1.0
    s = paper().truncated(100.0)
    assert s.duration == pytest.approx(100.0)


def test_with_vx_sets_every_pull_phase():
    s = paper().with_vx(-2.5)
    assert [p.vx for p in s.phases] == [0.0, 0.0, -2.5] and s.to_dict()["phases"][2]["vx"] == -2.5
    with pytest.raises(SceneError, match="scene 'indent': vx = 2.0 is invalid: .*no pull phase"):
        builtin("indent").with_vx(2.0)
    with pytest.raises(SceneError, match="vx = 0.0 is invalid: a 'pull' phase needs vx != 0"):
        paper().with_vx(0.0)


@pytest.mark.parametrize("kw,match", [
    (dict(name="a", duration=0.0), "duration = 0.0"),
    (dict(name="a", duration=1.0, ball="fly"), "ball = 'fly'"),
    (dict(name="a", duration=1.0, ball="pull"), "vx = 0.0 .*needs vx"),
    (dict(name="a", duration=1.0, ball="lift"), "vy = 0.0 .*needs vy"),
    (dict(name="a", duration=1.0, drop=("gravity",)), "drop = 'gravity'"),
    (dict(name="", duration=1.0), "name = ''"),
])
def test_bad_phase(kw, match):
    with pytest.raises(SceneError, match=match):
        Phase(**kw)


def test_bad_scene():
    with pytest.raises(SceneError, match="record_every = 0"):
        Scene("s", (Phase("a", 1.0),), record_every=0)
    with pytest.raises(SceneError, match="unique"):
        Scene("s", (Phase("a", 1.0), Phase("a", 2.0)))
    with pytest.raises(SceneError, match="unknown scene 'nope'"):
        builtin("nope")


def write(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(textwrap.dedent(text))
    return p


GOOD = """\
[scene]
name = "probe"
load = -5.0
ball_gap = -0.5
record_every = 5

[[phase]]
name = "settle"
duration = 1.0

[[phase]]
name = "press"
duration = 2.0
ball = "load"
drop = ["attraction"]

[params.bonds]
K0 = 10.0
"""


def test_toml_scene_round_trip(tmp_path):
    scene, overrides = load_toml(write(tmp_path, GOOD))
    assert scene.name == "probe" and scene.load == -5.0 and scene.record_every == 5
    assert [p.name for p in scene.phases] == ["settle", "press"]
    assert scene.phases[1].drop == ("attraction",)
    assert overrides == {"bonds": {"K0": 10.0}}
    s2, _ = resolve(str(tmp_path / "s.toml"), load=7.0)
    assert s2.load == 7.0


@pytest.mark.parametrize("old,new,match", [
    ('ball_gap = -0.5', 'ball_gup = -0.5', r"s.toml:4: unknown key 'ball_gup' in \[scene\]"),
    ('ball = "load"', 'bal = "load"', r"s.toml:14: unknown key 'bal' in \[\[phase\]\]"),
    ('duration = 2.0', 'duration = -2.0', r"s.toml:13: .*duration = -2.0 is invalid"),
    ('ball = "load"', 'ball = "hover"', r"s.toml:14: .*ball = 'hover'"),
    ('record_every = 5', 'record_every = 0', r"s.toml:5: .*record_every = 0"),
    ('[params.bonds]', '[extra]', r"unknown key 'extra'"),
    ('load = -5.0', 'load = -5.0 x', r"not valid TOML"),
])
def test_toml_errors_name_key_and_line(tmp_path, old, new, match):
    with pytest.raises(SceneError, match=match):
        load_toml(write(tmp_path, GOOD.replace(old, new)))


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(SceneError, match="cannot read scene file"):
        load_toml(tmp_path / "none.toml")


def test_hold_and_still_scenes_for_the_validation_runs():
    from taichi_adhesion.params import ModelParams

    hold, still = builtin("hold", 25.0), builtin("still")
    assert hold.duration == 40.0 and all(p.ball != "pull" for p in hold.phases)
    assert [p.name for p in hold.phases][:2] == ["relax", "load"]  # the paper scene's, to t = 12
    assert sum(p.duration for p in hold.phases[:2]) == 12.0
    # no ball term reaches the slab: the ball starts beyond Eqs. 6-7's cutoff and stays at rest
    assert still.ball_gap > ModelParams().ball.cutoff and all(p.ball == "rest" for p in still.phases)
    assert still.duration == 40.0 and hold.snapshot_every == still.snapshot_every == 100
