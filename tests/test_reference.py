"""Self-consistency tests of the NumPy oracle ``taichi_adhesion.reference``.

Every check here could fail if a formula, a derivative or a sign in the oracle were wrong:
forces against central-difference gradients of the energies, Newton's third law, the force on
the ball against the gradient of the energy with respect to the ball position (tether) or a
rigid translation of the ball and its glued automata (glue), and a few physical directions.
"""
from __future__ import annotations

import numpy as np
import pytest

from taichi_adhesion import reference as ref
from taichi_adhesion.lattice import triangular
from taichi_adhesion.params import ModelParams

H = 1e-5  # finite-difference step
MARGIN = 1e-3  # no distance closer than this to a cutoff (>> H)
ENERGY_TERMS = tuple(t for t in ref.TERMS if t != "dissipation")
PAIR_TERMS = ("repulsion", "attraction", "bonds", "dissipation")

BASE = {
    "slab": {"columns": 12, "rows": 6},
    # A short attraction cutoff so that the cut is exercised inside the small slab.
    # Non-unit lengths/stiffnesses so that c vs c**2 style slips cannot hide.
    "pair": {"attraction_cutoff": 6.5, "c": 1.1, "attraction": "direct"},
    "plate": {"c": 0.8},
    "bonds": {"K0": 1.3, "a": 1.05},
    "adhesion": {"k": 2.5},
    # A small ball with a wide adhesion range so that several automata feel both ball terms,
    # and a cutoff that falls inside the slab.
    "ball": {"R": 4.0, "Radh": 1.2, "U0adh": -0.5, "cutoff": 3.0, "Rrep": 0.9},
    "dissipation": {"cutoff": 3.2, "cv": 1.7},
}


def make_params(**groups: dict) -> ModelParams:
    merged = {k: dict(v) for k, v in BASE.items()}
    for k, v in groups.items():
        merged.setdefault(k, {}).update(v)
    return ModelParams().replace(**merged)


def _far_from_cutoffs(p: ModelParams, x: np.ndarray, ball: np.ndarray) -> bool:
    r = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    r = r[np.triu_indices(len(x), 1)]
    for rc in (p.pair.repulsion_cutoff, p.pair.attraction_cutoff, p.dissipation.cutoff):
        if np.min(np.abs(r - rc)) < MARGIN:
            return False
    s = np.linalg.norm(x - ball, axis=1) - p.ball.R
    return bool(np.min(np.abs(s - p.ball.cutoff)) > MARGIN)


def make_state(p: ModelParams, seed: int = 0):
    """A perturbed lattice, random velocities and a ball ~0.7 above the top row's middle.

    Attached: the automata within 1.0 of the ball surface, anchored at a random offset from
    where they are (so tethers are stretched)."""
    lat = triangular(p.slab)
    top_y = lat.positions[:, 1].max()
    ball = np.array([0.5 * (p.slab.columns - 1) * p.slab.spacing + 0.13, top_y + p.ball.R + 0.7])
    for s in range(seed, seed + 1000):
        rng = np.random.default_rng(s)
        x = lat.positions + rng.uniform(-0.1, 0.1, size=lat.positions.shape)
        if _far_from_cutoffs(p, x, ball):
            break
    else:  # pragma: no cover
        raise RuntimeError("no configuration away from the cutoffs")
    v = rng.normal(0.0, 0.5, size=x.shape)
    surface = np.linalg.norm(x - ball, axis=1) - p.ball.R
    attached = surface < 1.0
    anchor = x - ball + rng.uniform(-0.3, 0.3, size=x.shape)
    assert 0 < attached.sum() < (surface < p.ball.cutoff).sum()  # glued and free ones in range
    return lat.bonds, x, v, ball, attached, anchor


def numerical_gradient(fun, y: np.ndarray) -> np.ndarray:
    """Central differences of the scalar ``fun`` at ``y`` (any shape)."""
    g = np.zeros_like(y)
    for k in np.ndindex(y.shape):
        yp, ym = y.copy(), y.copy()
        yp[k] += H
        ym[k] -= H
        g[k] = (fun(yp) - fun(ym)) / (2 * H)
    return g


