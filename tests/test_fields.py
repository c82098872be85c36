"""Field estimators (taichi_adhesion.analysis.fields) on a perturbed triangular lattice: exact for
linear velocity fields, bounded bias for smooth ones, exact neighbour search."""
import numpy as np
import pytest

from taichi_adhesion.analysis import fields

NX, NY = 30, 12
PERTURB = 0.1


def lattice(nx=NX, ny=NY, perturb=PERTURB, seed=0):
    """Triangular lattice of spacing 1 (row pitch √3/2, odd rows shifted 0.5), each automaton
    moved by a uniform random offset in [−perturb, perturb]²; also returns the row index."""
    col, row = np.meshgrid(np.arange(nx), np.arange(ny))
    col, row = col.ravel(), row.ravel()
    x = np.stack([col + 0.5 * (row % 2), row * np.sqrt(3.0) / 2.0], axis=1).astype(float)
    x += np.random.default_rng(seed).uniform(-perturb, perturb, x.shape)
    return x, row


def brute_force(x, radius):
    d = x[None, :, :] - x[:, None, :]
    d2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    i, j = np.nonzero((d2 < radius * radius) & ~np.eye(len(x), dtype=bool))
    return i, j


def pair_set(i, j):
    return set(zip(i.tolist(), j.tolist()))


# ---------------------------------------------------------------- neighbours

@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("radius", [0.3, 1.0, 1.6, 5.0])
def test_neighbours_equal_brute_force_random(seed, radius):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-7.0, 13.0, (400, 2))
    i, j = fields.neighbours(x, radius)
    bi, bj = brute_force(x, radius)
    assert len(i) == len(set(zip(i.tolist(), j.tolist())))  # no duplicates
    assert pair_set(i, j) == pair_set(bi, bj)
    assert np.all(i != j)
    # Sorted by i then j, as documented.
    np.testing.assert_array_equal(np.lexsort((j, i)), np.arange(len(i)))


def test_neighbours_points_on_cell_borders_and_at_exact_radius():
    # Integer grid with radius 1: cells of side ≈ 1 start at the minimum, so every point sits
    # on a cell border and the axis neighbours are at distance exactly 1 (excluded: strict <).
    r = 1.0
    g = np.stack(np.meshgrid(np.arange(8.0), np.arange(6.0)), -1).reshape(-1, 2)
    i, j = fields.neighbours(g, r)
    assert len(i) == 0
    # Slightly larger radius: the 4 axis neighbours; larger than √2: also the diagonals.
    for radius, per_interior in ((1.0 + 1e-12, 4), (1.5, 8)):
        i, j = fields.neighbours(g, radius)
        assert pair_set(i, j) == pair_set(*brute_force(g, radius))
        interior = np.flatnonzero((g[:, 0] > 0) & (g[:, 0] < 7) & (g[:, 1] > 0) & (g[:, 1] < 5))
        assert np.all(np.bincount(i, minlength=len(g))[interior] == per_interior)
    # Grid of multiples of the radius, jittered by a few ulps, duplicated points and an offset
    # origin: still equal to brute force.
    rng = np.random.default_rng(7)
    radius = 0.7
    pts = radius * rng.integers(-5, 6, (300, 2)).astype(float) + 3.1
    pts[::3] = np.nextafter(pts[::3], np.inf)
    pts[1::3] = np.nextafter(pts[1::3], -np.inf)
    pts = np.concatenate([pts, pts[:20]])
    i, j = fields.neighbours(pts, radius)
    assert pair_set(i, j) == pair_set(*brute_force(pts, radius))


def test_neighbours_degenerate_inputs():
    for x in (np.zeros((0, 2)), np.zeros((1, 2))):
        i, j = fields.neighbours(x, 1.0)
        assert len(i) == len(j) == 0
    i, j = fields.neighbours(np.array([[0.0, 0.0], [0.0, 0.0]]), 1.0)  # coincident points
    assert pair_set(i, j) == {(0, 1), (1, 0)}
    far = np.array([[0.0, 0.0], [1e7, -1e7], [1e7 + 0.5, -1e7]])  # sparse, wide extent
    assert pair_set(*fields.neighbours(far, 1.0)) == {(1, 2), (2, 1)}
    with pytest.raises(ValueError):
        fields.neighbours(np.zeros((3, 2)), 0.0)
    with pytest.raises(ValueError):
        fields.neighbours(np.zeros((3, 3)), 1.0)


