"""The terminal phase at the end of an open path: slow down on the path, stop at its end.

kappa_0 cannot stop the car: its barrier keeps eta2 >= delta > 0, and the decoupling
matrix is singular at speed 0. So the supervisor hands the car over, near the end, to
this controller, kappa_end = (u1, u2) for the extended car (docs/mathematics.md, "The
end of an open path"):

- along the path, the remaining arc length d, the speed v = v_r + x5 and the
  acceleration a = x6 form a chain of three integrators e = -d, e' = v, e'' = a,
  e''' = u1 (exact on the path, where d' = -v). The law
  ``u1 = -(p^3 e + 3 p^2 v + 3 p a)`` puts its three poles at -p;
- across the path, the steering follows the path's curvature, x4 -> delta* with
  ``delta* = atan(l (kappa(lam) - k_y e_y - k_h e_h))`` (e_y the signed distance to the
  left of the path, e_h the heading error) and
  ``u2 = d/dt atan(l kappa(lam)) + k_s (delta* - x4)``. On the path (e_y = e_h = 0 and
  x4 = atan(l kappa)) the car stays on it at any speed profile.

Entered, on the path (distance <= ``entry_distance``, heading error <= ``entry_heading``),
when d <= D(v, a; p) = max(v / p, (a + 2 p v) / p^2) with a >= -p v. A car that comes
onto the path late, with d < D already, gets the larger rate p' with D(v, a; p') = d
(:meth:`TerminalStop.rate_for`, kept in the supervisor's memory). From there e stays < 0
and v > 0 for all time and (e, v, a) -> 0 like t^2 exp(-p' t): the car rests at the end
point, never past it, never backing up (the proof is in the docs, the tests check it).

Under a zero-order hold (``steering``: the run's sampled-data kappa_0) both laws are
redesigned for the period T (docs/sampled_data.md, "The stop at the end of an open
path"): u1 places the poles of the exactly sampled chain at exp(-p T)
(:func:`held_stop_gains`), and the steering is planned by kappa_0's own prediction with
that u1 held (three held steering rates or servo angles meeting the finite-time target
of the transverse chain); below ``steering_min_speed`` the continuous lateral law is
held.
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass

import numpy as np

from pathinvariant.car import Car, State
from pathinvariant.control.sampled import SampledLocalController

__all__ = ["TerminalStop", "held_stop_gains"]


@dataclass(frozen=True)
class TerminalStop:
    """kappa_end: bring the car to rest at the end point of an open path, on the path.

    Parameters
    ----------
    car : Car
    path : Path
        An open path; the end is sigma(lam_max), the end in the direction of travel.
    nominal_speed : float
        v_r [m/s] (speed = v_r + x5).
    rate : float, default 1
        p [1/s], the triple pole of the longitudinal chain.
    lateral_gains : (float, float), default (25, 10)
        (k_y [1/m^2], k_h [1/m]): the curvature correction per metre of distance and per
        radian of heading error (critically damped in arc length).
    steer_gain : float, default 40
        k_s [1/s]: how fast x4 follows delta*.
    entry_distance : float, default 1e-5
        Largest distance to the path [m] at which the terminal phase may begin.
    entry_heading : float, default 1e-3
        Largest heading error [rad] at which it may begin.
    steering : SampledLocalController, optional
        The sampled-data kappa_0 of the run (its car model, transverse law, period and
        servo): kappa_end is then designed for its hold (docs/sampled_data.md, "The
        stop at the end of an open path"). None: the continuous law.
    steering_min_speed : float, default 0.05
        Below this speed [m/s] the sampled kappa_end steers by the continuous law
        (kappa_0's decoupling L_g2 L_f^2 alpha ~ v^2 vanishes at rest).
    servo : SteeringServo, optional
        The steering is commanded by an angle (``steer_angle``): u2 is the angle command.
    speed_loop : SpeedLoop, optional
        The speed is commanded through this loop (``speed_interface: speed``): u1 is the
        speed command (sampled: placed on the loop's own sampled chain; continuous: the
        command whose loop jerk at the sample is the law's).
    """

    car: Car
    path: object
    nominal_speed: float
    rate: float = 1.0
    lateral_gains: tuple = (25.0, 10.0)
    steer_gain: float = 40.0
    entry_distance: float = 1e-5
    entry_heading: float = 1e-3
    steering: object = None
    steering_min_speed: float = 0.05
    servo: object = None
    speed_loop: object = None

    def __post_init__(self) -> None:
        if self.path.domain.periodic:
            raise ValueError(f"path = {self.path!r}: expected an open path (a closed path "
                             "never ends)")
        for name, value in (("rate", self.rate), ("steer_gain", self.steer_gain),
                            ("lateral_gains[0]", self.lateral_gains[0]),
                            ("lateral_gains[1]", self.lateral_gains[1])):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a finite number > 0")
        # the arc length from each knot of lam to the end, once (Gauss-Legendre, 8 nodes
        # a piece): remaining() is then a cubic Hermite interpolation between knots, in
        # floats (a guard evaluated at every control instant)
        lam_min, lam_max = self.path.domain.lam_min, self.path.domain.lam_max
        if not (math.isfinite(lam_min) and math.isfinite(lam_max)):
            raise ValueError(f"path domain [{lam_min}, {lam_max}]: expected a bounded open "
                             "path (an unbounded one never ends)")
        spacing = max(1.0 / 128.0, (lam_max - lam_min) / 2**16)
        knots = np.unique(np.concatenate(
            [[lam_min], np.arange(math.ceil(lam_min / spacing) * spacing, lam_max, spacing),
             [lam_max]]))
        nodes, weights = np.polynomial.legendre.leggauss(8)
        pieces = self._pieces(knots[:-1], knots[1:], nodes, weights)
        after = np.concatenate([np.cumsum(pieces[::-1])[::-1], [0.0]])
        speeds = np.asarray(self.path.speed(knots), dtype=float)
        if not (math.isfinite(self.steering_min_speed) and self.steering_min_speed >= 0):
            raise ValueError(f"steering_min_speed = {self.steering_min_speed!r}: expected a "
                             "speed >= 0 [m/s]")
        if self.steering is not None:
            object.__setattr__(self, "_planner", _StopSteering.like(self.steering))
        object.__setattr__(self, "_knots", knots.tolist())
        object.__setattr__(self, "_after", after.tolist())
        object.__setattr__(self, "_speeds", speeds.tolist())

    def _pieces(self, lo, hi, nodes, weights) -> np.ndarray:
        """Arc length of sigma over each [lo_i, hi_i] (Gauss-Legendre, 8 nodes)."""
        half, mid = 0.5 * (hi - lo), 0.5 * (hi + lo)
        grid = mid[:, None] + half[:, None] * nodes[None, :]
        return np.sum(half[:, None] * weights[None, :] * self.path.speed(grid), axis=1)

    @property
    def end_point(self) -> np.ndarray:
        """sigma(lam_max) [m]."""
        return np.asarray(self.path.point(self.path.domain.lam_max), dtype=float)

    def remaining(self, lam: float) -> float:
        """Arc length d from sigma(lam) to the end [m].

        The cubic Hermite interpolant of d between the knots (spaced <= 1/64 in lam),
        from d and its slope -|sigma'| at the knots: exact at the knots, between them
        within h^4 / 384 times the largest fourth derivative of d (~1e-11 m where
        |sigma'| and its derivatives are of order 1).
        """
        knots = self._knots
        if lam >= knots[-1]:
            return 0.0
        if lam <= knots[0]:
            return self._after[0]
        k = bisect.bisect_right(knots, lam)  # knots[k - 1] <= lam < knots[k]
        a, b = knots[k - 1], knots[k]
        h = b - a
        tau = (lam - a) / h
        tau2 = tau * tau
        tau3 = tau2 * tau
        return ((2.0 * tau3 - 3.0 * tau2 + 1.0) * self._after[k - 1]
                + (3.0 * tau2 - 2.0 * tau3) * self._after[k]
                - h * ((tau3 - 2.0 * tau2 + tau) * self._speeds[k - 1]
                       + (tau3 - tau2) * self._speeds[k]))

    def _along(self, x) -> tuple[float, float, float]:
        """(d, v, a) at the car state x."""
        foot = self.path.foot(x[: State.HEADING])
        return (self.remaining(float(foot.lam)),
                self.nominal_speed + float(x[State.SPEED_OFFSET]), float(x[State.ACCEL]))

    def entry_guard(self, x, foot=None) -> float:
        """>= 0 exactly where the terminal phase may begin: on the path (distance and
        heading error within the entry bounds), d <= D(v, a; p) and a >= -p v. ``foot``:
        ``path.foot(x[:2])`` if the caller has it."""
        foot = self.path.foot(x[: State.HEADING]) if foot is None else foot
        d = self.remaining(float(foot.lam))
        v = self.nominal_speed + float(x[State.SPEED_OFFSET])
        a = float(x[State.ACCEL])
        p = self.rate
        heading = float(x[State.HEADING])
        tx, ty = float(foot.tangent[0]), float(foot.tangent[1])
        alignment = math.cos(heading) * tx + math.sin(heading) * ty
        reach = max(v / p, (a + 2.0 * p * v) / p**2)
        return min(reach - d, a + p * v, self.entry_distance - float(foot.distance),
                   alignment - math.cos(self.entry_heading))

    def rate_for(self, x) -> float:
        """p' = max(p, v / d, (v + sqrt(v^2 + a d)) / d): the rate with D(v, a; p') <= d
        at the state x where the terminal phase begins [1/s]."""
        d, v, a = self._along(x)
        if d <= 0:
            return self.rate
        late = (v + math.sqrt(max(v * v + a * d, 0.0))) / d
        return max(self.rate, v / d, late)

    def __call__(self, t: float, x, rate: float | None = None) -> tuple[float, float]:
        """kappa_end(t, x) -> (u1, u2) for the 6-state x, with the rate p' of
        :meth:`rate_for` (default: p). Continuous (``steering`` None): the laws of the
        module notes. Sampled: u1 from :func:`held_stop_gains` and u2 planned by
        ``steering`` over the period on the car's model. With a ``servo`` u2 is the
        servo's angle command."""
        foot = self.path.foot(x[: State.HEADING])
        e = -self.remaining(float(foot.lam))
        v = self.nominal_speed + float(x[State.SPEED_OFFSET])
        a = float(x[State.ACCEL])
        p = self.rate if rate is None else float(rate)
        u2 = self._lateral(x, foot, v)
        if self.steering is None:
            u1 = -(p**3 * e + 3.0 * p**2 * v + 3.0 * p * a)
            if self.speed_loop is not None:  # the loop's jerk is u1 at the sample
                u1 = self.speed_loop.command_for(v, a, u1)
        else:
            loop = self.speed_loop
            k1, k2, k3 = held_stop_gains(p, self.steering.period,
                                         None if loop is None else loop.time_constant)
            u1 = -(k1 * e + k2 * v + k3 * a)
            if v >= self.steering_min_speed:
                # kappa_0's sampled design with this u1 (not its speed floor): the held
                # steering whose predicted transverse state after three periods meets
                # the finite-time target; the continuous u2 is its first guess
                return u1, self._planner._step(np.asarray(x, dtype=float), u1, u2)[1]
        if self.servo is not None:  # the servo starts at x4' = u2
            u2 = self.servo.command(float(x[State.STEER]) + self.servo.time_constant * u2,
                                    self.car.max_steer)
        return u1, u2

    def _lateral(self, x, foot, v: float) -> float:
        """u2 of the continuous law: x4 -> delta* with the curvature's feedforward."""
        lam = float(foot.lam)
        ell = self.car.wheelbase
        tx, ty = float(foot.tangent[0]), float(foot.tangent[1])
        px, py = float(x[State.PX]), float(x[State.PY])
        point = np.asarray(foot.point, dtype=float)
        e_y = -ty * (px - point[0]) + tx * (py - point[1])  # signed, > 0 left of travel
        heading = float(x[State.HEADING])
        e_h = math.atan2(math.sin(heading) * tx - math.cos(heading) * ty,
                         math.cos(heading) * tx + math.sin(heading) * ty)
        d = np.asarray(self.path.derivatives(lam, 3), dtype=float)
        (x1, y1), (x2, y2), (x3, y3) = d[1], d[2], d[3]
        speed2 = x1 * x1 + y1 * y1
        cross = x1 * y2 - y1 * x2
        kappa = cross / speed2**1.5
        dkappa = (x1 * y3 - y1 * x3) / speed2**1.5 - 3.0 * cross * (x1 * x2 + y1 * y2) \
            / speed2**2.5  # d kappa / d lam
        lam_rate = v * math.cos(e_h) / math.sqrt(speed2)  # d lam / dt, on the path
        feedforward = ell * dkappa * lam_rate / (1.0 + (ell * kappa) ** 2)
        k_y, k_h = self.lateral_gains
        target = math.atan(ell * (kappa - k_y * e_y - k_h * e_h))
        limit = self.car.max_steer
        target = min(max(target, -limit), limit)
        return feedforward + self.steer_gain * (target - float(x[State.STEER]))


class _StopSteering(SampledLocalController):
    """The sampled kappa_0's steering plan for a given held u1, without its speed floor
    (kappa_end brings the speed to 0 on purpose; its own law keeps v > 0)."""

    @classmethod
    def like(cls, sampled: SampledLocalController) -> _StopSteering:
        if not isinstance(sampled, SampledLocalController):
            raise TypeError(f"steering = {sampled!r}: expected a SampledLocalController")
        return cls(sampled.continuous, sampled.period,
                   prediction_step=sampled.prediction_step, min_speed=0.0,
                   tolerance=sampled.tolerance, max_iterations=sampled.max_iterations,
                   accept_residual=sampled.accept_residual, servo=sampled.servo,
                   speed_loop=sampled.speed_loop)

    def _speed_floor(self, u1: float, x: list) -> tuple:
        return u1, False  # kappa_end's own u1 (jerk or speed command), as it is


@functools.lru_cache(maxsize=64)  # a pure function of floats, called every period
def held_stop_gains(rate: float, period: float,
                    speed_time_constant: float | None = None) -> tuple[float, float, float]:
    """(k1, k2, k3) of the held tangential input u1 = -(k1 e + k2 v + k3 a).

    The chain e' = v, v' = a, a' = u1 (jerk), or with a speed loop of lag tau
    (``speed_time_constant``, :class:`~pathinvariant.car.SpeedLoop`)
    a' = (u1 - v) / tau^2 - 2 a / tau (u1 the speed command), sampled exactly over the
    period T (A, B from the matrix exponential), gets the triple eigenvalue
    z = exp(-p T): the continuous loop's poles -p, sampled. Ackermann's formula,
    K = (0, 0, 1) C^-1 (A - z I)^3 with C = [B, AB, A^2 B]. For the jerk K tends to
    (p^3, 3 p^2, 3 p) as T -> 0.
    """
    T = float(period)
    z = math.exp(-float(rate) * T)
    flow = np.zeros((4, 4))  # (e, v, a, u1): e' = v, v' = a, a' = ...
    flow[0, 1] = flow[1, 2] = 1.0
    if speed_time_constant is None:
        flow[2, 3] = 1.0
    else:
        tau = float(speed_time_constant)
        flow[2, 1], flow[2, 2], flow[2, 3] = -1.0 / tau**2, -2.0 / tau, 1.0 / tau**2
    from scipy.linalg import expm  # here: only a run that stops at a path's end needs it

    step = expm(flow * T)
    a, b = step[:3, :3], step[:3, 3]
    controllability = np.column_stack([b, a @ b, a @ a @ b])
    shifted = a - z * np.eye(3)
    row = np.linalg.solve(controllability.T, np.array([0.0, 0.0, 1.0]))
    gains = row @ shifted @ shifted @ shifted
    return float(gains[0]), float(gains[1]), float(gains[2])
