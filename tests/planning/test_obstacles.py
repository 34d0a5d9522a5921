"""Obstacles, workspace and unsafe set, against shapely as the oracle."""

import numpy as np
import pytest
import shapely

from pathinvariant.planning.obstacles import (
    Box,
    CircleObstacle,
    PolygonObstacle,
    UnsafeSet,
    Workspace,
)

RNG_SEED = 20240607


def _random_points(n=4000, lo=-3.0, hi=4.0):
    rng = np.random.default_rng(RNG_SEED)
    return rng.uniform(lo, hi, size=(n, 2))


def _oracle_signed_distance(geometry, points):
    """Signed distance with shapely: + outside, - inside (distance to the boundary)."""
    pts = shapely.points(points)
    to_boundary = shapely.distance(geometry.boundary, pts)
    inside = shapely.intersects(geometry, pts)
    return np.where(inside, -to_boundary, to_boundary)


OBSTACLES = [
    Box(0.5, -1.0, 1.5, 0.75),
    CircleObstacle((1.0, 2.0), 0.8),
    PolygonObstacle([(-2.0, -2.0), (0.0, -2.5), (1.0, 0.0), (-0.5, 1.0), (-1.0, -0.5)]),
]


@pytest.mark.parametrize("obstacle", OBSTACLES, ids=lambda o: type(o).__name__)
def test_signed_distance_and_contains_match_shapely(obstacle):
    points = _random_points()
    if isinstance(obstacle, CircleObstacle):  # exact disc, not shapely's polygon
        expected = np.hypot(*(points - obstacle.center).T) - obstacle.radius
    else:
        expected = _oracle_signed_distance(obstacle.geometry(), points)
    got = obstacle.signed_distance(points)
    assert got.shape == (len(points),)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    np.testing.assert_array_equal(obstacle.contains(points), expected <= 0)
    assert (expected < 0).any() and (expected > 0).any()


def test_box_is_closed_edges_and_corners_are_inside():
    box = Box(1.0, 2.0, 0.5, 0.5)
    edge_points = np.array([[1.0, 2.0], [1.5, 2.5], [1.25, 2.0], [1.0, 2.3], [1.5, 2.1]])
    assert box.contains(edge_points).all()
    np.testing.assert_allclose(box.signed_distance(edge_points), 0.0, atol=0)
    assert not box.contains([1.0 - 1e-12, 2.2])
    assert box.contains([1.25, 2.25]) and box.signed_distance([1.25, 2.25]) == -0.25


def test_box_convention_lower_left_corner():
    box = Box(1.0, 2.0, 0.5, 0.5)
    np.testing.assert_array_equal(box.lower, [1.0, 2.0])
    np.testing.assert_array_equal(box.upper, [1.5, 2.5])
    assert box.signed_distance([0.0, 0.0]) == pytest.approx(np.hypot(1.0, 2.0))


def test_circle_and_polygon_are_closed():
    disc = CircleObstacle((0.0, 0.0), 2.0)
    assert disc.contains([2.0, 0.0]) and disc.contains([0.0, -2.0])
    triangle = PolygonObstacle([(0, 0), (1, 0), (0, 1)])
    assert triangle.contains([[0.5, 0.0], [0.5, 0.5], [0.0, 0.0]]).all()
    assert triangle.signed_distance([0.5, 0.0]) == 0.0


def test_shapes_scalar_and_batched():
    box = OBSTACLES[0]
    grid = _random_points(24).reshape(2, 3, 4, 2)
    assert box.signed_distance(grid).shape == (2, 3, 4)
    assert isinstance(box.signed_distance([0.0, 0.0]), np.floating)
    assert isinstance(box.contains([0.0, 0.0]), np.bool_)
    with pytest.raises(ValueError, match=r"points of shape \(3,\): expected shape \(\.\.\., 2\)"):
        box.contains([1.0, 2.0, 3.0])


def test_workspace_contains_and_clearance():
    ws = Workspace(x=(-1.0, 26.0), y=(-3.0, 6.0))
    points = _random_points(3000, -5.0, 30.0)
    expected = -_oracle_signed_distance(ws.geometry(), points)
    np.testing.assert_allclose(ws.clearance(points), expected, atol=1e-12)
    np.testing.assert_array_equal(ws.contains(points), expected >= 0)
    assert ws.contains([26.0, 6.0]) and ws.clearance([26.0, 6.0]) == 0.0
    assert not ws.contains([np.nan, 0.0])