# ---------------------------------------------------------------- gradients: linear fields

def test_rigid_rotation():
    x, _ = lattice()
    x0 = np.array([11.3, 4.2])
    omega = 0.37
    r = x - x0
    v = omega * np.stack([-r[:, 1], r[:, 0]], axis=1)  # Ω ẑ × (x − x0)
    w = fields.vorticity(x, v)
    d = fields.divergence(x, v)
    ok = np.isfinite(w)
    assert ok.sum() >= len(x) - 4  # at most the lattice corners lack 3 neighbours
    np.testing.assert_allclose(w[ok], 2.0 * omega, rtol=1e-10)
    np.testing.assert_allclose(d[ok], 0.0, atol=1e-10 * omega)


def test_uniform_expansion():
    x, _ = lattice(seed=1)
    eps = -0.021
    v = eps * (x - np.array([3.0, -2.0]))
    d = fields.divergence(x, v)
    w = fields.vorticity(x, v)
    ok = np.isfinite(d)
    np.testing.assert_allclose(d[ok], 2.0 * eps, rtol=1e-10)
    np.testing.assert_allclose(w[ok], 0.0, atol=1e-10 * abs(eps))


def test_linear_field_exact_everywhere():
    x, row = lattice(seed=2)
    a = np.array([[0.3, -1.7], [2.2, 0.05]])
    b = np.array([4.0, -9.0])
    v = x @ a.T + b
    g = fields.velocity_gradient(x, v)
    ok = np.isfinite(g).all(axis=(1, 2))
    col = np.tile(np.arange(NX), NY)
    edge = (row == 0) | (row == NY - 1) | (col == 0) | (col == NX - 1)
    assert ok[~edge].all()
    assert ok[edge].sum() >= edge.sum() - 4
    assert np.isnan(g[~ok]).all()
    scale = np.abs(a).max()
    err = np.abs(g[ok] - a).max(axis=(1, 2))
    assert err.max() < 1e-10 * scale
    # Edge automata (one-sided neighbourhoods) are exact too.
    assert np.abs(g[ok & edge] - a).max() < 1e-10 * scale
    assert g.shape == (len(x), 2, 2)


def test_precomputed_pairs_and_radius():
    x, _ = lattice(seed=3)
    v = np.random.default_rng(3).normal(size=x.shape)
    pairs = fields.neighbours(x, 1.6)
    np.testing.assert_array_equal(fields.velocity_gradient(x, v, pairs=pairs),
                                  fields.velocity_gradient(x, v))


# ---------------------------------------------------------------- gradients: smooth field

def smooth_field(x, k, amp=1.0):
    """v = amp (sin kx cos ky, cos kx sin ky) and its exact gradient. Each component has
    Hessian eigenvalues −amp k² (s c ± c' s'), so spectral norm ≤ amp k² (|sin a cos b| +
    |cos a sin b| = max |sin(a ± b)| ≤ 1); third derivatives are bounded by amp k³."""
    sx, cx = np.sin(k * x[:, 0]), np.cos(k * x[:, 0])
    sy, cy = np.sin(k * x[:, 1]), np.cos(k * x[:, 1])
    v = amp * np.stack([sx * cy, cx * sy], axis=1)
    g = np.empty((len(x), 2, 2))
    g[:, 0, 0] = amp * k * cx * cy
    g[:, 0, 1] = -amp * k * sx * sy
    g[:, 1, 0] = -amp * k * sx * sy
    g[:, 1, 1] = amp * k * cx * cy
    return v, g


