"""Input fuzzing (hypothesis): every parameter set and scene file is either accepted or refused
with a ValueError naming the field; accepted ones run a few steps on a tiny slab and end
complete with finite observables, or stop with a diagnosed RunFailed (the guard's job: a huge
but finite input may blow up) — never another exception, NaN in a complete file, or a crash.

The pure-Python parts try many inputs; the Taichi part varies what the compiled kernels take at
run time (the scene, the load, the drive, dt), so that every example reuses one compiled setup.
A slow test also runs changed model parameters (each one compiles anew)."""
import dataclasses
import json
import math
import os
import tempfile
import uuid
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings, strategies as st

from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.params import ModelParams
from taichi_adhesion.simulate.driver import RunFailed, run
from taichi_adhesion.scene import BALL_MODES, Phase, Scene, SceneError, load_toml
from taichi_adhesion.terms import TERMS

TINY = ModelParams().replace(slab={"columns": 12, "rows": 6}, ball={"R": 5.0})


def fuzz(examples: int) -> settings:
    """Few examples, no deadline (Taichi compiles), no example database in the work tree.
    Under CI (the CI variable set, as .ci/run's runner does) the examples are derandomised: the
    same on every run, so that CI cannot fail by chance; elsewhere each run draws new ones."""
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=list(HealthCheck),
                    derandomize=bool(os.environ.get("CI")))


WORDS = ["glue", "tether", "off", "pm", "direct", "harmonic", "eq5", "free", "glued", "force",
         "displacement", "stretch", "rest", "load", "pull", "lift", "x"]
ANYTHING = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20), st.booleans(),
    st.sampled_from(WORDS), st.text(max_size=4), st.lists(st.sampled_from(WORDS), max_size=2))
"""Any TOML-able value: special floats, huge and negative numbers, wrong types."""

FIELDS = [(g.name, f.name) for g in dataclasses.fields(ModelParams)
          for f in dataclasses.fields(g.default_factory())]


def plausible(group: str, field: str):
    """Values a user might mean for a parameter, of its own type."""
    default = getattr(getattr(ModelParams(), group), field)
    if isinstance(default, str):
        return st.sampled_from(WORDS)
    if isinstance(default, int):
        return st.integers(-3, 300)
    return st.floats(-1e3, 1e3) | st.floats(1e-14, 1e14)


def change():
    """(group, field, value): mostly plausible, sometimes anything."""
    return st.sampled_from(FIELDS).flatmap(
        lambda gf: st.tuples(st.just(gf[0]), st.just(gf[1]), plausible(*gf) | ANYTHING))


def changes(max_size: int = 3):
    return st.lists(change(), min_size=1, max_size=max_size).map(
        lambda cs: {g: {f: v for g2, f, v in cs if g2 == g} for g, _, _ in cs})


def names(changed: dict) -> list[str]:
    """How a message names each changed field, e.g. 'Ball.R = '."""
    return [f"{type(getattr(ModelParams(), g)).__name__}.{f} = " for g, fs in changed.items() for f in fs]


@fuzz(50)
@given(changes())
def test_parameters_are_accepted_or_refused_naming_a_changed_field(changed):
    try:
        ModelParams().replace(**changed)
    except ValueError as e:
        assert any(n in str(e) for n in names(changed)), (changed, str(e))


# --- scene files ---------------------------------------------------------------------------

SCENE_VALUES = {"name": st.text(min_size=1, max_size=4), "description": st.text(max_size=8),
                "load": st.floats(-200, 200), "ball_x": st.floats(-50, 80),
                "ball_gap": st.floats(-3, 5), "record_every": st.integers(0, 20),
                "snapshot_every": st.integers(-1, 20)}
PHASE_VALUES = {"name": st.sampled_from(["relax", "load", "pull", "x"]),
                "duration": st.floats(-1, 5), "ball": st.sampled_from(BALL_MODES),
                "load": st.floats(-200, 200), "vx": st.floats(-20, 20), "vy": st.floats(-20, 20),
                "drop": st.lists(st.sampled_from(TERMS), max_size=2)}
UNKNOWN = ["lod", "speed", "phases"]


def table(values: dict, max_size: int):
    keys = st.sampled_from(sorted(values) + UNKNOWN)
    pair = keys.flatmap(lambda k: st.tuples(st.just(k), values.get(k, ANYTHING) | ANYTHING))
    return st.lists(pair, max_size=max_size, unique_by=lambda kv: kv[0]).map(dict)