def assert_close(actual: np.ndarray, expected: np.ndarray, rel: float = 1e-6) -> None:
    scale = np.max(np.abs(expected))
    assert scale > 1e-3, "test configuration too weak to be meaningful"
    err = np.max(np.abs(actual - expected)) / scale
    assert err < rel, f"relative error {err:.3e}"


CASES = [
    ("repulsion", {}),
    ("attraction", {}),
    ("attraction", {"pair": {"d": 2.0, "D": 1.0}}),
    ("plate", {}),
    ("bonds", {}),
    ("bonds", {"bonds": {"model": "eq5", "R0": 2.0, "a": 1.1}}),
    ("ball_repulsion", {}),
    ("ball_adhesion", {}),
    ("ball_repulsion", {"adhesion": {"rule": "glue", "detach": "force"}}),
    ("ball_adhesion", {"adhesion": {"rule": "glue", "detach": "force"}}),
    ("tether", {}),
]


@pytest.mark.parametrize("term,groups", CASES, ids=[f"{t}-{i}" for i, (t, _) in enumerate(CASES)])
def test_force_is_minus_energy_gradient(term: str, groups: dict) -> None:
    p = make_params(**groups)
    bonds, x, v, ball, attached, anchor = make_state(p)
    f = ref.term_forces(p, bonds, x, v, ball, attached, anchor, term)
    g = numerical_gradient(lambda y: ref.term_energy(p, bonds, y, ball, attached, anchor, term), x)
    assert f.shape == x.shape
    assert_close(f, -g)


def test_total_force_is_minus_total_energy_gradient() -> None:
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p, seed=3)
    f = ref.forces(p, bonds, x, v, ball, attached, anchor, ENERGY_TERMS)
    g = numerical_gradient(lambda y: ref.energy(p, bonds, y, ball, attached, anchor), x)
    assert_close(f, -g)
    # The default ``terms`` include dissipation, which adds to the forces but not the energy.
    f_all = ref.forces(p, bonds, x, v, ball, attached, anchor)
    f_dis = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "dissipation")
    np.testing.assert_allclose(f_all, f + f_dis, rtol=1e-12, atol=1e-12)
    assert ref.term_energy(p, bonds, x, ball, attached, anchor, "dissipation") == 0.0


@pytest.mark.parametrize("model", ["harmonic", "eq5"])
def test_newton_third_law(model: str) -> None:
    p = make_params(bonds={"model": model, "R0": 2.0})
    bonds, x, v, ball, attached, anchor = make_state(p, seed=1)
    for term in PAIR_TERMS:
        f = ref.term_forces(p, bonds, x, v, ball, attached, anchor, term)
        scale = np.abs(f).sum()
        assert scale > 1e-3, term
        assert np.all(np.abs(f.sum(axis=0)) < 1e-12 * scale), term


def test_ball_force_tether_is_minus_energy_gradient_in_ball() -> None:
    """Tether rule: the ball terms depend on x_i - ball only, so F_ball = -dE/d(ball)."""
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p, seed=2)
    fb = ref.ball_force(p, bonds, x, v, ball, attached, anchor)
    g = numerical_gradient(
        lambda b: ref.energy(p, bonds, x, b, attached, anchor, ref.BALL_TERMS), ball)
    assert fb.shape == (2,)
    assert_close(fb, -g)
    per_atom = ref.forces(p, bonds, x, v, ball, attached, anchor, ref.BALL_TERMS)
    np.testing.assert_allclose(fb, -per_atom.sum(axis=0), rtol=1e-12, atol=1e-12)
    # The tether really contributes (it is stretched), and slab forces do not.
    tether = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "tether")
    assert np.abs(tether[attached]).max() > 0.1
    assert np.all(tether[~attached] == 0.0)