def moments(x, radius=1.6):
    """Per automaton Σ|dx|³, Σ|dx|⁴ and λ_min(Σ dx dxᵀ) over the estimator's neighbours."""
    i, j = fields.neighbours(x, radius)
    dx = x[j] - x[i]
    r = np.hypot(dx[:, 0], dx[:, 1])
    n = len(x)
    s3 = np.bincount(i, r ** 3, n)
    s4 = np.bincount(i, r ** 4, n)
    mxx = np.bincount(i, dx[:, 0] ** 2, n)
    mxy = np.bincount(i, dx[:, 0] * dx[:, 1], n)
    myy = np.bincount(i, dx[:, 1] ** 2, n)
    m = np.stack([np.stack([mxx, mxy], -1), np.stack([mxy, myy], -1)], -2)
    return s3, s4, np.linalg.eigvalsh(m)[:, 0]


@pytest.mark.parametrize("k", [0.05, 0.1, 0.2])
def test_smooth_field_error_bounded(k):
    x, _ = lattice(seed=4)
    v, g_exact = smooth_field(x, k)
    g = fields.velocity_gradient(x, v)
    ok = np.isfinite(g).all(axis=(1, 2))
    err = np.sqrt(((g - g_exact) ** 2).sum(axis=(1, 2)))
    # Taylor: dv_j = ∇v dx_j + r_j with |r_j| ≤ √2 · ½ k² |dx_j|² (Hessian norm ≤ k² per
    # component). The fit error is (Σ r_j dx_jᵀ) M⁻¹, so |G − ∇v|_F ≤ (√2/2) k² Σ|dx|³/λ_min(M)
    # at every automaton, interior and edge: O(k² h) absolute, O(k h) relative to |∇v| ~ k.
    s3, _, lam = moments(x)
    bound = np.sqrt(2.0) / 2.0 * k ** 2 * s3 / lam
    assert np.all(err[ok] <= bound[ok] * (1 + 1e-9))
    # At h = 1 with ≤ 0.1 disorder the bound is ≈ 1.6 k² (median; ≤ 3.6 k² at corners) and the
    # measured worst error ≈ 0.93 k²: the relative error stays below k h.
    assert np.median(bound[ok]) < 2.0 * k ** 2
    assert err[ok].max() < 1.5 * k ** 2


def test_smooth_field_error_scales_as_k_squared():
    # On the perturbed lattice the leading bias is the quadratic term (asymmetric
    # neighbourhoods): halving k must divide the worst error by ≈ 4 (between 3 and 5).
    x, _ = lattice(seed=5)
    errs = []
    for k in (0.2, 0.1, 0.05):
        v, g_exact = smooth_field(x, k)
        g = fields.velocity_gradient(x, v)
        ok = np.isfinite(g).all(axis=(1, 2))
        errs.append(np.abs(g - g_exact)[ok].max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.0) & (ratios < 5.0)), ratios


def test_smooth_field_symmetric_interior_is_second_order():
    # Unperturbed lattice, interior automata (full, centrally symmetric hexagonal shell): the
    # third moments Σ dx⊗dx⊗dx vanish, the quadratic term drops out and what is left is the
    # cubic remainder r_a = (1/6) D³v_a(ξ)[dx, dx, dx], |r_a| ≤ (1/6) k³ (|dx_x| + |dx_y|)³
    # ≤ (√2/3) k³ |dx|³, so |r| ≤ (2/3) k³ |dx|³ and |G − ∇v|_F ≤ (2/3) k³ Σ|dx|⁴ / λ_min
    # = (2/3) k³ · 6 / 3 = (4/3) k³ (6 neighbours at distance 1, M = 3 I): relative error
    # O(k² h²).
    x, row = lattice(perturb=0.0)
    col = np.tile(np.arange(NX), NY)
    interior = (row > 0) & (row < NY - 1) & (col > 0) & (col < NX - 1)
    _, s4, lam = moments(x)
    for k in (0.1, 0.2):
        v, g_exact = smooth_field(x, k)
        g = fields.velocity_gradient(x, v)
        err = np.sqrt(((g - g_exact) ** 2).sum(axis=(1, 2)))[interior]
        bound = 2.0 / 3.0 * k ** 3 * (s4 / lam)[interior]
        np.testing.assert_allclose(bound, 4.0 / 3.0 * k ** 3, rtol=1e-9)
        assert np.all(err <= bound * (1 + 1e-9))
        assert err.max() / k < 0.5 * k ** 2  # relative to |∇v| ~ k: O(k² h²)


