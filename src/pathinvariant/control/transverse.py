"""Transverse feedback linearization of the extended car along a path.

Paper section "Local Path-invariant Control Design": virtual outputs alpha = s(y)
(transverse) and pi(y) (tangential), eq. (virtual); coordinates xi, eta, eq. (diffeo);
decoupling matrix D, eq. (decoupling_matrix_general); feedback kappa_fb, eq.
(regular_feedback_transformation).

The Lie derivatives are written once for a generic position function phi(y) from its
jet (value, gradient, Hessian, third derivative), docs/mathematics.md, appendix; each path only
supplies the jets of s and pi.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from pathinvariant._checks import nonzero_float, positive_float
from pathinvariant.car import EXTENDED_STATE_DIM, Car, State
from pathinvariant.control._backend import ARRAY, SCALAR, Backend

__all__ = [
    "TransverseLinearization",
    "TransverseQuantities",
    "TransverseState",
    "TransverseStatus",
    "lie_derivatives",
    "linearizing_feedback",
    "transverse_quantities",
]


class TransverseStatus(IntEnum):
    """Whether the linearizing transformation is defined at a state, and if not, why."""

    REGULAR = 0
    #: v_r + x5 is (nearly) zero: the car does not move, D loses rank.
    ZERO_SPEED = 1
    #: grad pi is (nearly) parallel to grad s: D loses rank (e.g. far from the path).
    PARALLEL_GRADIENTS = 2
    #: the state or the path's jets are not finite (e.g. the projection is undefined).
    NOT_FINITE = 3

    @property
    def message(self) -> str:
        return _STATUS_MESSAGES[self]


_STATUS_MESSAGES = {
    TransverseStatus.REGULAR: "decoupling matrix regular",
    TransverseStatus.ZERO_SPEED: "decoupling matrix singular: speed v_r + x5 is near 0",
    TransverseStatus.PARALLEL_GRADIENTS: (
        "decoupling matrix singular: grad pi is near parallel to grad s"
    ),
    TransverseStatus.NOT_FINITE: "state or path jets not finite (projection undefined?)",
}


#: integer codes of :class:`TransverseStatus` used by the formulas (plain ints on floats)
_REGULAR, _ZERO_SPEED, _PARALLEL_GRADIENTS, _NOT_FINITE = 0, 1, 2, 3


def lie_derivatives(xp: Backend, jet, cos_x3, sin_x3, speed, accel, rho, steer_gain):
    """Lie derivatives of a position function phi(y) along the extended car.

    Parameters
    ----------
    xp : Backend
        :data:`~pathinvariant.control._backend.SCALAR` or ``ARRAY``.
    jet : tuple
        ``(phi, g0, g1, h00, h01, h11, t000, t001, t011, t111)``: value, gradient,
        Hessian and third-derivative components of phi at y (floats or arrays).
    cos_x3, sin_x3 : float or ndarray
        Heading direction e = (cos x3, sin x3).
    speed : float or ndarray
        v = v_r + x5 [m/s].
    accel : float or ndarray
        x6 [m/s^2].
    rho : float or ndarray
        tan(x4) / ell [1/m], so that x3' = v rho.
    steer_gain : float or ndarray
        1 / (ell cos^2 x4) [1/m], d rho / d x4.

    Returns
    -------
    (lf0, lf1, lf2, lf3, lg1_lf2, lg2_lf2) : tuple
        L_f^k phi for k = 0..3, then L_g1 L_f^2 phi (u1 drives x6) and L_g2 L_f^2 phi
        (u2 drives x4).

    Notes
    -----
    docs/mathematics.md, appendix, with n = (-sin x3, cos x3)::

        L_f phi   = v g.e
        L_f^2 phi = x6 g.e + v^2 (e.H.e + rho g.n)
        L_f^3 phi = 3 v x6 (e.H.e + rho g.n) + v^3 (T[e,e,e] + 3 rho e.H.n - rho^2 g.e)
        L_g1 L_f^2 phi = g.e,   L_g2 L_f^2 phi = v^2 g.n / (ell cos^2 x4)
    """
    phi, g0, g1, h00, h01, h11, t000, t001, t011, t111 = jet
    c, s = cos_x3, sin_x3
    ge = g0 * c + g1 * s
    gn = g1 * c - g0 * s
    he0 = h00 * c + h01 * s  # H.e, then dotted with e and with n
    he1 = h01 * c + h11 * s
    ehe = he0 * c + he1 * s
    ehn = he1 * c - he0 * s
    teee = c * c * (t000 * c + 3.0 * t001 * s) + s * s * (3.0 * t011 * c + t111 * s)
    curv = ehe + rho * gn
    v2 = speed * speed
    return (
        phi,
        speed * ge,
        accel * ge + v2 * curv,
        3.0 * speed * accel * curv + v2 * speed * (teee + 3.0 * rho * ehn - rho * rho * ge),
        ge,
        v2 * gn * steer_gain,
    )


class TransverseQuantities(NamedTuple):
    """The flat numbers of :func:`transverse_quantities` (floats, or arrays for many
    states): what kappa_0 reads on every call, with no nested tuples or enums built.
    :class:`TransverseState` groups them for users (:meth:`TransverseState.from_quantities`).

    ``xi1..xi3``, ``eta1..eta3``, ``lf3_pi``, ``lf3_alpha``, ``det`` and ``gradient_sine``
    are :class:`TransverseState`'s; ``d11, d12, d21, d22`` its decoupling matrix (rows
    (pi, alpha), columns (u1, u2)); ``status`` an int (or int array) of
    :class:`TransverseStatus` codes.
    """

    xi1: object
    xi2: object
    xi3: object
    eta1: object
    eta2: object
    eta3: object
    lf3_pi: object
    lf3_alpha: object
    d11: object
    d12: object
    d21: object
    d22: object
    det: object
    gradient_sine: object
    status: object


class TransverseState(NamedTuple):
    """The transverse-feedback-linearization quantities at one state or many.

    Every field is a float (one state) or an array of shape (...) (states of shape
    (..., 6)); vectors and matrices are tuples of such components, components first:
    ``np.asarray(ts.xi)`` has shape (3, ...).

    Attributes
    ----------
    xi : (xi1, xi2, xi3)
        alpha, L_f alpha, L_f^2 alpha; paper eq. (diffeo). Units of s, per s, per s^2.
    eta : (eta1, eta2, eta3)
        pi, L_f pi, L_f^2 pi; path-parameter units, per s, per s^2.
    lf3_pi, lf3_alpha :
        L_f^3 pi and L_f^3 alpha, the drift of the third derivatives.
    decoupling_matrix : ((D11, D12), (D21, D22))
        Rows (pi, alpha), columns (u1 -> x6, u2 -> x4); paper eq.
        (decoupling_matrix_general).
    det : det D.
    gradient_sine :
        Sine of the angle between grad pi and grad s (D is singular where it is 0).
    status : TransverseStatus (one state) or int array
        REGULAR where kappa_fb is defined; otherwise the reason it is not.
    """

    xi: tuple
    eta: tuple
    lf3_pi: object
    lf3_alpha: object
    decoupling_matrix: tuple
    det: object
    gradient_sine: object
    status: object

    @property
    def heading_condition(self):
        """Lemma 1's heading condition <grad pi, (cos x3, sin x3)> > 0 (= D11 > 0)."""
        return self.decoupling_matrix[0][0] > 0

    @property
    def regular(self):
        """True where the decoupling matrix may be inverted."""
        return self.status == TransverseStatus.REGULAR

    def feedback(self, v_par, v_perp):
        """The linearizing feedback kappa_fb, paper eq. (regular_feedback_transformation).

        Parameters
        ----------
        v_par, v_perp : float or ndarray
            Auxiliary inputs: the desired third derivatives of pi and alpha.

        Returns
        -------
        (u1, u2) : floats or arrays
            u1 drives x6 [m/s^3], u2 drives x4 [rad/s]. NaN where :attr:`status` is not
            REGULAR: D is never inverted at a (near-)singular state.
        """
        (d11, d12), (d21, d22) = self.decoupling_matrix
        xp = ARRAY if isinstance(self.status, np.ndarray) else SCALAR
        return linearizing_feedback(xp, d11, d12, d21, d22, self.det, self.lf3_pi,
                                    self.lf3_alpha, self.status, v_par, v_perp)

    @classmethod
    def from_quantities(cls, q: TransverseQuantities) -> TransverseState:
        """The state from :func:`transverse_quantities`' flat numbers (enum status on
        floats)."""
        status = q.status
        if not isinstance(status, np.ndarray):
            status = TransverseStatus(int(status))
        return cls((q.xi1, q.xi2, q.xi3), (q.eta1, q.eta2, q.eta3), q.lf3_pi, q.lf3_alpha,
                   ((q.d11, q.d12), (q.d21, q.d22)), q.det, q.gradient_sine, status)


