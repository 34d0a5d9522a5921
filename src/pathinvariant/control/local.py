"""kappa_0 = (kappa_xi, kappa_eta): the local path-invariant controller.

Paper eq. (kappa_0): the transverse chain xi gets the finite-time law kappa_xi, the
tangential chain eta the CLF-CBF speed filter kappa_eta, and the linearizing feedback
kappa_fb (eq. (regular_feedback_transformation)) turns (v_par, v_perp) into the car's
inputs (u1 -> x6, u2 -> x4).

A :class:`LocalController` is immutable; ``controller(t, x)`` returns (u1, u2) and
``controller.evaluate(t, x)`` the same with every diagnostic of the call.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np

from pathinvariant.car import Car
from pathinvariant.control._backend import ARRAY, SCALAR
from pathinvariant.control.finite_time import FiniteTimeTransverseLaw, transverse_law
from pathinvariant.control.speed_filter import (
    QPStatus,
    SpeedFilter,
    SpeedFilterSolution,
    speed_filter,
)
from pathinvariant.control.speed_reference import SpeedReference
from pathinvariant.control.transverse import (
    TransverseLinearization,
    TransverseState,
    TransverseStatus,
    linearizing_feedback,
)

__all__ = ["LocalController", "LocalControlResult", "LocalControlStatus"]


class LocalControlStatus(IntEnum):
    """Overall outcome of one kappa_0 evaluation."""

    OK = 0
    #: the decoupling matrix is (near) singular or undefined: see ``transverse.status``
    SINGULAR = 1
    #: the speed QP failed: see ``speed.status``
    QP_FAILED = 2


class LocalControlResult(NamedTuple):
    """kappa_0 at one state (floats) or many (arrays), with its diagnostics.

    Attributes
    ----------
    u1, u2 : inputs, u1 -> x6 [m/s^3], u2 -> x4 [rad/s]; NaN unless status is OK.
    status : LocalControlStatus (one state) or int array.
    transverse : TransverseState (xi, eta, D, det, status, ...).
    speed : SpeedFilterSolution (v_par, slack, QP status, active constraints, ...).
    v_perp : kappa_xi(xi).
    reference : (r2, r3, r3') the eta2 reference and its derivatives.
    steer_limited : True where the plant's steering limit blocks u2 (|x4| at x4_max and
        u2 pushing outwards): the car then does not follow kappa_0 exactly.
    """

    u1: object
    u2: object
    status: object
    transverse: TransverseState
    speed: SpeedFilterSolution
    v_perp: object
    reference: tuple
    steer_limited: object

    @property
    def xi(self):
        return self.transverse.xi

    @property
    def eta(self):
        return self.transverse.eta


class LocalController:
    """The local path-invariant controller kappa_0 for a car and a path.

    Parameters
    ----------
    car : Car
    path : Path
    nominal_speed : float
        v_r [m/s], nonzero; the speed is v_r + x5.
    reference : SpeedReference or float or str, optional
        The tangential reference; a number or formula is an eta2 reference (paper
        units). Default: the constant speed ``nominal_speed`` along the path [m/s].
    transverse_law : FiniteTimeTransverseLaw, optional
        kappa_xi; default gains (27, 27, 9) ((s + 3)^3), alpha = 0.9.
    speed_filter : SpeedFilter, optional
        kappa_eta; default :class:`SpeedFilter` ().
    min_speed, min_gradient_sine : float, optional
        Singularity thresholds of :class:`TransverseLinearization`.

    Examples
    --------
    >>> from pathinvariant.car import Car
    >>> from pathinvariant.paths import Circle
    >>> kappa_0 = LocalController(Car(0.3, 0.6), Circle(1.0), 0.1, reference="sin(t)")
    >>> u1, u2 = kappa_0(0.0, [1.0, 0.0, 1.5707963, 0.0, 0.0, 0.0])
    """

    def __init__(self, car: Car, path, nominal_speed: float, reference=None,
                 transverse_law: FiniteTimeTransverseLaw | None = None,
                 speed_filter: SpeedFilter | None = None, *, min_speed: float = 1e-3,
                 min_gradient_sine: float = 1e-3):
        path.check_feasible(car)  # Assumption 2: K_max < tan(max_steer) / wheelbase
        self.linearization = TransverseLinearization(
            car, path, nominal_speed, min_speed=min_speed, min_gradient_sine=min_gradient_sine
        )
        if reference is None:
            reference = SpeedReference(self.linearization.nominal_speed, units="m/s")
        elif not isinstance(reference, SpeedReference):
            reference = SpeedReference(reference, units="eta2")
        if transverse_law is None:
            transverse_law = FiniteTimeTransverseLaw((27.0, 27.0, 9.0), alpha=0.9)
        if not isinstance(transverse_law, FiniteTimeTransverseLaw):
            raise TypeError(f"transverse_law = {transverse_law!r}: expected a "
                            "FiniteTimeTransverseLaw")
        if speed_filter is None:
            speed_filter = SpeedFilter()
        if not isinstance(speed_filter, SpeedFilter):
            raise TypeError(f"speed_filter = {speed_filter!r}: expected a SpeedFilter")
        self.reference = reference
        self.transverse_law = transverse_law
        self.speed_filter = speed_filter
        # constants read on every call (attribute chains cost on the float path)
        self._path = self.linearization.path
        self._quantities = self.linearization.quantities
        self._gains = transverse_law.gains
        self._exponents = transverse_law.exponents
        self._saturated_steer_rate = car.saturated_steer_rate

    @property
    def car(self) -> Car:
        return self.linearization.car

    @property
    def path(self):
        return self.linearization.path

    @property
    def nominal_speed(self) -> float:
        return self.linearization.nominal_speed

    def __repr__(self) -> str:
        return (f"LocalController(car={self.car!r}, path={self.path!r}, "
                f"nominal_speed={self.nominal_speed!r}, reference={self.reference!r}, "
                f"transverse_law={self.transverse_law!r}, speed_filter={self.speed_filter!r})")

    def __call__(self, t, x, foot=None):
        """kappa_0(t, x) -> (u1, u2); NaN where the controller is undefined.

        ``foot``: optionally ``path.foot(x[:2])``, the projection of this state's
        position when the caller has it already (the supervisor's guards need it each
        step): pi and the speed reference then use it instead of projecting again.
        """
        out = self._kappa_0(t, x, foot)
        return out[0], out[1]

    def evaluate(self, t, x, foot=None) -> LocalControlResult:
        """kappa_0 with diagnostics at time t [s] (float, or array broadcast against
        the states) and state x of shape (6,) or (..., 6); ``foot`` as in ``__call__``."""
        u1, u2, xp, steer, ts, qp, v_perp, reference = self._kappa_0(t, x, foot,
                                                                      diagnostics=True)
        status = xp.select((ts.status != _REGULAR, qp[2] != _OPTIMAL),
                           (_SINGULAR, _QP_FAILED), _OK)
        # the plant's soft end stop (Car.saturated_steer_rate) slows u2 here
        with np.errstate(invalid="ignore"):
            limited = np.abs(self.car.saturated_steer_rate(steer, u2)) < np.abs(u2)
        if not isinstance(status, np.ndarray):
            status, limited = LocalControlStatus(int(status)), bool(limited)
        return LocalControlResult(u1, u2, status, TransverseState.from_quantities(ts),
                                  SpeedFilterSolution.from_tuple(qp), v_perp, reference,
                                  limited)

    def _kappa_0(self, t, x, foot, diagnostics: bool = False) -> tuple:
        """(u1, u2, xp, x4, TransverseQuantities, QP, v_perp, reference): the one
        formula behind ``__call__`` and ``evaluate`` (floats for one state); ``evaluate``
        derives the overall status and the steering-limit flag from it. QP is
        :func:`speed_filter`'s tuple with ``diagnostics``, else v_par alone (the inputs
        need nothing else of it)."""
        xp, steer, ts = self._quantities(x, foot)
        xi1, xi2, xi3, eta1, eta2, eta3, lf3_pi, lf3_alpha, d11, d12, d21, d22, det, _, \
            status = ts  # one unpacking: attribute reads cost on the float path
        if xp is ARRAY:
            t = np.asarray(t, dtype=float)
        elif type(t) is not float:
            t = float(t)
        reference = self.reference(t, self._path, eta1, eta2, eta3)
        # paper eq. (kappa_0): (kappa_xi(xi), kappa_eta(eta, eta2_ref, eta3_ref))
        v_perp = transverse_law(xp, self._gains, self._exponents, xi1, xi2, xi3)
        qp = speed_filter(xp, self.speed_filter, eta2, eta3, *reference,
                          diagnostics=diagnostics)
        v_par = qp[0] if diagnostics else qp
        # NaN unless OK: kappa_fb is NaN where D is singular, v_par NaN where the QP failed
        u1, u2 = linearizing_feedback(xp, d11, d12, d21, d22, det, lf3_pi, lf3_alpha, status,
                                      v_par, v_perp)
        u1 = self._tangential_input(xp, steer, d11, d12, lf3_pi, v_par, u1, u2)
        return u1, u2, xp, steer, ts, qp, v_perp, reference

    def _tangential_input(self, xp, steer, d11, d12, lf3_pi, v_par, u1, u2):
        """u1 such that pi''' = v_par with the steering rate the plant applies.

        kappa_fb solves D (u1, u2) = v - L_f^3 (pi, alpha) for both chains; where the
        steering limit slows u2 to w = sat(x4, u2) (Car.saturated_steer_rate), the car
        does not follow that u2, and the u1 of kappa_fb then gives pi''' = v_par +
        D12 (w - u2), not v_par: the speed QP's barrier (eta2 >= delta) no longer holds
        (issue 9, the paper-sinusoid "speed" class: the car braked to 0.02 m/s with the
        steering at its limit for 5 s). There u1 = (v_par - L_f^3 pi - D12 w) / D11
        keeps the tangential chain exact, so Lemma 1's speed barrier holds whatever the
        steering does; only the transverse chain (xi''' != v_perp) waits for the
        steering to come off its limit. D11 = L_g1 L_f^2 pi != 0 under the heading
        condition (docs/mathematics.md, "The entry set").
        """
        if xp is SCALAR:  # floats: the same formula, no numpy state to set
            w = self._saturated_steer_rate(steer, u2)
            return (v_par - lf3_pi - d12 * w) / d11 if w != u2 else u1
        with np.errstate(invalid="ignore"):
            w = self._saturated_steer_rate(steer, u2)
            limited = w != u2  # False where u2 is NaN (u1 is NaN there too)
            if xp.all(xp.logical_not(limited)):
                return u1
            d11 = xp.where(limited, d11, 1.0)
            return xp.where(limited, (v_par - lf3_pi - d12 * w) / d11, u1)


#: integer codes of the statuses (plain ints on floats; the enums wrap them)
_OK, _SINGULAR, _QP_FAILED = 0, 1, 2
_REGULAR = int(TransverseStatus.REGULAR)
_OPTIMAL = int(QPStatus.OPTIMAL)