# ---------------------------------------------------------------- gradients: degenerate

def test_isolated_and_collinear_give_nan():
    x, _ = lattice(nx=6, ny=4, seed=6)
    lone = np.array([[100.0, 100.0]])
    line = np.stack([np.linspace(50.0, 54.0, 5), np.full(5, -30.0)], axis=1)  # ≤ 2 neighbours
    pair = np.array([[-40.0, 0.0], [-39.2, 0.3]])  # 1 neighbour each
    pts = np.concatenate([x, lone, line, pair])
    v = np.random.default_rng(6).normal(size=pts.shape)
    g = fields.velocity_gradient(pts, v)
    n = len(x)
    assert np.isnan(g[n:]).all()  # isolated, sparse line and a lone pair: too few neighbours
    assert np.isfinite(g[:n]).all(axis=(1, 2)).sum() >= n - 4
    # Collinear with enough neighbours: a dense line (spacing ≈ 0.34, 4 to 8 neighbours).
    dense = np.stack([np.arange(40) * 0.3, 0.5 * np.arange(40) * 0.3], axis=1)
    g = fields.velocity_gradient(dense, np.ones_like(dense))
    assert np.bincount(fields.neighbours(dense, 1.6)[0]).min() >= 4
    assert np.isnan(g).all()
    w = fields.vorticity(dense, np.ones_like(dense))
    assert w.shape == (40,) and np.isnan(w).all()
    # min_neighbours is honoured.
    g = fields.velocity_gradient(x, v[:n], min_neighbours=100)
    assert np.isnan(g).all()


def test_shape_errors():
    with pytest.raises(ValueError):
        fields.velocity_gradient(np.zeros((5, 2)), np.zeros((4, 2)))


# ---------------------------------------------------------------- profiles

def test_speed_ratio():
    v = np.array([[3.0, 4.0], [0.0, 0.0], [-1.0, 0.0]])
    np.testing.assert_allclose(fields.speed_ratio(v, -2.0), [2.5, 0.0, 0.5])
    with pytest.raises(ValueError):
        fields.speed_ratio(v, 0.0)


def test_top_layer_vx_sorted():
    x, row = lattice(seed=8)
    v = np.stack([np.sin(x[:, 0]), x[:, 1]], axis=1)
    top = np.flatnonzero(row == NY - 1)
    perm = np.random.default_rng(8).permutation(top)
    xs, vx = fields.top_layer_vx(x, v, perm)
    assert np.all(np.diff(xs) >= 0)
    np.testing.assert_array_equal(np.sort(x[top, 0]), xs)
    np.testing.assert_array_equal(vx, np.sin(xs))


def test_inverse_gap_floor_and_order():
    pos = np.array([[3.0, 0.0], [0.0, 0.0], [-2.0, 0.0], [1.0, 0.0], [9.0, 9.0]])
    top = np.array([0, 1, 2, 3])
    centre = np.array([0.0, 2.5])
    xs, inv = fields.inverse_gap(pos, top, centre, radius=2.0, floor=0.1)
    np.testing.assert_array_equal(xs, [-2.0, 0.0, 1.0, 3.0])
    dist = np.hypot(xs, 2.5)
    expected = 1.0 / np.maximum(dist - 2.0, 0.1)
    np.testing.assert_allclose(inv, expected)
    assert inv[1] == pytest.approx(2.0)  # gap 0.5 at x = 0
    # Touching / overlapping: capped at 1 / floor.
    xs, inv = fields.inverse_gap(pos, top, np.array([0.0, 1.0]), radius=2.0, floor=0.25)
    assert inv[1] == inv[2] == pytest.approx(4.0)  # gaps −1 and √2 − 2 < 0
    assert np.all(inv <= 4.0)
    with pytest.raises(ValueError):
        fields.inverse_gap(pos, top, centre, 2.0, floor=0.0)


