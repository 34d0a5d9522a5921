"""Out of the clearance margin: a short motion from a start that lies inside the margin
the planner's plans keep from the obstacles and the workspace edge (issue 9, item 1).

The planner searches in the free space with clearance > ``margin``; a start closer than
that (a random start, or a replan after the tracker drifted) has no plan there. It is
planned out first, along one of a few simple motions: forward or in reverse (when the
car has reverse gear), the steering turned at the full rate to the left, to the right or
held, then held at the angle reached. Each is cut at its first sample with clearance >=
``margin + exit_room`` from both the obstacles and the edge (then, as further
candidates, at ``margin + 5 exit_room``), and kept only if, checked
as a plan by :func:`~pathinvariant.planning.validation.validate_car_plan` (samples at
most 2 mm apart), it comes no closer to the obstacles than the start is, nor closer to
the edge than the start is (each to within the 2 mm of the checks' spacing, and never
into X_u). The shortest motions come first (per exit room). The margin then holds again
for the rest of the plan, which the planner searches from the motion's end as usual.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import State
from pathinvariant.planning.result import MotionPlan
from pathinvariant.planning.validation import validate_car_plan

__all__ = ["start_clearances", "escape_set", "escape_motions", "reversal_roll",
           "roll_positions"]

#: the validation's sample spacing [m]: between its samples the clearance (1-Lipschitz)
#: may dip by up to half of it
_SPACING = 0.002


def start_clearances(unsafe_set, start) -> tuple[float, float]:
    """(obstacle clearance, workspace-edge clearance) [m] of the start position (inf
    without a workspace)."""
    point = np.asarray(start, dtype=float)[:2]
    edge = (float(unsafe_set.workspace.clearance(point))
            if unsafe_set.workspace is not None else math.inf)
    return float(unsafe_set.obstacle_clearance(point)), edge


def escape_set(unsafe_set, start, margin: float):
    """X_u grown by min(margin, c - 2 mm) around the obstacles and shrunk by the same
    for the edge, c the start's clearance from each: the set a motion out of the margin
    must avoid (no closer than the start, to within the checks' spacing)."""
    obstacle, edge = start_clearances(unsafe_set, start)
    grow = [min(margin, max(c - _SPACING, 0.0)) for c in (obstacle, edge)]
    return unsafe_set.inflated(grow[0], grow[1] if math.isfinite(edge) else 0.0)


def escape_motions(problem, unsafe_set, start, margin: float, *, speed: float,
                   reverse: bool, length: float = 1.0, exit_room: float = 0.01) -> list:
    """Motions from ``start`` out of the margin, shortest first (see the module docstring).

    Parameters
    ----------
    problem : CarPlanningProblem
        For its closed-form propagation, steering-rate limit and target (any X_u).
    unsafe_set : UnsafeSet
        The real X_u (no margin).
    start : array_like (4,)
    margin : float
        The planner's clearance margin [m].
    speed : float
        |v| of the motion [m/s].
    reverse : bool
        Whether reverse motions are tried too.
    length : float
        Longest motion [m].
    exit_room : float
        The motion ends this far [m] outside the margin; then, as the next candidates,
        five times as far.

    Returns
    -------
    list of MotionPlan
        Possibly empty; the planner tries them in order.
    """
    start = np.asarray(start, dtype=float)
    avoid = escape_set(unsafe_set, start, margin)
    rate = problem.steer_rate_limit
    car = problem.car
    duration = length / speed
    found = []
    # cut with exit_room first, then with five times as much (more room for the search
    # that follows: 1 cm beside the edge may leave no turn but a long K-turn)
    for room in (exit_room, 5.0 * exit_room):
        cut = []
        for gear in ((1.0, -1.0) if reverse else (1.0,)):
            for omega in (0.0, rate, -rate):
                plan = _cut_outside(_motion(problem, start, gear * speed, omega, duration),
                                    unsafe_set, margin + room)
                if plan is None:
                    continue
                check = validate_car_plan(
                    plan, car, avoid, problem.target, speed_bounds=(speed, speed),
                    steer_rate_limit=rate,
                    reverse_speed_bounds=(speed, speed) if reverse else None, spacing=_SPACING)
                # its end is not in X_f in general, and it may end reversing (a cusp follows)
                if check.safe:
                    cut.append(plan)
        found += sorted(cut, key=MotionPlan.position_length)
    return found


def _motion(problem, start, v, omega, duration) -> MotionPlan:
    """The steering turned at ``omega`` until its limit (or for ``duration``), then held,
    for ``duration`` [s] in all, at speed v: a plan of one or two edges."""
    steer = float(start[State.STEER])
    limit = problem.car.max_steer
    turn = duration
    if omega != 0:
        turn = min(duration, max(((limit if omega > 0 else -limit) - steer) / omega, 0.0))
    edges = [(omega, turn)] if turn > 0 else []
    if duration - turn > 0:
        edges.append((0.0, duration - turn))
    t, states, inputs, knots = [0.0], [start], [], [0]
    x = start
    for w, length in edges:
        times, pieces = problem.propagate(x, np.array([[v, w]]), np.array([length]))
        t.extend(t[-1] + times[0, 1:])
        states.extend(pieces[0, 1:])
        inputs.extend([(v, w)] * (len(times[0]) - 1))
        knots.append(len(t) - 1)
        x = pieces[0, -1]
    inputs.append(inputs[-1])
    return MotionPlan(t=np.asarray(t), j=np.zeros(len(t), dtype=np.int64),
                      states=np.asarray(states), inputs=np.asarray(inputs, dtype=float),
                      knots=np.asarray(knots, dtype=np.int64))


def _cut_outside(plan: MotionPlan, unsafe_set, room: float) -> MotionPlan | None:
    """The plan up to its first sample with clearance >= ``room`` from the obstacles and
    the edge; None if it has none (or only the start)."""
    points = plan.states[:, :2]
    clear = np.asarray(unsafe_set.obstacle_clearance(points)) >= room
    if unsafe_set.workspace is not None:
        clear &= np.asarray(unsafe_set.workspace.clearance(points)) >= room
    if not clear[1:].any():
        return None
    end = int(np.argmax(clear[1:])) + 1
    knots = np.asarray(plan.knots)
    keep = knots[knots < end]
    inputs = np.array(plan.inputs[:end + 1])
    inputs[-1] = inputs[-2]
    return MotionPlan(t=plan.t[:end + 1], j=plan.j[:end + 1], states=plan.states[:end + 1],
                      inputs=inputs, knots=np.concatenate([keep, [end]]))


def reversal_roll(speed: float, reverse_speed: float, time_constant: float) -> float:
    """How far [m] a car moving forward at ``speed`` [m/s] (no acceleration) rolls on while
    a critically damped speed servo with time constant tau [s] takes it to
    -``reverse_speed``: v(t) = -r + (v0 + r)(1 + u) e^{-u}, u = t / tau, is zero where
    (1 + u) e^{-u} = r / (v0 + r), and the roll is

        d = -r tau u + (v0 + r) tau (2 - (2 + u) e^{-u}).

    0 for a car at rest (or reversing)."""
    v0, r, tau = float(speed), float(reverse_speed), float(time_constant)
    if v0 <= 0:
        return 0.0
    level = r / (v0 + r)
    lo, hi = 0.0, 60.0  # (1 + u) e^{-u} falls from 1 to ~0 on [0, 60]
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (1 + mid) * math.exp(-mid) > level else (lo, mid)
    u = 0.5 * (lo + hi)
    return -r * tau * u + (v0 + r) * tau * (2.0 - (2.0 + u) * math.exp(-u))


def roll_positions(car, start, speed: float, reverse_speed: float, time_constant: float,
                   steer_rate: float, spacing: float = 0.002) -> np.ndarray:
    """Positions (M, 2) of the roll of :func:`reversal_roll` from ``start`` (x1..x4), the
    steering turned at ``steer_rate`` [rad/s] (0: held) within the car's limit, at most
    ``spacing`` [m] apart: the kinematic car (paper eq. (car_robot)) under the servo's
    speed v(t) = -r + (v0 + r)(1 + u) e^{-u}, u = t / tau, until it stops (RK4 in time,
    steps of at most spacing / v0)."""
    v0, r, tau = float(speed), float(reverse_speed), float(time_constant)
    x = np.array(start[:4], dtype=float)
    points = [x[:2].copy()]
    if v0 <= 0:
        return np.array(points)
    level = r / (v0 + r)
    lo, hi = 0.0, 60.0  # the stop: (1 + u) e^{-u} = r / (v0 + r)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (1 + mid) * math.exp(-mid) > level else (lo, mid)
    stop = 0.5 * (lo + hi) * tau
    steps = max(1, math.ceil(stop * v0 / spacing))
    h = stop / steps

    def rhs(t, y):
        v = -r + (v0 + r) * (1.0 + t / tau) * math.exp(-t / tau)
        w = car.saturated_steer_rate(float(y[3]), float(steer_rate))
        return np.array([v * math.cos(y[2]), v * math.sin(y[2]),
                         v * math.tan(y[3]) / car.wheelbase, w])

    t = 0.0
    for _ in range(steps):
        k1 = rhs(t, x)
        k2 = rhs(t + h / 2, x + h / 2 * k1)
        k3 = rhs(t + h / 2, x + h / 2 * k2)
        k4 = rhs(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        points.append(x[:2].copy())
    return np.array(points)