def test_unsafe_set_is_union_of_obstacles_and_outside_workspace():
    ws = Workspace(x=(-2.5, 3.5), y=(-2.0, 3.0))
    unsafe = UnsafeSet(OBSTACLES, ws)
    points = _random_points(5000)
    per_obstacle = np.stack(
        [_oracle_signed_distance(o.geometry(), points) for o in OBSTACLES[::2]]
        + [np.hypot(*(points - OBSTACLES[1].center).T) - OBSTACLES[1].radius]
    )
    expected_obstacles = per_obstacle.min(axis=0)
    expected_ws = -_oracle_signed_distance(ws.geometry(), points)
    np.testing.assert_allclose(unsafe.obstacle_clearance(points), expected_obstacles, atol=1e-12)
    np.testing.assert_allclose(
        unsafe.clearance(points), np.minimum(expected_obstacles, expected_ws), atol=1e-12
    )
    # the oracle for the union: shapely's union of the obstacles, plus outside the box
    union = shapely.union_all([o.geometry() for o in OBSTACLES[::2]])
    in_union = shapely.intersects(union, shapely.points(points)) | (
        per_obstacle[-1] <= 0
    )
    expected_contains = in_union | ~shapely.intersects(ws.geometry(), shapely.points(points))
    np.testing.assert_array_equal(unsafe.contains(points), expected_contains)
    # outside every obstacle the clearance is the exact distance to the union
    outside = expected_obstacles > 0
    exact = np.minimum(
        shapely.distance(union, shapely.points(points[outside])),
        per_obstacle[-1][outside],
    )
    np.testing.assert_allclose(unsafe.obstacle_clearance(points[outside]), exact, atol=1e-12)
    assert unsafe.contains(points).any() and not unsafe.contains(points).all()


def test_unsafe_set_batched_shape_and_empty():
    unsafe = UnsafeSet(OBSTACLES, Workspace((-3, 4), (-3, 4)))
    grid = _random_points(60).reshape(3, 20, 2)
    assert unsafe.contains(grid).shape == (3, 20)
    assert unsafe.clearance(grid).shape == (3, 20)
    empty = UnsafeSet()
    assert not empty.contains([[1e9, -1e9]]).any()
    assert empty.clearance([0.0, 0.0]) == np.inf
    assert UnsafeSet(workspace=Workspace((0, 1), (0, 1))).contains([np.nan, 0.5])


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Box(0, 0, 0.0, 1), r"width = 0\.0: expected a number > 0 \[m\]"),
        (lambda: Box(0, 0, 1, -1), r"height = -1: expected a number > 0 \[m\]"),
        (lambda: Box(float("nan"), 0, 1, 1), r"x = nan: expected a finite number"),
        (lambda: Box("a", 0, 1, 1), r"x = 'a': expected a real number"),
        (lambda: CircleObstacle((0, 0), 0), r"radius = 0: expected a number > 0 \[m\]"),
        (lambda: CircleObstacle(3, 1), r"center = 3: expected a pair of numbers"),
        (lambda: PolygonObstacle([(0, 0), (1, 1)]),
         r"points has 2 distinct vertices: expected at least 3"),
        (lambda: PolygonObstacle([(0, 0), (1, 1), (2, 2)]),
         r"points = \[\[0\.0, 0\.0\], \[1\.0, 1\.0\], \[2\.0, 2\.0\]\]: expected a simple polygon"),
        (lambda: PolygonObstacle([(0, 0), (1, 1), (1, 0), (0, 1)]),
         r"points = .*: expected a simple polygon \(Self-intersection"),
        (lambda: PolygonObstacle([1, 2, 3]), r"points = \[1, 2, 3\]: expected a list of \[x, y\]"),
        (lambda: Workspace((1, 1), (0, 1)), r"x = \[1, 1\]: expected min < max"),
        (lambda: Workspace((0, 1), (2, -1)), r"y = \[2, -1\]: expected min < max"),
        (lambda: UnsafeSet([(0, 0, 1, 1)]), r"obstacles\[0\] = \(0, 0, 1, 1\): expected a Box"),
        (lambda: UnsafeSet(workspace=(0, 1)), r"workspace = \(0, 1\): expected a Workspace"),
    ],
)
def test_validation_messages(build, message):
    with pytest.raises((ValueError, TypeError), match=message):
        build()


def test_polygon_closed_ring_accepted_and_frozen():
    square = PolygonObstacle([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)])
    assert len(square.points) == 4
    with pytest.raises(AttributeError):
        square.points = ()


# -- min_along_path ------------------------------------------------------------------------


def test_min_along_path_circle_and_disc_closed_form():
    from pathinvariant.paths import Circle
    from pathinvariant.planning.obstacles import min_along_path

    path = Circle(radius=1.5, center=(0.5, -0.5))
    disc = CircleObstacle((0.5 + 3.0 * np.cos(2.0), -0.5 + 3.0 * np.sin(2.0)), 0.4)
    result = min_along_path(path, disc.signed_distance)
    assert result.distance == pytest.approx(3.0 - 1.5 - 0.4, abs=1e-12)
    assert result.lam == pytest.approx(2.0, abs=1e-6)
    np.testing.assert_allclose(result.point, path.point(2.0), atol=1e-6)


def test_min_along_path_wraps_periodic_domain():
    from pathinvariant.paths import Circle
    from pathinvariant.planning.obstacles import min_along_path

    path = Circle(radius=1.0)
    lo, hi, _ = path.domain
    disc = CircleObstacle((-2.0, 0.0), 0.5)  # nearest at the seam lam = +-pi
    result = min_along_path(path, disc.signed_distance)
    assert result.distance == pytest.approx(0.5, abs=1e-12)
    assert lo <= result.lam <= hi


