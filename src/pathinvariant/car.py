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

__all__ = ["Car", "State", "STATE_LABELS", "KINEMATIC_STATE_DIM", "EXTENDED_STATE_DIM",
           "SteeringServo", "SpeedLoop"]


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
class SteeringServo:
    """A steering servo commanded by an angle: first-order lag, rate limit, quantization.

    The servo applies the command q(delta) = the multiple of ``quantum`` nearest to
    delta, clipped to +-``max_steer``, and moves the wheels by
    x4' = clip((q(delta) - x4) / time_constant, -rate_limit, rate_limit).

    Parameters
    ----------
    time_constant : float
        tau_s [s], > 0.
    rate_limit : float
        Largest |x4'| [rad/s], > 0 (``math.inf``: none).
    quantum : float
        Step of the commanded angle [rad], >= 0 (0: none; the paper's two-byte packet
        sends whole degrees, ``math.radians(1)``).

    Examples
    --------
    >>> servo = SteeringServo(0.05, 5.0, math.radians(1.0))
    >>> round(math.degrees(servo.command(math.radians(9.4), 0.35)), 6)
    9.0
    """

    time_constant: float
    rate_limit: float = math.inf
    quantum: float = 0.0

    def __post_init__(self) -> None:
        tau = finite_float("time_constant", self.time_constant)
        if tau <= 0:
            raise ValueError(f"time_constant = {tau!r}: expected a time > 0 [s]")
        rate = float(self.rate_limit)
        if not rate > 0:
            raise ValueError(f"rate_limit = {self.rate_limit!r}: expected a rate > 0 [rad/s]")
        quantum = finite_float("quantum", self.quantum)
        if quantum < 0:
            raise ValueError(f"quantum = {quantum!r}: expected a step >= 0 [rad]")
        object.__setattr__(self, "time_constant", tau)
        object.__setattr__(self, "rate_limit", rate)
        object.__setattr__(self, "quantum", quantum)

    def command(self, angle: float, max_steer: float) -> float:
        """The angle the servo is told: quantized, then clipped to +-max_steer [rad]."""
        if self.quantum > 0:
            angle = self.quantum * round(angle / self.quantum)
        return min(max(angle, -max_steer), max_steer)

    def model_step(self, step: float) -> float:
        """The largest RK4 step [s] of a model of the car through this servo, at most
        ``step``: tau / 50. RK4 on the lag's exponential errs by about (h / tau)^5 / 120 a
        step, which a prediction amplifies about 1 / (3 T); at h = tau / 10 that was the
        floor of the sampled kappa_0 (docs/sampled_data.md). One rule for every model of
        the car that predicts through the servo (kappa_0's, the closed loop's latency)."""
        return min(step, self.time_constant / 50.0)

    def steer_rate(self, steer, command):
        """x4' for the (already quantized) command [rad/s]; floats or arrays."""
        rate = (command - steer) / self.time_constant
        if isinstance(rate, float):
            return min(max(rate, -self.rate_limit), self.rate_limit)
        return np.clip(rate, -self.rate_limit, self.rate_limit)


