"""Bell kinetics of the adhesion rule (``Adhesion.kinetics = "bell"``, engine/adhesion.py) against
its closed forms, on independent bonds: a slab of heavy automata (mass 1e12: they move by ~1e-10
over a test, so every bond's force is the one set) with every term but the tether switched
off. The generator (engine/philox.py) against Random123's known answers; the same seed gives the
same bits (alone, resumed, another seed another run).

Tolerances: a count of N bonds is binomial, so an empirical survival or CDF lies within
4.5·sqrt(S(1 − S)/N) of the law except once in ~3·10⁵; the Kolmogorov–Smirnov distance of N
samples stays below 1.95/sqrt(N) (α = 0.001; conservative for a discrete law). Each twin (f_β
off by 20 %, a rule that ignores the force) is rejected by the same statistic.
"""
import math

import numpy as np
import pytest
import taichi as ti

from cases import small_params
from taichi_adhesion import Simulation
from taichi_adhesion.analysis import bond_kinetics as bk
from taichi_adhesion.engine import philox
from taichi_adhesion.studies.kinetics import (EVERYWHERE, censored_mean_lifetime,
                                              dragged_friction, independent_bonds, lifetimes)

K = 3.0          # the tether's stiffness (Adhesion.k's default)
K_OFF, F_BETA = 0.05, 0.5
SEEDS = (1, 2, 3)  # of 3400 independent bonds each (studies/kinetics.py): ~10⁴
KS_CRITICAL = 1.95        # × 1/sqrt(N): the KS distance's 0.1 % level

# Random123's tests/kat_vectors for philox4x32 10: counter, key, output.
KNOWN = [((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
         ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
         ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0),
          (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1))]


def test_philox_gives_random123s_known_answers_in_numpy_and_taichi():
    counters = np.array([c for c, _, _ in KNOWN], np.uint32)
    keys = np.array([k for _, k, _ in KNOWN], np.uint32)
    want = np.array([o for _, _, o in KNOWN], np.uint32)
    np.testing.assert_array_equal(philox.philox(counters, keys), want)
    words = ti.field(ti.u32, (3, 4))
    draws = ti.field(ti.f64, 3)
    c, k = ti.field(ti.u32, (3, 4)), ti.field(ti.u32, (3, 2))
    c.from_numpy(counters)
    k.from_numpy(keys)

    @ti.kernel
    def run():
        for i in range(3):
            w0, w1, w2, w3 = philox.philox4x32(c[i, 0], c[i, 1], c[i, 2], c[i, 3], k[i, 0], k[i, 1])
            words[i, 0], words[i, 1], words[i, 2], words[i, 3] = w0, w1, w2, w3
            draws[i] = philox.uniform(c[i, 0], c[i, 1], c[i, 2], c[i, 3], k[i, 0], k[i, 1])

    run()
    np.testing.assert_array_equal(words.to_numpy(), want)
    np.testing.assert_array_equal(draws.to_numpy(), philox.uniforms(counters, keys))
    # 53 bits: the draws are multiples of 2^-53, not of 2^-24 as the spread's hash.
    u = philox.uniforms(np.stack([np.arange(4096), np.zeros(4096), np.zeros(4096),
                                  np.zeros(4096)], axis=1).astype(np.uint32),
                        np.array([7, 9], np.uint32))
    assert np.all((u >= 0) & (u < 1)) and np.any((u * 2.0 ** 24) % 1 != 0)


def bonds(seed: int, dt: float = 0.02, **adhesion):
    """The independent tethers of these tests: the module's rates, k = K."""
    return independent_bonds(seed, dt, k_off=K_OFF, f_beta=F_BETA, k=K, **adhesion)


def ks(life: np.ndarray, forces: np.ndarray, beta: float, dt: float) -> float:
    return bk.lifetime_ks(life, forces, K_OFF, beta, dt)


