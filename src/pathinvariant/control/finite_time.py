"""kappa_xi: the finite-time stabilizer of the transverse chain xi1' = xi2, xi2' = xi3,
xi3' = v_perp.

Paper eq. (v_trans) with the exponents corrected as in docs/mathematics.md, section 2,
item 1: the paper's beta1 = beta / (2 - beta), beta2 = beta, beta3 = 1 do not meet the
appendix's Proposition (linearfinitetime) (Bhat & Bernstein 2005, Prop. 8.1) for three
integrators. The exponents used here follow its recursion, eq. (xicontrol).
"""

from __future__ import annotations

from pathinvariant._checks import finite_float
from pathinvariant.control._backend import backend_for

__all__ = ["FiniteTimeTransverseLaw", "bhat_bernstein_exponents"]


def bhat_bernstein_exponents(alpha: float, order: int = 3) -> tuple[float, ...]:
    """Exponents a_1..a_n of the finite-time law for a chain of ``order`` integrators.

    Paper eq. (xicontrol): a_{n+1} = 1, a_n = alpha,
    a_{i-1} = a_i a_{i+1} / (2 a_{i+1} - a_i).

    Parameters
    ----------
    alpha : float
        In (0, 1]; 1 gives the linear law (all exponents 1).
    order : int
        Length n of the integrator chain, >= 1.

    Returns
    -------
    tuple of float
        (a_1, ..., a_n); for n = 3: (alpha / (3 - 2 alpha), alpha / (2 - alpha), alpha).

    Examples
    --------
    >>> [round(a, 6) for a in bhat_bernstein_exponents(0.9)]
    [0.75, 0.818182, 0.9]
    """
    alpha = finite_float("alpha", alpha)
    if not 0 < alpha <= 1:
        raise ValueError(f"alpha = {alpha!r}: expected a number in (0, 1] (1 = linear law)")
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise ValueError(f"order = {order!r}: expected an integer >= 1")
    a = [0.0] * (order + 2)  # a[1..n+1]
    a[order + 1], a[order] = 1.0, alpha
    for i in range(order, 1, -1):
        a[i - 1] = a[i] * a[i + 1] / (2.0 * a[i + 1] - a[i])
    return tuple(a[1 : order + 1])


class FiniteTimeTransverseLaw:
    """v_perp = kappa_xi(xi) = -sum_i k_i sign(xi_i) |xi_i|^{a_i}, paper eq. (v_trans).

    Parameters
    ----------
    gains : (k1, k2, k3)
        Positive gains with s^3 + k3 s^2 + k2 s + k1 Hurwitz (k3 k2 > k1), paper eq.
        (hurwitz).
    alpha : float, optional
        Exponent a_3 in (0, 1]; the others follow :func:`bhat_bernstein_exponents`.
        ``alpha = 1`` is the linear law v_perp = -k . xi (exponential, not finite-time).

    Notes
    -----
    Bhat & Bernstein guarantee finite-time stability for alpha in (1 - eps, 1) with some
    eps in (0, 1) that depends on the gains; values close to 1 (e.g. 0.8..0.95) are the
    safe choice. The law is homogeneous of degree kappa = (alpha - 1) / (3 - 2 alpha)
    with weights (1, 1 + kappa, 1 + 2 kappa).

    Examples
    --------
    >>> law = FiniteTimeTransverseLaw((10.0, 10.0, 10.0), alpha=0.9)
    >>> round(law(0.0, 0.0, -0.5), 6)
    5.358867
    """

    def __init__(self, gains=(1.0, 3.0, 3.0), alpha: float = 0.9):
        try:
            k = tuple(finite_float(f"gains[{i}]", g) for i, g in enumerate(gains))
        except TypeError:
            raise TypeError(f"gains = {gains!r}: expected three numbers (k1, k2, k3)") from None
        if len(k) != 3:
            raise ValueError(f"gains = {gains!r}: expected three numbers (k1, k2, k3)")
        k1, k2, k3 = k
        if min(k) <= 0 or k3 * k2 <= k1:
            raise ValueError(
                f"gains = {gains!r}: s^3 + k3 s^2 + k2 s + k1 is not Hurwitz; expected "
                f"k1, k2, k3 > 0 and k3 * k2 > k1 (here k3 * k2 = {k3 * k2!r}, k1 = {k1!r})"
            )
        self.gains = k
        self.alpha = finite_float("alpha", alpha)
        self.exponents = bhat_bernstein_exponents(self.alpha, 3)

    @classmethod
    def linear(cls, gains=(1.0, 3.0, 3.0)) -> FiniteTimeTransverseLaw:
        """The linear law v_perp = -(k1 xi1 + k2 xi2 + k3 xi3) (alpha = 1)."""
        return cls(gains, alpha=1.0)

    @property
    def is_linear(self) -> bool:
        return self.alpha == 1.0

    def __repr__(self) -> str:
        return f"FiniteTimeTransverseLaw(gains={self.gains!r}, alpha={self.alpha!r})"

    def __call__(self, xi1, xi2, xi3):
        """v_perp for xi components (floats, or arrays of one shape)."""
        xp = backend_for(xi1, xi2, xi3)
        return transverse_law(xp, self.gains, self.exponents, xi1, xi2, xi3)


def transverse_law(xp, gains, exponents, xi1, xi2, xi3):
    """paper eq. (v_trans) on floats or arrays (backend ``xp``)."""
    (k1, k2, k3), (a1, a2, a3) = gains, exponents
    return -(
        k1 * xp.signed_power(xi1, a1)
        + k2 * xp.signed_power(xi2, a2)
        + k3 * xp.signed_power(xi3, a3)
    )