def test_space_time():
    xs = [np.array([0.0, 1.0, 2.0]), np.array([1.0, 3.0]), np.array([]),
          np.array([2.0, 0.5, 1.0])]  # last one unsorted: sorted with its values
    values = [np.array([0.0, 10.0, 20.0]), np.array([5.0, 7.0]), np.array([]),
              np.array([2.0, 0.5, 1.0])]
    grid = np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 4.0])
    m = fields.space_time(xs, values, grid)
    assert m.shape == (4, len(grid))
    nan = np.nan
    np.testing.assert_array_equal(m[0], [nan, 0.0, 5.0, 10.0, 20.0, nan, nan, nan])
    np.testing.assert_array_equal(m[1], [nan, nan, nan, 5.0, 6.0, 6.5, 7.0, nan])
    assert np.isnan(m[2]).all()
    np.testing.assert_array_equal(m[3], [nan, nan, 0.5, 1.0, 2.0, nan, nan, nan])
    # Exact on the frame's own points.
    x = np.sort(np.random.default_rng(9).uniform(0, 10, 50))
    y = np.cos(x)
    np.testing.assert_array_equal(fields.space_time([x], [y], x)[0], y)
    assert fields.space_time([], [], grid).shape == (0, len(grid))
    with pytest.raises(ValueError):
        fields.space_time([x], [], grid)


# ---------------------------------------------------------------- the parts, one by one

def test_neighbours_find_a_pair_that_straddles_two_cell_borders():
    """Cells are a little wider than the radius, so a pair closer than it is never two cells
    apart: here A sits a hair below a cell border and B, 1 − 2e-10 away, a hair above the next
    one for cells a hair narrower than the radius."""
    side = 1.0 - 1e-9  # what a cell narrower than the radius 1 would be
    a = side * (1.0 - 1e-10)
    x = np.array([[0.0, 0.0], [a, 0.0], [a + 1.0 - 2e-10, 0.0]])
    assert pair_set(*fields.neighbours(x, 1.0)) == pair_set(*brute_force(x, 1.0)) == {
        (0, 1), (1, 0), (1, 2), (2, 1)}


def test_neighbours_refuse_a_radius_that_is_not_positive_and_finite():
    x = np.zeros((3, 2))
    for radius in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="radius must be positive and finite"):
            fields.neighbours(x, radius)
    with pytest.raises(ValueError, match="positions must be finite"):
        fields.neighbours(np.array([[0.0, 0.0], [np.nan, 1.0]]), 1.0)


def test_neighbours_refuse_more_cells_than_the_keys_can_number():
    """nx·ny cells (the extent over the radius, and a ring) must stay below 2^62, so that a key
    and its stencil's offsets fit an int64: 2.63e9 cells a side is 6.9e18 > 2^62 = 4.6e18."""
    far = np.array([[0.0, 0.0], [2.63e9, 2.63e9]])
    with pytest.raises(ValueError, match="radius too small"):
        fields.neighbours(far, 1.0)
    near = np.array([[0.0, 0.0], [2.0e9, 2.0e9]])  # 4.0e18 < 2^62: numbered, no pair
    assert len(fields.neighbours(near, 1.0)[0]) == 0


@pytest.mark.parametrize("direction", [(1.0, 0.0), (1.0, 1.0), (1.0, -1.0), (1.0, 2.0)])
def test_a_nearly_collinear_neighbourhood_gives_nan(direction):
    """A dense line with offsets of 1e-7 across it: det(M) ~ 1e-14·tr(M)², far below the
    _SINGULAR · tr(M)² = 1e-10·tr(M)² that marks it collinear, along x, both diagonals and
    (1, 2) alike (each moment matrix entry matters: M00 ≈ M11 on the diagonals, M01 ≈ 0 along
    x, M01 ≈ −M00 on the anti-diagonal, M01 ≠ M00 along (1, 2)); 0.1 across it is a plane,
    with finite gradients."""
    d = np.array(direction) / np.hypot(*direction)
    s = np.arange(40) * 0.3
    for across, finite in ((1e-7, False), (0.1, True)):
        wobble = across * np.where(np.arange(40) % 2 == 0, 1.0, -1.0)
        x = s[:, None] * d + wobble[:, None] * np.array([-d[1], d[0]])
        g = fields.velocity_gradient(x, np.ones_like(x))
        inner = g[5:-5]
        assert (np.isfinite(inner).all() if finite else np.isnan(inner).all()), across


