"""Global projection (one point and batched) against a dense-sampling oracle."""

import math

import numpy as np
import pytest

from pathinvariant.paths import Ellipse, Polynomial, Sinusoid
from pathinvariant.paths.projection import SampleIndex

NAMES = ["circle", "sinusoid-paper", "sinusoid", "polynomial", "ellipse",
         "expression-implicit", "expression-open", "spline-open", "spline-closed"]


def _test_points(path, rng, count):
    """Points near the path (within 0.05 / K_max) and far from it (up to 3 m)."""
    lam = rng.uniform(*path.domain[:2], count)
    base = path.point(lam)
    near = base[: count // 2] + rng.normal(scale=0.05 / path.max_curvature,
                                           size=(count // 2, 2))
    far = base[count // 2:] + rng.uniform(-3.0, 3.0, size=(count - count // 2, 2))
    return np.vstack([near, far])


def _oracle(path, pts, dense=200001):
    """Distances from pts to dense samples of the curve: (sorted rows, grid)."""
    grid = np.linspace(*path.domain[:2], dense)
    curve = path.point(grid)
    d = np.hypot(pts[:, None, 0] - curve[None, :, 0], pts[:, None, 1] - curve[None, :, 1])
    return d, grid


@pytest.mark.parametrize("name", NAMES)
def test_projection_is_the_global_nearest_point(all_paths, name):
    path = all_paths[name]
    rng = np.random.default_rng(11)
    pts = _test_points(path, rng, 60)
    d, grid = _oracle(path, pts)
    foot = path.foot(pts)
    best = np.min(d, axis=1)
    # never farther than the dense oracle (up to its own resolution), the foot lies on
    # the curve at that distance, and its lam is the oracle's where the nearest point is
    # unambiguous
    resolution = (grid[1] - grid[0]) * np.max(path.speed(grid[::100]))
    assert np.all(foot.distance <= best + 1e-9)
    assert np.all(foot.distance >= best - resolution)
    np.testing.assert_allclose(path.point(foot.lam), foot.point, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(pts - foot.point).T), foot.distance, atol=1e-14)
    lam_oracle = grid[np.argmin(d, axis=1)]
    gap = np.abs(foot.lam - lam_oracle)
    if path.domain.periodic:
        gap = np.minimum(gap, path.domain.span - gap)
    ambiguous = np.array([np.min(row[np.abs(grid - g) > 0.3]) - b < 1e-3
                          for row, g, b in zip(d, lam_oracle, best, strict=True)])
    assert np.sum(~ambiguous) >= 40
    assert np.max(gap[~ambiguous]) < 1e-3
    # first-order condition at interior feet: (sigma - y) . sigma' = 0
    d1 = path.point(foot.lam, 1)
    residual = np.einsum("ij,ij->i", foot.point - pts, d1) / np.hypot(*d1.T)
    lo, hi = path.domain[:2]
    interior = path.domain.periodic | ((foot.lam > lo + 1e-9) & (foot.lam < hi - 1e-9))
    assert np.max(np.abs(residual[interior])) < 1e-10
    np.testing.assert_allclose(foot.tangent, path.tangent(foot.lam), atol=1e-12)



@pytest.mark.parametrize("name", NAMES)
def test_a_distance_near_zero_is_exact_to_rounding(all_paths, name):
    # y = sigma(lam) + d n at interior lam, d down to 1e-12 m: the oracle is the normal
    # offset of the y that floats represent, |(y - sigma(lam)) x t|. The projection
    # stops within ~1e-12 (1 + |t|) of the foot; |y - foot| would carry that error to
    # first order (up to 1e-11 m), the normal component carries it to second order.
    path = all_paths[name]
    lo, hi = path.domain[:2]
    lam = np.random.default_rng(3).uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo), 40)
    base, tangent = path.point(lam), path.tangent(lam)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    for d in (1e-12, 1e-9, 1e-6):
        pts = base + d * normal
        w = pts - base
        exact = np.abs(w[:, 0] * tangent[:, 1] - w[:, 1] * tangent[:, 0])
        scale = 1e-15 * (1.0 + np.max(np.abs(base)))
        np.testing.assert_allclose(path.foot(pts).distance, exact, rtol=0, atol=4 * scale)
        one = np.array([path.distance(y) for y in pts])
        np.testing.assert_allclose(one, exact, rtol=0, atol=4 * scale)


def test_beyond_the_end_of_an_open_path_the_distance_is_to_the_end_point():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    # a point on the outward tangent ray 0.5 m past the end: the end point is nearest,
    # and y - end is not normal to the curve there
    end, tangent = path.point(25.0), path.tangent(25.0)
    y = end + 0.5 * tangent
    assert path.distance(y) == pytest.approx(0.5, abs=1e-15)
    assert path.foot(np.array([y, y])).distance == pytest.approx([0.5, 0.5], abs=1e-15)