@pytest.fixture(scope="module")
def constant_force():
    """Lifetimes under f = 1 (stretch 1/3): three seeds of 3400 bonds, 600 steps."""
    f, steps = 1.0, 600
    out = []
    for seed in SEEDS:
        with bonds(seed, force=f) as sim:
            out.append(lifetimes(sim, steps))
    return f, steps, np.concatenate(out)


def test_survival_at_constant_force_is_the_discrete_law_exactly(constant_force):
    f, steps, life = constant_force
    dt, n = 0.02, len(life)
    forces = np.full(steps, f)
    limit = KS_CRITICAL / math.sqrt(n)
    assert ks(life, forces, F_BETA, dt) < limit    # P(lifetime <= j) = 1 − exp(−j·k·dt)
    assert ks(life, forces, 1.2 * F_BETA, dt) > limit              # f_β off by 20 %
    assert ks(life, forces, 1e9, dt) > limit                       # the force ignored
    # The mean lifetime tends to e^(−f/f_β)/k_off as dt → 0: the discrete one is dt/(1 − e^(−k·dt)),
    # 1/k + dt/2 to O(dt²); the censored tail (S(600) = 1.2 %) is added back exactly.
    k = K_OFF * math.exp(f / F_BETA)
    mean = censored_mean_lifetime(life, steps, k, dt)
    sd = 1.0 / (k * math.sqrt(n))
    assert abs(mean - bk.mean_lifetime(f, K_OFF, F_BETA, dt)) < 4.5 * sd
    assert abs(bk.mean_lifetime(f, K_OFF, F_BETA) - math.exp(-f / F_BETA) / K_OFF) < 1e-12


def test_bound_fraction_at_rest_is_k_on_over_k_on_plus_k_off():
    """Every automaton in the belt (δR_crit = 10⁴), at rest with unstretched bonds: the bound
    fraction relaxes at k_on + k_off to p_on/(p_on + p_off) (the two-state chain of the step;
    k_on/(k_on + k_off) as dt → 0). Averaged over 400 steps after 100 (3 relaxation times)."""
    k_on, k_off, dt = 1.0, 0.5, 0.02
    fractions = []
    for seed in SEEDS:
        with independent_bonds(seed, dt, k_on=k_on, k_off=k_off, f_beta=F_BETA,
                               dR_crit=EVERYWHERE) as sim:
            sim.step(100)
            samples = []
            for _ in range(40):
                sim.step(10)
                samples.append(sim.n_attached / sim.n)
            fractions.append(np.mean(samples))
    got = float(np.mean(fractions))
    # sd of one step's fraction sqrt(π(1 − π)/N), N = 10⁴; ~400/(2·33) independent steps.
    se = math.sqrt(got * (1 - got) / (len(SEEDS) * sim.n)) / math.sqrt(400 / 66)
    assert abs(got - bk.bound_fraction(k_on, k_off, dt)) < 4.5 * se
    assert abs(bk.bound_fraction(k_on, k_off) - k_on / (k_on + k_off)) < 1e-15
    assert abs(got - bk.bound_fraction(k_on, 1.2 * k_off, dt)) > 4.5 * se   # k_off 20 % off
    assert np.ptp(fractions) > 0   # the seeds draw apart


RATES = (0.25, 2.5, 25.0)
"""Loading rates r = k·Vx, 10, 100 and 1000 times k_off·f_β = 0.025: each step raises the force by
r·dt = 0.01 = 0.02 f_β (dt = 0.01/r)."""
RAMP_STEPS = 520   # past 5.2 = the mode + 3.5 f_β at the fastest rate: S = e^−33 there


@pytest.fixture(scope="module")
def ramps():
    """Rupture forces under each ramp, k_on = 0 (each bond breaks once): 3 seeds × 3400."""
    out = {}
    for r in RATES:
        dt = 0.01 / r
        life = []
        for seed in SEEDS:
            with bonds(seed, dt) as sim:
                sim.drive(vx=r / K)
                life.append(lifetimes(sim, RAMP_STEPS))
        out[r] = np.concatenate(life)
    return out


