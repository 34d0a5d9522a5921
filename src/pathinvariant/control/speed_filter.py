"""kappa_eta: the CLF-CBF quadratic program on the tangential chain eta.

Paper eq. (QP-based-control) with the corrections of docs/mathematics.md, section 2, items 2-3:
eta' = (eta2, eta3, v_par); with the errors e2 = eta2 - r2, e3 = eta3 - r3 (r3 = r2')
and z = e3 + k e2, the Lyapunov function V = 1/2 e2^2 + 1/2 z^2 has the time derivative

    V' = e2 e3 + z (v_par - r3' + k e3),

including the reference's own rate r3', which the paper's L_f V leaves out.

k = 0 gives the paper's V = 1/2 e2^2 + 1/2 e3^2. That V is not a control Lyapunov
function: on e3 = 0 its derivative e2 e3 + e3 (...) vanishes whatever v_par, so the CLF
constraint can only be met through the slack, and eta2 drifts off its reference (for
eta2_ref = sin(t) the error stays near 1.7). With k > 0 (backstepping), V' = -2 k V on
z = 0, so the constraint is satisfiable for clf_rate < 2 k and eta2 tracks the reference;
the default is k = 2. The barrier
b = delta - eta2 (safe where b <= 0) has relative degree two: psi1 = b' + c1 b and the
constraint psi1' <= -c2 psi1, i.e. v_par >= c1 c2 (delta - eta2) - (c1 + c2) eta3.

The QP has two unknowns (v_par, slack d) and two constraints; it is solved exactly by
enumerating its four active sets and checking the KKT conditions (:func:`solve_speed_qp`).
"""

from __future__ import annotations

import math
import warnings
from enum import IntEnum, IntFlag
from typing import NamedTuple

import numpy as np

from pathinvariant._checks import finite_float, positive_float
from pathinvariant.control._backend import SCALAR, Backend, backend_for

__all__ = [
    "SpeedFilter",
    "SpeedFilterSolution",
    "QPStatus",
    "ActiveConstraints",
    "solve_speed_qp",
]


class QPStatus(IntEnum):
    """Outcome of the speed QP."""

    OPTIMAL = 0
    #: no v_par satisfies the hard constraints (only possible with slack_penalty = inf)
    INFEASIBLE = 1
    #: the data were not finite
    INVALID = 2


class ActiveConstraints(IntFlag):
    """Constraints that hold with equality at the solution (bit mask)."""

    NONE = 0
    CLF = 1
    BARRIER = 2


class SpeedFilterSolution(NamedTuple):
    """kappa_eta at one state or many (floats, or arrays of one shape).

    Attributes
    ----------
    v_par : the tangential input (third derivative of pi), NaN unless OPTIMAL.
    slack : the CLF relaxation d >= 0 (0 with a hard CLF).
    status : QPStatus (one state) or int array.
    active : ActiveConstraints (one state) or int array (bit mask).
    clf : V, the Lyapunov function value.
    barrier : b = delta - eta2 (safe where <= 0).
    psi1 : b' + c1 b (the high-order barrier's first function).
    barrier_bound : the lower bound the barrier puts on v_par.
    """

    v_par: object
    slack: object
    status: object
    active: object
    clf: object
    barrier: object
    psi1: object
    barrier_bound: object

    @classmethod
    def from_tuple(cls, values: tuple) -> SpeedFilterSolution:
        """From :func:`speed_filter`'s plain tuple; enums for the codes of one state."""
        v, d, status, active, *rest = values
        if not isinstance(status, np.ndarray):
            status, active = QPStatus(int(status)), ActiveConstraints(int(active))
        return cls(v, d, status, active, *rest)


#: integer codes used by the formulas (plain ints on floats; the enums wrap them)
_OPTIMAL, _INFEASIBLE, _INVALID = 0, 1, 2
_CLF, _BARRIER = 1, 2