@pytest.mark.parametrize("name", NAMES)
def test_one_point_and_batched_agree(all_paths, name):
    path = all_paths[name]
    pts = _test_points(path, np.random.default_rng(5), 40)
    batch = path.foot(pts)
    for i, y in enumerate(pts):
        one = path.foot(y)
        assert isinstance(one.lam, float) and isinstance(one.distance, float)
        assert one.point.shape == (2,) and one.tangent.shape == (2,)
        gap = abs(one.lam - batch.lam[i])
        if path.domain.periodic:
            gap = min(gap, path.domain.span - gap)
        assert gap <= 1e-12 * (1 + abs(one.lam))
        assert one.distance == pytest.approx(batch.distance[i], abs=1e-12)
        assert path.project(y) == one.lam and path.distance(y) == one.distance
        np.testing.assert_allclose(path.nearest_point(y), one.point, atol=0)


def test_competing_local_minima_pick_the_global_one():
    # inside a parabola y2 = y1^2 above its focus, two symmetric local minima of the
    # distance compete; just off the axis the nearer side must win, for one point
    # (windowed scan) and batched (block pruning) alike
    parabola = Polynomial([0.0, 0.0, 1.0], x_range=(-2.0, 2.0))
    for dx, side in ((0.01, 1.0), (-0.01, -1.0)):
        y = np.array([dx, 1.5])
        expected = side * math.sqrt(1.5 - 0.5)  # feet at y1 = +-sqrt(y2 - 1/2)
        assert parabola.project(y) == pytest.approx(expected, abs=0.05)
        assert parabola.project(y[None])[0] == pytest.approx(expected, abs=0.05)
    ellipse = Ellipse(3.0, 1.0, rotation=0.3)
    # near the centre the nearest points are the minor-axis vertices, not the major ones
    rot = np.array([[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]])
    pts = np.array([rot @ np.array([x, offset]) for x in (0.0, 0.4, -0.4)
                    for offset in (0.02, -0.02)])
    d, grid = _oracle(ellipse, pts)
    for y, row in zip(pts, d, strict=True):
        lam = ellipse.project(y)
        assert math.sin(lam) * (rot.T @ y)[1] > 0  # the minor-axis side of y
        assert np.min(row) - 1e-8 <= ellipse.distance(y) <= np.min(row) + 1e-12
        assert lam == pytest.approx(grid[np.argmin(row)], abs=1e-3)
    # far above a sinusoid, several crests are nearly equally near; the oracle decides
    sinusoid = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    pts = np.array([[x, 6.0] for x in np.linspace(2.0, 23.0, 15)])
    d, grid = _oracle(sinusoid, pts, 250001)
    best = np.min(d, axis=1)  # within 1e-8 m above the true minimum (grid 1e-4)
    batched = sinusoid.distance(pts)
    assert np.all((batched <= best + 1e-12) & (batched >= best - 1e-8))
    for y, dist in zip(pts, batched, strict=True):
        assert sinusoid.distance(y) == pytest.approx(dist, abs=1e-12)


def test_sample_index_finds_the_exact_nearest_sample():
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, 9.0, 1000)
    samples = np.stack([t, np.sin(3 * t) + 0.3 * np.cos(7 * t)], axis=-1)
    index = SampleIndex(samples)
    pts = rng.uniform((-2.0, -3.0), (11.0, 3.0), (500, 2))
    d = np.hypot(pts[:, None, 0] - samples[None, :, 0], pts[:, None, 1] - samples[None, :, 1])
    got = index.nearest(pts)
    np.testing.assert_array_equal(d[np.arange(500), got], np.min(d, axis=1))
    for y, row in zip(pts[:50], d[:50], strict=True):
        k, dist = index.nearest_one(*y)
        assert row[k] == np.min(row) and dist == pytest.approx(row[k], rel=1e-15)


def test_graph_search_window_contains_the_nearest_sample():
    # the one-point scan looks only at |lam - y1| <= r + margin; it must agree with a
    # scan of every sample, near and far, inside and outside x_range
    path = Sinusoid(0.7, 1.3, phase=0.2, offset=0.1, x_range=(-2.0, 6.0))
    rng = np.random.default_rng(8)
    grid, samples = path._samples
    for y in rng.uniform((-5.0, -4.0), (9.0, 4.0), (200, 2)):
        full = np.min(np.hypot(*(samples - y).T))
        near = path.distance(y)
        assert near <= full + 1e-12
        lo, hi = path._search_window(y[0], y[1], 0.0)
        assert lo <= path.project(y) <= hi
