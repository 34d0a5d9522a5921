"""Problem 2 for the car, end to end: build X_f and the planning problem from a car, a
path and an unsafe set, run the chosen planner, return a validated PlannerResult."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from pathinvariant.planning.car_problem import CarPlanningProblem
from pathinvariant.planning.escape import (
    escape_motions,
    escape_set,
    reversal_roll,
    roll_positions,
    start_clearances,
)
from pathinvariant.planning.failure import (
    explain_failure,
    no_free_goal_message,
    start_too_close_message,
    start_unsafe_message,
)
from pathinvariant.planning.hyrrt import HyRRTOptions, hyrrt
from pathinvariant.planning.options import PLANNER_ALGORITHMS, PlannerOptions
from pathinvariant.planning.result import (
    MotionPlan,
    PlannerReason,
    PlannerResult,
    PlannerStatus,
    TreeStatistics,
)
from pathinvariant.planning.shortcut import (
    ShortcutOptions,
    ShortcutReport,
    retime_plan,
    shortcut_plan,
    speed_profile,
)
from pathinvariant.planning.target_set import TargetSet
from pathinvariant.planning.validation import validate_car_plan

__all__ = ["plan_motion", "plan_scenario", "build_car_problem"]


def build_car_problem(car, unsafe_set, path, start, config, *,
                      reverse: bool = False) -> CarPlanningProblem:
    """The :class:`CarPlanningProblem` of a scenario's world and ``planner`` section.

    With ``reverse`` (and ``config.reverse_speed`` > 0) the car may reverse at speeds
    |v| in [min(v_min, reverse_speed), reverse_speed].

    Positions are sampled in the workspace, cut to the occupancy map when its outside
    counts as occupied (or, without either, in the bounding box of the path and the
    start widened by 2 m). Goal states are taken on the path within
    ``config.goal_lookahead`` ahead of the start's projection, or on the whole path if
    none of those is free. On an open path X_f and the goals leave out the last
    ``config.end_room`` metres (:func:`~pathinvariant.planning.target_set.end_room_used`).
    """
    start = np.asarray(start, dtype=float)
    target = TargetSet(path, config.target_distance, config.target_heading, car.max_steer,
                       end_room=config.end_room)
    extent = unsafe_set.extent()
    if extent is not None:
        region = np.column_stack(extent)
    else:
        dom = path.domain
        pts = np.asarray(path.point(np.linspace(dom.lam_min, dom.lam_max, 512)))
        pts = np.vstack([pts, start[None, :2]])
        region = np.column_stack([pts.min(axis=0) - 2.0, pts.max(axis=0) + 2.0])
    goals = CarPlanningProblem.goal_states_along(path, car, unsafe_set, start,
                                                 config.goal_lookahead,
                                                 lam_limit=target.lam_limit)
    if len(goals) == 0 and config.goal_lookahead is not None:
        goals = CarPlanningProblem.goal_states_along(path, car, unsafe_set, start, None,
                                                     lam_limit=target.lam_limit)
    reverse_speed = float(getattr(config, "reverse_speed", 0.0))
    reverse_bounds = None
    if reverse and reverse_speed > 0:
        reverse_bounds = (min(float(config.speed_bounds[0]), reverse_speed), reverse_speed)
    return CarPlanningProblem(
        car, unsafe_set, target,
        speed_bounds=config.speed_bounds,
        reverse_speed_bounds=reverse_bounds,
        steer_rate_limit=config.steer_rate_limit,
        max_duration=config.max_duration,
        samples_per_edge=config.samples_per_edge,
        region=region,
        goal_states=goals,
        cell_size=config.prune_cell,
    )


def plan_motion(car, unsafe_set, path, start, config=None, *, seed: int | None = None,
                algorithm: str | None = None, tracker=None,
                start_speed: float | None = None) -> PlannerResult:
    """Plan a motion of the car from ``start`` into X_f (paper Problem 2).

    Parameters
    ----------
    car : pathinvariant.Car
    unsafe_set : pathinvariant.planning.obstacles.UnsafeSet
    path : pathinvariant.paths.Path
    start : array_like, shape (4,)
        (x1, x2, x3, x4) [m, m, rad, rad].
    config : pathinvariant.planning.options.PlannerOptions, optional
        Defaults to ``PlannerOptions()`` (anything with its attributes works, e.g. the
        scenario's ``planner`` section).
    seed : int, optional
        Overrides ``config.seed``.
    algorithm : str, optional
        Overrides ``config.algorithm`` (hyrrt | ompl-rrt | ompl-kpiece | ompl-est).
    tracker : object, optional
        The pure pursuit settings that will follow the plan (``lookahead_gain``,
        ``min_lookahead``, ``search_window``, e.g. the scenario's ``tracker`` section),
        for the shortcut pass and the roll of a moving start (``speed_preview``); None:
        PurePursuit's defaults.
    start_speed : float, optional
        The car's speed [m/s] when the plan starts (a replan from a moving car, or from
        one at rest); overrides ``config.start_speed``.

    Returns
    -------
    PlannerResult
        Truthy only with a plan whose independent re-simulation ends in X_f without
        touching X_u. A found plan is post-processed (:func:`_postprocess`): shortcut
        and smoothed for pure pursuit when ``config.shortcut``, and retimed to
        ``config.cruise_speed`` braking to ``config.end_speed``; ``result.postprocess``
        reports it.

    Examples
    --------
    >>> from pathinvariant import Car
    >>> from pathinvariant.paths import Circle
    >>> from pathinvariant.planning.obstacles import UnsafeSet, Workspace
    >>> world = UnsafeSet((), Workspace(x=(-3, 3), y=(-3, 3)))
    >>> result = plan_motion(Car(0.3, 0.6), world, Circle(1.5), [0, 0, 0, 0], seed=1)
    >>> bool(result), result.status.value
    (True, 'exact')
    """
    config = config if config is not None else PlannerOptions()
    seed = config.seed if seed is None else int(seed)
    algorithm = config.algorithm if algorithm is None else algorithm
    if algorithm not in PLANNER_ALGORITHMS:
        raise ValueError(
            f"algorithm = {algorithm!r}: expected one of {', '.join(PLANNER_ALGORITHMS)}"
        )
    clock = time.perf_counter()
    start = np.asarray(start, dtype=float)
    if start.shape != (4,) or not np.all(np.isfinite(start)):
        return _failed(PlannerReason.INVALID_START,
                       f"start = {np.ravel(start).tolist()}: expected 4 finite numbers "
                       "(x1, x2, x3, x4)", algorithm, seed, clock)
    if abs(start[3]) > car.max_steer:
        return _failed(PlannerReason.INVALID_START,
                       f"the start's steering angle {start[3]:.4g} rad "
                       f"({math.degrees(start[3]):.1f} deg) exceeds car.max_steer = "
                       f"{car.max_steer:.4g} rad: set initial_state.steer within it",
                       algorithm, seed, clock)
    if bool(unsafe_set.contains(start[:2])):
        return _failed(PlannerReason.START_UNSAFE, start_unsafe_message(unsafe_set, start),
                       algorithm, seed, clock)
    margin = float(getattr(config, "clearance_margin", 0.0))
    real = unsafe_set
    escapes = [None]
    if margin > 0:
        # plan around obstacles grown by the margin and inside the workspace shrunk by
        # it; the plan is validated against them. A start inside the margin is planned
        # out of it first (:mod:`pathinvariant.planning.escape`)
        unsafe_set = real.inflated(margin, margin)
        if min(start_clearances(real, start)) <= margin:
            probe = build_car_problem(car, unsafe_set, path, start, config)
            reverse = float(getattr(config, "reverse_speed", 0.0))
            speed = min(config.speed_bounds[0], reverse) if reverse > 0 else \
                config.speed_bounds[0]
            escapes = escape_motions(probe, real, start, margin, speed=speed,
                                     reverse=reverse > 0 and algorithm == "hyrrt")
            if not escapes:
                return _failed(PlannerReason.START_UNSAFE,
                               start_too_close_message(start, min(start_clearances(
                                   real, start)), margin), algorithm, seed, clock)
    for escape in escapes:
        begin = start if escape is None else escape.states[-1]
        result, problem = _search(car, unsafe_set, path, begin, config, algorithm, seed)
        if result or escape is escapes[-1]:
            break
    if escape is not None and result and result.plan is not None:
        # the whole plan checked against X_u grown only as far as the start allows
        check_problem = build_car_problem(car, escape_set(real, start, margin), path, start,
                                          config, reverse=True)
        plan = escape.joined(result.plan)
        result = replace(result, plan=plan, validation=check_problem.validate(plan),
                         message=f"{result.message}; out of the clearance margin first "
                                 f"({escape.position_length():.3g} m)")
    else:
        check_problem, escape = problem, None
    if result and result.plan is not None:
        result = _postprocess(result, problem, path, config, tracker, seed,
                              keep=0 if escape is None else len(escape.t) - 1,
                              check_problem=check_problem)
    if result and result.plan is not None and result.plan.inputs[0, 0] < 0:
        speed = float(getattr(config, "start_speed", 0.0)) if start_speed is None else \
            float(start_speed)
        reason, refused = _roll_problem(car, real, start, speed, result.plan, config,
                                        problem, tracker)
        if refused:
            return _failed(reason, refused, algorithm, seed, clock)
    result = _with_total_time(result, clock)
    if not result and problem is not None:
        cut_off = _free_space(unsafe_set, begin, path, result.reason)
        result = replace(result, message=explain_failure(result, problem, config,
                                                         cut_off=cut_off))
    return result


def _roll_problem(car, real, start, speed, plan, config, problem, tracker) -> tuple:
    """(PlannerReason, why) the retimed ``plan``, which begins in reverse, cannot be
    driven from a car moving forward at ``speed`` [m/s] ((None, "") if it can): the car
    rolls on, steering held, while its speed servo brakes it (time constant
    ``config.braking_time_constant``) towards the plan's first reverse command
    (:func:`~pathinvariant.planning.escape.reversal_roll`), and that roll must keep out
    of X_u (the real one: the roll is not part of the plan). The command is the plan's
    speed ``speed_preview`` seconds in (pure pursuit's, while the car rolls away from
    the plan's start its nearest point stays there). A refused roll is also tried with
    the steering turned at the planner's full rate either way: when none of the three
    keeps out of X_u, the car (its servo braking at its fastest) cannot be steered
    clear while it stops, and the message says so (three steering programs checked,
    not a reachability proof)."""
    tau = float(getattr(config, "braking_time_constant", 0.1))
    preview = float(getattr(tracker, "speed_preview", 0.0) or 0.0)
    cusps = plan.cusps()
    last = (int(cusps[0]) if len(cusps) else len(plan.t) - 1) - 1  # the first leg's
    k = min(max(int(np.searchsorted(plan.t, preview, side="right")) - 1, 0), last)
    reverse = abs(float(plan.inputs[k, 0]))
    roll = reversal_roll(speed, reverse, tau)
    if roll <= 0:
        return None, ""
    times, states = problem.propagate(np.asarray(start, dtype=float),
                                      np.array([[speed, 0.0]]), np.array([roll / speed]))
    n = len(times[0])
    stub = MotionPlan(t=times[0], j=np.zeros(n, dtype=np.int64), states=states[0],
                      inputs=np.tile([speed, 0.0], (n, 1)),
                      knots=np.array([0, n - 1], dtype=np.int64))
    check = validate_car_plan(stub, car, real, problem.target, speed_bounds=(speed, speed),
                              steer_rate_limit=problem.steer_rate_limit)
    if check.safe:
        return None, ""
    rate = float(problem.steer_rate_limit)
    steered = [w for w in (rate, -rate) if not np.any(real.contains(roll_positions(
        car, start, speed, reverse, tau, w)))]
    edge = min(start_clearances(real, start))
    reason = PlannerReason.ROLL_NOT_PLANNED if steered else PlannerReason.CANNOT_STOP
    if steered:
        verdict = ("a roll steered at the full rate to the "
                   f"{'left' if steered[0] > 0 else 'right'} would keep clear, but the "
                   "planner does not plan the roll (it is checked with the steering held)")
    else:
        verdict = ("no roll keeps clear (steering held, or turned at the full rate either "
                   f"way): the car, {edge:.3g} m from X_u, cannot stop before it, so no "
                   "plan exists from this moving start")
    return reason, (
            f"the only plan found from {start[0]:.3g}, {start[1]:.3g} m begins in reverse, "
            f"but moving forward at {speed:.3g} m/s the car rolls {roll:.3g} m on while its "
            f"speed servo brakes (time constant {tau:g} s) and reverses it, and that roll "
            f"{check.message}; {verdict}: start the car slower (or at rest) or further from "
            "the obstacles and the edge")


def _search(car, unsafe_set, path, start, config, algorithm, seed):
    """(result, problem): the planner's search from ``start`` in ``unsafe_set`` (X_u with
    the margin), forward only first, then with reverse gear (HyRRT); the raw plan."""
    problem = build_car_problem(car, unsafe_set, path, start, config)
    if len(problem.goal_states) == 0:
        return _failed(PlannerReason.TARGET_UNREACHABLE,
                       no_free_goal_message(float(getattr(config, "clearance_margin", 0.0))),
                       algorithm, seed, time.perf_counter()), None
    if algorithm == "hyrrt":
        options = HyRRTOptions(
            max_iterations=config.max_iterations, time_limit=config.time_limit,
            goal_bias=config.goal_bias, candidates=config.candidates,
        )
        result = hyrrt(problem, start, options, seed=seed)
        if not result and float(getattr(config, "reverse_speed", 0.0)) > 0:
            forward = result
            problem = build_car_problem(car, unsafe_set, path, start, config, reverse=True)
            result = _reverse_plan(problem, car, unsafe_set, path, start, config, options,
                                   seed)
            result = replace(result, message=f"{result.message} (with reverse gear; "
                                             f"forward only: {forward.message})")
    else:
        from pathinvariant.planning.ompl_backend import plan_with_ompl

        result = plan_with_ompl(problem, start, algorithm, seed=seed,
                                time_limit=config.time_limit or 10.0)
    return result, problem


def _reverse_plan(problem, car, unsafe_set, path, start, config, options, seed):
    """HyRRT with reverse gear, the last resort (a cusp is slow and harder to track):
    where a forward-only car has no way out, e.g. facing a wall closer than R_min.

    The random inputs of the search change gear freely, so its plan may reverse farther
    than needed and wiggle through needless cusps. Less reversing is kept (the role of
    the reverse and gear-change penalties of Nav2's Smac planners): from the end of each
    reverse edge in turn (the tree's vertices, in the plan's order), a forward-only
    search is tried, and the plan up to the first vertex from which it succeeds is
    joined to its forward plan (validated as one plan).
    """
    result = hyrrt(problem, start, options, seed=seed)
    if not result:
        return result
    plan = result.plan
    knots = np.asarray(plan.knots)
    last_cusp = int(plan.cusps()[-1])
    for knot in knots[1:]:
        if knot > last_cusp:
            break  # from here on the plan drives forward already
        if plan.inputs[knot - 1, 0] > 0:
            continue  # the edge into it drives forward
        state = plan.states[knot]
        forward = hyrrt(build_car_problem(car, unsafe_set, path, state, config), state,
                        options, seed=seed)
        if not forward:
            continue
        joined = plan.split(int(knot))[0].joined(forward.plan)
        check = problem.validate(joined)
        if check.valid:
            return replace(result, plan=joined, validation=check,
                           message=f"{result.message}; forward only from "
                                   f"({state[0]:.3g}, {state[1]:.3g}) m on")
    return result


def plan_scenario(scenario, *, seed: int | None = None, algorithm: str | None = None,
                  start=None) -> PlannerResult:
    """:func:`plan_motion` for a :class:`~pathinvariant.scenarios.Scenario` (its car,
    path, unsafe set, initial state unless ``start`` is given, and ``planner`` section)."""
    return plan_motion(
        scenario.build_car(), scenario.build_unsafe_set(), scenario.build_path(),
        scenario.initial_state_vector() if start is None else start,
        scenario.planner_options(), seed=seed,
        algorithm=algorithm, tracker=scenario.tracker,
    )


def _postprocess(result, problem, path, config, tracker, seed, *, keep: int = 0,
                 check_problem=None) -> PlannerResult:
    """The found plan made for pure pursuit and kappa_0's hand-over (issue 9): shortcut
    and smoothed when ``config.shortcut`` (:func:`~pathinvariant.planning.shortcut.
    shortcut_plan`, rolled out at the cruise speed), then retimed (same positions) to
    the cruise speed braking to the end speed (:func:`~pathinvariant.planning.shortcut.
    speed_profile`; the planner's own plan, when the pass is off or refused it, at the
    end speed throughout); re-validated independently (a plan that fails stays the planner's
    own, with the reason in the report). The plan's samples up to ``keep`` (a motion out
    of the clearance margin) are never shortcut; the result is validated by
    ``check_problem`` (default ``problem``)."""
    check_problem = problem if check_problem is None else check_problem
    end_speed = getattr(config, "end_speed", None)
    shortcut = bool(getattr(config, "shortcut", False))
    if end_speed is None and not shortcut:
        return result
    clock = time.perf_counter()
    plan = result.plan
    v_max = problem.speed_bounds[1]

    def bounded(v):  # a valid plan drives forward at any speed in (0, v_max]
        return min(float(v), v_max)

    # without an end speed: the plan's first forward speed (its last edge drives forward)
    forward = plan.inputs[plan.inputs[:, 0] > 0, 0]
    end = bounded(end_speed if end_speed is not None
                  else forward[0] if forward.size else problem.speed_bounds[0])
    cruise = getattr(config, "cruise_speed", None)
    cruise = max(bounded(cruise), end) if cruise is not None else end
    # pure pursuit looks k v ahead; farther than the turning radius R_min it cuts the
    # plan's tightest turns (0.25 m on the ellipse track at 1.5 m/s, k v = 0.9 m > 0.44 m):
    # the cruise speed stays <= R_min / k (never below the end speed)
    gain = float(getattr(tracker, "lookahead_gain", ShortcutOptions().lookahead_gain))
    cruise = min(cruise, max(end, 1.0 / (gain * problem.car.max_path_curvature)))
    # a plan with cusps: the shortcut pass works on its last leg alone (forward, from the
    # last cusp on; chords never join legs of opposite gears), the legs before it are
    # kept as planned, with a knot at every sample for the cusps' speed profile
    cusps = plan.cusps()
    fixed = max(int(cusps[-1]) if len(cusps) else 0, int(keep))
    head, tail = (None, plan) if fixed == 0 else (
        (plan, None) if fixed == len(plan.t) - 1 else plan.split(fixed))
    if tail is None:  # nothing to shortcut (the motion out of the margin ends in X_f)
        new_tail, report = None, ShortcutReport(
            applied=False, length_before=0.0, length_after=0.0, duration_before=0.0,
            duration_after=0.0, end_speed=end, chords=0, rollouts=0, time_s=0.0,
            message="no leg to shortcut")
    elif shortcut:
        names = ("lookahead_gain", "min_lookahead", "search_window")
        settings = {} if tracker is None else {n: float(getattr(tracker, n)) for n in names}
        options = ShortcutOptions(attempts=int(getattr(config, "shortcut_attempts", 150)),
                                  **settings)
        new_tail, report = shortcut_plan(tail, problem, path, speed=cruise, options=options,
                                         seed=seed)
    else:
        new_tail, report = tail, ShortcutReport(
            applied=False, length_before=tail.position_length(),
            length_after=tail.position_length(), duration_before=tail.duration,
            duration_after=tail.duration, end_speed=end, chords=0, rollouts=0, time_s=0.0,
            message="shortcut off")
    new = new_tail
    if head is not None:
        new = head.with_sample_knots()
        new = new if new_tail is None else new.joined(new_tail)
        report = replace(report, length_before=plan.position_length(),
                         length_after=new.position_length(), duration_before=plan.duration,
                         message=f"{report.message} (the first {head.position_length():.3g} m "
                                 f"kept: {len(cusps)} cusps, the way out of the margin)")
    # the planner's own plan (the pass off or refused) keeps its wiggles: it is followed
    # at the end speed throughout (a faster pure pursuit looks farther and cuts them)
    speed = cruise if report.applied else end
    reverse_speed = float(getattr(config, "reverse_speed", 0.0)) or speed
    profile = speed_profile(new, speed, end, float(getattr(config, "deceleration", 0.5)),
                            float(getattr(config, "end_hold", 1.0)),
                            reverse_cruise=min(reverse_speed, speed),
                            cusp_speed=float(getattr(config, "cusp_speed", 0.05)))
    new = retime_plan(new, profile, problem.steer_rate_limit)
    report = replace(report, duration_after=new.duration, time_s=time.perf_counter() - clock,
                     end_speed=float(new.inputs[-1, 0]))
    check = check_problem.validate(new)
    if not check.valid:  # never expected: retiming keeps the positions; say so if it does
        report = replace(report, applied=False, length_after=report.length_before,
                         duration_after=plan.duration,
                         message=f"post-processed plan failed the validation "
                                 f"({check.message}): kept the planner's plan")
        return replace(result, postprocess=report)
    return replace(result, plan=new, validation=check, postprocess=report)


def _free_space(unsafe_set, start, path, reason):
    """The free-space connectivity of the start, checked after a search that ran out
    of budget or got stuck (None otherwise, or when the world is unbounded)."""
    if reason not in (PlannerReason.ITERATION_BUDGET, PlannerReason.TIME_BUDGET,
                      PlannerReason.TREE_EXHAUSTED):
        return None
    from pathinvariant.planning.free_space import path_connectivity

    # unsafe_set is already grown by the margin: the free space is clearance > 0
    return path_connectivity(unsafe_set, start, path)


def _with_total_time(result: PlannerResult, clock: float) -> PlannerResult:
    stats = replace(result.statistics, time_s=time.perf_counter() - clock)
    return replace(result, statistics=stats)


def _failed(reason, message, algorithm, seed, clock) -> PlannerResult:
    return PlannerResult(
        status=PlannerStatus.FAILED, reason=reason, message=message, plan=None,
        statistics=TreeStatistics(0, 0, time_s=time.perf_counter() - clock),
        algorithm=algorithm, seed=seed,
    )