def solve_speed_qp(xp: Backend, a, c, lower, penalty: float, tol: float = 1e-12):
    """Solve min 1/2 v^2 + p d^2 s.t. a v - d <= c (CLF), v >= lower (barrier), exactly.

    Parameters
    ----------
    xp : Backend
        SCALAR (floats) or ARRAY (numpy arrays of one shape).
    a, c : float or ndarray
        CLF constraint data: a = L_g V, c = -L_f V - alpha_V(V).
    lower : float or ndarray
        Barrier lower bound on v.
    penalty : float
        p in (0, inf]; ``inf`` makes the CLF constraint hard (d = 0).
    tol : float
        Relative tolerance of the KKT checks (rounding only).

    Returns
    -------
    (v, d, status, active)
        ``status`` a :class:`QPStatus` and ``active`` an :class:`ActiveConstraints` for
        floats, int arrays of their values for arrays.

    Notes
    -----
    The Hessian diag(1, 2p) is positive definite, so the KKT point is unique. The
    candidates of the four active sets (multiplier mu of the CLF row, nu of the barrier):

    - none: v = 0, d = 0; needs 0 <= c, 0 >= lower.
    - CLF: v = 2 p a c / (1 + 2 p a^2), d = a v - c; needs mu = 2 p d >= 0, v >= lower.
    - barrier: v = lower, d = 0; needs nu = lower >= 0, a lower <= c.
    - both: v = lower, d = a lower - c; needs mu = 2 p d >= 0, nu = lower + 2 p d a >= 0.

    With p = inf: CLF alone gives v = c / a (a != 0) with mu = -c / a^2 >= 0, and the
    problem is infeasible when no candidate passes.
    """
    v, d, status, active = speed_qp(xp, a, c, lower, penalty, tol)
    if xp is SCALAR:
        return v, d, QPStatus(int(status)), ActiveConstraints(int(active))
    return v, d, status, active


def speed_qp(xp: Backend, a, c, lower, penalty: float, tol: float = 1e-12, *,
             diagnostics: bool = True):
    """:func:`solve_speed_qp` with integer status and active-set codes (the hot path).

    ``diagnostics=False`` (kappa_0's inputs alone) computes v only and returns
    ``(v, None, None, None)``: the same v, without d, the status and the active set.
    """
    scale = 1.0 + xp.abs(a) + xp.abs(c) + xp.abs(lower)
    eps = tol * scale
    finite = xp.isfinite(a + c + lower)
    every_finite = xp.all(finite)
    if not every_finite:  # placeholders where the data are not finite (INVALID there)
        w = xp.where
        a = w(finite, a, 0.0)
        c = w(finite, c, 0.0)
        lower = w(finite, lower, 0.0)
    zero = 0.0 * a
    below = -eps
    ok_none = (c >= below) & (lower <= eps)
    ok_barrier = (lower >= below) & (a * lower <= c + eps)
    if penalty == math.inf:
        a_safe = xp.where(a != 0, a, 1.0)
        v_clf = c / a_safe
        ok_clf = (a != 0) & (c <= eps) & (v_clf >= lower - eps)
        d_clf = zero
        d_both = zero
        ok_both = (xp.abs(a * lower - c) <= eps) & ok_clf
    else:
        two_p = 2.0 * penalty
        v_clf = two_p * a * c / (1.0 + two_p * a * a)
        d_clf = a * v_clf - c
        ok_clf = (d_clf >= below) & (v_clf >= lower - eps)
        d_both = a * lower - c
        ok_both = (d_both >= below) & (lower + two_p * d_both * a >= below)
    # the first KKT-feasible candidate: 0 none, 1 CLF, 2 barrier, 3 both; 4 no candidate
    taken = xp.select((ok_none, ok_clf, ok_barrier, ok_both), (0, 1, 2, 3), 4)
    if not every_finite:  # a candidate counts only where the data are finite (INVALID)
        taken = xp.where(finite, taken, 4)
    nan = math.nan
    v = xp.choose(taken, (zero, v_clf, lower, lower, nan))  # NaN unless OPTIMAL
    if not diagnostics:
        return v, None, None, None
    status = xp.where(finite, (taken == 4) * _INFEASIBLE, _INVALID)
    d = xp.choose(taken, (zero, d_clf, zero, d_both, nan))
    d = xp.where(d > 0, d, zero)  # -0 and rounding below 0 -> 0
    active = _CLF * (xp.abs(a * v - d - c) <= eps) + _BARRIER * (xp.abs(v - lower) <= eps)
    return v, d, status, active


