"""Jets against independent symbolic derivations (sympy) and closed forms."""

import math

import numpy as np
import pytest
import sympy as sp

from pathinvariant.paths import Circle, Ellipse, Expression, Polynomial, Sinusoid

Y1, Y2 = sp.symbols("y1 y2", real=True)
POINTS = [(1.1, 0.9), (-0.7, 1.6), (0.4, -1.3)]


def _sympy_jet(expr, point):
    """(value, gradient, Hessian, third) of expr(y1, y2) at point, by sympy."""
    subs = {Y1: point[0], Y2: point[1]}
    ys = (Y1, Y2)
    value = float(expr.subs(subs))
    grad = np.array([float(sp.diff(expr, a).subs(subs)) for a in ys])
    hess = np.array([[float(sp.diff(expr, a, b).subs(subs)) for b in ys] for a in ys])
    third = np.array([[[float(sp.diff(expr, a, b, c).subs(subs)) for c in ys] for b in ys]
                      for a in ys])
    return value, grad, hess, third


def _assert_jet(jet, oracle, rtol=1e-10):
    for got, want in zip(jet, oracle, strict=True):
        np.testing.assert_allclose(got, want, rtol=rtol, atol=rtol * (1 + np.max(np.abs(want))))


@pytest.mark.parametrize("point", POINTS)
def test_circle_jets_match_sympy(point):
    c1, c2, r = 0.3, -0.2, 1.5
    path = Circle(r, center=(c1, c2))
    _assert_jet(path.s_jet(np.array(point)),
                _sympy_jet((Y1 - c1) ** 2 + (Y2 - c2) ** 2 - r**2, point))
    _assert_jet(path.pi_jet(np.array(point)), _sympy_jet(sp.atan2(Y2 - c2, Y1 - c1), point))


@pytest.mark.parametrize("point", POINTS)
def test_graph_s_jets_match_sympy(point):
    sinusoid = Sinusoid(0.7, 1.3, phase=0.2, offset=0.1, x_range=(-2.0, 6.0))
    f = 0.1 + 0.7 * sp.sin(1.3 * Y1 + 0.2)
    _assert_jet(sinusoid.s_jet(np.array(point)), _sympy_jet(Y2 - f, point))
    _assert_jet(sinusoid.pi_jet(np.array(point)), _sympy_jet(Y1 + 0 * Y2, point))
    coeffs = [0.1, -0.3, 0.5, 0.2]
    poly = Polynomial(coeffs, x_range=(-1.0, 2.0))
    f = sum(a * Y1**i for i, a in enumerate(coeffs))
    _assert_jet(poly.s_jet(np.array(point)), _sympy_jet(Y2 - f, point))


def _projection_jet_oracle(sigma, lam_star, point):
    """Jets of pi(y) defined by G = (sigma(l) - y) . sigma'(l) = 0, derived by sympy.

    Total derivative D_i e(l, y) = e_l p_i + e_{y_i}, with p_i = -G_{y_i} / G_l.
    """
    l_sym = sp.Symbol("l", real=True)
    s = sp.Matrix([e.subs("lam", l_sym) for e in sigma])
    g = (s - sp.Matrix([Y1, Y2])).dot(s.diff(l_sym))
    ys = (Y1, Y2)
    p = [-sp.diff(g, a) / sp.diff(g, l_sym) for a in ys]

    def total(e, i):
        return sp.diff(e, l_sym) * p[i] + sp.diff(e, ys[i])

    p2 = [[total(p[i], j) for j in range(2)] for i in range(2)]
    p3 = [[[total(p2[i][j], k) for k in range(2)] for j in range(2)] for i in range(2)]
    subs = {l_sym: lam_star, Y1: point[0], Y2: point[1]}
    ev = np.vectorize(lambda e: float(e.subs(subs)), otypes=[float])
    return lam_star, ev(np.array(p, dtype=object)), ev(np.array(p2, dtype=object)), ev(
        np.array(p3, dtype=object))


@pytest.mark.parametrize("point", [(1.9, 0.9), (-0.5, -1.2)])
def test_ellipse_pi_jets_match_symbolic_implicit_differentiation(point):
    a, b, rot, cx, cy = 2.0, 1.0, 0.4, 0.3, -0.1
    path = Ellipse(a, b, center=(cx, cy), rotation=rot)
    lam_star = path.project(np.array(point))
    cr, sr = math.cos(rot), math.sin(rot)
    lam = sp.Symbol("lam")
    sigma = (cx + cr * a * sp.cos(lam) - sr * b * sp.sin(lam),
             cy + sr * a * sp.cos(lam) + cr * b * sp.sin(lam))
    _assert_jet(path.pi_jet(np.array(point)),
                _projection_jet_oracle(sigma, lam_star, point), rtol=1e-9)


@pytest.mark.parametrize("point", [(1.2, 0.4), (0.2, -0.9)])
def test_signed_distance_s_of_a_circle_expression_is_r_minus_radius(point):
    path = Expression(("1.5*cos(lam)", "1.5*sin(lam)"), (-math.pi, math.pi), periodic=True)
    # counterclockwise: left of travel is inside, so s = r - |y|
    _assert_jet(path.s_jet(np.array(point)),
                _sympy_jet(1.5 - sp.sqrt(Y1**2 + Y2**2), point), rtol=1e-9)
    _assert_jet(path.pi_jet(np.array(point)), _sympy_jet(sp.atan2(Y2, Y1), point), rtol=1e-9)


def test_round_ellipse_pi_jets_equal_circle_jets():
    circle, round_ellipse = Circle(1.3, (0.2, 0.1)), Ellipse(1.3, 1.3, center=(0.2, 0.1))
    pts = np.array([[1.0, 0.8], [-0.4, 1.1], [0.3, -0.9]])
    for got, want in zip(round_ellipse.jets(pts), circle.jets(pts), strict=True):
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, w, rtol=1e-10, atol=1e-12)


def test_circle_curvature_is_one_over_r():
    path = Circle(2.5)
    lam = np.linspace(-3, 3, 11)
    np.testing.assert_allclose(path.curvature(lam), 0.4, rtol=1e-15)
    # the generic formula of the base class agrees
    np.testing.assert_allclose(type(path).__mro__[1].curvature(path, lam), 0.4, rtol=1e-12)
    assert path.max_curvature == pytest.approx(0.4)
    assert path.length == pytest.approx(2 * math.pi * 2.5)


def test_generic_max_curvature_and_length_match_closed_forms():
    from scipy.special import ellipe

    e = Ellipse(2.0, 1.0, rotation=0.7)
    assert e.max_curvature == pytest.approx(2.0 / 1.0**2, rel=1e-9)  # a / b^2
    assert e.length == pytest.approx(4 * 2.0 * ellipe(1 - (1.0 / 2.0) ** 2), rel=1e-10)
    s = Sinusoid(0.5, 2.0, x_range=(0.0, 10.0))
    assert s.max_curvature == pytest.approx(0.5 * 2.0**2, rel=1e-9)  # A k^2
    p = Polynomial([0.0, 0.0, 0.5], x_range=(-1.0, 1.0))
    assert p.max_curvature == pytest.approx(1.0, rel=1e-9)
    assert p.length == pytest.approx(math.sqrt(2) + math.asinh(1.0), rel=1e-10)