def scene_doc():
    params = st.lists(change(), max_size=2).map(
        lambda cs: {g: {f: v for g2, f, v in cs if g2 == g} for g, _, _ in cs})
    return st.fixed_dictionaries({"scene": table(SCENE_VALUES, 5),
                                  "phase": st.lists(table(PHASE_VALUES, 6), max_size=3),
                                  "params": params})


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if v != v else ("inf" if v > 0 else "-inf")
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        # JSON's escapes are TOML basic-string escapes; TOML also wants DEL escaped
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    return "[" + ", ".join(toml_value(x) for x in v) + "]"


def toml_text(doc: dict) -> str:
    lines = ["[scene]", *(f"{k} = {toml_value(v)}" for k, v in doc["scene"].items())]
    for ph in doc["phase"]:
        lines += ["[[phase]]", *(f"{k} = {toml_value(v)}" for k, v in ph.items())]
    for group, fields in doc["params"].items():
        lines += [f"[params.{group}]", *(f"{k} = {toml_value(v)}" for k, v in fields.items())]
    return "\n".join(lines) + "\n"


PHASE_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Phase)
                  if f.default is not dataclasses.MISSING}


def explanations(doc: dict) -> list[str]:
    """What a refusal of this scene document may say, one cause each: an unknown key by name,
    a key and its bad value as the file gave it (``k = v!r is invalid``; a default that the
    phase's other keys make bad, a pull's vx = 0.0, counts), a required key missing by name,
    no phase at all, repeated phase names. Words that every refusal contains are none of them."""
    found = []
    tables = [doc["scene"], *doc["phase"]]
    for table in tables:
        found += [f"unknown key {k!r}" for k in table if k in UNKNOWN]
    for k, v in doc["scene"].items():
        found.append(f"{k} = {v!r} is invalid")
    for ph in doc["phase"]:
        for k, v in {**PHASE_DEFAULTS, **ph}.items():
            if k == "drop" and isinstance(v, (list, tuple)):
                found += [f"drop = {t!r} is invalid" for t in v]  # each term is checked
            else:
                found.append(f"{k} = {v!r} is invalid")
        missing = [k for k in ("name", "duration") if k not in ph]
        if missing:
            found.append("missing %d required positional argument%s: %s" % (
                len(missing), "s" if len(missing) > 1 else "",
                " and ".join(repr(k) for k in missing)))
    if not doc["phase"]:
        found.append("a scene file needs at least one [[phase]] table")
    names = [ph.get("name") for ph in doc["phase"]]
    if len(set(map(repr, names))) < len(names):
        found.append("phase names must be unique")
    return found


@fuzz(50)
@given(scene_doc())
@example({"scene": {}, "phase": [], "params": {"slab": {"columns": "\x7f"}}})  # DEL: escaped
@example({"scene": {}, "phase": [{"name": "relax", "duration": -1.0}], "params": {}})
@example({"scene": {"load": "glue"}, "phase": [{"name": "p", "duration": 1.0}], "params": {}})
@example({"scene": {}, "phase": [{"name": "p", "duration": 1.0, "ball": "pull"}], "params": {}})
@example({"scene": {}, "phase": [{"name": "p", "vx": 2.0}], "params": {}})
@example({"scene": {"lod": 1.0}, "phase": [{"name": "p", "duration": 1.0}], "params": {}})
@example({"scene": {}, "phase": [{"name": "p", "duration": 1.0, "drop": 5}], "params": {}})
@example({"scene": {}, "phase": [{"name": "p", "duration": 1.0, "drop": "plate"}], "params": {}})
def test_scene_files_are_accepted_or_refused_naming_the_key(doc):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.toml"
        path.write_text(toml_text(doc))
        try:
            scene, overrides = load_toml(path)
        except SceneError as e:
            message = str(e)
            assert message.startswith(str(path)), message
            causes = explanations(doc)
            assert any(c in message for c in causes), (doc, message, causes)
            return
    assert set(overrides) == set(doc["params"])
    try:
        ModelParams().replace(**overrides)
    except ValueError as e:
        assert any(n in str(e) for n in names(overrides)), (overrides, str(e))


# --- running what was accepted -------------------------------------------------------------

def runs_cleanly(params: ModelParams, scene: Scene) -> str:
    """Run; 'complete' with finite records, 'failed' with a diagnosis, or 'refused' by the
    start checks naming the cause. Anything else fails the test."""
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / f"{uuid.uuid4().hex}.h5"
        try:
            run(out, params, scene, progress=False)
        except RunFailed as e:
            if out.exists():  # (a slab that cannot relax fails before the file)
                r = open_run(out)
                assert r.status == "failed" and r.diagnosis["message"] == str(e)
            return "failed"
        except ValueError as e:
            assert "ball_gap" in str(e) or "non-finite forces" in str(e), str(e)
            return "refused"
        r = open_run(out)
        assert r.complete
        for name, series in r.observables.items():
            assert np.isfinite(series.value).all(), name
        return "complete"