def test_min_along_path_sinusoid_box_against_dense_shapely():
    from pathinvariant.paths import Sinusoid
    from pathinvariant.planning.obstacles import min_along_path

    path = Sinusoid(amplitude=1.0, wavenumber=1.0, x_range=(0.0, 25.0))
    x = np.linspace(0.0, 25.0, 400001)
    curve = shapely.LineString(np.column_stack([x, np.sin(x)]))
    for box in (Box(1, 2, 0.5, 0.5), Box(3, 2.5, 0.5, 0.5), Box(4, 1, 0.5, 0.5),
                Box(7.5, -0.5, 0.3, 0.3), Box(0.5, 0.3, 0.3, 0.3)):
        expected = shapely.distance(curve, box.geometry())
        if shapely.intersects(curve, box.geometry()):
            expected = -np.inf
        result = min_along_path(path, box.signed_distance)
        if np.isfinite(expected):
            assert result.distance == pytest.approx(expected, abs=1e-8)
        else:
            assert result.distance < 0


def test_min_along_path_workspace_edge():
    from pathinvariant.paths import Sinusoid
    from pathinvariant.planning.obstacles import min_along_path

    path = Sinusoid(amplitude=1.0, wavenumber=1.0, x_range=(0.0, 25.0))
    ws = Workspace((-1.0, 26.0), (-1.5, 6.0))
    result = min_along_path(path, ws.clearance)
    assert result.distance == pytest.approx(0.5, abs=1e-10)  # sin = -1 vs y = -1.5
    assert np.sin(result.lam) == pytest.approx(-1.0, abs=1e-10)
    with pytest.raises(ValueError, match=r"spacing = 0: expected a number > 0 \[m\]"):
        min_along_path(path, ws.clearance, spacing=0)


def test_inflated_unsafe_set_is_the_minkowski_sum_outside_obstacles():
    base = UnsafeSet((Box(0, 0, 1, 1), CircleObstacle((3, 0), 0.5)), Workspace((-2, 6), (-2, 2)))
    grown = base.inflated(0.2)
    rng = np.random.default_rng(7)
    pts = rng.uniform((-2.5, -2.5), (6.5, 2.5), size=(4000, 2))
    raw = np.asarray(base.obstacle_clearance(pts))
    np.testing.assert_allclose(np.asarray(grown.obstacle_clearance(pts)), raw - 0.2,
                               atol=1e-15)
    edge = np.asarray(base.workspace.clearance(pts))  # the workspace edge does not move
    np.testing.assert_allclose(np.asarray(grown.clearance(pts)), np.minimum(raw - 0.2, edge))
    union = shapely.union_all([o.geometry() for o in base.obstacles]).buffer(0.2, 256)
    outside_ws = ~((pts >= (-2, -2)) & (pts <= (6, 2))).all(axis=1)
    oracle = shapely.contains_xy(union, pts[:, 0], pts[:, 1]) | outside_ws
    got = np.asarray(grown.contains(pts))
    near_edge = np.abs(raw - 0.2) < 1e-3  # polygonal buffer vs exact disc
    assert np.array_equal(got[~near_edge], oracle[~near_edge])
    assert grown.inflated(0.1).margin == pytest.approx(0.3)
    with pytest.raises(ValueError, match=r"margin = -0.1: expected a distance >= 0"):
        UnsafeSet((), None, -0.1)


def test_workspace_margin_shrinks_the_safe_box():
    ws = Workspace((0, 4), (0, 2))
    unsafe = UnsafeSet((), ws).inflated(0.0, 0.25)
    assert bool(unsafe.contains(np.array([0.2, 1.0])))
    assert not bool(unsafe.contains(np.array([0.3, 1.0])))
    assert float(unsafe.clearance(np.array([2.0, 1.0]))) == pytest.approx(0.75)
    lo, hi = unsafe.workspace_bounds
    np.testing.assert_allclose(lo, [0.25, 0.25])
    np.testing.assert_allclose(hi, [3.75, 1.75])
    with pytest.raises(ValueError, match="workspace_margin = 1.5: leaves no room"):
        UnsafeSet((), ws, 0.0, 1.5)


@pytest.mark.parametrize("margin", [0.0, 0.15])
def test_contains_and_clearance_equal_the_two_queries(margin):
    """One obstacle query for both: the same arrays as contains() and clearance(),
    on the obstacles' and the workspace's edges, inside, outside and at NaN."""
    world = UnsafeSet((Box(0.0, 0.0, 1.0, 1.0), CircleObstacle((3.0, 1.0), 0.5)),
                      Workspace(x=(-2.0, 5.0), y=(-2.0, 3.0))).inflated(margin)
    rng = np.random.default_rng(3)
    points = np.vstack([rng.uniform(-3.0, 6.0, (500, 2)),
                        [[1.0, 0.5], [1.15, 0.5], [3.5, 1.0], [5.0, 0.0], [-2.0, 3.0],
                         [np.nan, 0.0]]])
    inside, clearance = world.contains_and_clearance(points)
    np.testing.assert_array_equal(inside, world.contains(points))
    np.testing.assert_array_equal(clearance, world.clearance(points))
    assert inside.any() and not inside.all()
