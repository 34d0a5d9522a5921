"""Shapes, global projection, reversal semantics, spline smoothness, light imports."""

import math
import subprocess
import sys

import numpy as np
import pytest

from pathinvariant.paths import Circle, Ellipse, Sinusoid, Spline


@pytest.mark.parametrize("name", ["circle", "sinusoid", "ellipse", "spline-open",
                                  "expression-open"])
def test_shapes_scalar_and_arrays(all_paths, name):
    path = all_paths[name]
    lam = np.linspace(*path.domain[:2], 12).reshape(3, 4) * 0.9
    assert path.derivatives(lam).shape == (5, 3, 4, 2)
    assert path.derivatives(0.1, order=2).shape == (3, 2)
    assert path.point(lam, 1).shape == (3, 4, 2)
    assert path.curvature(lam).shape == (3, 4)
    y = path.point(lam) + 0.05
    s_jet, pi_jet = path.jets(y)
    assert (s_jet.value.shape, s_jet.gradient.shape, s_jet.hessian.shape, s_jet.third.shape) == (
        (3, 4), (3, 4, 2), (3, 4, 2, 2), (3, 4, 2, 2, 2))
    assert pi_jet.third.shape == (3, 4, 2, 2, 2)
    assert path.project(y).shape == (3, 4) and path.distance(y).shape == (3, 4)
    one = y[1, 2]
    s1, p1 = path.jets(list(one))  # a plain list is a point too
    assert isinstance(s1.value, float) and isinstance(p1.value, float)
    assert isinstance(path.project(one), float) and isinstance(path.distance(one), float)
    np.testing.assert_allclose(p1.hessian, pi_jet.hessian[1, 2], rtol=1e-13, atol=1e-15)


def test_projection_is_global_when_local_minima_compete():
    ellipse = Ellipse(2.0, 1.0)
    # from just above the centre the nearest point is the top vertex (lam = pi/2),
    # while the side vertices (lam = 0, pi) are local minima of the distance too
    assert ellipse.project(np.array([0.0, 0.05])) == pytest.approx(math.pi / 2, abs=1e-12)
    assert ellipse.project(np.array([0.0, -0.05])) == pytest.approx(-math.pi / 2, abs=1e-12)
    sinusoid = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    rng = np.random.default_rng(4)
    pts = rng.uniform((-1.0, -3.0), (26.0, 4.0), (150, 2))
    grid = np.linspace(0.0, 25.0, 50001)
    curve = sinusoid.point(grid)
    d2 = np.sum((pts[:, None, :] - curve[None]) ** 2, axis=-1)
    order = np.sort(d2, axis=1)
    best = grid[np.argmin(d2, axis=1)]
    lam = sinusoid.project(pts)
    dist = sinusoid.distance(pts)
    # the distance never exceeds the dense oracle; the lam agrees wherever the nearest
    # point is unambiguous (second basin clearly farther)
    assert np.all(dist <= np.sqrt(order[:, 0]) + 1e-12)
    second = np.array([np.min(row[np.abs(grid - b) > 0.5]) for row, b in zip(d2, best,
                                                                             strict=True)])
    clear = second - order[:, 0] > 1e-3
    assert clear.sum() > 100
    np.testing.assert_allclose(lam[clear], best[clear], atol=1e-3)


def test_graph_pi_is_y1_not_the_projection():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    y = np.array([2.0, 3.0])
    assert path.pi(y) == 2.0
    assert path.project(y) != pytest.approx(2.0)  # the nearest point is elsewhere
    assert path.s(y) == pytest.approx(3.0 - math.sin(2.0))


def test_reversed_semantics():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    rev = path.reversed()
    assert rev.domain == (-25.0, -0.0, False)
    y = np.array([[2.0, 0.3], [7.0, -0.4]])
    np.testing.assert_allclose(rev.pi(y), -y[:, 0])
    np.testing.assert_allclose(rev.s(y), path.s(y))
    np.testing.assert_allclose(rev.pi_jet(y).gradient, -path.pi_jet(y).gradient)
    np.testing.assert_allclose(rev.curvature(-3.0), -path.curvature(3.0))
    np.testing.assert_allclose(rev.point(-3.0, 1), -path.point(3.0, 1))
    np.testing.assert_allclose(rev.point(-3.0, 2), path.point(3.0, 2))
    assert rev.reversed() is path
    assert rev.length == pytest.approx(path.length)
    circle_rev = Circle(1.0).reversed()
    # travelling clockwise: from (1, 0) the path heads towards -y
    np.testing.assert_allclose(circle_rev.tangent(0.0), [0.0, -1.0], atol=1e-15)
    assert circle_rev.pi(np.array([0.0, -1.0])) == pytest.approx(math.pi / 2)


def test_spline_interpolates_at_arc_length_and_is_c4():
    waypoints = np.array([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)], dtype=float)
    path = Spline(waypoints)
    np.testing.assert_allclose(path.point(path.waypoint_lam), waypoints, atol=1e-12)
    lam = np.linspace(-0.3, path.domain.lam_max + 0.3, 2001)
    np.testing.assert_allclose(path.speed(lam), 1.0, atol=1e-12)
    assert path.length == pytest.approx(path.domain.lam_max, rel=1e-10)
    # continuity of sigma'''' across an interior waypoint
    knot = path.waypoint_lam[2]
    eps = 1e-7
    left, right = path.derivatives(knot - eps)[4], path.derivatives(knot + eps)[4]
    assert np.max(np.abs(left - right)) < 1e-4 * (1 + np.max(np.abs(left)))


def test_closed_spline_is_periodic_to_fourth_order():
    path = Spline([(1, 0), (0, 1), (-1, 0), (0, -1.2), (1, 0)], closed=True)  # closing point
    assert path.domain.periodic and len(path.waypoints) == 4
    ends = path.derivatives(np.array([0.0, path.domain.lam_max]))
    np.testing.assert_allclose(ends[:, 0], ends[:, 1], atol=1e-9)


def test_import_does_not_load_sympy_or_scipy():
    code = ("import sys, pathinvariant.paths as p; p.Circle(1.0).jets((1.0, 0.5)); "
            "print('sympy' in sys.modules, 'scipy' in sys.modules, 'shapely' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["False", "False", "False"]