def test_inverse_gap_floor_defaults_to_a_tenth_off_the_origin():
    pos = np.array([[3.0, 0.5], [7.0, 0.5]])  # the ball over x = 3, the layer at y = 0.5
    xs, inv = fields.inverse_gap(pos, np.array([0, 1]), np.array([3.0, 3.0]), radius=2.0)
    assert inv[0] == pytest.approx(2.0)  # gap 0.5: above the floor
    assert inv[1] == pytest.approx(1.0 / (np.hypot(4.0, 2.5) - 2.0))
    xs, inv = fields.inverse_gap(pos, np.array([0, 1]), np.array([3.0, 1.5]), radius=2.0)
    assert inv[0] == pytest.approx(10.0)  # overlapping: 1 / 0.1


def test_neighbours_of_clouds_across_the_origin_and_taller_than_wide():
    """Cells count from the cloud's own corner, and the key's column stride from its height:
    a lattice at (−100, −50), one just below the origin (y from −5.3 to −1: cells counted
    from anywhere else would number its rows with a stride too small to keep the stencil's
    offsets apart, and find pairs twice), the same turned on its side (taller than wide) and a
    random cloud across the origin; each pair exactly once, sorted by i then j (as brute
    force)."""
    x, _ = lattice(nx=12, ny=6, seed=3)
    cloud = np.random.default_rng(3).uniform([-10.0, -10.0], [10.0, 100.0], (500, 2))
    below = x + [0.0, -1.0 - x[:, 1].max()]
    for pts in (x - [100.0, 50.0], below, x[:, ::-1] + [7.0, -30.0], cloud):
        for got, want in zip(fields.neighbours(pts, 1.6), brute_force(pts, 1.6)):
            np.testing.assert_array_equal(got, want)


def test_min_neighbours_three_by_default_and_at_least_two():
    """A triangle: each corner has two neighbours, not collinear. Three are needed by
    default (NaN); two when asked (the exact gradient of a linear field); never fewer."""
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.9]])
    v = x @ np.array([[0.5, -1.0], [2.0, 0.25]]).T  # v = A x: G = A
    assert np.isnan(fields.velocity_gradient(x, v, radius=1.5)).all()
    for asked in (2, 1):
        g = fields.velocity_gradient(x, v, radius=1.5, min_neighbours=asked)
        np.testing.assert_allclose(g, np.broadcast_to([[0.5, -1.0], [2.0, 0.25]], g.shape),
                                   atol=1e-12)


def test_the_collinearity_test_is_relative_to_the_neighbourhood_s_size():
    """A plane lattice shrunk by 1e-3 (radius too): det(M) ~ 1e-12 is small in absolute terms
    but not against tr(M)²; the gradient of a linear field stays exact."""
    x, _ = lattice(nx=8, ny=6, seed=4)
    a = np.array([[0.3, -0.7], [1.1, 0.2]])
    small = 1e-3 * x
    g = fields.velocity_gradient(small, small @ a.T, radius=1.6e-3)
    inner = np.isfinite(g).all(axis=(1, 2))
    assert inner.sum() >= len(x) - 4
    np.testing.assert_allclose(g[inner], np.broadcast_to(a, g[inner].shape), atol=1e-9)


def test_space_time_sorts_any_frame_that_steps_back():
    """A small step back (−0.5) and a frame that only steps back are sorted before the
    interpolation; a sorted frame is used as it is."""
    grid = np.array([0.5, 1.0, 1.5])
    xs = [np.array([1.0, 0.5, 2.0]), np.array([2.0, 1.0, 0.0]), np.array([0.0, 1.0, 2.0])]
    values = [np.array([10.0, 5.0, 20.0]), np.array([20.0, 10.0, 0.0]),
              np.array([0.0, 10.0, 20.0])]
    np.testing.assert_allclose(fields.space_time(xs, values, grid),
                               [[5.0, 10.0, 15.0], [5.0, 10.0, 15.0], [5.0, 10.0, 15.0]])
