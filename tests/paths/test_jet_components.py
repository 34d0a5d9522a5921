"""Path.jet_components and Path.components: the float forms equal the array forms."""

import math

import numpy as np
import pytest

from pathinvariant.paths import Circle, Polynomial, Sinusoid
from pathinvariant.paths.base import JET_COMPONENTS, jet_components_of, jet_from_components

NAMES = ["circle", "sinusoid-paper", "sinusoid", "polynomial", "ellipse",
         "expression-implicit", "expression-open", "spline-open", "spline-closed"]


def _near_points(path, n=7, seed=1):
    rng = np.random.default_rng(seed)
    lo, hi, periodic = path.domain
    margin = 0.0 if periodic else 0.1 * (hi - lo)
    lam = rng.uniform(lo + margin, hi - margin, n)
    reach = 0.2 / max(path.max_curvature, 1e-3)
    return path.point(lam) + rng.uniform(-reach, reach, (n, 1)) * path.normal(lam)


def _entries(jet):
    """The ten entries, read off the full tensors by index (not by jet_components_of)."""
    g, h, t = jet.gradient, jet.hessian, jet.third
    return [jet.value, g[..., 0], g[..., 1], h[..., 0, 0], h[..., 0, 1], h[..., 1, 1],
            t[..., 0, 0, 0], t[..., 0, 0, 1], t[..., 0, 1, 1], t[..., 1, 1, 1]]


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_float_components_equal_the_array_jets(all_paths, name, reverse):
    path = all_paths[name].reversed() if reverse else all_paths[name]
    pts = _near_points(path)
    s_jet, pi_jet = path.jets(pts)
    for j, (y1, y2) in enumerate(pts.tolist()):
        s_one, pi_one = path.jet_components(y1, y2)
        for got, jet in ((s_one, s_jet), (pi_one, pi_jet)):
            assert len(got) == len(JET_COMPONENTS) == 10
            assert all(type(v) is float for v in got)
            want = [float(e[j]) for e in _entries(jet)]
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * max(map(abs, want)))
    s_arr, pi_arr = path.jet_components(pts[:, 0], pts[:, 1])
    for got, jet in ((s_arr, s_jet), (pi_arr, pi_jet)):
        for entry, want in zip(got, _entries(jet), strict=True):
            np.testing.assert_allclose(np.broadcast_to(entry, want.shape), want, rtol=1e-13,
                                       atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_components_floats_equal_derivatives(all_paths, name):
    path = all_paths[name]
    lam = np.linspace(path.domain.lam_min, path.domain.lam_max, 5)[1:-1]
    d = path.derivatives(lam, 4)
    batch = path.components(lam, 4)
    for k in range(5):
        np.testing.assert_allclose(np.stack(batch[k], axis=-1), d[k], rtol=1e-13, atol=1e-13)
    for j, value in enumerate(lam.tolist()):
        one = path.components(value, 3)
        assert len(one) == 4
        for k in range(4):
            assert all(type(v) is float for v in one[k])
            np.testing.assert_allclose(one[k], d[k][j], rtol=1e-13, atol=1e-13)


def test_circle_components_are_the_closed_forms():
    c = Circle(2.0, center=(0.5, -1.0))
    y1, y2 = 0.5 + 1.2, -1.0 + 0.9  # offset d = (1.2, 0.9), |d|^2 = 2.25
    s, p = c.jet_components(y1, y2)
    r2 = 2.25
    assert s == pytest.approx((r2 - 4.0, 2.4, 1.8, 2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0),
                              abs=1e-15)
    assert p[:3] == pytest.approx((math.atan2(0.9, 1.2), -0.9 / r2, 1.2 / r2), rel=1e-15)
    assert p[3] == pytest.approx(2 * 1.2 * 0.9 / r2**2, rel=1e-14)  # d2/dy1^2 atan2


def test_graph_components_are_the_closed_forms():
    sin = Sinusoid(0.5, 2.0, phase=0.3, offset=0.1, x_range=(-1.0, 3.0))
    s, p = sin.jet_components(0.7, 0.4)
    th = 2.0 * 0.7 + 0.3
    assert s == pytest.approx((0.4 - 0.1 - 0.5 * math.sin(th), -1.0 * math.cos(th), 1.0,
                               2.0 * math.sin(th), 0.0, 0.0, 4.0 * math.cos(th), 0.0, 0.0, 0.0),
                              rel=1e-14, abs=1e-15)
    assert p == (0.7, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    poly = Polynomial([1.0, 2.0, 3.0, 4.0], x_range=(-1.0, 1.0))
    s, _ = poly.jet_components(0.5, 0.0)
    assert s[:2] == pytest.approx((-(1 + 1 + 0.75 + 0.5), -(2 + 3 + 3)), rel=1e-15)
    assert (s[3], s[6]) == pytest.approx((-(6 + 12), -24.0), rel=1e-15)


def test_components_round_trip_through_jets():
    pts = np.array([[1.0, 0.3], [-0.4, 1.1]])
    s_jet, pi_jet = Circle(1.5).jets(pts)
    for jet in (s_jet, pi_jet):
        back = jet_from_components(jet_components_of(jet))
        for a, b in zip(back, jet, strict=True):
            np.testing.assert_array_equal(a, b)
        one = jet_from_components(jet_components_of(Circle(1.5).pi_jet(pts[0])))
        assert type(one.value) is float and one.hessian.shape == (2, 2)


def test_circle_centre_gives_nan_components_not_an_error():
    _, p = Circle(1.0).jet_components(0.0, 0.0)
    assert all(math.isnan(v) for v in p[1:])
    _, p = Circle(1.0).jet_components(np.zeros(2), np.array([0.0, 1.0]))
    assert np.isnan(p[1][0]) and p[1][1] == -1.0  # d atan2 / dy1 = -y2 / |y|^2


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_s_components_equal_the_s_jet(all_paths, name, reverse):
    """Path.s_components (the ellipse's closed form, the others' default) is s's jet."""
    path = all_paths[name].reversed() if reverse else all_paths[name]
    pts = _near_points(path, seed=2)
    s_jet = path.s_jet(pts)
    for j, (y1, y2) in enumerate(pts.tolist()):
        got = path.s_components(y1, y2)
        want = [float(e[j]) for e in _entries(s_jet)]
        assert len(got) == 10 and all(type(v) is float for v in got)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * max(map(abs, want)))


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_s_components_of_many_points_are_those_of_each(all_paths, name, reverse):
    """Arrays (the batched sampled controller's) give each point's s_components."""
    path = all_paths[name].reversed() if reverse else all_paths[name]
    pts = _near_points(path, seed=3)
    many = path.s_components(pts[:, 0], pts[:, 1])
    for j, (y1, y2) in enumerate(pts.tolist()):
        one = path.s_components(y1, y2)
        np.testing.assert_allclose([np.broadcast_to(e, len(pts))[j] for e in many], one,
                                   rtol=1e-13, atol=1e-13 * max(map(abs, one)))