def test_ramp_rupture_follows_the_discrete_bell_evans_law(ramps):
    for r, life in ramps.items():
        dt = 0.01 / r
        assert life.max() <= RAMP_STEPS, "a bond outlived the ramp: lengthen it"
        forces = r * dt * np.arange(1, RAMP_STEPS + 1)   # the force at each check
        limit = KS_CRITICAL / math.sqrt(len(life))
        assert ks(life, forces, F_BETA, dt) < limit, r
        assert ks(life, forces, 1.2 * F_BETA, dt) > limit, r          # f_β off by 20 %
        assert ks(life, forces, 1e9, dt) > limit, r                   # the force ignored


def kde_mode(forces: np.ndarray, weights: np.ndarray | None = None) -> float:
    return bk.kernel_mode(forces, 0.4 * F_BETA, weights)


def test_the_rupture_force_mode_grows_as_f_beta_ln_r(ramps):
    """Over two decades above k_off·f_β the mode is f_β·ln(r/(k_off·f_β)) (Evans & Ritchie).
    The samples' kernel-density mode (10⁴ bonds: it scatters by ~0.012 between sets of seeds)
    lies within 0.1 f_β of the same kernel's mode of the exact discrete law, whose own mode is
    the continuous one to within a force step; the smoothing shifts every rate's mode alike
    (−0.03), so the slope against ln r is f_β's within 5 %."""
    modes = []
    for r in RATES:
        dt = 0.01 / r
        forces = r * dt * np.arange(1, RAMP_STEPS + 1)
        pmf, _ = bk.discrete_rupture(forces, K_OFF, F_BETA, dt)
        assert abs(forces[np.argmax(pmf)] - bk.rupture_mode(K_OFF, F_BETA, r)) <= r * dt
        modes.append(kde_mode(r * dt * ramps[r]))
        assert abs(modes[-1] - kde_mode(forces, pmf)) < 0.1 * F_BETA, (r, modes)
    slope = np.polyfit(np.log(RATES), modes, 1)[0]
    assert abs(slope / F_BETA - 1.0) < 0.05, (slope, modes)


@pytest.mark.parametrize("speed", [0.2, 0.72, 2.68])
def test_dragged_bonds_give_the_mean_field_friction(speed):
    """Independent tethers dragged at V over heavy automata, all in the belt: the engine's
    friction per site −Fx/N is the discrete mean field's (analysis/bond_kinetics.py: the same
    renewal process), on the rising side, near the maximum (V* = 0.49) and past it. 700 steps
    after 300 (≥ 3 bound times); the standard error over the independent sites."""
    k_on, dt = 2.0, 0.02
    got, se, _ = dragged_friction(speed, SEEDS[0], dt, k_on=k_on, k_off=K_OFF, f_beta=F_BETA, k=K)
    want = bk.mean_field(speed, K, k_on, K_OFF, F_BETA, dt=dt).friction
    assert abs(got - want) < 4.5 * se, (got, want, se)
    assert abs(got - bk.mean_field(speed, K, k_on, K_OFF, 1.2 * F_BETA, dt=dt).friction) > 4.5 * se


def pressed(seed: int) -> Simulation:
    """A small slab with Bell tethers under the ball, pulled: bonds form and break."""
    params = small_params(adhesion={"kinetics": "bell", "k_on": 5.0, "k_off": 0.5,
                                    "dv_crit": math.inf, "seed": seed})
    sim = Simulation(params)
    x = sim.lattice.positions
    sim.set_ball((x[:, 0].mean(), x[:, 1].max() + params.ball.R + 0.3))
    sim.drive(vx=0.5)
    return sim


def history(sim: Simulation, chunks: int = 6) -> list[np.ndarray]:
    out = []
    for _ in range(chunks):
        sim.step(20)
        out += [sim.positions, sim.attached.copy()]
    return out


