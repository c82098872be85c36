"""The adhesion rule's pieces one at a time (engine/adhesion.py, Eqs. 11–12; docs/model.md):
each detachment criterion at just below and just above its threshold, the sliding anchor,
the velocity test, the capture counter, the spread's 32-bit hash bit for bit against an
independent NumPy copy, and Bell's draws step by step against Philox in NumPy.

Set-ups: the small slab of tests/cases.py with the ball 0.3 above it, steps of TINY = 1e-9, so
that a step moves nothing by more than ~1e-8 and the rule decides on the state the test set.
Thresholds are probed at 0.95 and 1.05 of their value (or 0.9 and 1.1 for a speed): 5 % is far
outside what the step moves, and far inside what a wrong power or factor in a rule changes.
f_crit/k = 2 (not the default 1, where a limit, its square and its cube agree) and spread 0.5
(q ≠ 1, so a q misplaced in a product shows)."""
import math

import numpy as np
import pytest
import taichi as ti

from cases import small_params
from taichi_adhesion import Simulation, terms
from taichi_adhesion.engine import philox
from taichi_adhesion.studies.kinetics import EVERYWHERE
from test_adhesion import TINY, ball_over_surface

K, F_CRIT = 3.0, 6.0
LIMIT = F_CRIT / K  # the distance readings' threshold f_crit/k
SPREAD = 0.5
BELOW, ABOVE = 0.95, 1.05
SLIDING = {"rule": "tether", "anchor": "surface", "slip": "tangential", "detach": "tension",
           "rearm": "leave"}
"""The sliding bond (tests/test_bond.py's BOND): the tension criterion and the slip."""


def rule_params(**adhesion):
    return small_params(adhesion={"dv_crit": math.inf, "k": K, "f_crit": F_CRIT,
                                  "spread": SPREAD, **adhesion}, numerics={"dt": TINY})


def captured(params) -> tuple[Simulation, np.ndarray, np.ndarray]:
    """The Simulation after its first step (the ball 0.3 above the slab): the indices of the
    automata it captured and their spread factors q."""
    sim = ball_over_surface(params, gap=0.3)
    sim.step()
    held = np.flatnonzero(sim.attached)
    assert len(held) >= 6
    q = sim.state.factor.to_numpy()[held]
    assert np.ptp(q) > 0.1  # drawn, not one threshold
    return sim, held, q


def alternate(n: int, *values) -> np.ndarray:
    return np.array(values)[np.arange(n) % len(values)]


def directions(n: int, seed: int = 1) -> np.ndarray:
    angle = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n)
    return np.stack([np.cos(angle), np.sin(angle)], axis=1)


def set_anchors(sim: Simulation, idx: np.ndarray, anchors: np.ndarray) -> None:
    a = sim.state.anchor.to_numpy()
    a[idx] = anchors
    sim.state.anchor.from_numpy(a)


