"""The adhesive contact's references and readings (analysis/adhesive_contact.py, issue 22 item 3):
JKR's cylinder against ContactEngineering's Baney–Hui solution in its JKR limit, that solution
against the half-plane's elasticity (its load and its cohesive zone's opening w/σ0), a wrong
modulus and a wrong w caught by ``agreement``, ``law`` on a traced threshold rule, and the
interface law measured by the engine's flat on a small slab of the ``sliding`` preset against
the rule's closed form (studies/adhesive_contact.py).

The Baney–Hui tests need the ``mechanics`` extra (``pytest -m mechanics``); the flat runs the
engine (``pytest -m slow``)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from taichi_adhesion.analysis import adhesive_contact as ac

R, E, W = 30.0, 34.6, 2.65  # the sliding preset's scale: a_c ≈ 3.5, pull-off ≈ −34


def test_jkr_pulloff_is_the_minimum_of_its_load_at_the_critical_half_width():
    ac_ = ac.jkr_critical_half_width(R, E, W)
    assert ac.jkr_load(ac_, R, E, W) == pytest.approx(ac.jkr_pulloff(R, E, W), rel=1e-12)
    a = np.linspace(0.2, 20, 2001)
    assert ac.jkr_load(a, R, E, W).min() >= ac.jkr_pulloff(R, E, W) - 1e-12
    # w = 0: Hertz's cylinder
    assert ac.jkr_load(5.0, R, E, 0.0) == pytest.approx(math.pi * E * 25 / (4 * R))


@pytest.mark.mechanics
def test_maugis_dugdale_tends_to_jkr_and_is_the_library_s():
    from Adhesion.ReferenceSolutions import BaneyHui

    a = np.array([1.0, 3.0, 8.0])
    P, c = ac.maugis_dugdale(a, R, E, W, sigma0=2000.0)  # λ ≈ 790: the JKR limit
    assert ac.maugis_parameter(R, E, W, 2000.0) > 500
    np.testing.assert_allclose(P, ac.jkr_load(a, R, E, W), rtol=1e-4)
    np.testing.assert_allclose(c, a, rtol=1e-4)
    assert ac.md_pulloff(R, E, W, 2000.0)[0] == pytest.approx(ac.jkr_pulloff(R, E, W), rel=1e-5)
    # at λ ≈ 1.7 (the sliding preset's) the library's dimensional load, and a cohesive zone
    P, c = ac.maugis_dugdale(a, R, E, W, sigma0=4.4)
    np.testing.assert_allclose(P, BaneyHui.load(a, R, E, W, 4.4), rtol=1e-12)
    assert np.all(c > a * 1.05)
    assert ac.maugis_parameter(R, E, W, 4.4) == pytest.approx(
        4 * 4.4 / (math.pi**2 * E**2 * W / R) ** (1 / 3))
    # the pull-off grows with λ towards JKR's: no Dugdale law of this w pulls off harder
    # (docs/adhesive_contact.md reads a model beyond JKR's as beyond every σ0)
    pulls = [ac.md_pulloff(R, E, W, s)[0] for s in (0.3, 1.0, 2.0, 4.0, 8.0, 50.0)]
    assert np.all(np.diff(pulls) < 0)
    assert min(pulls) >= ac.jkr_pulloff(R, E, W) * (1 + 1e-6)


@pytest.mark.mechanics
@pytest.mark.parametrize("sigma0", [1.5, 4.4, 20.0])
def test_maugis_dugdale_is_the_half_plane_s_cohesive_zone(sigma0):
    """Independently of the library: the Maugis–Dugdale pressure of a cylinder (plane strain)
    with contact half-width a and cohesive zone to c, p = E*√(a² − x²)/(2R) −
    (2σ0/π)·arctan(√((c² − a²)/(a² − x²))) inside and −σ0 on a < |x| < c, integrates to the
    load ``maugis_dugdale`` gives, and the half-plane's surface under it (u = 2/(πE*)·∫p ln
    1/|x − s| ds) opens by h0 = w/σ0 at c: the Dugdale law of that w and σ0. A σ0 read with
    another factor (the library's ``_pressure`` is π/2 too large for its own load) fails."""
    from scipy.integrate import quad

    def p(s, a, c):
        if abs(s) >= a:
            return -sigma0 if abs(s) <= c else 0.0
        return E * math.sqrt(a * a - s * s) / (2 * R) \
            - 2 * sigma0 / math.pi * math.atan(math.sqrt((c * c - a * a) / (a * a - s * s)))

    def u(x, a, c):
        return 2 / (math.pi * E) * quad(lambda s: p(s, a, c) * math.log(1 / abs(x - s)), -c, c,
                                        points=sorted({-a, a, x}), limit=400)[0]

    for a in (1.0, 4.0, 10.0):
        P, c = (float(v[0]) for v in ac.maugis_dugdale(a, R, E, W, sigma0))
        assert c > a
        assert quad(p, -c, c, args=(a, c), points=[-a, a], limit=400)[0] == pytest.approx(P, rel=1e-6)
        opening = (c * c - a * a) / (2 * R) + u(c, a, c) - u(a, a, c)
        assert opening == pytest.approx(W / sigma0, rel=1e-5)


@pytest.mark.mechanics
@pytest.mark.parametrize("wrong", [{"E": 1.25 * E}, {"w": 1.25 * W}, {}])
def test_a_wrong_modulus_or_w_is_caught(wrong):
    a = np.linspace(2.0, 9.0, 15)
    model = ac.maugis_dugdale(a, R, E, W, 4.4)[0]
    model = model + np.random.default_rng(1).normal(0.0, 0.3, a.size)  # ~1 % of the pull-off
    E_, w_ = wrong.get("E", E), wrong.get("w", W)
    scale = ac.md_pulloff(R, E_, w_, 4.4)[0]
    score = ac.agreement(a, model, lambda x: ac.maugis_dugdale(x, R, E_, w_, 4.4)[0], scale)
    assert (score > 0.05) if wrong else (score < 0.02)


def traced_spring(capture: float, limit: float, k: float = 3.0, n: int = 4000):
    """A bond of stiffness k (Δ measured from its rest) traced out and back: free (no force)
    until Δ ≤ capture on the way in, then held until Δ > limit on the way out."""
    out = np.linspace(-0.3, 3.0, n)
    way_in, way_out = out[::-1], out
    held_in = np.maximum.accumulate(way_in <= capture)
    held_out = np.minimum.accumulate(way_out <= limit)
    t = lambda d, h: np.where(h, k * d, 0.0)  # noqa: E731
    return ((way_in[:, None], t(way_in, held_in)[:, None], held_in[:, None]),
            (way_out[:, None], t(way_out, held_out)[:, None], held_out[:, None]))


def test_law_reads_a_threshold_rule_s_two_branches():
    loading, unloading = traced_spring(capture=1.0, limit=1.5)
    on = ac.law(*loading, surface=np.ones(1, bool), length=2.0, unloading=False)
    off = ac.law(*unloading, surface=np.ones(1, bool), length=2.0, unloading=True)
    # ½k·capture² and ½k·limit² per automaton, per 2 of surface
    assert on.w == pytest.approx(0.75, abs=on.w_bound + 2e-3)
    assert off.w == pytest.approx(1.6875, abs=off.w_bound + 2e-3)
    assert off.peak == pytest.approx(1.5 * 3.0 / 2.0, rel=2e-3)
    assert off.range == pytest.approx(1.5, abs=2e-3) and on.range == pytest.approx(1.0, abs=2e-3)
    assert off.w_bound < 1e-2 and off.dugdale_range == pytest.approx(off.w / off.peak)
    assert off.dugdale_stress == pytest.approx(off.w / off.range)
    # a bond captured unstretched (its force k·(Δ − capture) compressive on the way in) never
    # pulls on loading: w = 0, the contact closing at the capture
    way_in = loading[0]
    pushed = ac.law(way_in, 3.0 * np.minimum(way_in - 1.0, 0.0), way_in <= 1.0,
                    np.ones(1, bool), 2.0, unloading=False)
    assert pushed.w == 0.0 and pushed.peak == 0.0 and math.isnan(pushed.range)
    assert pushed.opening0 == pytest.approx(1.0, abs=2e-3)
    with pytest.raises(ValueError, match="never touches"):
        ac.law(way_in, np.zeros_like(way_in), way_in <= 1.0, np.ones(1, bool), 2.0, False)
    # a retreat that starts in tension has no zero-traction opening to read w from
    opening, traction, held = unloading
    with pytest.raises(ValueError, match="starts in tension"):
        ac.law(opening[1500:], traction[1500:], held[1500:], np.ones(1, bool), 2.0, True)


def test_separation_work_is_the_area_under_the_pull():
    """A flat pressed (P = −10h below the surface), then pulled by a linear spring that breaks
    at h = 1 (P = −3h): the work from P = 0 to the end is ∫3h dh = 1.5, per 2 of surface;
    the break's jump within one sampling step (3·dh per 2 of surface) bounds the trapezoid's error."""
    h = np.linspace(-0.5, 2.0, 2501)
    P = np.where(h < 0, -10.0 * h, np.where(h <= 1.0, -3.0 * h, 0.0))
    assert ac.separation_work(h, P, 2.0) == pytest.approx(0.75, abs=3.0 * (h[1] - h[0]) / 2.0)
    # the compression before the pull does not count: from P = 0 on, wherever the retreat starts
    assert ac.separation_work(h[200:], P[200:], 2.0) == ac.separation_work(h, P, 2.0)
    with pytest.raises(ValueError, match="never pulls"):
        ac.separation_work(h, np.abs(P), 2.0)
    with pytest.raises(ValueError, match="starts in tension"):
        ac.separation_work(h[1000:], P[1000:], 2.0)


def test_the_zone_half_width_counts_a_spacing_per_automaton():
    x = np.arange(-3, 4) * 1.0
    assert ac.zone_half_width(x, np.abs(x) <= 2, 1.0) == pytest.approx(2.5)
    assert ac.zone_half_width(x, np.zeros(7, bool), 1.0) == 0.0


@pytest.mark.parametrize("rule, detach", [("glue", "displacement"), ("tether", "stretch")])
def test_the_sampler_s_pulls_sum_to_the_ball_force(rule, detach):
    """The sampler's pull of each automaton on the ball (what its traction projects) summed over
    every automaton is the engine's ball force (Eq. 14) with automata held: a glued one carries
    the slab's force on it, any other minus the ball's force on it. Reading a glued automaton
    as a tethered one (the ball's force on it is zero) misses the glued contact's pull."""
    from cases import small_params
    from taichi_adhesion import Simulation
    from taichi_adhesion.studies.adhesive_contact import _Sampler

    params = small_params(adhesion={"rule": rule, "detach": detach, "dv_crit": math.inf})
    sim = Simulation(params)
    x = sim.lattice.positions
    sim.set_ball((x[:, 0].mean(), x[:, 1].max() + params.ball.R + 0.3))
    sim.step(3)
    assert sim.attached.sum() >= 3
    sampler = _Sampler(np.arange(sim.n), params.ball.R, 0.0, glue=rule == "glue")
    np.testing.assert_allclose(sampler.pull(sim).sum(axis=0), sim.ball_force(), rtol=1e-9, atol=1e-9)
    if rule == "glue":
        as_tethered = -sim.state.f_ball.to_numpy().sum(axis=0)
        assert not np.allclose(as_tethered, sim.ball_force(), atol=1e-3)


@pytest.fixture(scope="module")
def flat_law(tmp_path_factory):
    """The flat's law, its slab cache in a fresh folder while this module's tests run (the
    variable put back as it was afterwards: monkeypatch)."""
    from taichi_adhesion.presets import preset
    from taichi_adhesion.studies.adhesive_contact import flat, read_law

    tmp = tmp_path_factory.mktemp("flat")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TAICHI_ADHESION_CACHE", str(tmp))
        p = preset("sliding").replace(slab={"rows": 4})
        trace, middle = flat(p, vy=0.1, out=tmp / "flat.h5", depth=0.5, rise=2.5, gap=2.5,
                             sample_every=1, columns=12, rows=4)
        yield p, trace, middle, {unloading: read_law(trace, middle, 1.0, unloading)
                                 for unloading in (False, True)}


def _wall(p, opening):
    """Eqs. 6–7's energy of an automaton at ``opening`` from the ball's surface."""
    b = p.ball
    return b.U0rep * np.exp(-opening / b.Rrep) + b.U0adh * np.exp(-(opening / b.Radh) ** 2)


@pytest.mark.slow
def test_the_flat_measures_the_sliding_rule_s_closed_form(flat_law):
    """On the engine's flat (a 12 × 4 slab of the ``sliding`` preset, every row sampled):
    each automaton's traction is the rule's closed form, k·(Δ − rest) while held plus Eqs.
    6–7's −dU/dΔ, at every sample; the bonds break at the stretch f_crit/k and are captured at
    δR_crit; and ``law``'s w, a sum of integrals over the samples, is what that conservative
    traction gives between the branch's end states (ΔU, with the bond's ½k·s² lost at the break
    and found at the capture), within its bound. The rule's hysteresis: w on unloading above
    w on loading."""
    p, trace, middle, branches = flat_law
    a, b = p.adhesion, p.ball
    d = trace.opening
    bond = np.where(trace.attached, a.k * (d - a.rest), 0.0)
    wall = -(b.U0rep / b.Rrep) * np.exp(-d / b.Rrep) \
        - 2 * b.U0adh * d / b.Radh**2 * np.exp(-(d / b.Radh) ** 2)
    np.testing.assert_allclose(trace.traction, bond + wall, atol=1e-5)
    length = np.count_nonzero(trace.surface[middle])
    for unloading, law in branches.items():
        sel = trace.retreating == unloading
        D, held = d[sel][:, middle], trace.attached[sel][:, middle]
        total = trace.traction[sel][:, middle].sum(axis=1)
        if unloading:  # from the last compressive sample before the pull to the end
            first = np.flatnonzero(total[: np.flatnonzero(total > 0)[0]] <= 0)[-1]
            w = 0.5 * a.k * ((a.f_crit / a.k) ** 2 - (D[first] - a.rest) ** 2) * held[first] \
                + _wall(p, D[-1]) - _wall(p, D[first])
            threshold = a.rest + a.f_crit / a.k
        else:  # from the start to the first compressive sample after the last pull
            last = np.flatnonzero(total > 0)[-1] + 1
            w = 0.5 * a.k * ((a.dR_crit - a.rest) ** 2 - (D[last] - a.rest) ** 2) * held[last] \
                - (_wall(p, D[last]) - _wall(p, D[0]))
            threshold = a.dR_crit
        assert law.w == pytest.approx(w.sum() / length, abs=law.w_bound + 0.01), unloading
        assert law.range + law.opening0 == pytest.approx(threshold, abs=0.01), unloading
    assert branches[True].w > 1.5 * branches[False].w  # the rule's hysteresis


def test_the_example_scene_is_the_study_s_protocol():
    from pathlib import Path

    from taichi_adhesion.lattice import triangular
    from taichi_adhesion.presets import preset
    from taichi_adhesion.scene import load_toml
    from taichi_adhesion.studies.adhesive_contact import protocol

    scene, overrides = load_toml(Path(__file__).parents[1] / "examples" / "adhesive_contact.toml")
    assert not overrides
    assert scene == protocol(scene.ball_x, depth=2.0, rise=4.0, vy=0.01)
    x = triangular(preset("sliding").slab).positions[:, 0]
    assert scene.ball_x == pytest.approx(0.5 * (x.min() + x.max()), abs=0.05)


@pytest.fixture(scope="module")
def tiny_samples(tmp_path_factory):
    """Samples of every run the report asks of ``calibrated`` (studies.adhesive_contact.jobs:
    no deep slab, so the report minimises only the preset's own, as the study does), on small
    slabs (the flat 20 × 8, the ball's 60 × 8) and faster (the flat at 0.5, 10 times FLAT_VY;
    the ball at 12.5 times its speed; each phase still a whole number of steps, so that every
    retreat ends where RISE and FLAT_RISE ask): the report reads them back (--reuse) as it
    reads the study's own."""
    from taichi_adhesion.presets import preset
    from taichi_adhesion.studies import adhesive_contact as s

    runs = tmp_path_factory.mktemp("adhesive_runs")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TAICHI_ADHESION_CACHE", str(runs / "cache"))
        for kind, name, R, vy in s.jobs([PRESET]):
            samples = s.samples_path(kind, name, R, vy, runs)
            if kind == "flat":
                trace, band = s.flat(preset(name).replace(slab={"rows": 8}), 0.5,
                                     samples.with_suffix(".h5"), rise=s.FLAT_RISE[name], columns=20)
                s.save_samples(samples, trace, 0.0, band=band)
                continue
            p = preset(name).replace(slab={"columns": 60, "rows": 8}, ball={"R": R})
            trace = s.run(p, s.DEPTH, s.RISE[name][R], 12.5 * vy, samples.with_suffix(".h5"))
            s.save_samples(samples, trace, 0.0)
    return runs


PRESET = "calibrated"
"""The smoke test's preset: its glue has no adhesive law on a flat (the report's rows without
a theory), and DEEP holds none for it."""


@pytest.mark.slow
def test_the_script_reports_the_samples_it_reads(tiny_samples, tmp_path):
    """scripts/adhesive_contact.py --presets calibrated --reuse on ``tiny_samples``: the page,
    its figure, a row per run in the pull-off table, and the flat's w on each branch as
    ``read_law`` reads the same samples."""
    import subprocess
    import sys
    from pathlib import Path

    from taichi_adhesion.studies import adhesive_contact as s

    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "adhesive_contact.md"
    done = subprocess.run([sys.executable, str(root / "scripts" / "adhesive_contact.py"),
                           "--presets", PRESET, "--reuse", "--runs", str(tiny_samples),
                           "--out", str(out)], cwd=root, capture_output=True, text=True,
                          timeout=1200)
    assert done.returncode == 0, done.stderr[-3000:]
    text = out.read_text()
    assert f"Generated by `python scripts/adhesive_contact.py --presets {PRESET} --reuse`" in text
    assert (tmp_path / "figures" / f"adhesive_contact_{PRESET}.png").stat().st_size > 50_000
    jobs = s.jobs([PRESET])
    pulls = text.split("## Pull-off")[1].split("## Quasi-static")[0]
    assert sum(line.startswith(f"| {PRESET}, 200 × ") for line in pulls.splitlines()) \
        == len(jobs) - 1
    d = dict(np.load(s.samples_path(*jobs[0], tiny_samples)))
    flat, band = s.as_trace(d), d["band"].astype(bool)
    spacing = s.as_trace(dict(np.load(s.samples_path(*jobs[1], tiny_samples)))).spacing
    for branch in ("loading", "unloading"):
        law = s.read_law(flat, band, spacing, branch == "unloading")
        assert f"| {PRESET} | {branch} | {law.w:.3f} ± {law.w_bound:.3f} |" in text, branch
