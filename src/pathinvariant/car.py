"""The car-like robot: kinematic model, its dynamic extension, and the state layout.

Paper eqs. (car_robot), (constraint) and (dynamic_car_robot). The kinematic car has
4 states (x1, x2, x3, x4) and inputs (v, omega); the extended car adds the controller
states x5 (speed offset, speed = v_r + x5) and x6 = x5' with inputs u1 -> x6' and
u2 -> x4'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from pathinvariant._checks import finite_float

__all__ = ["Car", "State", "STATE_LABELS", "KINEMATIC_STATE_DIM", "EXTENDED_STATE_DIM"]


class State(IntEnum):
    """Index of each component of the car's state (0-based; the paper's x1..x6)."""

    PX = 0  # x1, position [m]
    PY = 1  # x2, position [m]
    HEADING = 2  # x3, heading [rad]
    STEER = 3  # x4, steering angle [rad]
    SPEED_OFFSET = 4  # x5, speed offset [m/s]; speed = v_r + x5
    ACCEL = 5  # x6 = x5', acceleration [m/s^2]


#: Labels of x1..x6, in order; the only place the layout is spelled out.
STATE_LABELS = ("px", "py", "heading", "steer", "speed_offset", "accel")
KINEMATIC_STATE_DIM = 4
EXTENDED_STATE_DIM = 6


@dataclass(frozen=True)
class Car:
    """A kinematic car-like robot with a steering limit.

    Parameters
    ----------
    wheelbase : float
        Distance between the axles, the paper's ell [m]; > 0.
    max_steer : float
        Steering limit x4_max [rad], in (0, pi/2); paper eq. (constraint).
    steer_stop_gain : float, default 20
        k_s [1/s]: near the limit the actuator slows down like a soft end stop,
        |x4'| <= k_s (x4_max - |x4|) when moving outward (see
        :meth:`saturated_steer_rate`); > 0.

    Examples
    --------
    >>> car = Car(wheelbase=0.3, max_steer=0.6)
    >>> round(car.min_turning_radius, 4)
    0.4385
    """

    wheelbase: float
    max_steer: float
    steer_stop_gain: float = 20.0  # [1/s]

    def __post_init__(self) -> None:
        wheelbase = finite_float("wheelbase", self.wheelbase)
        max_steer = finite_float("max_steer", self.max_steer)
        stop_gain = finite_float("steer_stop_gain", self.steer_stop_gain)
        if stop_gain <= 0:
            raise ValueError(f"steer_stop_gain = {stop_gain!r}: expected a rate > 0 [1/s]")
        if wheelbase <= 0:
            raise ValueError(f"wheelbase = {wheelbase!r}: expected a length > 0 [m]")
        if not 0 < max_steer < math.pi / 2:
            raise ValueError(
                f"max_steer = {max_steer!r}: expected an angle in (0, pi/2) [rad]"
            )
        object.__setattr__(self, "wheelbase", wheelbase)
        object.__setattr__(self, "max_steer", max_steer)
        object.__setattr__(self, "steer_stop_gain", stop_gain)

    @property
    def max_path_curvature(self) -> float:
        """Largest curvature the car can follow, tan(x4_max) / ell [1/m] (Assumption 2)."""
        return math.tan(self.max_steer) / self.wheelbase

    @property
    def min_turning_radius(self) -> float:
        """Minimum turning radius ell / tan(x4_max) [m]."""
        return self.wheelbase / math.tan(self.max_steer)

    # -- dynamics -----------------------------------------------------------------

    def saturated_steer_rate(self, steer, steer_rate):
        """The steering rate the plant applies: omega, slowed near the steering limit.

        sat(x4, omega) = min(omega, k_s (x4_max - x4)) for omega > 0 and
        max(omega, -k_s (x4_max + x4)) for omega < 0 (k_s = ``steer_stop_gain``): a soft
        end stop. Works on scalars and arrays.

        Notes
        -----
        The steering angle is physical, |x4| <= x4_max (paper eq. (constraint)). A hard
        stop (omega -> 0 at |x4| = x4_max) makes the flow map discontinuous: the
        adaptive solver chatters at the kink and an explicit step taken from just inside
        the limit lands past it. The soft stop is Lipschitz in x4, so the flow is well
        defined; outward, x4' <= k_s (x4_max - x4) keeps x4 <= x4_max forward invariant
        (x4_max - x4 decays at most like exp(-k_s t)), inward it never acts. Classical
        RK4 with the rate held over a step dt keeps |x4| <= x4_max too when
        k_s dt <= 2: on the linear part the step multiplies x4_max - x4 by
        1 - z + z^2/2 - z^3/6 + z^4/24 (z = k_s dt), which is positive for every real z,
        and tests/test_car.py checks the whole map on a grid of states and rates
        (it fails from k_s dt ~ 2.7 on).
        """
        limit, gain = self.max_steer, self.steer_stop_gain
        if isinstance(steer, float | int) and isinstance(steer_rate, float | int):
            if steer_rate > 0:
                return float(min(steer_rate, gain * (limit - steer)))
            if steer_rate < 0:
                return float(max(steer_rate, -gain * (limit + steer)))
            return float(steer_rate)
        steer = np.asarray(steer, dtype=float)
        steer_rate = np.asarray(steer_rate, dtype=float)
        out = np.where(steer_rate > 0, np.minimum(steer_rate, gain * (limit - steer)),
                       np.maximum(steer_rate, -gain * (limit + steer)))
        return float(out) if out.ndim == 0 else out

    def kinematic_rhs(self, x, speed, steer_rate):
        """Right-hand side of the 4-state kinematic car, paper eq. (car_robot).

        Parameters
        ----------
        x : array_like, shape (..., 4)
            (x1, x2, x3, x4).
        speed : float or array_like, shape (...)
            v [m/s].
        steer_rate : float or array_like, shape (...)
            omega [rad/s]; saturated at the steering limit.

        Notes
        -----
        The paper prints x3' = tan(x4)/ell; the kinematic car turns at v tan(x4)/ell
        (as in eq. (dynamic_car_robot)), which is what is implemented.
        """
        return self._rhs(x, speed, steer_rate, None, None)

    def extended_rhs(self, x, u1, u2, nominal_speed):
        """Right-hand side of the 6-state extended car, paper eq. (dynamic_car_robot).

        Parameters
        ----------
        x : array_like, shape (..., 6)
            (x1, ..., x6).
        u1 : float or array_like
            Drives x6' (jerk) [m/s^3].
        u2 : float or array_like
            Drives x4' (steering rate) [rad/s]; saturated at the steering limit.
        nominal_speed : float
            v_r [m/s], nonzero.
        """
        return self._rhs(x, None, u2, u1, nominal_speed)

    def _rhs(self, x, speed, steer_rate, u1, nominal_speed):
        """(v cos x3, v sin x3, v tan(x4)/ell, sat(omega)[, x6, u1]), with
        v = speed (kinematic) or v_r + x5 (extended, when ``nominal_speed`` is given).

        One formula for one state (plain floats: no numpy per-call overhead, a
        controller step is called hundreds of times a second) and for arrays."""
        one = (
            (x.ndim == 1 if isinstance(x, np.ndarray) else np.ndim(x) == 1)
            and isinstance(steer_rate, float | int)
            and isinstance(speed if nominal_speed is None else u1, float | int)
        )
        if one:
            xs = x.tolist() if isinstance(x, np.ndarray) else [float(v) for v in x]
            xp = math
        else:
            xs = np.moveaxis(np.asarray(x, dtype=float), -1, 0)
            xp = np
        heading, steer = xs[State.HEADING], xs[State.STEER]
        extended = nominal_speed is not None
        v = nominal_speed + xs[State.SPEED_OFFSET] if extended else speed
        parts = [v * xp.cos(heading), v * xp.sin(heading), v * xp.tan(steer) / self.wheelbase,
                 self.saturated_steer_rate(steer, steer_rate)]
        if extended:
            parts += [xs[State.ACCEL], u1]
        if one:
            return np.array(parts, dtype=float)
        shape = np.broadcast_shapes(*(np.shape(p) for p in parts))
        return np.stack([np.broadcast_to(p, shape) for p in parts], axis=-1)
