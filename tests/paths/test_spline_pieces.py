"""The spline's piecewise-polynomial evaluation against scipy's BSpline, its arc length
against adaptive quadrature, and |sigma'| = 1."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline

from pathinvariant.paths import Spline

WAYPOINTS = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0), (4.0, 0.0)]
LOOP = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.2)]


def _bspline(waypoints, closed):
    """scipy's quintic interpolant with the spline's knots and end conditions."""
    pts = np.asarray(waypoints, dtype=float)
    ring = np.vstack([pts, pts[:1]]) if closed else pts
    knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(ring, axis=0).T))])
    if closed:
        return make_interp_spline(knots, ring, k=5, bc_type="periodic"), knots
    natural = [(3, np.zeros(2)), (4, np.zeros(2))]
    return make_interp_spline(knots, pts, k=5, bc_type=(natural, natural)), knots


@pytest.mark.parametrize("closed", [False, True])
def test_pieces_equal_scipy_bspline_to_fifth_order(closed):
    waypoints = LOOP if closed else WAYPOINTS
    path = Spline(waypoints, closed=closed)
    oracle, knots = _bspline(waypoints, closed)
    rng = np.random.default_rng(0)
    span = knots[-1]
    # inside, on the knots, and (open) beyond the ends, where both continue the end pieces
    t = np.concatenate([rng.uniform(0.0, span, 200), knots,
                        [-0.3, span + 0.3] if not closed else [-0.3 * span, 1.7 * span]])
    batch = path._curve_components(t, 5, False)
    for k in range(6):
        want = oracle(t, nu=k)
        scale = 1.0 + np.max(np.abs(want))
        np.testing.assert_allclose(np.stack(batch[k], axis=-1), want, rtol=0,
                                   atol=1e-12 * scale)
        for j in range(0, len(t), 17):
            one = path._curve_components(float(t[j]), 5, True)[k]
            assert all(type(v) is float for v in one)
            np.testing.assert_allclose(one, want[j], rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("closed", [False, True])
def test_arc_length_equals_adaptive_quadrature(closed):
    waypoints = LOOP if closed else WAYPOINTS
    path = Spline(waypoints, closed=closed)
    oracle, knots = _bspline(waypoints, closed)

    def speed(u):
        d = oracle(u, nu=1)
        return float(np.hypot(d[0], d[1]))

    def arc(t):
        return quad(speed, 0.0, t, epsabs=1e-13, epsrel=1e-13, limit=200,
                    points=knots[(knots > 0) & (knots < t)])[0]

    for t in np.linspace(0.0, knots[-1], 23)[1:-1]:  # (t = end wraps to 0 when closed)
        want = arc(t)
        assert path._arc_at(float(t)) == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert float(path._arc_at(np.array([t]))[0]) == pytest.approx(want, rel=1e-12,
                                                                      abs=1e-12)
    assert path.domain.lam_max == pytest.approx(arc(knots[-1]), rel=1e-12)


def test_arc_length_parametrization_has_unit_speed():
    path = Spline(WAYPOINTS)
    lam = np.linspace(0.0, path.domain.lam_max, 101)
    d = path.derivatives(lam, 3)
    speed = np.hypot(d[1][..., 0], d[1][..., 1])
    np.testing.assert_allclose(speed, 1.0, atol=1e-14)
    # d|sigma'|/dlam = sigma'.sigma''/|sigma'| vanishes identically: inverse_speed is exact
    np.testing.assert_allclose(np.einsum("ij,ij->i", d[1], d[2]), 0.0, atol=1e-13)
    assert path.inverse_speed(1.3) == (1.0, 0.0, 0.0)
    q, q1, q2 = path.inverse_speed(lam)
    assert np.all(q == 1.0) and np.all(q1 == 0.0) and np.all(q2 == 0.0)


def test_no_scipy_call_after_construction(monkeypatch):
    path = Spline(WAYPOINTS)
    y = np.array([1.5, 0.4])
    near = path.foot(y, near=path.foot(y))
    import scipy.interpolate

    def refuse(*args, **kwargs):
        raise AssertionError("scipy.interpolate called after construction")

    for name in ("BSpline", "PPoly", "make_interp_spline"):
        monkeypatch.setattr(scipy.interpolate, name, refuse)
    foot = path.foot(y + 1e-3, near=near)
    s, pi = path.jet_components(1.5 + 1e-3, 0.4 + 1e-3, foot)
    assert all(type(v) is float for v in s + pi)
    assert np.all(np.isfinite(path.derivatives(np.linspace(0.0, 1.0, 5))))