def few_steps(phases, dt: float) -> bool:
    """Whether a run of these phases at dt takes at most 60 steps (a fuzzed run stays short)."""
    return sum(round(p.duration / dt) for p in phases) <= 60


def phases():
    def phase(i, ball, duration, load, vx, vy, drop):
        vx = vx if ball != "pull" or vx else 1.0  # a pull needs vx != 0, a lift vy != 0
        vy = vy if ball != "lift" or vy else 1.0
        return Phase(f"p{i}", duration, ball, load, vx, vy, tuple(drop))
    one = st.tuples(st.sampled_from(BALL_MODES), st.floats(0.001, 0.1),
                    st.none() | st.floats(-1e6, 1e6), st.floats(-50, 50), st.floats(-50, 50),
                    st.lists(st.sampled_from(TERMS), max_size=2))
    return st.lists(one, min_size=1, max_size=3).map(
        lambda ps: tuple(phase(i, *p) for i, p in enumerate(ps)))


def gentle(phases, load: float, ball_gap: float, dt: float) -> bool:
    """Whether a scene asks only what every sound run does: loads and speeds of the paper's
    order, the ball starting clear of the slab, all terms on, dt at most the default."""
    loads = [load] + [p.load for p in phases if p.load is not None]
    return (all(abs(x) <= 100 for x in loads) and ball_gap >= 0 and dt <= 0.02
            and all(abs(p.vx) <= 5 and abs(p.vy) <= 5 and not p.drop for p in phases))


@pytest.mark.slow
@fuzz(5)
@given(phases(), st.floats(-1e3, 1e3), st.none() | st.floats(-100, 200), st.floats(-8, 30),
       st.integers(1, 7), st.integers(0, 7), st.floats(1e-3, 0.06))
@example((Phase("p0", 0.1, "load"), Phase("p1", 0.2, "pull", vx=1.0), Phase("p2", 0.1, "lift", vy=2.0)),
         25.0, None, 0.5, 3, 2, 0.01)
def test_accepted_scenes_run_cleanly(phases, load, ball_x, ball_gap, record_every,
                                     snapshot_every, dt):
    """Every accepted scene ends complete, failed with a diagnosis or refused naming the cause;
    a gentle one (see ``gentle``; the explicit example is one) ends complete."""
    scene = Scene("fuzz", phases, load=load, ball_x=ball_x, ball_gap=ball_gap,
                  record_every=record_every, snapshot_every=snapshot_every)
    assume(few_steps(phases, dt))
    outcome = runs_cleanly(TINY.replace(numerics={"dt": dt}), scene)
    assert outcome in ("complete", "failed", "refused")
    if gentle(phases, load, ball_gap, dt):
        assert outcome == "complete", (scene, dt)


@pytest.mark.slow
@fuzz(5)
@given(st.lists(st.sampled_from([gf for gf in FIELDS if gf[0] != "slab" or gf[1] in
                                 ("mass", "spacing", "bottom_y", "anchor")]).flatmap(
    lambda gf: st.tuples(st.just(gf[0]), st.just(gf[1]), plausible(*gf))), min_size=1, max_size=2))
@example([("ball", "gamma", 0.11), ("slab", "mass", 0.11)])
def test_accepted_model_parameters_run_cleanly(cs):
    """Every accepted parameter set ends complete, failed with a diagnosis or refused naming
    the cause; one whose every change is within 20 % of its (non-zero) default ends complete
    (the explicit example is one)."""
    changed = {g: {f: v for g2, f, v in cs if g2 == g} for g, _, _ in cs}
    try:
        params = TINY.replace(**changed)
    except ValueError:
        assume(False)
    scene = Scene("fuzz", (Phase("rest", 0.1), Phase("load", 0.2, "load"), Phase("pull", 0.2, "pull", vx=1.0)))
    assume(few_steps(scene.phases, params.numerics.dt))  # a drawn dt = 1e-14 is 5e13 steps
    outcome = runs_cleanly(params, scene)
    assert outcome in ("complete", "failed", "refused")
    near = [getattr(getattr(TINY, g), f) for g, f, _ in cs]
    if all(isinstance(d, float) and d != 0 and not isinstance(v, bool) and isinstance(v, (int, float))
           and 0.8 <= v / d <= 1.25 for d, (_, _, v) in zip(near, cs)):
        assert outcome == "complete", changed