def test_a_seed_gives_the_same_bits_and_another_seed_another_run():
    runs = []
    for seed in (4, 4, 5):
        with pressed(seed) as sim:
            runs.append(history(sim))
    for a, b in zip(runs[0], runs[1]):
        np.testing.assert_array_equal(a, b)
    assert any(not np.array_equal(a, c) for a, c in zip(runs[0][1::2], runs[2][1::2]))
    assert 0 < runs[0][-1].sum() < runs[0][-1].size   # some bound, some free


def test_a_restored_run_continues_bitwise_with_the_step_counter():
    with pressed(6) as sim:
        sim.step(60)
        cp = sim.checkpoint()
        want = history(sim)
    with pressed(6) as again:
        again.restore(cp)
        assert again.steps == 60
        np.testing.assert_array_equal(history(again)[-1], want[-1])
        np.testing.assert_array_equal(again.positions, want[-2])
    with pressed(6) as reset:   # the twin: the same state with the counter at 0 draws anew
        reset.restore(cp)
        reset.steps = 0
        assert not np.array_equal(history(reset)[-1], want[-1])


def test_bad_kinetics_are_clear_errors():
    from taichi_adhesion.params import Adhesion

    with pytest.raises(ValueError, match="Adhesion.kinetics = 'kramers' is invalid: allowed "
                                         "values are none, bell"):
        Adhesion(kinetics="kramers")
    with pytest.raises(ValueError, match="Adhesion.k_on = -1.0 is invalid"):
        Adhesion(kinetics="bell", k_on=-1.0)
    with pytest.raises(ValueError, match="Adhesion.f_beta = 0.0 is invalid: must be a finite "
                                         "number > 0"):
        Adhesion(kinetics="bell", f_beta=0.0)
    with pytest.raises(ValueError, match="needs a bond"):
        Adhesion(kinetics="bell", rule="off")


BELL_RUN = ["run", "--preset", "paper", "--set", "slab.columns=30", "--set", "slab.rows=8",
            "--set", "ball.R=8.0", "--set", "adhesion.kinetics=bell", "--set", "adhesion.k_off=0.5",
            "--load", "25", "--t-end", "14", "--quiet"]


@pytest.mark.slow
def test_a_bell_run_file_is_the_same_at_one_and_two_threads_and_records_its_seed(env, tmp_path):
    from clirun import cli
    from taichi_adhesion.io.h5md import open_run

    runs = {}
    for name, extra in (("one", ["--threads", "1"]), ("two", ["--threads", "2"]),
                        ("other", ["--threads", "2", "--set", "adhesion.seed=8"])):
        out = tmp_path / f"{name}.h5"
        seed = [] if name == "other" else ["--set", "adhesion.seed=7"]
        res = cli(env, *BELL_RUN, *seed, *extra, "--out", str(out))
        assert res.returncode == 0, res.stderr
        runs[name] = open_run(out)
    adhesion = runs["one"].parameters["model"]["adhesion"]
    assert adhesion["kinetics"] == "bell" and adhesion["seed"] == 7
    for name in ("Fx", "Fz", "indentation"):
        np.testing.assert_array_equal(runs["one"].observables[name].value,
                                      runs["two"].observables[name].value, err_msg=name)
    assert not np.array_equal(runs["one"].observables["Fx"].value,
                              runs["other"].observables["Fx"].value)


@pytest.mark.slow
def test_surface_stiffness_is_linear_and_grows_with_the_bonds():
    """A small stiff slab: the same k_s at pulls of 0.01 and 0.02 (the linear response: 24.008 at
    both, where a one-sided difference read 21.7 and 22.8, its drift uncancelled), and a
    slab of twice the bond stiffness stiffer by ~2 (the harmonic bonds dominate its shear)."""
    from taichi_adhesion.studies.kinetics import surface_stiffness

    def k_s(K0: float, pull: float) -> float:
        params = small_params(slab={"columns": 30, "rows": 10}, bonds={"K0": K0})
        return surface_stiffness(params, pull)

    soft = k_s(30.0, 0.01)
    assert soft > 0 and abs(k_s(30.0, 0.02) / soft - 1.0) < 1e-3
    assert 1.6 < k_s(60.0, 0.01) / soft < 2.05