def normals(sim: Simulation, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d = r − X, the outward normal n = d/|d| and the tangent t (n turned by +90°)."""
    d = sim.positions[idx] - sim.ball.position
    n = d / np.linalg.norm(d, axis=1)[:, None]
    return d, n, np.stack([-n[:, 1], n[:, 0]], axis=1)


@pytest.mark.parametrize("rule,detach", [("tether", "stretch"), ("glue", "displacement"),
                                         ("glue", "origin")])
def test_a_distance_criterion_releases_just_above_q_f_crit_over_k(rule, detach):
    """k·|r − r0| > q·f_crit, r0 the anchor (stretch), the place at capture (displacement) or
    the starting place (origin): each captured automaton's anchor is moved by 0.95 or 1.05 of
    its own q·f_crit/k in a random direction, which stretches a tether by that much and carries
    a glued automaton that far from where it was captured and where it started."""
    sim, held, q = captured(rule_params(rule=rule, detach=detach))
    ratio = alternate(len(held), BELOW, ABOVE)
    shift = (ratio * q * LIMIT)[:, None] * directions(len(held))
    set_anchors(sim, held, sim.anchors[held] + shift)
    sim.step()
    assert np.array_equal(sim.attached[held], ratio < 1)


def test_a_tethers_capture_and_release_book_its_spring_energy_as_events():
    """The ledger's events column books the change of the automaton's own ball terms: a capture
    onto an anchor at its offset (anchor = 'attach') puts no spring energy in (0 to round-off);
    a release takes ½k·|e|² out, e the spring's extension; Eqs. 6–7 act before and after (contact
    'kept') and cancel. Energies of ~10 here: agreement to 1e-9."""
    sim, held, q = captured(rule_params())
    events = terms.LEDGER.index("events")
    assert abs(sim.ledgers()[0, events]) < 1e-9
    shift = (ABOVE * q * LIMIT)[:, None] * directions(len(held))
    set_anchors(sim, held, sim.anchors[held] + shift)
    sim.step()
    assert not sim.attached[held].any()
    assert sim.ledgers()[0, events] == pytest.approx(-0.5 * K * np.sum(shift ** 2), abs=1e-9)


def test_the_origin_reading_captures_only_within_f_crit_over_k_of_the_start():
    """Eq. 11 as one condition: the slab and the ball moved together by 0.9·f_crit/k, the
    automata in the belt are captured; by 1.1·f_crit/k, none is. f_crit/k = 1.5 here, where
    the limit's square (2.25) is neither twice (3) nor the cube (3.4) of it."""
    limit = 1.5
    for ratio, captures in ((1.1, False), (0.9, True)):
        params = rule_params(rule="glue", detach="origin", spread=0.0, f_crit=limit * K)
        with ball_over_surface(params, gap=0.3) as sim:
            shift = np.array([ratio * limit, 0.0])
            sim.set_state(sim.positions + shift, np.zeros((sim.n, 2)))
            sim.set_ball(sim.ball.position + shift)
            sim.step()
            assert (sim.n_attached >= 6) == captures and sim.attached.any() == captures


@pytest.mark.parametrize("rule", ["glue", "tether"])
def test_the_force_criterion_releases_just_above_q_f_crit_in_any_direction(rule):
    """|f| > q·f_crit, f the slab's force on a bonded automaton (its total less the ball's
    Eqs. 6–7), both set before the step: the slab's part 0.95 or 1.05 of q·f_crit in random
    directions, pushing into the ball as well as pulling, the ball's part 3·f_crit in others
    (which a total or a sum would count)."""
    sim, held, q = captured(rule_params(rule=rule, detach="force"))
    ratio = alternate(len(held), BELOW, ABOVE)
    f_ball = sim.state.f_ball.to_numpy()
    f_ball[held] = 3.0 * F_CRIT * directions(len(held), seed=6)
    f = sim.state.f.to_numpy()
    f[held] = f_ball[held] + (ratio * q * F_CRIT)[:, None] * directions(len(held))
    sim.state.f_ball.from_numpy(f_ball)
    sim.state.f.from_numpy(f)
    sim.step()
    assert np.array_equal(sim.attached[held], ratio < 1)


def test_tension_releases_on_the_outward_normal_stretch_only():
    """The sliding bond: its anchor set so that the spring's extension is e = σ·n + τ·t, σ =
    0.95 or 1.05 of q·f_crit/k outward, or 3 of it inward (compressed), τ = ±half the slip
    limit q·f_shear/k (so the anchor does not slide). Released exactly where k·σ > q·f_crit:
    the tangential part and a compression never release."""
    sim, held, q = captured(rule_params(**SLIDING))
    d, n, t = normals(sim, held)
    sigma = alternate(len(held), BELOW, ABOVE, -3.0) * q * LIMIT
    tau = alternate(len(held), 0.5, 0.5, -0.5, -0.5) * q * sim.params.adhesion.f_shear / K
    set_anchors(sim, held, d - sigma[:, None] * n - tau[:, None] * t)
    sim.step()
    assert np.array_equal(~sim.attached[held], sigma > q * LIMIT)
    assert (sigma < 0).any() and (sigma > q * LIMIT).any()