def test_ball_force_glue_rigid_translation() -> None:
    """Glue rule: translating the ball together with its glued automata by δ changes the total
    energy by -F_ball·δ (with v = 0), and the glued automata feel no ball terms."""
    p = make_params(adhesion={"rule": "glue", "detach": "force"})
    bonds, x, v, ball, attached, anchor = make_state(p, seed=4)
    g = attached  # glued under the glue rule
    zero_v = np.zeros_like(v)

    def moved_energy(delta: np.ndarray) -> float:
        y = x + g[:, None] * delta[None, :]
        return ref.energy(p, bonds, y, ball + delta, attached, anchor)

    fb0 = ref.ball_force(p, bonds, x, zero_v, ball, attached, anchor)
    grad = numerical_gradient(moved_energy, np.zeros(2))
    assert_close(fb0, -grad)

    for term in ref.BALL_TERMS:
        f = ref.term_forces(p, bonds, x, v, ball, attached, anchor, term)
        assert np.all(f[g] == 0.0), term
    assert np.all(ref.term_forces(p, bonds, x, v, ball, attached, anchor, "tether") == 0.0)

    # Explicit decomposition, with velocities: dissipation on glued automata reaches the ball.
    fb = ref.ball_force(p, bonds, x, v, ball, attached, anchor)
    slab = ref.forces(p, bonds, x, v, ball, attached, anchor, ref.SLAB_TERMS)
    balls = ref.forces(p, bonds, x, v, ball, attached, anchor, ref.BALL_TERMS)
    np.testing.assert_allclose(fb, slab[g].sum(0) - balls[~g].sum(0), rtol=1e-12, atol=1e-12)
    dis = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "dissipation")
    assert np.abs(dis[g].sum(0)).max() > 1e-3
    np.testing.assert_allclose(fb - fb0, dis[g].sum(0), rtol=1e-10, atol=1e-12)

    # The same state under the tether rule gives a different ball force (glued slab forces
    # are no longer included, glued automata feel the ball again).
    pt = make_params(adhesion={"rule": "tether"})
    assert np.abs(ref.ball_force(pt, bonds, x, v, ball, attached, anchor) - fb).max() > 1e-3


def test_eq5_bonds_with_published_R0_are_exactly_zero() -> None:
    p = make_params(bonds={"model": "eq5"})
    assert p.bonds.R0 == 1e-5
    bonds, x, v, ball, attached, anchor = make_state(p)
    assert ref.term_energy(p, bonds, x, ball, attached, anchor, "bonds") == 0.0
    assert np.all(ref.term_forces(p, bonds, x, v, ball, attached, anchor, "bonds") == 0.0)


def test_harmonic_bonds_relaxed_on_the_ideal_lattice() -> None:
    p = make_params(bonds={"a": 1.0})
    lat = triangular(p.slab)
    n = lat.n
    args = (lat.bonds, lat.positions, np.zeros((n, 2)), np.zeros(2), np.zeros(n, bool),
            np.zeros((n, 2)))
    assert abs(ref.term_energy(p, *args[:2], *args[3:], "bonds")) < 1e-25
    assert np.abs(ref.term_forces(p, *args, "bonds")).max() < 1e-12
    # Each bond counted once: stretching all bonds by 1 % gives n_bonds · K0/2 · 0.01².
    x = lat.positions * 1.01
    e = ref.term_energy(p, lat.bonds, x, *args[3:], "bonds")
    n_bonds = int((lat.bonds >= 0).sum()) // 2
    assert e == pytest.approx(n_bonds * 0.5 * p.bonds.K0 * 0.01**2, rel=1e-9)


def _two(p: ModelParams, r: float, bonded: bool = False):
    x = np.array([[0.0, 50.0], [r, 50.0]])
    bonds = -np.ones((2, 6), np.int32)
    if bonded:
        bonds[0, 0], bonds[1, 0] = 1, 0
    far_ball = np.array([0.0, 1e6])
    return bonds, x, np.zeros((2, 2)), far_ball, np.zeros(2, bool), np.zeros((2, 2))