def linearizing_feedback(xp: Backend, d11, d12, d21, d22, det, lf3_pi, lf3_alpha, status,
                         v_par, v_perp):
    """kappa_fb on floats or arrays: (u1, u2), NaN where ``status`` is not REGULAR (0)."""
    # D is never inverted at a (near-)singular state: det -> NaN there makes u NaN
    regular = status == _REGULAR
    if not xp.all(regular):
        det = xp.where(regular, det, math.nan)
    # paper eq. (regular_feedback_transformation): u = D^{-1} (-L_f^3 (pi, alpha) + v)
    r1 = v_par - lf3_pi
    r2 = v_perp - lf3_alpha
    return (r1 * d22 - d12 * r2) / det, (d11 * r2 - d21 * r1) / det


class TransverseLinearization:
    """The map x -> (xi, eta, L_f^3, D) for the extended car along a path.

    Parameters
    ----------
    car : Car
        Wheelbase ell [m] and steering limit.
    path : Path
        Supplies the jets of s and pi through ``path.jet_components(y1, y2, foot)``
        (floats for one state, arrays for many).
    nominal_speed : float
        v_r [m/s], nonzero; the car's speed is v_r + x5.
    min_speed : float, optional
        |v_r + x5| [m/s] below which D counts as (near) singular (ZERO_SPEED); default
        1 mm/s: det D scales with the speed squared, so below it the inputs grow past
        1e6 times their size at 1 m/s and are reported instead of applied.
    min_gradient_sine : float, optional
        |sin angle(grad pi, grad s)| below which D counts as (near) singular; default
        1e-3.

    Notes
    -----
    det D = (v_r + x5)^2 / (ell cos^2 x4) (grad pi x grad s), paper proof of
    Proposition (relative_degree); it vanishes exactly when the speed is zero or the
    gradients are parallel, which is what :class:`TransverseStatus` reports.

    Examples
    --------
    >>> from pathinvariant.car import Car
    >>> from pathinvariant.paths import Circle  # doctest: +SKIP
    >>> tfl = TransverseLinearization(Car(0.3, 0.6), Circle(1.0), 0.1)  # doctest: +SKIP
    >>> ts = tfl([1.0, 0.0, 1.5708, 0.0, 0.0, 0.0])  # doctest: +SKIP
    """

    def __init__(self, car: Car, path, nominal_speed: float, *, min_speed: float = 1e-3,
                 min_gradient_sine: float = 1e-3):
        if not isinstance(car, Car):
            raise TypeError(f"car = {car!r}: expected a pathinvariant.car.Car")
        if not callable(getattr(path, "jet_components", None)):
            raise TypeError(f"path = {path!r}: expected a pathinvariant Path (with "
                            "jet_components(y1, y2, foot))")
        self.car = car
        self.path = path
        self.nominal_speed = nonzero_float("nominal_speed", nominal_speed)
        self.min_speed = positive_float("min_speed", min_speed)
        self.min_gradient_sine = positive_float("min_gradient_sine", min_gradient_sine)
        # the same numbers, read once per call (attribute chains cost on the float path)
        self._wheelbase = car.wheelbase
        self._nominal_speed = self.nominal_speed
        self._min_speed = self.min_speed
        self._min_gradient_sine = self.min_gradient_sine
        self._jet_components = path.jet_components

    def __repr__(self) -> str:
        return (f"TransverseLinearization(car={self.car!r}, path={self.path!r}, "
                f"nominal_speed={self.nominal_speed!r})")

    def __call__(self, x, foot=None) -> TransverseState:
        """Evaluate at one state x of shape (6,) or at many of shape (..., 6).

        ``foot``: ``path.foot(x[:2])`` if the caller has it (one projection per step,
        shared with the supervisor's guards); paths whose pi is the projection then
        skip theirs. It must be the foot of this x's position.
        """
        return TransverseState.from_quantities(self.quantities(x, foot)[2])

    def quantities(self, x, foot=None) -> tuple:
        """(xp, x4, q): the backend, the steering angle and the
        :class:`TransverseQuantities` at x; the allocation-free core of ``__call__``
        (``foot`` as there)."""
        if type(x) is not np.ndarray or x.dtype is not _FLOAT64:
            x = np.asarray(x, dtype=float)  # no copy for a float64 array
        if x.shape == _ONE_STATE:
            x1, x2, x3, x4, x5, x6 = x.tolist()
            # floats: no arrays built; a duck-typed path need not take a foot
            alpha_jet, pi_jet = (self._jet_components(x1, x2) if foot is None
                                 else self._jet_components(x1, x2, foot))
            return SCALAR, x4, transverse_quantities(
                SCALAR, self._wheelbase, self._nominal_speed, x3, x4, x5, x6, alpha_jet,
                pi_jet, self._min_speed, self._min_gradient_sine)
        if x.ndim == 0 or x.shape[-1] != EXTENDED_STATE_DIM:
            raise ValueError(
                f"x: expected an extended state of shape (..., {EXTENDED_STATE_DIM}), "
                f"got shape {x.shape}"
            )
        y1, y2 = x[..., State.PX], x[..., State.PY]
        alpha_jet, pi_jet = (self._jet_components(y1, y2) if foot is None
                             else self._jet_components(y1, y2, foot))
        x4 = x[..., State.STEER]
        return ARRAY, x4, transverse_quantities(
            ARRAY, self._wheelbase, self._nominal_speed, x[..., State.HEADING], x4,
            x[..., State.SPEED_OFFSET], x[..., State.ACCEL], alpha_jet, pi_jet,
            self._min_speed, self._min_gradient_sine)


