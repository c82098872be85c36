"""Hard cases: heavy loads, a ball flying away, dt around the measured stability limit, f32
against f64 over a long run, fast pulling, automata leaving the grid or on top of each other,
a ball started inside the slab. Each ends cleanly, or with a clear error — never a crash.
The stability guard itself (stability.Guard) is tested on synthetic records first."""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.params import ModelParams
from taichi_adhesion.presets import preset
from taichi_adhesion.simulate.driver import RunFailed, run
from taichi_adhesion.scene import Phase, SceneError, indent, lift, paper
from taichi_adhesion.simulate.stability import DT_LIMITS, Guard, Unstable, dt_limit
from taichi_adhesion.analysis.summary import summarise
from taichi_adhesion.terms import LEDGER

SLAB = ModelParams().replace(slab={"columns": 40, "rows": 12}, ball={"R": 10.0})
THICK = ModelParams().replace(slab={"columns": 40, "rows": 40}, ball={"R": 15.0})
"""A slab as thick as the paper's: its compressed bulk is what goes unstable first (docs/model.md,
"Stability limit of dt"); thin test slabs are stable well above the limit."""


def record(ke=1.0, pe=0.0, **books):
    """A record with the energy ledger's columns ``books`` (by name; the rest 0)."""
    ledger = np.zeros(len(LEDGER))
    for name, value in books.items():
        ledger[LEDGER.index(name)] = value
    return {"kinetic_energy": ke, "potential_energy": pe, "Fx": 0.0, "Fz": 0.0,
            "ball_position": np.array([0.0, 10.0]), "energy_ledger": ledger}


# --- the guard on synthetic records ------------------------------------------------------

def test_guard_reads_the_books():
    """Energy the drive put in is no gain, nor a rise the events explain; the dissipation lowers
    the balance B = ΔE − W_drive − W_events; a rise of U that nothing booked is a gain."""
    g = Guard(n=100, mass=0.1, dt=0.02, dt_limit=0.0425)  # tolerance 0.1 · 100 · 0.1 / 2 = 0.5 at speed 1
    g.check(0, 0.0, record(), ("bonds",), 1.0)
    g.check(10, 0.2, record(pe=10.0, drive=10.0), ("bonds",), 1.0)  # B = 0
    g.check(15, 0.3, record(pe=12.0, drive=10.0, events=2.0), ("bonds",), 1.0)  # a capture: B = 0
    # The bonds' work 1 dissipated (KE unchanged): B = 11 − 10 − 2 = −1.
    g.check(20, 0.4, record(pe=11.0, drive=10.0, events=2.0, bonds=1.0, dissipation=-1.0),
            ("bonds",), 1.0)
    with pytest.raises(Unstable) as e:  # B = −0.4: +0.6 since step 20, nothing booked
        g.check(30, 0.6, record(pe=11.6, drive=10.0, events=2.0, bonds=1.0, dissipation=-1.0),
                ("bonds",), 1.0)
    d = e.value.diagnosis
    assert (d.kind, d.step, d.last_good_step) == ("energy", 30, 20)
    assert "energy exploded" in d.message and "gained 0.6 more energy" in d.message
    assert "since step 20" in d.message
    assert "dt = 0.02 is within the stability limit dt = 0.0425 measured for this slab's K0" in d.message
    unmeasured = Guard(n=100, mass=0.1, dt=0.02).failure("energy", 30, 0.6, "energy exploded")
    assert "no stability limit of dt is measured for this slab's K0 (K0 = 1: 0.0425, K0 = 30: 0.0275" \
        in unmeasured.message


def test_guard_finds_a_force_no_term_booked():
    """ΔKE without the work that made it: the books do not close, at the first check after;
    the same ΔKE booked to the repulsion (its potential falling by as much) passes, and events
    (potential jumps) are not work."""
    g = Guard(n=100, mass=0.1, dt=0.02)
    g.check(0, 0.0, record(), ("bonds",), 1.0)
    g.check(10, 0.2, record(ke=1.5, repulsion=0.5, events=0.3, pe=-0.2), ("bonds",), 1.0)
    with pytest.raises(Unstable, match=r"the energy books do not close: ΔKE − Σ W = 1e-06 since "
                                       r"step 0 .*a force acted that no term booked") as e:
        g.check(20, 0.4, record(ke=1.500001, repulsion=0.5, events=0.3, pe=-0.2), ("bonds",), 1.0)
    assert e.value.diagnosis.kind == "energy"
    f32 = Guard(n=100, mass=0.1, dt=0.02, precision="f32")  # f32 rounds at ~1e-7
    f32.check(0, 0.0, record(), ("bonds",), 1.0)
    f32.check(10, 0.2, record(ke=1.5000001, repulsion=0.5, pe=-0.5), ("bonds",), 1.0)