def test_pair_directions_values_and_cutoff_shift() -> None:
    p = make_params(pair={"attraction_cutoff": 30.0})
    bonds, x, v, ball, att, anc = _two(p, 1.2)
    rep = ref.term_forces(p, bonds, x, v, ball, att, anc, "repulsion")
    att_f = ref.term_forces(p, bonds, x, v, ball, att, anc, "attraction")
    assert rep[0, 0] < 0 < rep[1, 0]  # pushed apart
    assert att_f[0, 0] > 0 > att_f[1, 0]  # pulled together
    # Pair counted once, shifted-force: U(r) - U(rc) - (r - rc) U'(rc).
    C, c, D, d = p.pair.C, p.pair.c, p.pair.D, p.pair.d

    def sf(A, w, r, rc):
        u = lambda q: A * np.exp(-(q / w) ** 2)
        du = lambda q: -2.0 * A * q / w**2 * np.exp(-(q / w) ** 2)
        return u(r) - u(rc) - (r - rc) * du(rc)

    e_rep = sf(C, c, 1.2, p.pair.repulsion_cutoff)
    e_att = sf(-D, d, 1.2, 30.0)
    assert ref.term_energy(p, bonds, x, ball, att, anc, "repulsion") == pytest.approx(e_rep)
    assert ref.term_energy(p, bonds, x, ball, att, anc, "attraction") == pytest.approx(e_att)
    # Energies go continuously to zero at the cutoffs, and vanish beyond.
    for term, rc in (("repulsion", p.pair.repulsion_cutoff), ("attraction", 30.0)):
        for r, tol in ((rc - 1e-9, 1e-8), (rc + 1e-9, 0.0)):
            b, x2, v2, ball2, a2, an2 = _two(p, r)
            assert abs(ref.term_energy(p, b, x2, ball2, a2, an2, term)) <= tol, (term, r)
        b, x2, v2, ball2, a2, an2 = _two(p, rc + 1e-9)
        assert np.all(ref.term_forces(p, b, x2, v2, ball2, a2, an2, term) == 0.0)
        # ... and so do the forces (shifted-force form).
        b, x2, v2, ball2, a2, an2 = _two(p, rc - 1e-9)
        assert np.abs(ref.term_forces(p, b, x2, v2, ball2, a2, an2, term)).max() < 1e-8
    # Attraction off.
    off = make_params(pair={"attraction": "off"})
    assert ref.term_energy(off, bonds, x, ball, att, anc, "attraction") == 0.0
    assert np.all(ref.term_forces(off, bonds, x, v, ball, att, anc, "attraction") == 0.0)
    # A stretched harmonic bond pulls together, a compressed one pushes apart.
    for r, sign in ((1.3, +1), (0.8, -1)):
        b, x2, v2, ball2, a2, an2 = _two(p, r, bonded=True)
        f = ref.term_forces(p, b, x2, v2, ball2, a2, an2, "bonds")
        assert sign * f[0, 0] > 0 and sign * f[1, 0] < 0


def test_plate_and_ball_directions() -> None:
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p)
    plate = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "plate")
    assert np.all(plate[:, 0] == 0.0) and np.all(plate[:, 1] > 0)
    outward = (x - ball) / np.linalg.norm(x - ball, axis=1)[:, None]
    rep = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "ball_repulsion")
    adh = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "ball_adhesion")
    s = np.linalg.norm(x - ball, axis=1) - p.ball.R
    inside = s < p.ball.cutoff
    assert np.all(np.sum(rep * outward, axis=1)[inside] > 0)  # repelled
    assert np.all(np.sum(adh * outward, axis=1)[inside & (s > 0)] < 0)  # attracted
    assert np.all(rep[~inside] == 0.0) and np.all(adh[~inside] == 0.0)
    # Energies shifted to zero at the cutoff: negligible just inside.
    e_in = ref.term_energy(p, bonds, x, ball, attached, anchor, "ball_repulsion")
    assert e_in > 0
    single = np.array([[0.0, 0.0]])
    b1 = -np.ones((1, 6), np.int32)
    for term in ("ball_repulsion", "ball_adhesion"):
        at_cut = np.array([0.0, -(p.ball.R + p.ball.cutoff - 1e-9)])
        e = ref.term_energy(p, b1, single, at_cut, np.zeros(1, bool), np.zeros((1, 2)), term)
        assert abs(e) < 1e-8, term


# Closed forms, hand-evaluated from docs/model.md (the paper's Eqs. 4-7 and the tether) at
# BASE's parameters: literals, so that a formula wrong in its energy and its force alike (which
# force = -grad E cannot see) is caught.

def _one(x: tuple[float, float], attached: bool = False, anchor=(0.0, 0.0)):
    """One automaton at x, no bonds, the ball at the origin."""
    return (-np.ones((1, 6), np.int32), np.array([x], float), np.zeros((1, 2)), np.zeros(2),
            np.array([attached]), np.array([anchor], float))


