"""The car's Problem 2 solved with OMPL's control planners (optional extra ``[ompl]``).

OMPL's Python bindings (``pip install ompl``, 2.0.1) construct oc.RRT, oc.KPIECE1 and
oc.EST for control problems (oc.SST has no constructor there). The problem handed to
OMPL is the same as HyRRT's: state (x1, x2, x3, x4) as SE(2) x R (heading wrapped,
|x4| <= x4_max), controls (v, omega) in the same box, a propagator that integrates
eq. (car_robot) in closed form for the heading and by Simpson's rule for the position
over each propagation step (the steering stops at its limit, as the actuator does), a
validity checker that tests the state's position against X_u, and a goal region that
is X_f (distance to the path and heading error to its direction of travel).

OMPL checks validity only at the propagation steps, not between them; so its plans can
clip obstacle corners. Every plan is converted to a MotionPlan (one edge per
propagation step, with the steering rate that actually acts) and checked with the same
independent validation as HyRRT's; one that fails is returned as FAILED with reason
INVALID_PLAN, never as a success.

OMPL seeds its random numbers once per process (``ompl.util.RNG.setSeed`` before the
first planner): only the first call in a process is reproducible from ``seed``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from pathinvariant.car import State
from pathinvariant.planning.result import (
    MotionPlan,
    PlannerReason,
    PlannerResult,
    PlannerStatus,
    TreeStatistics,
)

__all__ = ["plan_with_ompl", "ompl_available", "OMPL_PLANNERS"]

#: algorithm name -> planner class name in ompl.control
OMPL_PLANNERS = {"ompl-rrt": "RRT", "ompl-kpiece": "KPIECE1", "ompl-est": "EST"}


def ompl_available() -> bool:
    """Whether the OMPL Python bindings can be imported."""
    try:
        import ompl.control  # noqa: F401
    except ImportError:
        return False
    return True


def _flow_step(x, v, omega, duration, car):
    """One constant-input step of eq. (car_robot) with the steering stopping at its limit.

    Returns the list of (state at the end, effective omega, duration) pieces (two when
    the limit is reached inside the step).
    """
    x1, x2, x3, x4 = x
    pieces = []
    remaining = duration
    while remaining > 0:
        w = omega
        if (w > 0 and x4 >= car.max_steer) or (w < 0 and x4 <= -car.max_steer):
            w = 0.0
        step = remaining
        if w != 0.0:
            to_limit = ((car.max_steer if w > 0 else -car.max_steer) - x4) / w
            step = min(step, max(to_limit, 0.0))
        # heading in closed form: x3 + (v / l) * integral tan(x4 + w s) ds
        def heading(tau, x3=x3, x4=x4, w=w):
            if abs(w) < 1e-9:
                return x3 + v * math.tan(x4) * tau / car.wheelbase
            return x3 - v / (car.wheelbase * w) * math.log(math.cos(x4 + w * tau) / math.cos(x4))

        h_mid, h_end = heading(0.5 * step), heading(step)
        x1 += step / 6.0 * v * (math.cos(x3) + 4.0 * math.cos(h_mid) + math.cos(h_end))
        x2 += step / 6.0 * v * (math.sin(x3) + 4.0 * math.sin(h_mid) + math.sin(h_end))
        x3 = h_end
        x4 = max(min(x4 + w * step, car.max_steer), -car.max_steer)
        pieces.append(((x1, x2, x3, x4), w, step))
        remaining -= step
        if step == 0.0:
            break
    return pieces


def plan_with_ompl(problem, start, algorithm: str, *, seed: int | None = None,
                   time_limit: float = 10.0, step: float = 0.05) -> PlannerResult:
    """Solve a :class:`~pathinvariant.planning.car_problem.CarPlanningProblem` with OMPL.

    Parameters
    ----------
    problem : CarPlanningProblem
    start : array_like (4,)
    algorithm : {"ompl-rrt", "ompl-kpiece", "ompl-est"}
    seed : int, optional
        Passed to ``ompl.util.RNG.setSeed`` (effective once per process).
    time_limit : float
        OMPL's solve time [s].
    step : float
        OMPL's propagation step size [s]; control durations are 1 ..
        ceil(T_m / step) steps.
    """
    clock = time.perf_counter()
    if algorithm not in OMPL_PLANNERS:
        raise ValueError(f"algorithm = {algorithm!r}: expected one of {', '.join(OMPL_PLANNERS)}")
    try:
        from ompl import base as ob
        from ompl import control as oc
        from ompl import util as ou
    except ImportError:
        return _failed(PlannerReason.PLANNER_ERROR,
                       "OMPL is not installed: pip install 'pathinvariant[ompl]'",
                       algorithm, seed, clock)
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    if seed is not None:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL treats seed 0 as "pick one"
    car, unsafe, target = problem.car, problem.unsafe_set, problem.target

    space = ob.CompoundStateSpace()
    se2 = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, float(problem.region[axis, 0]))
        bounds.setHigh(axis, float(problem.region[axis, 1]))
    se2.setBounds(bounds)
    steer_space = ob.RealVectorStateSpace(1)
    steer_bounds = ob.RealVectorBounds(1)
    steer_bounds.setLow(-car.max_steer)
    steer_bounds.setHigh(car.max_steer)
    steer_space.setBounds(steer_bounds)
    space.addSubspace(se2, 1.0)
    space.addSubspace(steer_space, problem.steer_weight)
    # KPIECE1 and EST grid the (x1, x2) projection: SE(2)'s default one
    space.registerDefaultProjection(ob.SubspaceProjectionEvaluator(space, 0))
    controls = oc.RealVectorControlSpace(space, 2)
    cbounds = ob.RealVectorBounds(2)
    cbounds.setLow(0, problem.speed_bounds[0])
    cbounds.setHigh(0, problem.speed_bounds[1])
    cbounds.setLow(1, -problem.steer_rate_limit)
    cbounds.setHigh(1, problem.steer_rate_limit)
    controls.setBounds(cbounds)
    setup = oc.SimpleSetup(controls)

    def as_tuple(state):
        se = state[0]
        return (se.getX(), se.getY(), se.getYaw(), state[1][0])

    grid = problem.clearance_grid

    def is_valid(state) -> bool:
        x = as_tuple(state)
        if abs(x[3]) > car.max_steer:
            return False
        if grid.lower_bound_at(x[0], x[1]) > 0 and unsafe.workspace is not None:
            lo, hi = unsafe.workspace.lower, unsafe.workspace.upper
            return bool(lo[0] <= x[0] <= hi[0] and lo[1] <= x[1] <= hi[1])
        return not bool(unsafe.contains((x[0], x[1])))

    def propagate(begin, control, duration, result) -> None:
        (x1, x2, x3, x4), _, _ = _flow_step(as_tuple(begin), control[0], control[1], duration,
                                            car)[-1]
        result[0].setX(x1)
        result[0].setY(x2)
        result[0].setYaw((x3 + math.pi) % (2 * math.pi) - math.pi)
        result[1][0] = x4

    class TargetRegion(ob.GoalRegion):
        """X_f as an OMPL goal region: distanceGoal = excess over the X_f bounds."""

        def distanceGoal(self, state) -> float:  # noqa: N802 (OMPL's name)
            x = np.array(as_tuple(state))
            if not target.maybe_contains(x):  # the fast raster first, as HyRRT does
                return float(target.distance)
            return float(problem.target_gap(x))

    setup.setStateValidityChecker(is_valid)
    setup.setStatePropagator(propagate)
    si = setup.getSpaceInformation()
    si.setPropagationStepSize(step)
    si.setMinMaxControlDuration(1, max(int(math.ceil(problem.max_duration / step)), 1))
    first = space.allocState()
    first[0].setX(float(start[State.PX]))
    first[0].setY(float(start[State.PY]))
    first[0].setYaw((float(start[State.HEADING]) + math.pi) % (2 * math.pi) - math.pi)
    first[1][0] = float(start[State.STEER])
    setup.setStartState(first)
    goal = TargetRegion(si)
    goal.setThreshold(1e-12)  # OMPL tests distanceGoal < threshold (strictly)
    setup.setGoal(goal)
    planner = getattr(oc, OMPL_PLANNERS[algorithm])(si)
    setup.setPlanner(planner)
    status = setup.solve(float(time_limit))
    kind = status.asString() if hasattr(status, "asString") else str(status)
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    n_vertices = int(data.numVertices())
    vertices = np.array([as_tuple(data.getVertex(i).getState()) for i in range(n_vertices)])
    stats = TreeStatistics(iterations=n_vertices, vertices=n_vertices,
                           time_s=time.perf_counter() - clock)
    if "Exact" not in kind and "Approximate" not in kind:
        return PlannerResult(PlannerStatus.FAILED, PlannerReason.TIME_BUDGET,
                             f"OMPL {OMPL_PLANNERS[algorithm]}: {kind}", None, stats,
                             algorithm=algorithm, seed=seed)
    path = setup.getSolutionPath()
    plan = _replay(path, start, step, car)
    check = problem.validate(plan)
    exact = "Exact" in kind
    tree = (vertices, _parents(data, n_vertices)) if n_vertices else None
    if exact and check.valid:
        status_, reason, plan_out = PlannerStatus.EXACT, PlannerReason.REACHED_TARGET, plan
    elif exact:
        status_, reason, plan_out = PlannerStatus.FAILED, PlannerReason.INVALID_PLAN, None
    elif check.safe:
        status_, reason, plan_out = PlannerStatus.APPROXIMATE, PlannerReason.TIME_BUDGET, plan
    else:
        status_, reason, plan_out = PlannerStatus.FAILED, PlannerReason.INVALID_PLAN, None
    message = f"OMPL {OMPL_PLANNERS[algorithm]}: {kind.lower()}, {n_vertices} vertices"
    if not check.valid:
        message += f"; validation: {check.message}"
    return PlannerResult(status_, reason, message, plan_out, stats, validation=check,
                         algorithm=algorithm, seed=seed, tree=tree)


def _replay(path, start, step, car) -> MotionPlan:
    """The OMPL control path as a MotionPlan: each control replayed step by step through
    the same propagation OMPL used, one edge per (possibly split) step."""
    x = tuple(float(s) for s in start)
    t = [0.0]
    states = [x]
    inputs = [(0.0, 0.0)]
    knots = [0]
    edge = None  # (v, w, dt) of the edge being extended
    for k in range(path.getControlCount()):
        control = path.getControl(k)
        v, omega = float(control[0]), float(control[1])
        steps = max(int(round(path.getControlDuration(k) / step)), 1)
        for _ in range(steps):
            for end, w, dt in _flow_step(x, v, omega, step, car):
                if edge != (v, w, dt):  # a new constant-input edge with equal sample spacing
                    edge = (v, w, dt)
                    if len(t) - 1 != knots[-1]:
                        knots.append(len(t) - 1)
                    inputs[-1] = (v, w)
                t.append(t[-1] + dt)
                states.append(end)
                inputs.append((v, w))
                x = end
    knots.append(len(t) - 1)
    n = len(t)
    return MotionPlan(t=np.array(t), j=np.zeros(n, dtype=np.int64), states=np.array(states),
                      inputs=np.array(inputs), knots=np.array(sorted(set(knots))))


def _parents(data, n_vertices) -> np.ndarray:
    parents = np.full(n_vertices, -1, dtype=np.int64)
    for i in range(n_vertices):
        try:
            children = data.getEdges(i)
        except TypeError:
            return parents
        for c in list(children):
            parents[int(c)] = i
    return parents


def _failed(reason, message, algorithm, seed, clock) -> PlannerResult:
    return PlannerResult(PlannerStatus.FAILED, reason, message, None,
                         TreeStatistics(0, 0, time_s=time.perf_counter() - clock),
                         algorithm=algorithm, seed=seed)