def test_the_anchor_slides_to_the_slip_limit_on_the_side_it_was():
    """A tangential extension τ·t beyond the slip limit q·f_shear/k (τ = ±2 of it) turns the
    anchor about the ball's centre, its distance ρ kept, until the spring's tangential force
    k·|anchor·t| is q·f_shear, on the side the anchor was (the sign of anchor·t kept); within the
    limit (τ = ±0.5 of it) the anchor stays where it is."""
    f_shear = 0.6
    sim, held, q = captured(rule_params(**SLIDING, f_crit=1e6, f_shear=f_shear))
    d, n, t = normals(sim, held)
    limit = q * f_shear / K
    tau = alternate(len(held), 2.0, -2.0, 0.5, -0.5) * limit
    before = d - 0.1 * n - tau[:, None] * t
    set_anchors(sim, held, before)
    sim.step()
    assert sim.attached[held].all()
    after = sim.anchors[held]
    slid = np.abs(tau) > limit
    rho = np.linalg.norm(before, axis=1)
    # Anchors of ~10 moved by the step's ~1e-8 at most: agreement to 1e-7.
    assert np.allclose(np.linalg.norm(after, axis=1), rho, rtol=0, atol=1e-7)
    along_before = np.sum(before * t, axis=1)
    along = np.sum(after * t, axis=1)
    assert np.allclose(K * np.abs(along[slid]), q[slid] * f_shear, rtol=0, atol=1e-7)
    assert np.array_equal(np.sign(along), np.sign(along_before))
    assert np.all(np.sum(after * n, axis=1) > 0)  # turned, not flipped through the centre
    assert np.allclose(after[~slid], before[~slid], rtol=0, atol=1e-7)