def test_the_limit_is_the_one_measured_for_the_slab():
    assert dt_limit(ModelParams()) == DT_LIMITS[1.0] == 0.0425
    assert dt_limit(preset("sliding")) == DT_LIMITS[30.0] == 0.0275
    assert dt_limit(ModelParams().replace(bonds={"K0": 12.0})) is None


def test_guard_starts_anew_when_the_terms_change_and_scales_with_the_drive():
    g = Guard(n=100, mass=0.1, dt=0.1, dt_limit=0.0425)
    g.check(0, 0.0, record(pe=0.0), ("bonds",), 1.0)
    g.check(10, 1.0, record(pe=50.0), ("bonds", "plate"), 1.0)  # other terms: a new balance
    g.check(20, 2.0, record(pe=54.0), ("bonds", "plate"), 10.0)  # tolerance 50 at speed 10
    with pytest.raises(Unstable, match=r"dt = 0.1 is above the stability limit dt = 0.0425.*--dt 0.02"):
        g.check(30, 3.0, record(pe=110.0), ("bonds", "plate"), 10.0)


def test_guard_rejects_non_finite_records():
    g = Guard(n=10, mass=0.1, dt=0.02)
    with pytest.raises(Unstable, match=r"step 5 .*non-finite kinetic_energy, Fx") as e:
        g.check(5, 0.1, {**record(ke=np.nan), "Fx": np.inf}, ("bonds",), 1.0)
    assert e.value.diagnosis.kind == "non-finite"


# --- hard cases on small slabs -----------------------------------------------------------

def run_file(tmp_path, name, params, scene, **kw):
    out = tmp_path / f"{name}.h5"
    run(out, params, scene, progress=False, **kw)
    return open_run(out)


@pytest.mark.slow
@pytest.mark.parametrize("load", [100.0, 150.0])
def test_heavy_indentation_settles_at_the_load(tmp_path, load):
    r = run_file(tmp_path, f"indent{load:g}", SLAB, indent(load))
    assert r.complete and all(np.isfinite(s.value).all() for s in r.observables.values())
    assert r["Fz"][-1] == pytest.approx(load, rel=0.02)  # Eq. 13 has settled: Fz = P
    ball_bottom = r["ball_position"][-1, 1] - SLAB.ball.R
    assert r["indentation"][-1] > 0 and ball_bottom > SLAB.slab.bottom_y  # above the fixed row
    x = r.snapshots["position"].value[-1]
    assert x[:, 1].min() > 0  # nothing pushed through the plate


@pytest.mark.slow
def test_ball_flying_away_ends_cleanly(tmp_path):
    """P = −50: the ball rises at γ·|P| = 5 and leaves the slab where it was."""
    r = run_file(tmp_path, "lift", SLAB, lift(-50.0))
    s = summarise(r, window=5.0)
    assert r.complete and s.detached and s.D_rate_slide == pytest.approx(-5.0, rel=1e-6)
    assert r["n_attached"][-1] == 0 and np.isfinite(r["kinetic_energy"]).all()
    first, last = r.snapshots["position"].value[[0, -1]]
    assert last[:, 1].max() < first[:, 1].max() + 1.0  # no automaton carried off by the ball


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["paper", "calibrated", "sliding"])
def test_pulling_at_vx_10(tmp_path, preset):
    from taichi_adhesion.presets import preset as named

    params = named(preset).replace(slab={"columns": 40, "rows": 12}, ball={"R": 10.0})
    scene = dataclasses.replace(paper(25.0), phases=(
        Phase("relax", 2.0), Phase("load", 4.0, "load"), Phase("pull", 2.0, "pull", vx=10.0)))
    r = run_file(tmp_path, f"vx10_{preset}", params, scene)
    pull = r["phase"] == 2
    assert r.complete and np.isfinite(r["Fx"]).all()
    assert np.allclose(np.diff(r["ball_position"][pull, 0]), 10.0 * 10 * 0.02)  # the ball keeps Vx
    assert r["Fx"][pull].mean() < 0  # friction against the pull


