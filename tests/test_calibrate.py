"""The calibration search (taichi_adhesion/studies/calibrate/): space files and their errors, the
search's resumption and table with stand-in runs (files written directly), and a real search on
a tiny slab (in this process; through the CLI and two worker processes under -m slow)."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("optuna")

from taichi_adhesion.studies import calibrate as C  # noqa: E402
from taichi_adhesion.studies.calibrate import execution as CE  # noqa: E402
from taichi_adhesion.studies.calibrate import space as CS  # noqa: E402
from taichi_adhesion.analysis import validation as V  # noqa: E402
from taichi_adhesion.io.h5md import RunWriter  # noqa: E402
from taichi_adhesion.simulate.observables import OBSERVABLES  # noqa: E402
from taichi_adhesion.presets import DEFAULT  # noqa: E402

TINY = """
[search]
preset = "paper"
trials = 3
confirm = 1
batch = 2
seed = 3

[set]
"slab.columns" = 40
"slab.rows" = 8
"ball.R" = 8.0
"adhesion.detach" = "displacement"

[space]
"adhesion.f_crit" = {{ low = 1.0, high = 6.0, log = true }}
"adhesion.rule" = ["tether", "glue"]

[screen]
t_end = {t_end}
loads = [-10, 25]
precision = "f64"
jobs = {jobs}
threads = {threads}
set = {{}}