@pytest.mark.parametrize("dv_crit", [0.5, 1.5, math.inf])
def test_the_velocity_test_compares_the_relative_speed_with_dv_crit(dv_crit):
    """|v − V| ≤ δv_crit (compared as squares): automata in the belt at 0.9 or 1.1 of δv_crit
    relative to the sliding ball, in random directions; only the slower are captured.
    δv_crit = 0.5 and 1.5: on either side of 1, where a square and a double differ; math.inf
    (no velocity test): all of them, at 9 and 11 relative to the ball."""
    params = small_params(adhesion={"dv_crit": dv_crit}, numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    ball_velocity = np.array([0.7, 0.0])
    sim.drive(vx=ball_velocity[0])
    ratio = alternate(sim.n, 0.9, 1.1)
    speed = ratio * (dv_crit if math.isfinite(dv_crit) else 10.0)
    sim.set_state(sim.positions, ball_velocity + speed[:, None] * directions(sim.n, seed=2))
    distance = np.linalg.norm(sim.positions - sim.ball.position, axis=1) - params.ball.R
    close = (np.abs(distance) <= params.adhesion.dR_crit) & ~sim.lattice.fixed
    sim.step()
    expected = close & ((ratio < 1) | (dv_crit == math.inf))
    assert (close & (ratio < 1)).sum() >= 3 and (close & (ratio > 1)).sum() >= 3
    assert np.allclose(sim.ball.velocity, ball_velocity)
    assert np.array_equal(sim.attached, expected)


MASK = np.uint64(0xFFFFFFFF)
PRIME32_1, PRIME32_2, PRIME32_4, PRIME32_5 = 0x9E3779B1, 0x85EBCA77, 0x27D4EB2F, 0x165667B1
"""xxHash32's published primes: the hash's input weights, and the seed's map to its salt."""
MIXER = ((15, 0x2C1B3C6D), (12, 0x297A2D39), 15)
"""The finaliser, in the xorshift-multiply form of C. Wellons' hash-prospector:
h ^= h >> 15; h *= 0x2C1B3C6D; h ^= h >> 12; h *= 0x297A2D39; h ^= h >> 15."""


def salt_of(seed: int) -> int:
    return (seed * PRIME32_4 + PRIME32_5) % 2**32


def hash_uniform(salt: int, i: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The spread's draw in [0, 1) from (salt, i, k), written from the constants above alone:
    the top 24 bits of the mixed word, over 2^24."""
    h = ((i.astype(np.uint64) * np.uint64(PRIME32_1)) & MASK) \
        ^ ((k.astype(np.uint64) * np.uint64(PRIME32_2)) & MASK) ^ np.uint64(salt)
    for shift, multiplier in MIXER[:2]:
        h ^= h >> np.uint64(shift)
        h = (h * np.uint64(multiplier)) & MASK
    h ^= h >> np.uint64(MIXER[2])
    return (h >> np.uint64(8)).astype(np.float64) / 2.0 ** 24


def spread_factors(seed: int, index: np.ndarray, count: int) -> np.ndarray:
    """q = 1 + spread·(2u − 1) of the automata of ``index`` (within their member) at their
    capture number ``count`` (0 first), u the hash; the engine's own order of operations."""
    u = hash_uniform(salt_of(seed), index.astype(np.int32), np.full(len(index), count))
    return (2.0 * SPREAD) * u + (1.0 - SPREAD)


@ti.kernel
def _rule_uniforms(rule: ti.template(), i: ti.types.ndarray(), k: ti.types.ndarray(),
                   out: ti.types.ndarray()):
    for j in range(out.shape[0]):
        out[j] = rule.uniform(i[j], k[j])


def test_the_spread_hash_is_the_documented_32_bit_hash_bit_for_bit():
    """The engine's ``uniform`` equals the NumPy copy exactly on 4000 (i, k) for seeds whose
    salt wraps past 2^32 (7, 2^31 − 1) and not (0, 1): the same seed gives the same bits in any
    version that keeps the published constants."""
    rng = np.random.default_rng(3)
    i = np.concatenate([np.arange(2000), rng.integers(0, 2**31, 2000)]).astype(np.int32)
    k = np.concatenate([np.arange(2000) % 5, rng.integers(0, 2**31, 2000)]).astype(np.int32)
    for seed in (0, 1, 7, 2**31 - 1):
        with Simulation(small_params(adhesion={"seed": seed})) as sim:
            assert int(sim.rule.salt[None]) == salt_of(seed)
            got = np.zeros(len(i))
            _rule_uniforms(sim.rule, i, k, got)
        np.testing.assert_array_equal(got, hash_uniform(salt_of(seed), i, k))
    assert salt_of(7) != (7 * PRIME32_4 + PRIME32_5) % 2**33  # 7's salt wraps


def test_each_capture_counts_once_and_draws_its_factor_from_the_hash():
    """Captured, released (the ball lifted by 2 > q·f_crit/k for every q ≤ 1.5) and captured
    again: the counter goes 1, 1, 2, and each capture's factor is 1 + spread·(2u − 1) with u the
    hash of (automaton, captures before it)."""
    seed = 5
    params = small_params(adhesion={"dv_crit": math.inf, "spread": SPREAD, "seed": seed},
                          numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    home = sim.ball.position.copy()
    sim.step()
    held = np.flatnonzero(sim.attached)
    assert len(held) >= 6
    np.testing.assert_array_equal(sim.state.captures.to_numpy(), sim.attached.astype(np.int32))
    factor = sim.state.factor.to_numpy()[held]
    np.testing.assert_array_equal(factor, spread_factors(seed, held, 0))
    sim.set_ball(home + [0.0, 2.0])
    sim.step()
    assert not sim.attached.any()
    np.testing.assert_array_equal(sim.state.captures.to_numpy()[held], 1)
    sim.set_ball(home)
    sim.step()
    assert np.array_equal(np.flatnonzero(sim.attached), held)
    np.testing.assert_array_equal(sim.state.captures.to_numpy()[held], 2)
    factor = sim.state.factor.to_numpy()[held]
    np.testing.assert_array_equal(factor, spread_factors(seed, held, 1))


KINETICS_STREAM = int.from_bytes(b"Kine", "big")
"""The kinetics' second key word as documented ("Kine", 0x4B696E65), not read from the engine."""


def exponentials(seed: int, index: np.ndarray, step: int) -> np.ndarray:
    """Bell's draws E = −ln(1 − u) of the automata of ``index`` (within their member) at
    ``step``, u Philox4x32-10 of counter (index, step, 0, 0) and key (seed, KINETICS_STREAM)."""
    zero = np.zeros(len(index))
    counter = np.stack([index, np.full(len(index), step), zero, zero], axis=1).astype(np.uint32)
    return -np.log1p(-philox.uniforms(counter, np.array([seed, KINETICS_STREAM], np.uint32)))


def test_bell_binds_and_unbinds_exactly_as_philox_draws():
    """Bell kinetics on tethers of forces 0 to 2 (bound ones) and free automata all in the belt,
    rates 1e8 at dt = 1e-9 (k_on·dt = 0.5, k_off·dt = 0.1): in each of three steps a free one
    binds iff E < k_on·dt and a bound one unbinds iff E < k_off·exp(|f|/f_β)·dt, E = −ln(1 − u)
    and u Philox4x32-10 of counter (automaton, step, 0, 0) and key (seed, KINETICS_STREAM).
    Every E is ≥ 1e-6 (relative) from its threshold, far beyond the step's ~1e-8 on |f|."""
    seed, k_on, k_off, f_beta = 9, 5e8, 1e8, 0.5
    params = small_params(adhesion={"kinetics": "bell", "k_on": k_on, "k_off": k_off,
                                    "f_beta": f_beta, "f_crit": 1e6, "dv_crit": math.inf,
                                    "dR_crit": EVERYWHERE, "seed": seed},
                          numerics={"dt": TINY})
    sim = ball_over_surface(params, gap=0.3)
    free = sim.lattice.fixed == 0
    force = np.random.default_rng(4).uniform(0.0, 2.0, sim.n)
    offsets = sim.positions - sim.ball.position
    sim.set_attachment(np.arange(sim.n) % 2 == 0,
                       offsets - (force / K)[:, None] * directions(sim.n, seed=5))
    index = np.arange(sim.n)
    unbound, bound = 0, 0
    for step in range(3):
        was = sim.attached
        f = K * np.linalg.norm(sim.positions - sim.ball.position - sim.anchors, axis=1)
        e = exponentials(seed, index, step)
        threshold = np.where(was, k_off * np.exp(f / f_beta), k_on) * TINY
        assert np.all(np.abs(e / threshold - 1.0)[free] > 1e-6)
        expected = np.where(free, was ^ (e < threshold), was)
        sim.step()
        assert np.array_equal(sim.attached, expected), step
        unbound += int((was & ~expected).sum())
        bound += int((~was & expected).sum())
    assert unbound >= 5 and bound >= 5 and sim.attached[free].sum() >= 5


def test_an_ensemble_member_draws_as_its_run_alone():
    """Two members, every automaton free in the belt (Bell, k_on·dt = 0.5, spread 0.5): in each
    member the automaton j within it binds in the first step iff E(j) < k_on·dt and draws the
    factor of hash(j, 0), as in a run of its own: both draws are keyed on the index within the
    member, not in the ensemble."""
    seed, k_on = 9, 5e8
    params = small_params(adhesion={"kinetics": "bell", "k_on": k_on, "f_crit": 1e6,
                                    "dv_crit": math.inf, "dR_crit": EVERYWHERE, "spread": SPREAD,
                                    "seed": seed}, numerics={"dt": TINY})
    with Simulation(params, members=2) as ens:
        ens.set_attachment(np.zeros(ens.n, bool))
        ens.step()
        per = ens.per
        attached = ens.attached.reshape(2, per)
        factor = ens.state.factor.to_numpy().reshape(2, per)
        free = ~ens.lattice.fixed
    j = np.arange(per)
    binds = free & (exponentials(seed, j, 0) < k_on * TINY)
    assert 5 <= binds.sum() <= free.sum() - 5
    for member in range(2):
        assert np.array_equal(attached[member], binds), member
        np.testing.assert_array_equal(factor[member, binds], spread_factors(seed, j[binds], 0))