@pytest.mark.slow
def test_dt_below_and_at_the_limit_is_stable(tmp_path):
    for factor in (0.5, 1.0):
        p = THICK.replace(numerics={"dt": factor * dt_limit(THICK)})
        r = run_file(tmp_path, f"dt{factor}", p, paper().truncated(12.0))
        assert r.complete and np.isfinite(r["kinetic_energy"]).all()


@pytest.mark.slow
def test_dt_above_the_limit_fails_naming_dt_and_the_limit(tmp_path):
    dt = 1.5 * dt_limit(THICK)
    out = tmp_path / "dt1.5.h5"
    with pytest.raises(RunFailed) as e:
        run(out, THICK.replace(numerics={"dt": dt}), paper().truncated(12.0), progress=False)
    message = str(e.value)
    assert f"dt = {dt:g} is above the stability limit dt = {dt_limit(THICK):g} measured for this slab's K0" in message
    assert "energy exploded" in message and "step " in message
    r = open_run(out)
    assert r.status == "failed" and r.message == message
    assert r.diagnosis["kind"] == "energy" and r.diagnosis["dt"] == dt
    assert r.checkpoint_step is not None and r.checkpoint_step <= r.diagnosis["last_good_step"]


F32_RUN = """
import json, sys
from taichi_adhesion import runtime
runtime.init("cpu", sys.argv[1], threads=1)
import dataclasses
from taichi_adhesion.params import ModelParams
from taichi_adhesion.presets import preset
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.scene import indent
p = ModelParams().replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
scene = dataclasses.replace(indent(25.0).truncated(200.0), record_every=100, snapshot_every=0)
start = open_run(sys.argv[3]).snapshots["position"].value[0] if len(sys.argv) > 3 else None
run(sys.argv[2], p, scene, progress=False, initial=start)
r = open_run(sys.argv[2]); late = r.observables["Fz"].time > 150
print(json.dumps({k: float(r[k][late].mean()) for k in ("Fz", "indentation", "n_contact")}
                 | {"status": r.status}))
"""


@pytest.mark.slow
def test_f32_against_f64_over_t_200(tmp_path, env_cache):
    """Indentation at P = 25 to t = 200 (10^4 steps), the f32 run started from the f64 run's
    slab (a slab minimised in f32 stops elsewhere within FIRE's force tolerance, 2 % off in
    D_ind). Measured: the settled observables (means over t ∈ [150, 200]) agree to ~1e-6
    (D_ind 2.714743 against 2.714740, Fz 25.00000 against 24.99996): f32 keeps ~7 digits and
    the dissipative slab does not amplify its rounding (raising the ball's start by 1e-6 moves
    D_ind by 6e-7 in f64: no chaos). Tolerance 1e-4 relative, a margin of 100 over the
    measured gap for other machines and thread counts."""
    def once(precision, name, start=None):
        args = [precision, str(tmp_path / name)] + ([str(tmp_path / start)] if start else [])
        res = subprocess.run([sys.executable, "-c", F32_RUN, *args], capture_output=True,
                             text=True, timeout=600, env=env_cache)
        assert res.returncode == 0, res.stderr[-2000:]
        return json.loads(res.stdout.strip().splitlines()[-1])

    a = once("f64", "a.h5")
    c = once("f32", "c.h5", start="a.h5")
    assert a["status"] == c["status"] == "complete"
    assert a["Fz"] == pytest.approx(25.0, rel=0.01)
    for key in ("Fz", "indentation", "n_contact"):
        assert c[key] == pytest.approx(a[key], rel=1e-4), (key, a, c)


@pytest.mark.slow
def test_automaton_carried_out_of_the_grid_is_a_clear_failure(tmp_path):
    """Glue that never lets go, and a ball lifted kinematically: the glued automata leave the
    cell grid; the run stops with the engine's message (what left, where, what to change)."""
    params = SLAB.replace(adhesion={"rule": "glue", "detach": "displacement", "f_crit": 1e6},
                          numerics={"margin": 10.0})
    scene = dataclasses.replace(paper(25.0), phases=(
        Phase("relax", 1.0), Phase("lift", 20.0, "lift", vy=5.0)))
    out = tmp_path / "escape.h5"
    with pytest.raises(RunFailed, match=r"left the grid .*increase Numerics.margin"):
        run(out, params, scene, progress=False)
    r = open_run(out)
    assert r.status == "failed" and r.diagnosis["kind"] == "grid" and r.checkpoint_step is not None