@dataclass(frozen=True)
class SpeedLoop:
    """An Ackermann drive's speed loop, commanded by a speed: critically damped.

    The car's speed v = v_r + x5 follows the held command c as the second-order loop
    v'' = (c - v) / tau^2 - 2 v' / tau (double pole -1/tau, no overshoot), so the speed
    and the acceleration x6 = v' stay the extended car's states: the loop's output is
    its jerk x6'. kappa_1's speed servo is this loop.

    Braking. A car brakes harder than it speeds up: where the command stops or reverses
    the motion (c v <= 0, v != 0) the loop runs with ``braking_time_constant`` tau_b
    instead (critically damped too, so the speed passes through zero once and the roll
    to rest is :func:`pathinvariant.planning.escape.reversal_roll` with tau_b); the
    acceleration stays continuous where the law changes, only the jerk steps.

    Parameters
    ----------
    time_constant : float
        tau [s], > 0.
    braking_time_constant : float, optional
        tau_b [s] in (0, tau]; None: tau (one law throughout).

    Examples
    --------
    >>> loop = SpeedLoop(0.2)
    >>> round(loop.jerk(1.0, 0.0, loop.command_for(1.0, 0.0, 0.5)), 12)
    0.5
    """

    time_constant: float
    braking_time_constant: float | None = None

    def __post_init__(self) -> None:
        tau = finite_float("time_constant", self.time_constant)
        if tau <= 0:
            raise ValueError(f"time_constant = {tau!r}: expected a time > 0 [s]")
        object.__setattr__(self, "time_constant", tau)
        if self.braking_time_constant is not None:
            braking = finite_float("braking_time_constant", self.braking_time_constant)
            if not 0 < braking <= tau:
                raise ValueError(f"braking_time_constant = {braking!r}: expected a time in "
                                 f"(0, time_constant = {tau!r}] [s]")
            object.__setattr__(self, "braking_time_constant", braking)

    @property
    def braking(self) -> float:
        """tau_b [s]: the lag while the loop stops or reverses the motion."""
        return self.time_constant if self.braking_time_constant is None else \
            self.braking_time_constant

    def jerk(self, speed, accel, command):
        """x6' = (c - v) / tau^2 - 2 x6 / tau [m/s^3], tau_b for tau where c v <= 0 and
        v != 0 (braking); floats or arrays."""
        tau = self.time_constant
        if self.braking_time_constant is not None:
            braking = (speed * command <= 0) & (speed != 0)
            if isinstance(braking, (bool, np.bool_)):
                tau = self.braking_time_constant if braking else tau
            else:
                tau = np.where(braking, self.braking_time_constant, tau)
        return (command - speed) / (tau * tau) - 2.0 * accel / tau

    def command_for(self, speed, accel, jerk):
        """The command c under which the loop's jerk is ``jerk`` now [m/s]:
        c = v + tau^2 j + 2 tau x6 (the loop inverted at one instant; with tau, not
        tau_b: the drive's loops have no braking constant)."""
        tau = self.time_constant
        return speed + tau * tau * jerk + 2.0 * tau * accel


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

    def held_input_motion(self, x, u1: float, u2: float, nominal_speed: float,
                          duration: float, steps: int) -> list:
        """The extended car after ``duration`` [s] with (u1, u2) held (its own model).

        Classical RK4 with ``steps`` equal steps on :meth:`extended_rhs` (the soft steering
        end stop :meth:`saturated_steer_rate` included, as the plant applies it), in plain
        floats: the prediction a sampled-data controller makes of the car over a control
        period. ``x`` is a sequence of 6 floats; returns a list of 6 floats. For a batch
        of runs, x is a sequence of 6 arrays (N,) and u1, u2 arrays (N,): the same
        formulas on numpy.

        Notes
        -----
        x5, x6 (and x4 away from the end stop) are polynomials in time under held inputs
        (RK4 integrates them exactly); x1..x3 carry RK4's O(h^5) error per step.
        """
        if type(u2) is np.ndarray:  # one start per entry (a batch of runs)
            x1, x2, x3, x4, x5, x6 = x
        else:
            x1, x2, x3, x4, x5, x6 = map(float, x)
            u1, u2 = float(u1), float(u2)
        h = duration / steps
        speeds, x5, x6 = self.held_speeds(x5, x6, u1, nominal_speed, h, steps)
        return [*self.held_steering_motion(x1, x2, x3, x4, u2, speeds, h), x5, x6]

    @staticmethod
    def held_speeds(x5, x6, u1, nominal_speed: float, step: float, steps: int) -> tuple:
        """(speeds, x5, x6): :meth:`held_input_motion`'s RK4 on x5' = x6, x6' = u1 (u1
        held), with the speed v_r + x5 at the four stages of each step.

        ``speeds`` is one ``(v_a, v_b, v_c, v_d)`` per step. Under a held u1 these do not
        depend on the steering, so a prediction that tries several steering rates from one
        state computes them once. Floats, or arrays of one start per entry.
        """
        h2, h6 = 0.5 * step, step / 6.0
        speeds = []
        for _ in range(steps):
            b5 = x6 + h2 * u1  # x6 at the middle stages, x5' there
            v = nominal_speed + x5
            speeds.append((v, v + h2 * x6, v + h2 * b5, v + step * b5))
            x6_next = x6 + step * u1  # x6 at the last stage, and after the step
            x5 = x5 + h6 * (x6 + 4.0 * b5 + x6_next)
            x6 = x6_next
        return speeds, x5, x6

    def held_steering_motion(self, x1, x2, x3, x4, u2, speeds, step: float) -> tuple:
        """(x1, x2, x3, x4) after :meth:`held_input_motion`'s RK4 steps of ``step`` with
        the speeds of :meth:`held_speeds` and the steering rate u2 held (the soft end stop
        :meth:`saturated_steer_rate` included). Floats, or arrays of one start per entry.

        Where the end stop cannot act over the motion (its rate at the farthest stage
        point is no slower than u2), x4 is linear: the stage rates all equal u2, and the
        two middle stages share one steering angle, hence one tangent. The floats are
        those of the general steps, bit for bit.
        """
        return self.held_steering_plan(x1, x2, x3, x4, (u2,), (speeds,), step)[0]

    def held_steering_plan(self, x1, x2, x3, x4, rates, periods, step: float) -> list:
        """(x1, x2, x3, x4) at the end of each of several periods, :meth:`held_steering_motion`
        one after the other: period k holds the steering rate ``rates[k]`` with the speeds
        ``periods[k]`` (:meth:`held_speeds`). One call for a whole plan of held rates (a
        prediction over a horizon); floats, or arrays of one start per entry."""
        ell, h = self.wheelbase, step
        h2, h6 = 0.5 * h, h / 6.0
        limit, gain = self.max_steer, self.steer_stop_gain
        ends = []
        for u2, speeds in zip(rates, periods, strict=True):
            reach = x4 + len(speeds) * h * u2  # x4 at the end if the stop does not act
            if type(u2) is np.ndarray:
                cos, sin, tan = np.cos, np.sin, np.tan
                free = np.where(u2 > 0.0, gain * (limit - (reach + 1e-12)) >= u2,
                                -gain * (limit + (reach - 1e-12)) <= u2)
                if free.any() and not free.all():  # each part with its own steps
                    x1, x2, x3, x4 = self._split_steering_motion(free, (x1, x2, x3, x4), u2,
                                                                 speeds, h)
                    ends.append((x1, x2, x3, x4))
                    continue
                free = bool(free.all())
            else:
                cos, sin, tan = math.cos, math.sin, math.tan
                free = (gain * (limit - (reach + 1e-12)) >= u2 if u2 > 0.0 else
                        not u2 < 0.0 or -gain * (limit + (reach - 1e-12)) <= u2)  # 0, NaN
            rate = None if free else self._stop_rate(u2)
            half, full = h2 * u2, h * u2  # x4's stage offsets where every stage rate is u2
            linear = h6 * (u2 + 2.0 * (u2 + u2) + u2)  # and its step
            for va, vb, vc, vd in speeds:
                if free:
                    ta, tb, td = tan(x4), tan(x4 + half), tan(x4 + full)
                    tc = tb
                    x4_next = x4 + linear
                else:
                    a4 = rate(x4)
                    y4 = x4 + h2 * a4
                    b4, tb = rate(y4), tan(y4)
                    y4 = x4 + h2 * b4
                    c4, tc = rate(y4), tan(y4)
                    y4 = x4 + h * c4
                    d4, td, ta = rate(y4), tan(y4), tan(x4)
                    x4_next = x4 + h6 * (a4 + 2.0 * (b4 + c4) + d4)
                # the stages' x1', x2' summed where they are computed (the same sums
                # in the same order, fewer names: this loop is the prediction's cost)
                a3 = va * ta / ell
                y3 = x3 + h2 * a3
                b3 = vb * tb / ell
                mid_1, mid_2 = vb * cos(y3), vb * sin(y3)
                y3 = x3 + h2 * b3
                c3 = vc * tc / ell
                mid_1, mid_2 = mid_1 + vc * cos(y3), mid_2 + vc * sin(y3)  # b + c
                y3 = x3 + h * c3
                x1 = x1 + h6 * (va * cos(x3) + 2.0 * mid_1 + vd * cos(y3))
                x2 = x2 + h6 * (va * sin(x3) + 2.0 * mid_2 + vd * sin(y3))
                x3 = x3 + h6 * (a3 + 2.0 * (b3 + c3) + vd * td / ell)
                x4 = x4_next
            ends.append((x1, x2, x3, x4))
        return ends

    def _split_steering_motion(self, free, x, u2, speeds, step) -> tuple:
        """:meth:`held_steering_motion` of a batch, the starts where the end stop cannot
        act (``free``) apart from the others: the same numbers, fewer operations."""
        out = [np.empty(len(u2)) for _ in range(4)]
        for rows in (np.flatnonzero(free), np.flatnonzero(~free)):

            def part_of(v, rows=rows):
                return v[rows] if np.ndim(v) else v

            part = self.held_steering_motion(
                *(part_of(v) for v in x), u2[rows],
                [tuple(part_of(v) for v in stage) for stage in speeds], step)
            for whole, values in zip(out, part, strict=True):
                whole[rows] = values
        return tuple(out)

    def _stop_rate(self, u2):
        """x4 -> :meth:`saturated_steer_rate` (x4, u2) for one held rate u2 (for a float
        u2 without the type tests)."""
        if type(u2) is np.ndarray:
            return lambda x4: self.saturated_steer_rate(x4, u2)
        limit, gain = self.max_steer, self.steer_stop_gain
        if u2 > 0.0:

            def rate(x4):
                stop = gain * (limit - x4)
                return stop if stop < u2 else u2
        else:

            def rate(x4):
                stop = -gain * (limit + x4)
                return stop if stop > u2 else u2
        return rate

    def servo_motion(self, x, u1: float, steer_command: float, nominal_speed: float,
                     servo: SteeringServo, duration: float, steps: int) -> list:
        """The extended car after ``duration`` [s] with the jerk u1 and the servo's
        command held (``steer_command`` already quantized): RK4, plain floats.

        The same as :meth:`held_input_motion` with x4' from the servo
        (:meth:`SteeringServo.steer_rate`) instead of a held steering rate.
        """
        return self._held_motion(x, u1, lambda x4: servo.steer_rate(x4, steer_command),
                                 nominal_speed, duration, steps)

    def _held_motion(self, x, u1: float, steer_rate, nominal_speed: float,
                     duration: float, steps: int) -> list:
        """RK4 in plain floats of the extended car with the jerk u1 held and x4' =
        ``steer_rate(x4)``; the one integrator of both predictions above."""
        ell = self.wheelbase
        if type(u1) is np.ndarray:  # a batch: x holds 6 arrays (copied: += below)
            cos, sin, tan = np.cos, np.sin, np.tan
            x1, x2, x3, x4, x5, x6 = (np.array(v, dtype=float) for v in x)
        else:
            cos, sin, tan = math.cos, math.sin, math.tan
            x1, x2, x3, x4, x5, x6 = (float(v) for v in x)
        h = duration / steps
        h2, h6 = 0.5 * h, h / 6.0
        v_r = nominal_speed
        for _ in range(steps):
            # stages of (x1, x2, x3, x4, x5); x6' = u1 is held (x6, x5 polynomials)
            b5 = x6 + h2 * u1  # x6 at the middle stages, x5' there
            v = v_r + x5
            a3, a4 = v * tan(x4) / ell, steer_rate(x4)
            a1, a2 = v * cos(x3), v * sin(x3)
            y3, y4, v = x3 + h2 * a3, x4 + h2 * a4, v_r + x5 + h2 * x6
            b3, b4 = v * tan(y4) / ell, steer_rate(y4)
            b1, b2 = v * cos(y3), v * sin(y3)
            y3, y4, v = x3 + h2 * b3, x4 + h2 * b4, v_r + x5 + h2 * b5
            c3, c4 = v * tan(y4) / ell, steer_rate(y4)
            c1, c2 = v * cos(y3), v * sin(y3)
            y3, y4, v = x3 + h * c3, x4 + h * c4, v_r + x5 + h * b5
            d3, d4 = v * tan(y4) / ell, steer_rate(y4)
            d1, d2 = v * cos(y3), v * sin(y3)
            x1 += h6 * (a1 + 2.0 * (b1 + c1) + d1)
            x2 += h6 * (a2 + 2.0 * (b2 + c2) + d2)
            x3 += h6 * (a3 + 2.0 * (b3 + c3) + d3)
            x4 += h6 * (a4 + 2.0 * (b4 + c4) + d4)
            x5 += h6 * (x6 + 4.0 * b5 + (x6 + h * u1))
            x6 += h * u1
        return [x1, x2, x3, x4, x5, x6]

    def commands_motion(self, x, commands, nominal_speed: float,
                        servo: SteeringServo | None = None, step: float = 0.01,
                        speed_loop: SpeedLoop | None = None) -> list:
        """The extended car after a sequence of held commands (its own model).

        ``commands`` is ``((t_start, t_stop, u), ...)`` with u = (u1, u2, ...) (u2 a
        steering rate, or with ``servo`` the angle command; further entries ignored), as
        a simulator or a robot's loop reports the commands still pending over a latency;
        with ``speed_loop`` u1 is the speed command. Each is integrated by RK4 with steps
        of at most ``step`` [s] (:meth:`held_input_motion`, :meth:`servo_motion`,
        :meth:`actuated_motion`). Returns 6 floats.
        """
        state = [float(v) for v in x]
        for start, stop, u in commands:
            duration = stop - start
            if duration > 0:
                u1, u2 = float(u[0]), float(u[1])
                steps = max(1, math.ceil(duration / step - 1e-9))
                if speed_loop is not None:
                    state = self.actuated_motion(state, u1, u2, nominal_speed, servo,
                                                 speed_loop, duration, steps)
                elif servo is None:
                    state = self.held_input_motion(state, u1, u2, nominal_speed, duration,
                                                   steps)
                else:
                    state = self.servo_motion(state, u1, u2, nominal_speed, servo, duration,
                                              steps)
        return state

    def servo_rhs(self, x, u1: float, steer_command: float, nominal_speed: float,
                  servo: SteeringServo) -> np.ndarray:
        """The extended car's x' with x4' from the servo (one state, plain floats)."""
        x1, x2, x3, x4, x5, x6 = (float(v) for v in x)
        v = nominal_speed + x5
        return np.array((v * math.cos(x3), v * math.sin(x3), v * math.tan(x4) / self.wheelbase,
                         servo.steer_rate(x4, steer_command), x6, u1))

    def actuated_rhs(self, x, u1: float, u2: float, nominal_speed: float,
                     servo: SteeringServo | None, speed_loop: SpeedLoop | None) -> list:
        """The extended car's x' (one state, plain floats) through its actuators: x4' from
        the servo's angle command u2 (or the held rate u2, saturated), x6' from the speed
        loop's command u1 (or the jerk u1)."""
        x1, x2, x3, x4, x5, x6 = x
        v = nominal_speed + x5
        steer = (self.saturated_steer_rate(x4, u2) if servo is None
                 else servo.steer_rate(x4, u2))
        jerk = u1 if speed_loop is None else speed_loop.jerk(v, x6, u1)
        return [v * math.cos(x3), v * math.sin(x3), v * math.tan(x4) / self.wheelbase, steer,
                x6, jerk]

    def actuated_motion(self, x, u1: float, u2: float, nominal_speed: float,
                        servo: SteeringServo | None, speed_loop: SpeedLoop | None,
                        duration: float, steps: int) -> list:
        """The extended car after ``duration`` [s] with its actuators' commands held
        (:meth:`actuated_rhs`): classical RK4 in ``steps`` equal steps, plain floats.
        With a speed loop the speed is no polynomial in time (the loop's jerk moves with
        it), so all six states take RK4 stages here."""
        x1, x2, x3, x4, x5, x6 = (float(v) for v in x)
        u1, u2 = float(u1), float(u2)
        ell, v_r = self.wheelbase, nominal_speed
        cos, sin, tan = math.cos, math.sin, math.tan
        if servo is None:
            def steer_rate(y4):
                return self.saturated_steer_rate(y4, u2)
        else:
            def steer_rate(y4):
                return servo.steer_rate(y4, u2)
        if speed_loop is None:
            def jerk(y5, y6):
                return u1
        else:
            tau = speed_loop.time_constant
            gain, damping = 1.0 / (tau * tau), 2.0 / tau

            def jerk(y5, y6):
                return gain * (u1 - v_r - y5) - damping * y6
        h = duration / steps

        def rates(y):  # the six derivatives; the position does not enter them
            v = v_r + y[4]
            return (v * cos(y[2]), v * sin(y[2]), v * tan(y[3]) / ell, steer_rate(y[3]), y[5],
                    jerk(y[4], y[5]))

        state = [x1, x2, x3, x4, x5, x6]
        for _ in range(steps):
            a = rates(state)
            b = rates([y + 0.5 * h * r for y, r in zip(state, a, strict=True)])
            c = rates([y + 0.5 * h * r for y, r in zip(state, b, strict=True)])
            d = rates([y + h * r for y, r in zip(state, c, strict=True)])
            state = [y + h / 6.0 * (p + 2.0 * (q + r) + w)
                     for y, p, q, r, w in zip(state, a, b, c, d, strict=True)]
        return state
