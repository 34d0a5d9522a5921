"""How long kappa_1 takes to drive a motion plan: the plan's clock as the car keeps it.

A plan carries its own clock, the retimed speed profile
(:func:`~pathinvariant.planning.shortcut.speed_profile`), and lasts T_plan. Pure pursuit
follows the plan by arc length, not by time, and kappa_1's speed servo lags its command.
Three things cost the car time the plan's clock does not have:

- a start that moves forward while its plan begins in reverse rolls on, stops and
  comes back (the planner checks that roll against X_u);
- each cusp: the servo stops the car and starts it again from the cusp speed;
- the plan's last leg inside U0, where kappa_1 commands v_r instead of the plan's
  cruise speed (:meth:`ClosedLoop._control`), so that the car enters D_1's speed band.

On paper-circle-center (seed 61, sample 65: a 9.2 m plan with three cusps) they added
up to 4.3 s, more than the 3 s ``replan_after`` allows: the supervisor counted a plan
the car was tracking to within 0.13 m as overdue (Assumption 3 failed). The overdue
deadline therefore counts from the *driven duration* T_drive computed here.

The model is the car on its plan (its nearest plan point is its carried progress), in
one dimension: d, the distance along the current leg from its start in the leg's gear;
v, the car's signed speed; a = v'. The progress is s = s_leg + clip(d, 0, L_leg) (a car
rolling away from a leg stays at its start, as pure pursuit's nearest point does), the
command c = the tracker's speed at s (:meth:`PurePursuit.speed_at`), v_r on the last leg
where the plan lies inside U0, and

    d' = g v,   v' = a,   a' = servo.jerk(v, a, c)

with g = +-1 the leg's gear. A leg is done once s is within the tracker's cusp tolerance
of its end; the car is then L_leg - d along the next leg (it goes back the way it came).
T_drive is the time s reaches the plan's end (semi-implicit Euler, steps of ``step``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["driven_duration", "inside_u0"]


def driven_duration(tracker, plan_length: float, servo, speed: float, accel: float, *,
                    inside=None, nominal_speed: float = 0.0, step: float = 0.01,
                    limit: float = 600.0) -> float | None:
    """T_drive [s]: when the car reaches the end of its plan (see the module docstring);
    None if the model has not reached it after ``limit`` seconds (a command that stops
    the car short of the end: the caller falls back to the plan's own clock).

    Parameters
    ----------
    tracker : PurePursuit
        kappa_1 of the plan (its positions may continue past the plan's end).
    plan_length : float
        Arc length [m] of the plan itself.
    servo : SpeedLoop
        kappa_1's speed servo (its jerk law, braking included).
    speed, accel : float
        The car's speed [m/s] and acceleration [m/s^2] when the plan starts.
    inside : ndarray of bool, optional
        Per tracker point: the plan lies inside U0 there (the command on the last leg
        is ``nominal_speed``); None: nowhere.
    nominal_speed : float
        v_r [m/s].
    step : float
        Integration step [s].
    limit : float
        Longest T_drive [s] integrated.
    """
    begin = [float(tracker.arc[k]) for k in tracker.leg_start]
    end = [float(tracker.arc[k]) for k in tracker.leg_end]
    gears = [math.copysign(1.0, float(tracker.speeds[k])) for k in tracker.leg_start]
    final = len(end) - 1
    tolerance = float(tracker.cusp_tolerance)
    leg, d, v, a, t = 0, 0.0, float(speed), float(accel), 0.0
    while t < limit:
        length = end[leg] - begin[leg]
        s = begin[leg] + min(max(d, 0.0), length)
        if leg == final and s >= plan_length:
            return t
        if leg < final and s >= end[leg] - tolerance:
            leg, d = leg + 1, length - d  # past the cusp: back the way it came
            continue
        c, i = tracker.speed_at(s, leg)
        if leg == final and inside is not None and inside[i]:
            c = nominal_speed
        gear = gears[leg]
        a += step * float(servo.jerk(v, a, c))
        v += step * a
        d += step * gear * v
        t += step
    return None


def inside_u0(path, points, leave_distance: float) -> np.ndarray:
    """Per point (N, 2): its distance to the path is below ``leave_distance`` (U0)."""
    return np.asarray(path.foot(np.asarray(points, dtype=float)).distance) < leave_distance