@pytest.mark.slow
def test_margin_too_small_to_relax_the_slab_is_a_clear_failure(tmp_path):
    with pytest.raises(RunFailed, match=r"relaxing the starting slab failed .*left the grid"):
        run(tmp_path / "m.h5", SLAB.replace(numerics={"margin": 0.3}), paper(), progress=False)
    assert not (tmp_path / "m.h5").exists()


def test_neighbour_list_too_small_for_the_start_is_a_clear_failure(tmp_path):
    """A start the list cannot hold fails naming the field and the capacity it needs, whether
    the slab is relaxed for the run or given (a cached relaxed slab skips the relaxation)."""
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    small = SLAB.replace(numerics={"neighbour_capacity": 11})
    for initial in (None, relaxed_slab(SLAB)):
        with pytest.raises(RunFailed, match=r"neighbour_capacity >= \d+"):
            run(tmp_path / "n.h5", small, paper(), progress=False, initial=initial)
        assert not (tmp_path / "n.h5").exists()


def test_two_automata_on_top_of_each_other_are_refused(tmp_path):
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    x = relaxed_slab(SLAB).copy()
    x[100] = x[101]
    with pytest.raises(ValueError, match=r"non-finite forces on 2 automata .*on top of each other"):
        run(tmp_path / "c.h5", SLAB, paper(), progress=False, initial=x)


def test_ball_started_inside_the_slab(tmp_path):
    """Deep inside: refused, naming ball_gap and by how much to raise it; a shallower overlap
    is pushed out during the relaxation (the documented recovery)."""
    with pytest.raises(SceneError, match=r"ball_gap = -10.0 is invalid: .* deep inside the slab.*"
                                         r"raise ball_gap by at least"):
        run(tmp_path / "deep.h5", SLAB, dataclasses.replace(paper(), ball_gap=-10.0), progress=False)
    r = run_file(tmp_path, "shallow", SLAB, dataclasses.replace(paper().truncated(3.0), ball_gap=-4.0,
                                                                snapshot_every=100))
    assert r.complete
    snaps = r.snapshots["position"]
    assert snaps.time.tolist() == [0.0, 2.0, 3.0]  # the start, the relaxation's end, the end
    ball = r["ball_position"][0]  # at rest during the relaxation
    s = [np.linalg.norm(x - ball, axis=1) - SLAB.ball.R for x in snaps.value[:2]]
    assert s[0].min() < -3.0  # it did start deep (-4.7 inside)
    # ... and the relaxation pushed the slab out to the contact's ordinary overlap (-0.94 at
    # t = 2, of the order of Rrep = 1, as at any contact under the load to come)
    assert s[1].min() > -1.5, s[1].min()


@pytest.fixture(scope="module")
def env_cache(tmp_path_factory):
    import os
    return {**os.environ, "TAICHI_ADHESION_CACHE": str(tmp_path_factory.mktemp("cache"))}


def test_a_pull_past_the_slabs_edge_is_warned_of(tmp_path):
    """The paper scene's 48 of pull from x = 5.6 cross the 40-column slab's right edge (48.9):
    warned of at the start, naming where the pull ends and the edge (and the stage, for a
    spring); a pull out and back is measured at its farthest."""
    import warnings

    from taichi_adhesion.simulate.stability import SlabEdgeWarning, pull_reach

    with warnings.catch_warnings():
        warnings.simplefilter("error", SlabEdgeWarning)
        with pytest.raises(SlabEdgeWarning, match=r"carries the ball to x = 53.6\d, past the "
                                                  r"slab's right edge at x = 48.9\d"):
            run(tmp_path / "edge.h5", SLAB, paper(), progress=False)
        with pytest.raises(SlabEdgeWarning, match="carries the stage to"):
            run(tmp_path / "spring.h5", SLAB, paper().with_drive(5.0), progress=False)
    back = dataclasses.replace(paper(), phases=paper().phases[:2] + (
        Phase("out", 10.0, "pull", vx=1.0), Phase("back", 15.0, "pull", vx=-1.0)))
    assert pull_reach(10.0, back) == 20.0 and pull_reach(10.0, paper()) == 58.0
    assert pull_reach(10.0, back.truncated(20.0)) == 18.0   # 8 of the way out
