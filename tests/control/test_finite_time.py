"""kappa_xi: Bhat-Bernstein exponents, Hurwitz check, homogeneity, finite-time settling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pathinvariant.control.finite_time import (
    FiniteTimeTransverseLaw,
    bhat_bernstein_exponents,
)


@pytest.mark.parametrize("alpha", [0.5, 0.8, 0.9, 0.99, 1.0])
def test_exponents_follow_the_recursion_and_closed_form(alpha):
    a1, a2, a3 = bhat_bernstein_exponents(alpha)
    # paper eq. (xicontrol) with a4 = 1, a3 = alpha
    assert a3 == alpha
    assert math.isclose(a2, a3 * 1.0 / (2 * 1.0 - a3), rel_tol=1e-15)
    assert math.isclose(a1, a2 * a3 / (2 * a3 - a2), rel_tol=1e-15)
    assert math.isclose(a1, alpha / (3 - 2 * alpha), rel_tol=1e-14)
    assert a1 <= a2 <= a3 <= 1


def test_exponents_differ_from_the_papers():
    beta = 0.9
    paper = (beta / (2 - beta), beta, 1.0)  # paper eq. (v_trans), not finite-time
    assert not np.allclose(bhat_bernstein_exponents(beta), paper)
    assert bhat_bernstein_exponents(0.9, order=2) == pytest.approx((0.9 / 1.1, 0.9))


def test_law_is_homogeneous_with_the_bhat_bernstein_weights():
    alpha = 0.85
    law = FiniteTimeTransverseLaw((2.0, 4.0, 3.0), alpha)
    kappa = (alpha - 1) / (3 - 2 * alpha)
    r = (1.0, 1 + kappa, 1 + 2 * kappa, 1 + 3 * kappa)
    rng = np.random.default_rng(3)
    xi = rng.normal(size=(3, 20))
    for lam in (0.1, 2.0, 7.5):
        scaled = law(*(lam ** r[i] * xi[i] for i in range(3)))
        np.testing.assert_allclose(scaled, lam ** r[3] * law(*xi), rtol=1e-12)


def test_linear_law_and_scalar_batched_agree():
    lin = FiniteTimeTransverseLaw.linear((1.0, 3.0, 3.0))
    assert lin.is_linear and lin.exponents == (1.0, 1.0, 1.0)
    assert lin(0.5, -1.0, 2.0) == pytest.approx(-(0.5 - 3.0 + 6.0))
    ft = FiniteTimeTransverseLaw((1.0, 3.0, 3.0), 0.9)
    xi = np.array([[0.3, -2.0, 0.0], [-1e-12, 0.0, 5.0], [0.1, 0.1, -0.1]])
    batched = ft(*xi)
    for j in range(3):
        assert ft(*xi[:, j].tolist()) == pytest.approx(float(batched[j]), rel=1e-14)
    assert ft(0.0, 0.0, 0.0) == 0.0


def _settle(law, t_end=10.0):
    def rhs(t, z):
        return [z[1], z[2], law(z[0], z[1], z[2])]
    return solve_ivp(rhs, (0, t_end), [0.5, -0.2, 0.1], method="LSODA", rtol=1e-12,
                     atol=1e-14, dense_output=True)


def test_finite_time_law_settles_where_the_linear_law_only_decays():
    gains = (8.0, 12.0, 6.0)  # (s + 2)^3
    ft = _settle(FiniteTimeTransverseLaw(gains, 0.8))
    lin = _settle(FiniteTimeTransverseLaw.linear(gains))
    assert ft.success and lin.success
    t = np.linspace(8.0, 10.0, 50)
    # finite time: numerically zero (settled near t = 5) and stays there
    assert np.abs(ft.sol(t)).max() <= 1e-12
    # linear: a triple pole at -2 still leaves about 1e-5 at t = 8 and 1e-6 at t = 10
    assert np.abs(lin.sol(t)[0]).min() >= 1e-7


def test_bad_gains_and_alpha_are_refused():
    with pytest.raises(ValueError, match=r"gains = \(1, 1, 1\): s\^3 \+ k3 s\^2 \+ k2 s \+ k1 "
                                         r"is not Hurwitz; expected .*k3 \* k2 > k1"):
        FiniteTimeTransverseLaw((1, 1, 1))
    with pytest.raises(ValueError, match="not Hurwitz"):
        FiniteTimeTransverseLaw((-1.0, 3.0, 3.0))
    with pytest.raises(ValueError, match=r"gains = \(1.0, 2.0\): expected three numbers"):
        FiniteTimeTransverseLaw((1.0, 2.0))
    with pytest.raises(TypeError, match="gains = 'abc': expected three numbers"):
        FiniteTimeTransverseLaw("abc")
    with pytest.raises(ValueError, match=r"alpha = 1.5: expected a number in \(0, 1\]"):
        FiniteTimeTransverseLaw((1.0, 3.0, 3.0), alpha=1.5)
    with pytest.raises(ValueError, match=r"alpha = 0.0: expected a number in \(0, 1\]"):
        bhat_bernstein_exponents(0.0)
    with pytest.raises(ValueError, match="order = 0: expected an integer >= 1"):
        bhat_bernstein_exponents(0.9, order=0)