def test_plate_closed_form() -> None:
    """Eq. 4, U = C·exp(−y/c), C = 10, c = 0.8: at y = 0.7, U = 10·e^(−0.875) = 4.16862 and
    f_y = U/c = 5.21078; at y = 2.3, 0.564161 and 0.705202 (summed over automata)."""
    p = make_params()
    assert (p.plate.C, p.plate.c) == (10.0, 0.8)
    x = np.array([[0.3, 0.7], [5.0, 2.3]])
    args = (-np.ones((2, 6), np.int32), x, np.zeros((2, 2)), np.array([0.0, 1e6]),
            np.zeros(2, bool), np.zeros((2, 2)))
    e = ref.term_energy(p, *args[:2], *args[3:], "plate")
    assert e == pytest.approx(4.168620196785085 + 0.5641613950377737, rel=1e-12)
    f = ref.term_forces(p, *args, "plate")
    np.testing.assert_allclose(f, [[0.0, 5.210775245981355], [0.0, 0.7052017437972171]],
                               rtol=1e-12, atol=0)


def test_eq5_bond_closed_form() -> None:
    """Eq. 5, U = K0·[1 − (r/a)²]·exp(−(r/R0)²), K0 = 1.3, a = 1.05, R0 = 2, at r = 1.2:
    U = 1.3·(1 − 1.306122)·e^(−0.36) = −0.277647; dU/dr = K0·e^(−(r/R0)²)·[−2r/a² −
    (2r/R0²)(1 − (r/a)²)] = −1.807789, so f_0 = dU/dr·x̂ on the automaton at the origin (its
    partner at +x) and the opposite on the partner."""
    p = make_params(bonds={"model": "eq5", "R0": 2.0})
    assert (p.bonds.K0, p.bonds.a, p.bonds.R0) == (1.3, 1.05, 2.0)
    bonds, x, v, ball, att, anc = _two(p, 1.2, bonded=True)
    assert ref.term_energy(p, bonds, x, ball, att, anc, "bonds") == pytest.approx(
        -0.2776467011915327, rel=1e-12)
    f = ref.term_forces(p, bonds, x, v, ball, att, anc, "bonds")
    np.testing.assert_allclose(f, [[-1.8077885210915352, 0.0], [1.8077885210915352, 0.0]],
                               rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("term,energy,push", [
    # Eq. 6, U0rep = 1, Rrep = 0.9: U(s) = e^(−s/0.9); U_sf(0.5) = U(0.5) − U(3) − (0.5 − 3)·U'(3)
    # = 0.573753 − 0.035674 − 0.099095; outward −(U'(0.5) − U'(3)) = 0.637503 − 0.039638.
    ("ball_repulsion", 0.43898500142559027, 0.5978660304335337),
    # Eq. 7, U0adh = −0.5, Radh = 1.2: U(s) = −0.5·e^(−(s/1.2)²); U_sf(0.5) = −0.420316 +
    # 0.000965 + 2.5·0.004022; outward −(U'(0.5) − U'(3)) = −(0.291886 − 0.004022): inward.
    ("ball_adhesion", -0.4092921959729528, -0.2878614647628955),
], ids=["eq6", "eq7"])
def test_ball_terms_closed_form(term: str, energy: float, push: float) -> None:
    """Eqs. 6-7 shifted-force at s = Ball.cutoff = 3, on a free automaton at s = 0.5 from the
    surface of the ball R = 4 (at the origin), in the direction (0.6, 0.8)."""
    p = make_params()
    b = p.ball
    assert (b.R, b.cutoff, b.U0rep, b.Rrep, b.U0adh, b.Radh) == (4.0, 3.0, 1.0, 0.9, -0.5, 1.2)
    args = _one((0.6 * 4.5, 0.8 * 4.5))
    assert ref.term_energy(p, *args[:2], *args[3:], term) == pytest.approx(energy, rel=1e-12)
    f = ref.term_forces(p, *args, term)
    np.testing.assert_allclose(f, [[0.6 * push, 0.8 * push]], rtol=1e-12, atol=0)
    # the ball feels the opposite of both terms together
    both = 0.5978660304335337 - 0.2878614647628955
    np.testing.assert_allclose(ref.ball_force(p, *args), [-0.6 * both, -0.8 * both], rtol=1e-12)


def test_tether_closed_form() -> None:
    """The tether, U = k/2·|r − X − anchor|², k = 2.5: stretched by e = (0.3, −0.4) from its
    anchor (0, 10) of the ball at X = (1, 2), U = 1.25·0.25 = 0.3125, f = −k·e = (−0.75, 1.0),
    and the ball pulled by +k·e = (0.75, −1.0) (the automaton beyond the reach of Eqs. 6-7)."""
    p = make_params()
    assert p.adhesion.k == 2.5 and p.adhesion.rule == "tether"
    ball = np.array([1.0, 2.0])
    x = np.array([[1.3, 11.6], [4.0, 40.0]])  # the second one free
    args = (-np.ones((2, 6), np.int32), x, np.zeros((2, 2)), ball, np.array([True, False]),
            np.array([[0.0, 10.0], [0.0, 3.0]]))
    assert ref.term_energy(p, *args[:2], *args[3:], "tether") == pytest.approx(0.3125, rel=1e-12)
    np.testing.assert_allclose(ref.term_forces(p, *args, "tether"), [[-0.75, 1.0], [0.0, 0.0]],
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ref.ball_force(p, *args), [0.75, -1.0], rtol=1e-12, atol=1e-15)


def test_dissipation_properties() -> None:
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p)
    f = ref.term_forces(p, bonds, x, v, ball, attached, anchor, "dissipation")
    assert np.sum(f * v) < 0  # removes kinetic energy
    uniform = np.tile([[0.7, -0.3]], (len(x), 1))
    f_u = ref.term_forces(p, bonds, x, uniform, ball, attached, anchor, "dissipation")
    assert np.abs(f_u).max() < 1e-12  # Galilean invariant
    # Two automata: f_0 = -eta (v_0 - v_1) exp(-(r/cv)^2).
    b, x2, _, ball2, a2, an2 = _two(p, 1.5)
    v2 = np.array([[1.0, 0.0], [0.0, 2.0]])
    f2 = ref.term_forces(p, b, x2, v2, ball2, a2, an2, "dissipation")
    w = np.exp(-(1.5 / p.dissipation.cv) ** 2)
    np.testing.assert_allclose(f2[0], -p.dissipation.eta * w * (v2[0] - v2[1]), rtol=1e-12)
    # Cut at dissipation.cutoff.
    for r, on in ((p.dissipation.cutoff - 1e-9, True), (p.dissipation.cutoff + 1e-9, False)):
        b, x2, _, ball2, a2, an2 = _two(p, r)
        f2 = ref.term_forces(p, b, x2, v2, ball2, a2, an2, "dissipation")
        assert bool(np.any(f2 != 0.0)) == on, r