_ONE_STATE = (EXTENDED_STATE_DIM,)
_new_tuple = tuple.__new__
_FLOAT64 = np.dtype(np.float64)


def transverse_quantities(xp: Backend, wheelbase, nominal_speed, x3, x4, x5, x6, alpha_jet,
                          pi_jet, min_speed, min_gradient_sine) -> TransverseQuantities:
    """The formulas behind :class:`TransverseLinearization`, on floats or arrays.

    Returns
    -------
    TransverseQuantities
        With the meaning of :class:`TransverseState`'s fields; ``status`` an int
        (floats) or int array of :class:`TransverseStatus` codes.
    """
    cos_x3, sin_x3 = xp.cos(x3), xp.sin(x3)
    cos_x4 = xp.cos(x4)
    speed = nominal_speed + x5
    rho = xp.tan(x4) / wheelbase
    steer_gain = 1.0 / (wheelbase * cos_x4 * cos_x4)
    a0, a1, a2, a3, d21, d22 = lie_derivatives(xp, alpha_jet, cos_x3, sin_x3, speed, x6, rho,
                                               steer_gain)
    p0, p1, p2, p3, d11, d12 = lie_derivatives(xp, pi_jet, cos_x3, sin_x3, speed, x6, rho,
                                               steer_gain)
    # paper eq. (decoupling_matrix_general): rows (pi, alpha), columns (u1, u2)
    det = d11 * d22 - d12 * d21
    gp0, gp1 = pi_jet[1], pi_jet[2]
    ga0, ga1 = alpha_jet[1], alpha_jet[2]
    norms = xp.hypot(gp0, gp1) * xp.hypot(ga0, ga1)
    positive = norms > 0
    if not xp.all(positive):  # (where a check costs less than a where: floats)
        norms = xp.where(positive, norms, 1.0)
    sine = (gp0 * ga1 - gp1 * ga0) / norms
    finite = xp.isfinite(a0 + a1 + a2 + a3 + p0 + p1 + p2 + p3 + det + sine)
    zero_speed = xp.abs(speed) < min_speed
    parallel = xp.abs(sine) < min_gradient_sine
    # NOT_FINITE, else ZERO_SPEED, else PARALLEL_GRADIENTS, else REGULAR; bools count as
    # 0 / 1 on floats and arrays alike ("parallel > zero_speed": parallel and not zero_speed)
    status = zero_speed * _ZERO_SPEED + (parallel > zero_speed) * _PARALLEL_GRADIENTS
    if not xp.all(finite):
        status = xp.where(finite, status, _NOT_FINITE)
    # tuple.__new__ as NamedTuple._make does: the generated keyword __new__ costs 0.4 us
    return _new_tuple(TransverseQuantities, (a0, a1, a2, p0, p1, p2, p3, a3, d11, d12, d21,
                                             d22, det, sine, status))
