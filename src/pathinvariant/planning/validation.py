"""Independent validation of a car motion plan.

A plan is accepted only if re-simulating the car from its start with the plan's inputs
reproduces it and the re-simulated motion satisfies Problem 2: inputs within bounds
(forward speeds in (0, v_max], reverse ones, where the car has reverse gear, in
[-r_max, 0); the last edge forward, as kappa_0 takes over a car moving forward),
|x4| <= x4_max throughout, every sample (at most ``spacing`` apart along the path)
outside the closed unsafe set X_u (obstacles and the outside of the workspace), and the
end in X_f.

The re-simulation is the classical fixed-step RK4 of eq. (car_robot) at step
h <= ``dt`` (and h |v| <= ``spacing``), edge after edge, each edge starting from the
re-simulated end of the previous one. The kinematic car is triangular: x4' = omega,
x3' = v tan(x4)/l depends on x4 only, (x1', x2') = v (cos x3, sin x3) on x3 only. So the
RK4 recursion of each component is a cumulative sum over steps of stage slopes that
depend only on the components before it, and it is evaluated for all steps of an edge at
once -- the same numbers as a step-by-step loop (the tests check this against a loop
over :meth:`pathinvariant.Car.kinematic_rhs`). This shares no code with the planner's
closed-form propagation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathinvariant.car import State

__all__ = ["PlanValidation", "validate_car_plan", "resimulate_car_plan"]


@dataclass(frozen=True)
class PlanValidation:
    """Result of :func:`validate_car_plan`.

    Attributes
    ----------
    valid : bool
        Everything below holds, including ``reached``.
    safe : bool
        Dynamics, input bounds, steering limit and X_u all fine (the end may miss X_f,
        and the last edge may reverse).
    reached : bool
        The re-simulated end lies in X_f.
    message : str
        "ok" or the first problem found.
    min_clearance : float
        Smallest clearance to X_u over the re-simulated samples [m].
    end_distance, end_heading_error : float
        Of the re-simulated end to the path [m] / its direction of travel [rad].
    max_deviation : float
        Largest position difference between plan and re-simulation at the plan's
        samples [m].
    max_abs_steer : float
        [rad].
    samples : int
        Number of re-simulated samples checked.
    max_spacing : float
        Largest distance between consecutive re-simulated positions [m].
    """

    valid: bool
    safe: bool
    reached: bool
    message: str
    min_clearance: float
    end_distance: float
    end_heading_error: float
    max_deviation: float
    max_abs_steer: float
    samples: int
    max_spacing: float


def resimulate_car_plan(plan, car, *, dt: float = 0.005, spacing: float = 0.002):
    """RK4 re-simulation of a car plan from its start and its inputs.

    Each edge is :func:`_rk4_edge` from the end of the one before. The edges with the
    same number of steps are integrated together (:func:`_rk4_edges`): x4 is linear
    in time, so every edge's start is known before any step, and the heading and the
    position of an edge depend on the ones before it only through their start value;
    the three chains of start values are carried in edge order, with the additions of
    the edge-by-edge integration. The states are those of the edge-by-edge one, bit
    for bit.

    Returns
    -------
    t : ndarray (M,)
    states : ndarray (M, 4)
    at_plan : ndarray (N, 4)
        The re-simulated states at the plan's own sample times.
    """
    knots = np.asarray(plan.knots)
    x = np.array(plan.states[0], dtype=float)
    edges = []  # (v, omega, h, n, per_sample) of each edge
    for a, b in zip(knots[:-1], knots[1:], strict=True):
        v, omega = (float(u) for u in plan.inputs[a])
        duration = float(plan.t[b] - plan.t[a])
        n_plan = int(b - a)
        h_max = min(dt, spacing / max(abs(v), 1e-12))
        per_sample = max(int(math.ceil(duration / n_plan / h_max)), 1) if duration > 0 else 1
        n = n_plan * per_sample
        edges.append((v, omega, duration / n, n, per_sample))
    steps = _rk4_edges(x, edges, car.wheelbase)
    t_all = [np.array([plan.t[0]])]
    x_all = [x[None, :]]
    at_plan = [x[None, :]]
    for a, (_, _, h, n, per_sample), piece in zip(knots[:-1], edges, steps, strict=True):
        t_all.append(plan.t[a] + h * np.arange(1, n + 1))
        x_all.append(piece[1:])
        at_plan.append(piece[per_sample::per_sample])
    return np.concatenate(t_all), np.concatenate(x_all), np.concatenate(at_plan)


def _rk4_edge(x0, v, omega, h, n, wheelbase):
    """n RK4 steps of size h of eq. (car_robot) with constant (v, omega); (n + 1, 4)."""
    k = np.arange(n + 1)
    # x4: linear in time; the RK4 stages hit it exactly
    steer = x0[State.STEER] + omega * h * k
    s1 = v * np.tan(steer[:-1]) / wheelbase
    s2 = v * np.tan(steer[:-1] + 0.5 * h * omega) / wheelbase  # = stage 3
    s4 = v * np.tan(steer[1:]) / wheelbase
    heading = x0[State.HEADING] + np.concatenate([[0.0], np.cumsum(h / 6.0 * (s1 + 4 * s2 + s4))])
    th = heading[:-1]
    # x3 at the four RK4 stages: x3_k, x3_k + h/2 k1, x3_k + h/2 k2, x3_k + h k3
    stages = np.stack([th, th + 0.5 * h * s1, th + 0.5 * h * s2, th + h * s2])
    weights = np.array([1.0, 2.0, 2.0, 1.0]) * (h / 6.0 * v)
    dx = weights @ np.cos(stages)
    dy = weights @ np.sin(stages)
    out = np.empty((n + 1, 4))
    out[:, State.PX] = x0[State.PX] + np.concatenate([[0.0], np.cumsum(dx)])
    out[:, State.PY] = x0[State.PY] + np.concatenate([[0.0], np.cumsum(dy)])
    out[:, State.HEADING] = heading
    out[:, State.STEER] = steer
    return out


def _rk4_edges(x0, edges, wheelbase) -> list:
    """:func:`_rk4_edge` of consecutive edges (v, omega, h, n, ...) from x0, each from
    the end of the one before: a list of (n + 1, 4) arrays, the same bits."""
    if not edges:
        return []
    groups: dict = {}  # step count -> the edges with it, in order
    for e, edge in enumerate(edges):
        groups.setdefault(edge[3], []).append(e)
    place = [(0, 0)] * len(edges)  # edge -> (its step count, its row in the group)
    for n, rows in groups.items():
        for k, e in enumerate(rows):
            place[e] = (n, k)
    # x4 is linear: each edge's start steering, as _rk4_edge's last x4 of the one before
    steer0 = [float(x0[State.STEER])]
    for _, omega, h, n, *_ in edges:
        steer0.append(steer0[-1] + omega * h * float(n))
    parts = {}
    for n, rows in groups.items():  # heading increments, by edges of n steps
        v, omega, h = (np.array([edges[e][i] for e in rows])[:, None] for i in range(3))
        steer = np.array([steer0[e] for e in rows])[:, None] + omega * h * np.arange(n + 1)
        s1 = v * np.tan(steer[:, :-1]) / wheelbase
        s2 = v * np.tan(steer[:, :-1] + 0.5 * h * omega) / wheelbase  # = stage 3
        s4 = v * np.tan(steer[:, 1:]) / wheelbase
        turned = np.cumsum(h / 6.0 * (s1 + 4 * s2 + s4), axis=1)
        parts[n] = (v, h, steer, s1, s2, turned, turned[:, -1].tolist())
    heading0 = [float(x0[State.HEADING])]  # the heading chain, in edge order
    for n, k in place:
        heading0.append(heading0[-1] + parts[n][-1][k])
    moves = {}
    for n, rows in groups.items():
        v, h, steer, s1, s2, turned, _ = parts[n]
        heading = np.array([heading0[e] for e in rows])[:, None] + np.concatenate(
            [np.zeros((len(rows), 1)), turned], axis=1)
        th = heading[:, :-1]
        # x3 at the four RK4 stages: x3_k, x3_k + h/2 k1, x3_k + h/2 k2, x3_k + h k3
        stages = np.stack([th, th + 0.5 * h * s1, th + 0.5 * h * s2, th + h * s2], axis=1)
        weights = np.array([1.0, 2.0, 2.0, 1.0]) * (h / 6.0 * v)  # (G, 4)
        cos, sin = np.cos(stages), np.sin(stages)
        dx = np.cumsum(np.stack([weights[g] @ cos[g] for g in range(len(rows))]), axis=1)
        dy = np.cumsum(np.stack([weights[g] @ sin[g] for g in range(len(rows))]), axis=1)
        moves[n] = (heading, steer, dx, dy, dx[:, -1].tolist(), dy[:, -1].tolist())
    px, py = [float(x0[State.PX])], [float(x0[State.PY])]  # the position chain
    for n, k in place:
        px.append(px[-1] + moves[n][4][k])
        py.append(py[-1] + moves[n][5][k])
    out = [None] * len(edges)
    for n, rows in groups.items():
        heading, steer, dx, dy, _, _ = moves[n]
        pieces = np.empty((len(rows), n + 1, 4))
        pieces[:, 0, State.PX] = [px[e] for e in rows]
        pieces[:, 0, State.PY] = [py[e] for e in rows]
        pieces[:, 1:, State.PX] = pieces[:, :1, State.PX] + dx
        pieces[:, 1:, State.PY] = pieces[:, :1, State.PY] + dy
        pieces[:, :, State.HEADING] = heading
        pieces[:, :, State.STEER] = steer
        for k, e in enumerate(rows):
            out[e] = pieces[k]
    return out


def validate_car_plan(plan, car, unsafe_set, target, *, speed_bounds, steer_rate_limit,
                      reverse_speed_bounds=None, start=None, dt: float = 0.005,
                      spacing: float = 0.002, tolerance: float = 1e-4) -> PlanValidation:
    """Check a car plan independently of the planner that made it.

    Parameters
    ----------
    plan : MotionPlan
    car : pathinvariant.Car
    unsafe_set : UnsafeSet
    target : TargetSet
    speed_bounds : (float, float)
        The search's forward speeds [m/s]; a plan may drive forward at any speed in
        (0, v_max] (retimed plans slow down below v_min, e.g. into a cusp).
    steer_rate_limit : float
        [rad/s]
    reverse_speed_bounds : (float, float), optional
        The search's reverse speeds |v| [m/s]; a plan may reverse at |v| <= r_max.
        None: every edge must drive forward.
    start : array_like (4,), optional
        The requested start; the plan must begin there.
    dt : float
        Largest re-simulation step [s] (<= 5 ms).
    spacing : float
        Largest distance between checked samples [m] (<= 2 mm).
    tolerance : float
        Largest accepted difference between plan and re-simulation [m, rad].
    """
    problems = []
    knots = np.asarray(plan.knots)
    if len(plan.t) == 0 or len(knots) == 0 or knots[0] != 0 or knots[-1] != len(plan.t) - 1:
        return _invalid("plan has no samples or inconsistent knots")
    if np.any(np.asarray(plan.j) != 0):
        problems.append("the car's plan must not jump")
    if start is not None and np.max(np.abs(np.asarray(start, float) - plan.states[0])) > 1e-12:
        problems.append("plan does not begin at the start state")
    if np.any(np.diff(plan.t) < 0):
        problems.append("plan time decreases")
    v = plan.inputs[knots[:-1], 0] if len(knots) > 1 else np.zeros(0)
    omega = plan.inputs[knots[:-1], 1] if len(knots) > 1 else np.zeros(0)
    tol = 1e-12
    reverse_max = 0.0 if reverse_speed_bounds is None else float(reverse_speed_bounds[1])
    if np.any(v > speed_bounds[1] + tol) or np.any(v < -reverse_max - tol) or np.any(v == 0):
        allowed = f"(0, {speed_bounds[1]:g}]" + (
            f" or [-{reverse_max:g}, 0)" if reverse_speed_bounds is not None else "")
        problems.append(f"speed outside {allowed} m/s")
    if np.any(np.abs(omega) > steer_rate_limit + tol):
        problems.append(f"steering rate beyond {steer_rate_limit} rad/s")

    t, states, at_plan = resimulate_car_plan(plan, car, dt=dt, spacing=spacing)
    points = states[:, :2]
    gaps = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(1)
    max_spacing = float(np.max(gaps)) if gaps.size else 0.0
    max_abs_steer = float(np.max(np.abs(states[:, State.STEER])))
    if max_abs_steer > car.max_steer + 1e-9:
        problems.append(f"|x4| reaches {max_abs_steer:.6g} > max_steer {car.max_steer:.6g} rad")
    if max_spacing > spacing * (1 + 1e-9):
        problems.append(f"samples {max_spacing:.3g} m apart > {spacing} m")
    unsafe, clearance = (np.asarray(a) for a in unsafe_set.contains_and_clearance(points))
    min_clearance = float(np.min(clearance))
    if unsafe.any():
        k = int(np.argmax(unsafe))
        problems.append(
            f"touches X_u at t = {t[k]:.4f} s, position ({points[k, 0]:.4f}, {points[k, 1]:.4f})"
        )
    deviation = float(np.max(np.hypot(*(at_plan[:, :2] - plan.states[:, :2]).T)))
    heading_dev = float(np.max(np.abs(at_plan[:, 2:] - plan.states[:, 2:])))
    if deviation > tolerance or heading_dev > tolerance:
        problems.append(
            f"plan differs from its re-simulation by {deviation:.3g} m / {heading_dev:.3g} rad"
        )
    safe = not problems
    if len(v) and v[-1] < 0:  # not a safety problem (a plan's first part may end so)
        problems.append("plan ends reversing: kappa_0 takes over a car moving forward")
    end = states[-1].copy()
    # rounding of the linear x4 may pass the limit by ~1e-16 (checked to 1e-9 above)
    end[State.STEER] = min(max(end[State.STEER], -car.max_steer), car.max_steer)
    end_distance, end_heading = (float(e) for e in target.errors(end))
    reached = bool(target.contains(end))
    if not reached:
        problems.append(
            f"re-simulated end misses X_f: {end_distance:.4g} m from the path "
            f"(<= {target.distance}), heading error {end_heading:.4g} rad (<= {target.heading})"
        )
    return PlanValidation(
        valid=not problems, safe=safe, reached=reached,
        message="ok" if not problems else problems[0],
        min_clearance=min_clearance, end_distance=end_distance, end_heading_error=end_heading,
        max_deviation=deviation, max_abs_steer=max_abs_steer, samples=len(points),
        max_spacing=max_spacing,
    )


def _invalid(message: str) -> PlanValidation:
    nan = float("nan")
    return PlanValidation(False, False, False, message, nan, nan, nan, nan, nan, 0, nan)
