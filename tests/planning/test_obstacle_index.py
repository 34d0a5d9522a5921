"""ObstacleIndex and UnsafeSet over many obstacles: the same numbers as evaluating every
obstacle (the brute-force oracle), wherever the point is."""

import numpy as np
import pytest
import shapely

from pathinvariant.planning.obstacle_index import ObstacleIndex, box_signed_distance
from pathinvariant.planning.obstacles import Box, CircleObstacle, PolygonObstacle, UnsafeSet


def _world(n, seed=3):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(0, 20, (n, 2))
    hi = lo + rng.uniform(0.05, 1.0, (n, 2))
    centres = rng.uniform(0, 20, (n // 3 + 1, 2))
    radii = rng.uniform(0.05, 0.5, n // 3 + 1)
    polygons = []
    for _ in range(6):
        p = shapely.Polygon(rng.uniform(0, 1, (3, 2)) * 0.8 + rng.uniform(0, 20, 2))
        if p.is_valid and p.area > 1e-3:
            polygons.append(p)
    return lo, hi, centres, radii, polygons


def _brute(points, lo, hi, centres, radii, polygons):
    out = box_signed_distance(points[:, None, :], lo, hi).min(axis=1)
    d = points[:, None, :] - centres
    out = np.minimum(out, (np.hypot(d[..., 0], d[..., 1]) - radii).min(axis=1))
    inside = ((points[:, None, :] >= lo) & (points[:, None, :] <= hi)).all(-1).any(-1)
    inside |= (np.hypot(d[..., 0], d[..., 1]) <= radii).any(-1)
    pts = shapely.points(points)
    for polygon in polygons:
        to_ring = shapely.distance(polygon.exterior, pts)
        within = shapely.intersects(polygon, pts)
        out = np.minimum(out, np.where(within, -to_ring, to_ring))
        inside |= within
    return out, inside


@pytest.mark.parametrize("n", [3, 40, 400, 1500])
@pytest.mark.parametrize("brute_force_below", [0, 8])
def test_index_matches_every_obstacle_evaluated(n, brute_force_below):
    lo, hi, centres, radii, polygons = _world(n)
    index = ObstacleIndex(lo, hi, centres, radii, polygons, brute_force_below=brute_force_below)
    rng = np.random.default_rng(n)
    # inside the grid, far outside it (tree queries), and exactly on box edges and corners
    points = np.vstack([rng.uniform(-5, 25, (3000, 2)), rng.uniform(-200, 200, (50, 2)),
                        lo[:20], hi[:20], np.column_stack([lo[:20, 0], hi[:20, 1]])])
    expected, inside = _brute(points, lo, hi, centres, radii, polygons)
    np.testing.assert_allclose(index.signed_distance(points), expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(index.contains(points), inside)
    assert index.contains(lo[:20]).all() and index.contains(hi[:20]).all()  # closed sets


def test_index_shapes_nan_and_empty():
    lo, hi, centres, radii, polygons = _world(50)
    index = ObstacleIndex(lo, hi, centres, radii, polygons)
    grid = np.zeros((3, 4, 2))
    assert index.signed_distance(grid).shape == (3, 4)
    out = index.signed_distance(np.array([[np.nan, 1.0], [1.0, 1.0]]))
    assert np.isnan(out[0]) and np.isfinite(out[1])
    assert not index.contains(np.array([[np.nan, 1.0]]))[0]
    empty = ObstacleIndex(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    assert np.isinf(empty.signed_distance(np.ones((5, 2)))).all()
    assert not empty.contains(np.ones((5, 2))).any()


def test_index_memory_is_bounded_by_the_grid():
    lo, hi, centres, radii, polygons = _world(2000)
    index = ObstacleIndex(lo, hi, centres, radii, polygons, cell=0.01, max_cells=4096)
    nx, ny = index._shape
    assert nx * ny <= 4096
    # a few candidates per cell, far below cells x obstacles
    assert index.candidate_count < 40 * nx * ny < index.size * nx * ny


def test_cell_must_be_positive():
    with pytest.raises(ValueError, match=r"cell = 0: expected a size > 0 \[m\]"):
        ObstacleIndex(np.zeros((1, 2)), np.ones((1, 2)), np.zeros((0, 2)), np.zeros(0), cell=0)


def test_unsafe_set_with_thousands_of_obstacles_is_exact():
    lo, hi, centres, radii, polygons = _world(3000, seed=9)
    obstacles = ([Box(*a, *(b - a)) for a, b in zip(lo, hi, strict=True)]
                 + [CircleObstacle(c, r) for c, r in zip(centres, radii, strict=True)]
                 + [PolygonObstacle(list(p.exterior.coords)) for p in polygons])
    unsafe = UnsafeSet(tuple(obstacles), margin=0.05)
    points = np.random.default_rng(0).uniform(-1, 21, (5000, 2))
    expected, _ = _brute(points, lo, hi, centres, radii, polygons)
    np.testing.assert_allclose(unsafe.obstacle_clearance(points), expected - 0.05, atol=1e-12)
    np.testing.assert_array_equal(unsafe.contains(points), expected - 0.05 <= 0)
