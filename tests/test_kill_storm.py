"""The kill storm's short version (issue 36, item 3; the full one: benchmarks/kill_storm.py,
docs/soak.md): a run of 2600 steps SIGKILLed 4 times, 2 of them forced inside checkpoint
writes, resumed each time, ends bitwise the uninterrupted run; and the comparison it relies
on finds one observable value changed by one ulp. The storm's first full run found that a
scene of over 100 phases was resumed with its phases out of order ("100" sorted before "11"):
its twin here, in the default tier."""
import shutil
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from taichi_adhesion.analysis.runs import phases
from taichi_adhesion.analysis.summary import _phase_end
from taichi_adhesion.io.tree import recorded, stored_scene
from taichi_adhesion.scene import load_toml
from taichi_adhesion.simulate.killstorm import compare_files, kill_storm, reciprocating_scene

SMALL = ["--preset", "sliding", "--set", "slab.columns=40", "--set", "slab.rows=12",
         "--set", "ball.R=10", "--checkpoint-every", "50", "--threads", "1", "--quiet"]


@pytest.fixture(scope="module")
def storm(env, tmp_path_factory):
    where = tmp_path_factory.mktemp("storm")
    scene = where / "scene.toml"
    scene.write_text(reciprocating_scene(52.0))  # 2600 steps, one pull there and back
    result = kill_storm(["--scene", str(scene), *SMALL], where / "storm.h5", where / "ref.h5",
                        kills=4, forced=2, seed=3, env=env)
    return result, where


@pytest.mark.slow
def test_a_storm_of_kills_ends_bitwise_the_uninterrupted_run(storm):
    result, _ = storm
    assert result.steps == 2600
    assert result.landed >= 3, result.kills
    assert result.forced >= 1 and result.in_checkpoint >= result.forced, result.kills
    assert result.differences == [] and result.leftovers == []
    assert result.equal and "BITWISE EQUAL" in result.verdict()


@pytest.mark.slow
def test_the_comparison_finds_one_changed_observable_value(storm, tmp_path):
    _, where = storm
    assert compare_files(where / "storm.h5", where / "ref.h5") == []
    changed = tmp_path / "changed.h5"
    shutil.copy(where / "ref.h5", changed)
    with h5py.File(changed, "r+") as f:
        value = f["observables/Fx/value"]
        value[200] = np.nextafter(value[200], np.inf)  # one ulp
    found = compare_files(changed, where / "ref.h5")
    assert len(found) == 1, found
    assert found[0].startswith("/observables/Fx/value: differs first at [200]"), found


def test_a_scene_of_over_100_phases_reads_back_in_order(tmp_path):
    """Its phases are stored keyed "00", "01", ..., "101": read back in their numbers' order."""
    path = tmp_path / "long.toml"
    path.write_text(reciprocating_scene(2000.0))
    scene, _ = load_toml(path)
    assert len(scene.phases) == 102
    stored = recorded(scene.to_dict())
    assert stored_scene(stored) == scene
    run = SimpleNamespace(parameters={"scene": stored})
    assert _phase_end(run, "pull9") == 12 + 10 * 20 and _phase_end(run, "pull99") == 12 + 100 * 20
    spans = phases(run)  # analysis.runs' phase spans, the same order
    assert [sp.name for sp in spans] == [ph.name for ph in scene.phases]
    assert spans[101].end == pytest.approx(scene.duration)
