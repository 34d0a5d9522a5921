"""X_f: membership against closed forms on a circle, the fast tests against the exact one."""

import math

import numpy as np
import pytest

from pathinvariant.paths import Circle, Sinusoid
from pathinvariant.planning.target_set import TargetSet, wrap_angle


@pytest.fixture
def circle_target():
    return TargetSet(Circle(1.5), distance=0.05, heading=0.2, max_steer=0.6)


def test_circle_errors_closed_form(circle_target):
    # at angle phi and radius r: distance |r - 1.5|, travel direction phi + pi/2
    rng = np.random.default_rng(0)
    phi = rng.uniform(-math.pi, math.pi, 200)
    r = rng.uniform(1.0, 2.0, 200)
    heading = rng.uniform(-math.pi, math.pi, 200)
    states = np.column_stack([r * np.cos(phi), r * np.sin(phi), heading, np.zeros(200)])
    distance, error = circle_target.errors(states)
    np.testing.assert_allclose(distance, np.abs(r - 1.5), atol=1e-12)
    np.testing.assert_allclose(error, np.abs(wrap_angle(heading - phi - math.pi / 2)), atol=1e-9)


def test_contains_bounds_are_closed_and_heading_wraps(circle_target):
    on = [1.5, 0.0, math.pi / 2, 0.0]
    assert circle_target.contains(on)
    exact_bound = TargetSet(Circle(1.0), distance=0.5, heading=0.2, max_steer=0.6)
    assert exact_bound.contains([1.5, 0.0, math.pi / 2, 0.0])  # on the bound: closed
    assert not circle_target.contains([1.56, 0.0, math.pi / 2, 0.0])
    assert circle_target.contains([1.5, 0.0, math.pi / 2 + 0.2 - 1e-12, 0.0])
    assert not circle_target.contains([1.5, 0.0, math.pi / 2 + 0.21, 0.0])
    assert circle_target.contains([1.5, 0.0, math.pi / 2 + 2 * math.pi, 0.0])  # wrapped
    assert not circle_target.contains([1.5, 0.0, -math.pi / 2, 0.0])  # against travel
    assert not circle_target.contains([1.5, 0.0, math.pi / 2, 0.61])  # steering limit
    assert circle_target.contains(on, margin=0.01)  # margin shrinks; the centre stays in
    assert not circle_target.contains([1.545, 0.0, math.pi / 2, 0.0], margin=0.01)


@pytest.mark.parametrize("path", [Circle(1.5), Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))])
def test_fast_tests_agree_with_exact(path):
    target = TargetSet(path, distance=0.05, heading=0.2, max_steer=0.6)
    rng = np.random.default_rng(1)
    dom = path.domain
    lam = rng.uniform(dom.lam_min, dom.lam_max, 4000)
    normal = np.asarray(path.normal(lam))
    tangent = np.asarray(path.tangent(lam))
    offset = rng.uniform(-0.08, 0.08, 4000)
    points = np.asarray(path.point(lam)) + offset[:, None] * normal
    heading = np.arctan2(tangent[:, 1], tangent[:, 0]) + rng.uniform(-0.3, 0.3, 4000)
    states = np.column_stack([points, heading, rng.uniform(-0.6, 0.6, 4000)])
    exact = target.contains(states)
    assert 0.2 < exact.mean() < 0.8  # the sample straddles the boundary
    # the raster never rules out a state of X_f
    assert np.all(target.maybe_contains(states)[exact])
    # the polyline test agrees except within a hair of the boundary
    approx = target.contains_approx(states)
    d, e = target.errors(states)
    near_boundary = (np.abs(d - 0.05) < 1e-4) | (np.abs(e - 0.2) < 1e-4)
    assert np.all((approx == exact) | near_boundary)
    far = np.column_stack([points + 0.3 * normal, heading, np.zeros(4000)])
    assert not target.maybe_contains(far).any()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"distance": 0.0}, r"target_distance = 0\.0: expected a finite number > 0 \[m\]"),
        ({"distance": "a"}, r"target_distance = 'a': expected a real number"),
        ({"heading": 4.0}, r"target_heading = 4\.0: expected an angle in \(0, pi\)"),
        ({"heading": -1.0}, r"target_heading = -1\.0: expected a finite number > 0"),
        ({"max_steer": 0.0}, r"max_steer = 0\.0: expected a finite number > 0"),
    ],
)
def test_bad_parameters(kwargs, match):
    args = {"distance": 0.05, "heading": 0.2, "max_steer": 0.6, **kwargs}
    with pytest.raises((ValueError, TypeError), match=match):
        TargetSet(Circle(1.0), **args)


def test_polyline_errors_are_the_projection_on_the_nearest_segments():
    """Oracle: the distance to the polyline is the least over all its segments (for
    points near a path that does not come back near itself), and the foot's angle and
    lam interpolate those of the segment's ends."""
    path = Sinusoid(1.0, 0.5, 0.0, 6.0)
    poly = TargetSet(path, distance=0.05, heading=0.2, max_steer=0.6).polyline
    rng = np.random.default_rng(11)
    i = rng.integers(0, len(poly.points), 400)
    points = poly.points[i] + rng.normal(0.0, 0.02, (400, 2))
    points[:2] = poly.points[[0, -1]] + [[-0.01, 0.0], [0.01, 0.0]]  # beyond both ends
    headings = rng.uniform(-math.pi, math.pi, 400)
    d, err, lam = poly.errors(points, headings)
    a, b = poly.points[:-1], poly.points[1:]
    seg = b - a
    u = np.clip(np.einsum("kj,ikj->ik", seg, points[:, None, :] - a) / np.einsum(
        "kj,kj->k", seg, seg), 0.0, 1.0)
    gap = np.hypot(*np.moveaxis(points[:, None, :] - (a + u[..., None] * seg), -1, 0))
    best = np.argmin(gap, axis=1)
    rows = np.arange(400)
    np.testing.assert_allclose(d, gap[rows, best], atol=1e-12)
    ub = u[rows, best]
    np.testing.assert_allclose(lam, poly.lam[best] + ub * (poly.lam[best + 1] - poly.lam[best]),
                               atol=1e-9)
    angle = poly.angles[best] + ub * (poly.angles[best + 1] - poly.angles[best])
    np.testing.assert_allclose(err, np.abs(wrap_angle(headings - angle)), atol=1e-9)
