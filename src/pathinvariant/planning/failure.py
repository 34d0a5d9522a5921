"""Planner failures in the user's words: what happened, in metres, seconds and degrees,
and which field of the scenario's ``planner`` section (or which other section) to change.

The search reports why it stopped in its own terms (a :class:`PlannerReason`, counts
of iterations and vertices); :func:`explain_failure` turns that, with the car's problem,
into one line a user can act on. Messages hold no times (those are in the statistics),
so the same seed gives the same message on any machine. The field names are those of
:class:`~pathinvariant.planning.options.PlannerOptions`, which the scenario's ``planner``
section carries under the same names.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.planning.result import PlannerReason, PlannerResult

__all__ = ["explain_failure", "start_unsafe_message", "start_too_close_message",
           "no_free_goal_message"]


def _point(p) -> str:
    return f"({float(p[0]):.3g}, {float(p[1]):.3g}) m"


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.0f} deg"


def start_unsafe_message(unsafe_set, start) -> str:
    """Where the start position lies in X_u: outside the workspace, outside the map,
    on an occupied map cell or inside which obstacle shapes."""
    p = np.asarray(start, dtype=float)[:2]
    where = []
    workspace = unsafe_set.workspace
    if workspace is not None and not bool(workspace.contains(p)):
        where.append(f"outside the {workspace.describe()}")
    grid = unsafe_set.occupancy_map
    if grid is not None:
        inside_map = bool(np.all(p >= grid.lower) and np.all(p <= grid.upper))
        if not inside_map and grid.unknown_occupied:
            where.append(f"outside the {grid.describe()} (counted as occupied: "
                         "obstacles.unknown)")
        elif inside_map:
            row, col = (min(int(i), n - 1) for i, n in
                        zip(grid.cell_of(p), grid.shape, strict=True))
            if grid.occupied[row, col]:
                state = ("unknown cell (counted as occupied: obstacles.unknown)"
                         if grid.cells[row, col] < 0 else "occupied cell")
                where.append(f"on an {state} of the map {grid.source or '(array)'}")
    inside = [f"obstacles[{i}] ({o.describe()})" for i, o in enumerate(unsafe_set.obstacles)
              if bool(o.contains(p))]
    if len(inside) > 3:
        inside = inside[:3] + [f"{len(inside) - 3} more"]
    if inside:
        where.append("inside " + ", ".join(inside))
    if not where:
        where.append("in the unsafe set")
    return (f"the start {_point(p)} lies {'; '.join(where)}: move the start "
            "(initial_state.position for the first plan) into the free space")


def start_too_close_message(start, clearance: float, margin: float) -> str:
    """The start is free but within the clearance margin the plans keep, and no short
    motion leads out of it without coming closer."""
    return (f"the start {_point(start)} is only {clearance:.3g} m from the nearest "
            f"obstacle or edge, closer than the planner.clearance_margin = {margin:g} m its "
            "plans keep, and no short motion (forward or in reverse, steering left, right "
            "or straight) leads out of it without coming closer: move the start "
            "(initial_state.position for the first plan) away from it or lower "
            "planner.clearance_margin")


def no_free_goal_message(margin: float) -> str:
    """No point of the path is free: no plan can end on it."""
    return (f"no point of the path is free: all of it lies within planner.clearance_margin "
            f"= {margin:g} m of an obstacle or outside the workspace, so no plan can end on "
            "it; move the path or the obstacles, or lower planner.clearance_margin")


def explain_failure(result: PlannerResult, problem, options, *, cut_off=None) -> str:
    """One line for a planner call that found no plan into X_f.

    Parameters
    ----------
    result : PlannerResult
        A falsy result of HyRRT or an OMPL planner on ``problem``.
    problem : CarPlanningProblem
        Its target set gives the distances the tree's vertices stay from the path.
    options : PlannerOptions
        The budget and margins the message names.
    cut_off : planning.free_space.Connectivity, optional
        A free-space check of the start; when it proves the path unreachable the
        message says so first.

    Returns
    -------
    str
    """
    stats = result.statistics
    reason = result.reason
    margin = float(options.clearance_margin)
    room = (f"give the car more room (move obstacles or the start, or lower "
            f"planner.clearance_margin = {margin:g} m)")
    if cut_off is not None and not cut_off.connected:
        return (f"the path cannot be reached from the start: the free space the car may use "
                f"(clearance > planner.clearance_margin = {margin:g} m) ends at "
                f"{_point(cut_off.cut_point)}, {cut_off.gap:.3g} m short of the path at "
                f"{_point(cut_off.path_point)}; {room}")
    closest = _closest(result, problem)
    if reason is PlannerReason.ITERATION_BUDGET:
        spent = (f"the planner spent its budget of planner.max_iterations = "
                 f"{options.max_iterations} iterations")
        change = "raise planner.max_iterations, or " + room
    elif reason is PlannerReason.TIME_BUDGET:
        limit = options.time_limit if options.time_limit is not None else 10.0
        unset = "" if options.time_limit is not None else ", the OMPL default when unset"
        spent = (f"the planner spent its time budget of planner.time_limit = {limit:g} s"
                 f"{unset} ({stats.iterations} iterations)")
        change = "raise planner.time_limit, or " + room
    elif reason is PlannerReason.TREE_EXHAUSTED:
        places = _count(stats.vertices, "place", "places")
        trees = (f", in each of {stats.restarts + 1} search trees grown anew from the start"
                 if stats.restarts else "")
        reached = "the tree that came closest reached" if stats.restarts else "it reached"
        spent = (f"the search got stuck after {stats.iterations} iterations{trees}: from "
                 f"none of the {places} {reached} could the "
                 "car drive on without coming within "
                 f"planner.clearance_margin = {margin:g} m of an obstacle or the edge")
        radius = problem.car.min_turning_radius
        gear = ("forward and in reverse (planner.reverse_speed = "
                f"{problem.reverse_speed_bounds[1]:g} m/s)"
                if getattr(problem, "reverse_speed_bounds", None) else
                "forward only (planner.reverse_speed = 0)")
        change = (f"give the car room to turn (it drives {gear}, on circles of radius "
                  f">= {radius:.3g} m): move obstacles or the start (initial_state.position, "
                  f"initial_state.heading), or lower planner.clearance_margin = {margin:g} m")
    elif reason is PlannerReason.INVALID_PLAN:
        return (f"{result.algorithm} found a motion into the target set, but the independent "
                f"re-simulation rejected it ({result.validation.message}); try another "
                "planner.algorithm or planner.seed")
    else:
        return result.message
    rejected = (f"; {stats.rejected_plans} motions that reached the target set failed the "
                "independent re-simulation" if stats.rejected_plans else "")
    return (f"no motion into the target set (within planner.target_distance = "
            f"{options.target_distance:g} m of the path, heading within "
            f"planner.target_heading = {options.target_heading:g} rad): {spent}; "
            f"{closest}{rejected}; {change}")


def _closest(result: PlannerResult, problem) -> str:
    """Where the tree came closest to X_f, in metres from the path and degrees."""
    if result.tree is None or len(result.tree[0]) == 0:
        return "the search tree stayed at the start"
    states = np.asarray(result.tree[0], dtype=float)[:, :4]
    distance, heading = problem.target.errors(states)
    gap = problem.target_gap(states)
    k = int(np.argmin(gap))
    vertices = _count(len(states), "tree vertex", "tree vertices")
    return (f"its {vertices} came within {float(distance[k]):.3g} m of the "
            f"path, heading {_deg(float(heading[k]))} off, at {_point(states[k])}")