[confirm]
t_end = {t_end}
loads = [-10, 25]
precision = "f64"
jobs = {jobs}
threads = {threads}
fields = false
"""


def space_file(tmp_path, text=None, name="space.toml", t_end=13.0, jobs=1, threads=2, **kw):
    path = tmp_path / name
    path.write_text(text if text is not None else TINY.format(t_end=t_end, jobs=jobs, threads=threads))
    return C.load_space(path, out=kw.get("out", tmp_path / "out"), table=tmp_path / "calibration.md",
                        trials=kw.get("trials"), top=kw.get("top"))


# ------------------------------------------------------------------------------ space files

def test_space_file_is_read_with_its_defaults(tmp_path):
    space = space_file(tmp_path)
    assert space.keys == ("adhesion.f_crit", "adhesion.rule") and space.preset == "paper"
    f_crit, rule = space.dimensions
    assert (f_crit.low, f_crit.high, f_crit.log, f_crit.integer) == (1.0, 6.0, True, False)
    assert rule.choices == ("tether", "glue")
    assert space.screen.loads == (-10.0, 25.0) and space.confirm.fields is False
    params = space.params({"adhesion.f_crit": 2.5, "adhesion.rule": "glue"}, space.screen)
    assert params.adhesion.f_crit == 2.5 and params.adhesion.rule == "glue" and params.slab.columns == 40
    # what the file leaves out: the screening and confirmation defaults
    bare = tmp_path / "bare.toml"
    bare.write_text('[space]\nadhesion.f_shear = { low = 0.5, high = 4.0 }\n"adhesion.seed" = { low = 0, high = 3 }\n')
    space = C.load_space(bare)
    assert space.trials == 100 and space.top == 3 and space.sampler == "tpe" and space.preset == DEFAULT
    assert space.screen.precision == "f32" and space.screen.settings == {"dissipation.cutoff": 4.0}
    assert space.confirm.loads == C.PAPER_LOADS and space.confirm.t_end == 60.0 and space.confirm.fields
    assert space.out == Path("runs/calibrate/bare") and space.table == Path("docs/calibration.md")
    assert space.dimensions[1].integer and not space.dimensions[0].integer  # bare dotted key read too


@pytest.mark.parametrize("edit, message", [
    ('[sweep]\nx = 1\n', "sweep = {'x': 1} is invalid: allowed tables are [search]"),
    ('[search]\nworkers = 2\n', "workers = 2 is invalid: unknown key in [search]; keys are preset"),
    ('[search]\npreset = "best"\n', "preset = 'best' is invalid: allowed values are paper, calibrated"),
    ('[search]\nsampler = "grid"\n', "sampler = 'grid' is invalid: allowed values are tpe, random"),
    ('[search]\ntrials = 0\n', "trials = 0 is invalid: must be an integer >= 1"),
    ('[space]\n"bond.K0" = [1, 2]\n', "bond.K0 = [1, 2] is invalid: 'bond' is no parameter group; groups: slab"),
    ('[space]\n"bonds.k0" = [1, 2]\n', "bonds.k0 = [1, 2] is invalid: unknown field of bonds; fields: model, K0"),
    ('[space]\n"bonds.K0" = 3.0\n', "bonds.K0 = 3.0 is invalid: a [space] entry is a list of choices or a table"),
    ('[space]\n"bonds.K0" = { low = 3.0, high = 1.0 }\n', "low and high must be finite numbers with low < high"),
    ('[space]\n"bonds.K0" = { low = 0.0, high = 1.0, log = true }\n', "a log range needs low > 0"),
    ('[space]\n"bonds.K0" = { low = 1.0, hi = 2.0 }\n', "unknown range key 'hi'; allowed: low, high, log, step"),
    ('[space]\n"adhesion.spread" = { low = 0.0, high = 1.5 }\n', "Adhesion.spread = 1.5 is invalid: must be a number in [0, 1)"),
    ('[space]\n"adhesion.rule" = ["glue", "sticky"]\n', "Adhesion.rule = 'sticky' is invalid: allowed values are"),
    ('[space]\n"adhesion.rule" = []\n', "a list of choices must be non-empty"),
    ('[set]\n"adhesion.f_crit" = 2.0\n', "adhesion.f_crit = 2.0 is invalid: this key is searched in [space]; it cannot also be fixed in [set]"),
    ('[space]\n"adhesion.rule" = ["tether", "glue"]\n"adhesion.f_shear" = { low = 0.0, high = 1.0 }\n',
     "Adhesion.f_shear = 0.0 is invalid: must be a finite number > 0"),
    ('[screen]\nprecision = "f16"\n', "precision = 'f16' is invalid: allowed values are f32, f64"),
    ('[screen]\nloads = []\n', "loads = [] is invalid: must be a non-empty list of distinct numbers"),
    ('[confirm]\njobs = 0\n', "jobs = 0 is invalid: must be an integer >= 1"),
    ('[screen]\nset = { "adhesion.rule" = "glue" }\n', "this key is searched; [screen] cannot override it"),
    ('[confirm]\nwindow = 5\n', "window = 5 is invalid: unknown key in [confirm]; keys are t_end"),
])
def test_bad_space_files_name_the_key_the_value_and_what_is_allowed(tmp_path, edit, message):
    text = TINY.format(t_end=13.0, jobs=1, threads=2)
    table = edit.split("]")[0] + "]"
    if table in text:  # replace that table's body by the edit's
        head, _, tail = text.partition(table)
        rest = tail.split("\n[", 1)
        text = head + edit + ("\n[" + rest[1] if len(rest) > 1 else "")
    else:
        text += "\n" + edit
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as e:
        C.load_space(path)
    assert message in str(e.value) and str(path) in str(e.value)


def test_the_example_space_file_is_valid():
    space = C.load_space(Path(__file__).resolve().parents[1] / "examples" / "calibrate_space.toml")
    assert space.screen.loads == (-45.0, -10.0, -5.0, 25.0, 100.0) and space.confirm.fields
    assert "adhesion.detach" in space.keys and space.trials >= 100


def test_the_paper_rule_space_file_lists_the_points_issue_21_asks_for():
    from taichi_adhesion.presets import preset

    space = C.load_space(Path(__file__).resolve().parents[1] / "examples" / "calibrate_paper_rule.toml")
    assert space.confirm_each == "reading" and space.trials >= 100 and space.top >= 5
    assert {"glue_origin", "tether_origin", "glue_force", "tether_force", "glue_capture",
            "tether_capture", "tether_stretch", "sliding"} == set(space.readings)
    assert -30.0 in space.screen.loads and -20.0 in space.screen.loads
    assert {-30.0, -20.0} <= set(space.confirm.loads) and space.confirm.fields
    points = dict(space.points)
    unrounded = preset("sliding").replace(adhesion={  # the default as the search began
        "f_crit": 4.846678692851532, "f_shear": 0.1552767813204789, "rest": -0.4009440137204468})
    assert space.params(points["sliding (the default)"], space.confirm) == unrounded
    paper = space.params(points["paper (the preset)"], space.confirm)
    assert paper.replace(adhesion={"f_shear": 1.0}) == preset("paper")  # f_shear unread there
    assert sum(name.startswith("paper values") for name in points) == 6
    assert space.journal is not None and space.journal.suffix == ".journal"
    # part 2 samples the same readings (but the sliding bond) uniformly, on the same protocols
    part2 = C.load_space(Path(__file__).resolve().parents[1] / "examples" / "calibrate_paper_rule_carried.toml")
    assert part2.sampler == "random" and part2.trials >= 50 and part2.points == ()
    assert part2.readings == {k: v for k, v in space.readings.items() if k != "sliding"}
    assert part2.dimensions[1:] == space.dimensions[1:]
    assert (part2.screen, part2.confirm) == (space.screen, space.confirm)


def test_the_sensitivity_file_moves_one_rounded_value_at_a_time_by_ten_percent():
    root = Path(__file__).resolve().parents[1] / "examples"
    space = C.load_space(root / "sensitivity_sliding.toml")
    part1 = C.load_space(root / "calibrate_paper_rule.toml")
    assert space.confirm == part1.confirm  # the same full protocol as the search's confirmation
    assert space.trials == len(space.points) and space.top == 0  # only the listed points run
    points = dict(space.points)
    chosen = points.pop(space.reference)
    for value in chosen.values():  # 3 significant digits
        assert float(f"{value:.3g}") == value
    for name, values in points.items():
        moved = [k for k in space.keys if values[k] != chosen[k]]
        assert len(moved) == 1, name
        k = moved[0]
        if k != "adhesion.dv_crit":
            # ±10 % (to the last digit written: rest −0.441 is +9.98 %)
            assert abs(values[k] / chosen[k] - 1) == pytest.approx(0.1, abs=0.001), name


def test_empty_space_and_missing_file_are_refused(tmp_path):
    path = tmp_path / "none.toml"
    path.write_text('[search]\ntrials = 2\n')
    with pytest.raises(ValueError, match=r"\[space\] names no parameter to search"):
        C.load_space(path)
    with pytest.raises(ValueError, match="cannot read space file .*nothing.toml: no such file"):
        C.load_space(tmp_path / "nothing.toml")


def test_another_space_in_the_same_out_directory_is_refused(tmp_path):
    space = space_file(tmp_path)
    C.optuna_study(space)
    other = space_file(tmp_path, TINY.format(t_end=13.0, jobs=1, threads=2).replace("seed = 3", "seed = 4"),
                       name="other.toml")
    with pytest.raises(ValueError, match="holds a search of another space"):
        C.optuna_study(other)
    # the number of trials, the confirmation and the processes may change
    C.optuna_study(space_file(tmp_path, trials=7, top=0))


def test_a_search_resumes_on_its_base_values_not_the_presets_name(tmp_path, monkeypatch):
    space = space_file(tmp_path)
    C.optuna_study(space)
    assert C.optuna_study(space).user_attrs["base"]["bonds.K0"] == 1.0
    assert "adhesion.f_crit" not in space.base() and "adhesion.rule" not in space.base()
    # the preset's values change under the search: refused, naming the value
    real = CS.preset
    monkeypatch.setattr(CS, "preset", lambda name: real(name).replace(bonds={"K0": 2.0}))
    moved = space_file(tmp_path)
    with pytest.raises(ValueError, match=r"bonds.K0 = 1.0 then, 2.0 now — pin the old ones in \[set\]"):
        C.optuna_study(moved)
    # the old value pinned in [set]: the same points, the search resumes
    text = TINY.format(t_end=13.0, jobs=1, threads=2).replace("[set]\n", "[set]\n\"bonds.K0\" = 1.0\n")
    C.optuna_study(space_file(tmp_path, text, name="pinned.toml"))
    # a searched key's preset value never reaches a point: its change does not matter
    monkeypatch.setattr(CS, "preset", lambda name: real(name).replace(adhesion={"f_crit": 5.0}))
    C.optuna_study(space_file(tmp_path))


def test_a_journal_fingerprinted_by_the_presets_name_resumes_and_is_brought_up_to_date(tmp_path):
    space = space_file(tmp_path)
    study = C.optuna_study(space)
    study.set_user_attr("fingerprint", space.named_fingerprint())  # as before the base's values
    study.set_user_attr("base", {})
    assert C.optuna_study(space).user_attrs["fingerprint"] == space.fingerprint()
    assert C.optuna_study(space).user_attrs["base"] == space.base()


# ------------------------------------------------------- the search with stand-in runs

class StandIn:
    """Writes a run file for each run the search asks for, as simulate.driver.run records it
    (model, scene): D_ind = f_crit − 3, A = 20, Fx = −f_crit·A/10, Fz = P. Counts the runs; raises
    KeyboardInterrupt at run number ``interrupt_at`` (a killed search)."""

    def __init__(self, interrupt_at=None):
        self.paths, self.interrupt_at = [], interrupt_at

    def __call__(self, path, params, scene):
        if self.interrupt_at is not None and len(self.paths) + 1 == self.interrupt_at:
            raise KeyboardInterrupt
        self.paths.append(Path(path))
        f = params.adhesion.f_crit
        w = RunWriter(path, n_particles=4, box=np.array([[0.0, 0.0], [10.0, 10.0]]),
                      parameters={"model": params.to_dict(), "scene": scene.to_dict()},
                      metadata={"creator_version": "t"}, observables=OBSERVABLES,
                      snapshot_fields=("position",))
        dt = 0.1
        for k, _ in enumerate(np.arange(0.0, scene.duration + 1e-9, dt)):
            values = {n: (np.zeros(s) if s else 0.0) for n, s in OBSERVABLES.items()}
            values.update(indentation=f - 3.0, contact_length=20.0, Fx=-f * 2.0, Fz=scene.load)
            w.write_observables(k, k * dt, values)
        w.set_status("complete")
        w.close()
        return "", 0.5, 0.4


@pytest.fixture()
def stand_in(monkeypatch, tmp_path):
    monkeypatch.setenv("TAICHI_ADHESION_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(CE, "_relax_task", lambda params: "")
    runs = StandIn()
    monkeypatch.setattr(CE, "_run_task", runs)
    return runs


def test_search_scores_every_trial_and_resumes_without_redoing_any(tmp_path, stand_in):
    space = space_file(tmp_path)
    confirmed = C.search(space, progress=False)
    trials = C.optuna_study(space).get_trials()
    assert len(trials) == 3 and len(stand_in.paths) == 3 * 2 + 2  # 3 trials and 1 confirmation, 2 loads
    for t in trials:  # the value is the total of the margins recorded with it
        margins = t.user_attrs["margins"]
        assert set(margins) == {s.key for s in V.SPECS}
        assert t.value == pytest.approx(sum(min(max(m, -1), 1) for m in margins.values() if m is not None))
        # D = f_crit − 3 at P = −10: the saddle-depth margin is 1 − |f_crit − 3|
        assert margins["saddle_depth"] == pytest.approx(min(1 - abs(t.params["adhesion.f_crit"] - 3), 1.0))
        assert margins["detach"] is None  # no −45, −50 in this screening
    best = max(trials, key=lambda t: t.value)
    assert confirmed[0].values["trial"] == best.number and confirmed[0].protocol.name == "confirm"
    table = space.table.read_text()
    for t in trials:
        assert f"| {t.number} | {t.params['adhesion.f_crit']:.4g} | {t.params['adhesion.rule']} |" in table
    assert "## Confirmed" in table and "`far_field`" in table and "`fig4_pair` (sanity)" in table
    assert f"{os.cpu_count()} cores" in table and "```toml" in table

    # run again: nothing is run, the table is the same but for the date
    C.search(space, progress=False)
    assert len(stand_in.paths) == 8
    # one more trial (no confirmation): its two runs only
    more = space_file(tmp_path, trials=4, top=0)
    C.search(more, progress=False)
    assert len(stand_in.paths) == 10 and len(C.optuna_study(more).get_trials()) == 4
    assert len(stand_in.paths) == len(set(stand_in.paths))  # no run made twice


def _without_generation_line(table: str) -> list[str]:
    return [line for line in table.splitlines() if not line.startswith("Generated by ")]


def test_table_only_rewrites_a_table_from_the_journal_alone(tmp_path, stand_in):
    """A fresh clone has the journal and the table, not the runs: --table-only writes the table
    again from the journal's records of the confirmations, byte for byte but for the line that
    says when (several confirmed points, held-out loads, a reference point's flips)."""
    text = READINGS.replace("confirm = 1", 'confirm = 1\nconfirm_each = "reading"\n'
                                           'reference = "paper values"')
    text = text.replace("loads = [-10, 25]\nprecision = \"f64\"\njobs = 1\nthreads = 2\nfields",
                        "loads = [-10, 25, 0, 50]\nprecision = \"f64\"\njobs = 1\nthreads = 2\n"
                        "fields")
    space = space_file(tmp_path, text, trials=3, top=2)
    assert space.confirm.loads == (-10.0, 25.0, 0.0, 50.0)
    C.search(space, progress=False)
    before = space.table.read_text()
    assert C.confirmed_rows(space.table) >= 2
    assert "on the held-out loads alone (P = 0, 50)" in before
    assert "## Against the reference point `paper values`" in before
    import shutil
    for part in ("screen", "confirm"):  # every run file: the journal alone is left
        shutil.rmtree(space.out / part)
    assert [p.name for p in space.out.iterdir()] == ["optuna.journal"]
    C.calibrate(space.source, out=space.out, table=space.table, trials=3, n_confirm=2,
                table_only=True)
    after = space.table.read_text()
    assert after != before  # the generation line: written again
    assert _without_generation_line(after) == _without_generation_line(before)


def test_table_only_keeps_the_confirmations_a_journal_without_records_cannot_give(
        tmp_path, stand_in, monkeypatch):
    """A journal from before the confirmations were recorded in it, without the runs:
    --table-only must not rewrite the table without its confirmed rows; elsewhere it writes the
    screening alone."""
    monkeypatch.setattr(C.records, "remember", lambda study, point: None)
    space = space_file(tmp_path)
    C.search(space, progress=False)
    assert C.confirmed_rows(space.table) == 1
    import shutil
    shutil.rmtree(space.out / "confirm")
    before = space.table.read_text()
    with pytest.raises(ValueError, match=r"lists 1 confirmed points and only 0 have complete runs"):
        C.calibrate(tmp_path / "space.toml", out=space.out, table=space.table, table_only=True)
    assert space.table.read_text() == before
    other = tmp_path / "other.md"
    C.calibrate(tmp_path / "space.toml", out=space.out, table=other, table_only=True)
    assert C.confirmed_rows(other) == 0 and "## Screening" in other.read_text()


def test_a_killed_search_asks_the_interrupted_trial_again_and_reuses_its_runs(tmp_path, stand_in,
                                                                                monkeypatch):
    space = space_file(tmp_path, trials=2, top=0)
    killer = StandIn(interrupt_at=4)  # one batch: 2 trials × 2 loads; killed at the last run
    monkeypatch.setattr(CE, "_run_task", killer)
    with pytest.raises(KeyboardInterrupt):
        C.search(space, progress=False)
    first = list(killer.paths)  # 3 runs made before the kill, both trials left running
    assert len(first) == 3
    study = C.optuna_study(space)
    assert [t.state.name for t in study.get_trials()] == ["RUNNING", "RUNNING"]
    values = [t.params for t in study.get_trials()]
    resumed = StandIn()
    monkeypatch.setattr(CE, "_run_task", resumed)
    C.search(space, progress=False)
    trials = C.optuna_study(space).get_trials()
    assert [t.state.name for t in trials] == ["FAIL", "FAIL", "COMPLETE", "COMPLETE"]
    assert [t.params for t in trials[2:]] == values  # asked again with the same values
    assert len(resumed.paths) == 1 and resumed.paths[0] not in first  # only the missing run
    table = space.table.read_text()
    assert table.count("interrupted (asked again)") == 2


READINGS = TINY.format(t_end=13.0, jobs=1, threads=2).replace('"adhesion.detach" = "displacement"\n', "").replace(
    '"adhesion.rule" = ["tether", "glue"]\n', "") + """
[readings.glue_origin]
"adhesion.rule" = "glue"
"adhesion.detach" = "origin"

[readings.tether_stretch]
adhesion.rule = "tether"
adhesion.detach = "stretch"

[[points]]
name = "paper values"
reading = "tether_stretch"
"adhesion.f_crit" = 3.0
"""


def test_readings_are_one_choice_and_listed_points_are_screened_and_confirmed(tmp_path, stand_in):
    text = READINGS.replace("confirm = 1", 'confirm = 1\nconfirm_each = "reading"')
    space = space_file(tmp_path, text, trials=3)
    assert space.keys == ("reading", "adhesion.f_crit")
    assert space.dimensions[0].choices == ("glue_origin", "tether_stretch")
    params = space.params({"reading": "glue_origin", "adhesion.f_crit": 2.0}, space.screen)
    assert (params.adhesion.rule, params.adhesion.detach, params.adhesion.f_crit) == ("glue", "origin", 2.0)
    assert space.points == (("paper values", {"reading": "tether_stretch", "adhesion.f_crit": 3.0}),)
    confirmed = C.search(space, progress=False)
    trials = C.optuna_study(space).get_trials()
    assert len(trials) == 3 and trials[0].params == space.points[0][1]  # the listed point first
    assert trials[0].user_attrs["listed"] == "paper values"
    whys = [p.values["why"] for p in confirmed]
    assert whys[0].startswith("top 1") and any("listed: paper values" in w for w in whys)
    for reading in {t.params["reading"] for t in trials}:  # the best of each reading screened
        assert any(f"best reading = {reading}" in w for w in whys)
    assert len({p.directory for p in confirmed}) == len(confirmed)  # no point twice
    table = space.table.read_text()
    assert "| 0 (paper values) |" in table and "## How many of the screened points pass" in table
    assert "| `saddle_depth` |" in table
    assert "no held-out loads" in table  # screening and confirmation both ran P = -10, 25
    # listed points are screened even when the trials are used up, and only once
    C.search(space_file(tmp_path, text.replace('name = "paper values"', 'name = "again"'),
                        name="again.toml", out=tmp_path / "out2", trials=1), progress=False)
    again = C.optuna_study(space_file(tmp_path, text, name="again.toml", out=tmp_path / "out2")).get_trials()
    assert len(again) == 1 and again[0].user_attrs["listed"] == "again"


def test_confirmed_points_are_also_scored_on_the_held_out_loads_alone(tmp_path, stand_in):
    text = READINGS.replace("loads = [-10, 25]\nprecision = \"f64\"\njobs = 1\nthreads = 2\nfields = false",
                            "loads = [-10, 25, 0, 50]\nprecision = \"f64\"\njobs = 1\nthreads = 2\nfields = false")
    space = space_file(tmp_path, text, trials=1, top=1)
    assert space.confirm.loads == (-10.0, 25.0, 0.0, 50.0)
    confirmed = C.search(space, progress=False)
    line = C.held_out(space, confirmed[0])
    assert line.startswith("on the held-out loads alone (P = 0, 50): ")
    # grow needs three loads P >= 0, tau two: tau is evaluated on 0 and 50 alone
    assert "claims evaluated pass" in line and line in space.table.read_text()


def test_a_reference_point_lists_the_claims_that_flip_against_it(tmp_path, stand_in):
    # the stand-in's D at P = -10 is f_crit - 3: saddle_depth passes at f_crit = 3, fails at 4.5
    text = READINGS.replace("confirm = 1", 'confirm = 0\nreference = "paper values"') + """
[[points]]
name = "f_crit up"
reading = "tether_stretch"
"adhesion.f_crit" = 4.5
"""
    space = space_file(tmp_path, text, trials=2)
    assert space.reference == "paper values"
    C.search(space, progress=False)
    table = space.table.read_text()
    section = table.split("## Against the reference point `paper values`")[1].split("\n## ")[0]
    assert "passes " in section and "`saddle_depth`" in section.split("| trial |")[0]
    row = next(line for line in section.splitlines() if line.startswith("| 1 |"))
    assert "adhesion.f_crit = 4.5" in row and "reading" not in row.split("|")[3]
    assert row.split("|")[5].count("`saddle_depth`") == 1  # fails here, passed at the reference
    assert "Claims that flip at one or more of these points: `saddle_depth` (trials 1" in section
    with pytest.raises(ValueError, match="reference = 'nobody' is invalid: must name one of the"):
        space_file(tmp_path, text.replace('reference = "paper values"', 'reference = "nobody"'))


def test_pass_counts_name_a_claim_every_point_passes():
    points = [{"grow": 0.5, "tau": -0.1}, {"grow": 0.2, "tau": 0.3, "hold": None}]
    lines = C.pass_counts("x", points, [("grow", "tau"), ("grow", "hold")])
    assert "| `grow` + `tau` | 1 | 2 | +0.20 |" in lines  # both pass at the second point
    assert "| `grow` + `hold` | 0 | 0 | — |" in lines
    lines = C.pass_counts("x", [{"grow": 0.5, "tau": -0.1}, {"grow": 0.2, "tau": 0.3, "hold": None}])
    assert "| `grow` | 2 | 2 | **passes everywhere** |" in lines
    assert "| `tau` | 1 | 2 |  |" in lines and "| `hold` | 0 | 0 |  |" in lines
    assert C.pass_counts("x", []) == []


def test_a_sanity_check_stands_beside_a_points_total_not_in_it(tmp_path):
    """fig4_pair (docs/validation.md: a sanity check) is in the point's status and its column,
    not in its total; the penalty is every scored claim a full failure."""
    space = space_file(tmp_path)
    point = C.make_point(space, {"adhesion.f_crit": 3.0, "adhesion.rule": "glue"}, space.confirm)
    scored = [s for s in V.SPECS if not s.sanity]
    point.claims = [s.result("", 0.5 if not s.sanity else -2.0) for s in V.SPECS]
    assert point.total == pytest.approx(0.5 * len(scored))
    assert point.status == (f"complete: {len(scored)}/{len(scored)} pass; "
                            "sanity checks, not scored: `fig4_pair` fail")
    assert C.PENALTY == -len(scored) == -(len(V.SPECS) - 1)
    lines = C.pass_counts("x", [{"fig4_pair": 0.5, "slab_flat": 0.2}])
    assert "| `fig4_pair` | 1 | 1 | sanity check, not scored; **passes everywhere** |" in lines
    assert "| `slab_flat` | 1 | 1 | **passes everywhere** |" in lines


@pytest.mark.parametrize("edit,message", [
    ('\n[[points]]\nname = "far"\nreading = "glue_origin"\n"adhesion.f_crit" = 9.0\n',
     "point 'far': outside the searched log-uniform in [1, 6]"),
    ('\n[[points]]\nname = "short"\nreading = "glue_origin"\n', "point 'short' lacks a value for adhesion.f_crit"),
    ('\n[[points]]\nname = "paper values"\nreading = "glue_origin"\n"adhesion.f_crit" = 2.0\n',
     "each [[points]] needs its own name"),
    ('\n[readings.bad]\n"adhesion.f_crit" = 2.0\n', "this key is searched in [space]; reading 'bad' sets it too"),
    ('', "joint = [['carried']] is invalid: must be a list of lists of two or more claims"),
    ('\n[readings.bad]\n"adhesion.rule" = "glue"\n"adhesion.detach" = "stretch"\n',
     "'stretch' needs rule='tether'"),
])
def test_bad_readings_and_points_are_refused(tmp_path, edit, message):
    text = READINGS + edit if edit else READINGS.replace("seed = 3", 'seed = 3\njoint = [["carried"]]')
    with pytest.raises(ValueError) as e:
        space_file(tmp_path, text)
    assert message in str(e.value)


def test_combinations_the_model_refuses_are_invalid_points(tmp_path):
    text = TINY.format(t_end=13.0, jobs=1, threads=2).replace(
        '"adhesion.detach" = "displacement"\n', "").replace(
        '"adhesion.rule" = ["tether", "glue"]', '"adhesion.rule" = ["tether", "glue"]\n'
                                                '"adhesion.detach" = ["stretch", "shear"]')
    space = space_file(tmp_path, text)  # each choice is valid with some other: the file is read
    point = C.make_point(space, {"adhesion.f_crit": 3.0, "adhesion.rule": "tether",
                                 "adhesion.detach": "shear"}, space.screen)
    assert point.error.startswith("invalid: Adhesion.detach = 'shear' is invalid: 'shear' needs "
                                  "rule='glue'") and point.total == C.PENALTY
    one = text.replace('"adhesion.rule" = ["tether", "glue"]\n', "")  # tether (paper) + shear: never
    with pytest.raises(ValueError, match="Adhesion.detach = 'shear' is invalid: 'shear' needs"):
        space_file(tmp_path, one, name="one.toml")


def test_failed_runs_score_the_penalty(tmp_path, stand_in, monkeypatch):
    monkeypatch.setattr(CE, "_run_task", lambda path, params, scene: ("RunFailed: energy exploded", 1.0, 1.0))
    space = space_file(tmp_path, trials=1, top=0)
    C.search(space, progress=False)
    trial, = C.optuna_study(space).get_trials()
    assert trial.value == C.PENALTY and "RunFailed: energy exploded" in trial.user_attrs["status"]
    assert C.best_values(C.optuna_study(space), 3) == []  # nothing to confirm
    row = next(line for line in space.table.read_text().splitlines() if line.startswith("| 0 |"))
    assert row.split(" | ")[3] == "—"  # no total shown for a failed point


def test_in_process_runs_need_this_process_runtime(tmp_path):
    space = space_file(tmp_path, threads=1)  # the test session runs Taichi with 2 threads
    with pytest.raises(ValueError, match=r"\[screen\] jobs = 1 runs in this process, where Taichi "
                                         r"is already initialised .* use jobs >= 2"):
        C.Runner(space.screen).run([C.make_point(space, {"adhesion.f_crit": 3.0,
                                                         "adhesion.rule": "glue"}, space.screen)])


# --------------------------------------------------------------- a real search, tiny slab

@pytest.mark.slow
def test_real_search_on_a_tiny_slab_in_this_process(tmp_path, monkeypatch):
    """Two trials, one load each (the 40 × 8 slab, t = 13); run again, nothing is run."""
    text = TINY.format(t_end=13.0, jobs=1, threads=2).replace("loads = [-10, 25]", "loads = [25]")
    space = space_file(tmp_path, text, trials=2, top=0)
    C.search(space, progress=False)
    trials = C.optuna_study(space).get_trials()
    assert [t.state.name for t in trials] == ["COMPLETE"] * 2
    for t in trials:
        margins = t.user_attrs["margins"]
        assert t.user_attrs["status"].startswith("complete") and margins["settled"] is not None
        assert margins["slab_size"] < 0  # the K0 = 1 slab swells (tests/test_validation.py)
        assert Path(t.user_attrs["dir"], "paper_P+25.h5").exists()
    calls = []
    monkeypatch.setattr(CE, "_run_task", lambda *a: calls.append(a) or ("", 0.0, 0.0))
    C.search(space, progress=False)
    assert calls == [] and str(trials[0].number) in space.table.read_text()


@pytest.mark.slow
def test_real_search_table_is_written_again_from_its_journal_alone(tmp_path):
    """Two trials and one confirmation, one load each (the 40 × 8 slab, t = 13); every run file
    removed, --table-only writes the same table but for its generation line."""
    text = TINY.format(t_end=13.0, jobs=1, threads=2).replace("loads = [-10, 25]", "loads = [25]")
    space = space_file(tmp_path, text, trials=2, top=1)
    C.search(space, progress=False)
    before = space.table.read_text()
    assert C.confirmed_rows(space.table) == 1
    import shutil
    for part in ("screen", "confirm"):
        shutil.rmtree(space.out / part)
    C.calibrate(space.source, out=space.out, table=space.table, trials=2, n_confirm=1,
                table_only=True)
    assert _without_generation_line(space.table.read_text()) == _without_generation_line(before)


@pytest.mark.slow
def test_cli_search_on_two_processes_resumes(tmp_path):
    """`taichi-adhesion calibrate` with two worker processes of one thread: three trials and one
    confirmation on the tiny slab; a second call runs nothing and keeps the table's rows."""
    path = tmp_path / "space.toml"
    path.write_text(TINY.format(t_end=13.0, jobs=2, threads=1))
    cmd = [sys.executable, "-m", "taichi_adhesion.cli", "calibrate", str(path),
           "--out", str(tmp_path / "out"), "--table", str(tmp_path / "calibration.md")]
    env = {**os.environ, "TAICHI_ADHESION_CACHE": str(tmp_path / "cache")}
    first = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    assert first.returncode == 0, first.stderr[-3000:]
    assert "[calibrate] trial 2 (3/3)" in first.stderr and "confirmed trial" in first.stderr
    table = (tmp_path / "calibration.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ") and line[2].isdigit()]
    assert len(rows) == 4  # three screened, one confirmed
    runs = sorted((tmp_path / "out").rglob("*.h5"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    assert again.returncode == 0 and "3 of 3 screening trials done" in again.stderr
    assert [p.stat().st_mtime_ns for p in runs] == stamps  # no run touched
    bad = subprocess.run([sys.executable, "-m", "taichi_adhesion.cli", "calibrate",
                          str(tmp_path / "no.toml")], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "cannot read space file" in bad.stderr


def test_cli_table_only_and_bad_file_exit_2(tmp_path, capsys):
    from taichi_adhesion import cli

    path = tmp_path / "bad.toml"
    path.write_text(textwrap.dedent("""
        [space]
        "adhesion.f_crit" = 3.0
    """))
    assert cli.main(["calibrate", str(path)]) == 2
    assert "a [space] entry is a list of choices" in capsys.readouterr().err


def test_a_dead_worker_fails_its_point_and_the_pool_is_renewed(tmp_path, monkeypatch):
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    class Dead:
        def result(self):
            raise BrokenProcessPool("killed")

    space = space_file(tmp_path, jobs=2, threads=1)
    runner = C.Runner(space.screen)
    monkeypatch.setattr(runner, "_submit", lambda fn, *args: Dead())
    monkeypatch.setenv("TAICHI_ADHESION_CACHE", str(tmp_path / "cache"))
    point = C.make_point(space, {"adhesion.f_crit": 3.0, "adhesion.rule": "glue"}, space.screen)
    runner.pool = closed = ProcessPoolExecutor(1)
    runner.run([point])
    assert point.error == "failed: the starting slab: BrokenProcessPool: a worker process died (killed)"
    assert runner.pool is None and not runner.broken
    with pytest.raises(RuntimeError, match="after shutdown"):  # the dead pool was closed
        closed.submit(print)


def test_an_interrupted_runner_stops_its_workers_at_once(tmp_path):
    """SIGTERM to the search (kill PID) interrupts only its main process; ``Runner.stop`` ends
    the workers' tasks then (each run marks its file interrupted) instead of waiting for them."""
    import time

    space = space_file(tmp_path, jobs=2, threads=1)
    runner = C.Runner(space.screen)
    futures = [runner._submit(time.sleep, 120.0) for _ in range(2)]
    time.sleep(3.0)  # the workers started (Taichi initialised) and sleep
    t0 = time.monotonic()
    runner.stop()
    assert time.monotonic() - t0 < 30.0 and runner.pool is None
    assert all(f.done() for f in futures)


def _carried_search(tmp_path) -> Path:
    """A search of three screened points with stand-in runs; its space file."""
    text = READINGS.replace("loads = [-10, 25]", "loads = [25, -10]")
    space_path = tmp_path / "space.toml"
    space_path.write_text(text.replace("[search]", f'[search]\nout = "{tmp_path / "out"}"\n'
                                                   f'table = "{tmp_path / "calibration.md"}"'))
    C.search(C.load_space(space_path), progress=False)
    return space_path


def _carried_rows(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("| space #")]


def test_carried_report_lists_every_screened_point(tmp_path, stand_in):
    """studies.calibrate.carried: one row per screened point; a point whose P = 25 run has no
    pull snapshots (the stand-in runs have none) is listed as such, not left out."""
    from taichi_adhesion.studies.calibrate import carried

    text = carried.report([_carried_search(tmp_path)], "the command")
    assert "Generated by `the command` on " in text
    rows = _carried_rows(text)
    assert len(rows) == 3 and all("no P = 25 run with pull snapshots here" in r for r in rows)


@pytest.mark.slow
def test_the_carried_report_script_writes_its_table(tmp_path, stand_in):
    """scripts/carried_report.py, the smoke test: the table of a search, in the file --out
    names."""
    space_path, out = _carried_search(tmp_path), tmp_path / "carried.md"
    script = Path(__file__).resolve().parents[1] / "scripts" / "carried_report.py"
    res = subprocess.run([sys.executable, str(script), str(space_path), "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert f"python scripts/carried_report.py {space_path}" in out.read_text()
    assert len(_carried_rows(out.read_text())) == 3