class SpeedFilter:
    """kappa_eta: track an eta2 reference subject to the barrier eta2 >= delta.

    Parameters
    ----------
    barrier_delta : float
        delta > 0 of b = delta - eta2 [path parameter per second]; keeps eta2, hence
        the speed v_r + x5, away from 0 (paper Proposition (nonzero-speed)).
    clf_rate : float
        c_V > 0 of the class-K function alpha_V(V) = c_V V [1/s]; below 2 clf_coupling.
    clf_coupling : float
        k >= 0 [1/s] of z = e3 + k e2 in V; 0 reproduces the paper's V (see module notes).
    barrier_rates : (c1, c2)
        Positive rates [1/s] of psi1 = b' + c1 b and psi1' <= -c2 psi1.
    slack_penalty : float
        p > 0 of the CLF relaxation d (``math.inf``: hard CLF, may be infeasible).

    Examples
    --------
    >>> f = SpeedFilter(barrier_delta=0.02)
    >>> sol = f(eta2=0.03, eta3=-0.1, r2=-0.5, r3=0.0, r3_rate=0.0)
    >>> sol.status.name, sol.active.name
    ('OPTIMAL', 'CLF|BARRIER')
    """

    def __init__(self, barrier_delta: float = 0.02, clf_rate: float = 2.0,
                 clf_coupling: float = 2.0, barrier_rates=(5.0, 5.0),
                 slack_penalty: float = 1000.0):
        self.barrier_delta = positive_float("barrier_delta", barrier_delta)
        self.clf_rate = positive_float("clf_rate", clf_rate)
        self.clf_coupling = finite_float("clf_coupling", clf_coupling)
        if self.clf_coupling < 0:
            raise ValueError(f"clf_coupling = {clf_coupling!r}: expected a number >= 0 [1/s]")
        try:
            c1, c2 = barrier_rates
        except (TypeError, ValueError):
            raise ValueError(
                f"barrier_rates = {barrier_rates!r}: expected two rates (c1, c2) > 0 [1/s]"
            ) from None
        self.barrier_rates = (positive_float("barrier_rates[0]", c1),
                              positive_float("barrier_rates[1]", c2))
        p = slack_penalty
        if not (isinstance(p, (int, float)) and not isinstance(p, bool) and p == math.inf):
            p = positive_float("slack_penalty", p)
        self.slack_penalty = float(p)
        # c1 c2 and c1 + c2 of the barrier's bound, once (the float hot path)
        self._barrier_products = (self.barrier_rates[0] * self.barrier_rates[1],
                                  self.barrier_rates[0] + self.barrier_rates[1])
        if self.clf_rate >= 2.0 * self.clf_coupling:
            warnings.warn(
                f"clf_rate = {self.clf_rate!r} >= 2 clf_coupling = {2.0 * self.clf_coupling!r}: "
                "V = 1/2 e2^2 + 1/2 (e3 + k e2)^2 decays at that rate only with the slack "
                "(k = 0 is not a control Lyapunov function)",
                stacklevel=2,
            )

    def __repr__(self) -> str:
        return (f"SpeedFilter(barrier_delta={self.barrier_delta!r}, clf_rate={self.clf_rate!r}, "
                f"clf_coupling={self.clf_coupling!r}, barrier_rates={self.barrier_rates!r}, "
                f"slack_penalty={self.slack_penalty!r})")

    def __call__(self, eta2, eta3, r2, r3, r3_rate) -> SpeedFilterSolution:
        """Solve the QP at (eta2, eta3) for the reference (r2, r3 = r2', r3')."""
        xp = backend_for(eta2, eta3, r2, r3, r3_rate)
        return SpeedFilterSolution.from_tuple(speed_filter(xp, self, eta2, eta3, r2, r3,
                                                           r3_rate))


def speed_filter(xp: Backend, params: SpeedFilter, eta2, eta3, r2, r3, r3_rate, *,
                 diagnostics: bool = True) -> tuple:
    """The formulas behind :class:`SpeedFilter`, on floats or arrays.

    Returns the fields of :class:`SpeedFilterSolution` as a plain tuple, with integer
    status and active-set codes; ``diagnostics=False``: v_par alone, as :func:`speed_qp`
    gives it (kappa_0's inputs need nothing else).
    """
    k = params.clf_coupling
    e2 = eta2 - r2
    e3 = eta3 - r3
    z = e3 + k * e2
    clf = 0.5 * (e2 * e2 + z * z)
    # V' = L_f V + L_g V v_par, with the reference's rate r3'
    # (docs/mathematics.md, section 2, item 2)
    lf_v = e2 * e3 + z * (k * e3 - r3_rate)
    lg_v = z
    # paper eq. (QP_lyapunov): L_f V + L_g V v <= -alpha_V(V) + d
    c = -lf_v - params.clf_rate * clf
    # paper eq. (QP_barrier) with b = delta - eta2, b' = -eta3, b'' = -v_par
    barrier = params.barrier_delta - eta2
    c1c2, c1_plus_c2 = params._barrier_products
    lower = c1c2 * barrier - c1_plus_c2 * eta3
    if not diagnostics:
        return speed_qp(xp, lg_v, c, lower, params.slack_penalty, diagnostics=False)[0]
    v, d, status, active = speed_qp(xp, lg_v, c, lower, params.slack_penalty)
    psi1 = -eta3 + params.barrier_rates[0] * barrier
    return v, d, status, active, clf, barrier, psi1, lower