def test_tether_only_under_tether_rule() -> None:
    for rule, detach in (("glue", "force"), ("off", "force")):
        p = make_params(adhesion={"rule": rule, "detach": detach})
        bonds, x, v, ball, attached, anchor = make_state(p)
        assert ref.term_energy(p, bonds, x, ball, attached, anchor, "tether") == 0.0
        assert np.all(ref.term_forces(p, bonds, x, v, ball, attached, anchor, "tether") == 0.0)
    # Under the tether rule, NaN anchors of unattached automata are never read.
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p)
    anchor = np.where(attached[:, None], anchor, np.nan)
    assert np.isfinite(ref.energy(p, bonds, x, ball, attached, anchor))
    assert np.all(np.isfinite(ref.ball_force(p, bonds, x, v, ball, attached, anchor)))


def test_unknown_term() -> None:
    p = make_params()
    bonds, x, v, ball, attached, anchor = make_state(p)
    with pytest.raises(ValueError, match="nope") as info:
        ref.term_forces(p, bonds, x, v, ball, attached, anchor, "nope")
    for t in ref.TERMS:
        assert t in str(info.value)
    with pytest.raises(ValueError, match="nope"):
        ref.term_energy(p, bonds, x, ball, attached, anchor, "nope")
    with pytest.raises(ValueError, match="nope"):
        ref.forces(p, bonds, x, v, ball, attached, anchor, terms=("plate", "nope"))
    with pytest.raises(ValueError, match="nope"):
        ref.energy(p, bonds, x, ball, attached, anchor, terms=("nope",))


def test_term_tuples() -> None:
    assert set(ref.SLAB_TERMS) | set(ref.BALL_TERMS) == set(ref.TERMS)
    assert not set(ref.SLAB_TERMS) & set(ref.BALL_TERMS)
