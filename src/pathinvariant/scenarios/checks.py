"""The paper's standing assumptions, checked on a scenario before anything runs.

- Assumption 2: the path's largest curvature K_max is below the car's limit
  tan(max_steer) / wheelbase.
- The tube (Lemma 1's neighbourhood, the paper's delta_y) is below the minimum turning
  radius and 1 / K_max, free of obstacles and inside the workspace: every obstacle's
  clearance from the path exceeds the tube width.
- The start lies in the workspace and outside every (closed) obstacle, and does not
  point out of the workspace from its edge.

:func:`assess_scenario` returns everything measured (used by ``pathinvariant check``);
:func:`check_scenario` only the problems, one line each (empty: all assumptions hold).
Later parts pass their tube width (e.g. ``local_controller.tube``) as ``tube``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pathinvariant.scenarios.base import ScenarioError

__all__ = ["ObstacleReport", "StartReport", "ScenarioReport", "assess_scenario",
           "check_scenario", "format_point"]

#: a start heading counts as pointing out of the workspace when its outward component
#: exceeds this (so a heading along the edge is fine) [-]
_OUTWARD = 1e-9


@dataclass(frozen=True)
class ObstacleReport:
    """One obstacle: its clearance from the path (a PathClearance: distance [m], lam,
    the nearest path point)."""

    index: int
    description: str
    clearance: object


@dataclass(frozen=True)
class StartReport:
    """The start pose and where it lies."""

    position: tuple[float, float]
    heading: float
    steer: float
    in_workspace: bool | None  # None: no workspace
    workspace_clearance: float  # [m], +inf without a workspace
    obstacle_clearance: float  # [m], +inf without obstacles; <= 0 inside one
    inside_obstacles: tuple[int, ...]
    leaves_workspace: str | None  # the workspace edge it points out of, if any


@dataclass(frozen=True)
class ScenarioReport:
    """What ``pathinvariant check`` prints; ``problems`` is empty when all holds."""

    name: str
    path: object = None
    car: object = None
    max_curvature: float = math.nan  # K_max [1/m]
    curvature_limit: float = math.nan  # tan(max_steer) / wheelbase [1/m]
    min_turning_radius: float = math.nan  # [m]
    obstacles: tuple[ObstacleReport, ...] = ()
    workspace: object = None
    workspace_clearance: object = None  # PathClearance of the path from the edge
    max_tube: float = math.nan  # supremum of admissible tube widths [m]
    max_tube_reason: str = ""
    tube: float | None = None
    start: StartReport | None = None
    problems: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.problems


def check_scenario(scenario, tube: float | None = None) -> list[str]:
    """Problems with the paper's assumptions in ``scenario``, one line each.

    Parameters
    ----------
    scenario : pathinvariant.scenarios.Scenario
    tube : float, optional
        Tube width n_c [m] to check; default: the tube a run uses,
        ``scenario.local_controller.resolved_tube(car, path)`` (the section's ``tube``, or
        0.8 x the largest width the car and the path admit).
    """
    return list(assess_scenario(scenario, tube).problems)


def assess_scenario(scenario, tube: float | None = None, *,
                    spacing: float = 1e-3) -> ScenarioReport:
    """Measure ``scenario`` against the paper's assumptions (see the module docstring).

    ``spacing`` [m] is the arc-length step of the search for the obstacles' clearance
    from the path (refined afterwards; see
    :func:`pathinvariant.planning.obstacles.min_along_path`).
    """
    from pathinvariant.paths import PathError
    from pathinvariant.planning.obstacles import min_along_path

    problems: list[str] = []
    car = scenario.build_car()
    start = _start_report(scenario)
    problems += _start_problems(start, scenario)
    try:
        path = scenario.build_path()
    except ScenarioError as exc:
        return ScenarioReport(scenario.name, car=car, tube=tube, start=start,
                              problems=tuple(exc.problems) + tuple(problems))

    try:
        path.check_feasible(car)
    except PathError as exc:
        problems.append(str(exc))
    if tube is None and not problems:  # the tube `run` uses (resolved default)
        tube = scenario.local_controller.resolved_tube(car, path)
    if tube is not None:
        try:
            path.check_tube(tube, car)
        except (PathError, TypeError) as exc:
            problems.append(str(exc))

    obstacles = []
    for i, obstacle in enumerate(scenario.build_obstacles()):
        clearance = min_along_path(path, obstacle.signed_distance, spacing=spacing)
        obstacles.append(ObstacleReport(i, obstacle.describe(), clearance))
        where = f"at path point {format_point(clearance.point)}"
        if clearance.distance <= 0:
            problems.append(
                f"obstacles[{i}] ({obstacle.describe()}) touches or crosses the path: "
                f"clearance {clearance.distance:.4g} m {where}"
            )
        elif tube is not None and clearance.distance <= tube:
            problems.append(
                f"obstacles[{i}] ({obstacle.describe()}) is {clearance.distance:.4g} m from "
                f"the path, within the tube {tube:g} m ({where})"
            )

    workspace = scenario.build_workspace()
    ws_clearance = None
    if workspace is not None:
        ws_clearance = min_along_path(path, workspace.clearance, spacing=spacing)
        where = f"at {format_point(ws_clearance.point)}"
        if ws_clearance.distance < 0:
            problems.append(
                f"the path leaves the {workspace.describe()} by "
                f"{-ws_clearance.distance:.4g} m {where}"
            )
        elif tube is not None and ws_clearance.distance < tube:
            problems.append(
                f"the tube {tube:g} m leaves the {workspace.describe()}: the path comes "
                f"within {ws_clearance.distance:.4g} m of its edge {where}"
            )

    limits = [(car.min_turning_radius, "minimum turning radius")]
    if path.max_curvature > 0:
        limits.append((1.0 / path.max_curvature, "1/K_max"))
    limits += [(o.clearance.distance, f"obstacles[{o.index}]") for o in obstacles]
    if ws_clearance is not None:
        limits.append((ws_clearance.distance, "workspace edge"))
    max_tube, reason = min(limits, key=lambda item: item[0])
    if tube is not None:
        problems += _threshold_problems(scenario, tube)
    return ScenarioReport(
        name=scenario.name, path=path, car=car, max_curvature=path.max_curvature,
        curvature_limit=car.max_path_curvature, min_turning_radius=car.min_turning_radius,
        obstacles=tuple(obstacles), workspace=workspace, workspace_clearance=ws_clearance,
        max_tube=max(max_tube, 0.0), max_tube_reason=reason, tube=tube, start=start,
        problems=tuple(problems),
    )


def _threshold_problems(scenario, tube: float) -> list[str]:
    """The sections that must agree with each other, checked once for check and run."""
    problems = []
    sup, planner = scenario.supervisor, scenario.planner
    # the plan must end where kappa_0 may take over: X_f inside D_1 (T10 and the
    # heading band), or kappa_1 delivers the car where the supervisor cannot switch
    if planner.target_distance >= sup.c10 * tube:
        problems.append(
            f"planner.target_distance = {planner.target_distance:g} m: expected below "
            f"supervisor.c10 * tube = {sup.c10 * tube:.4g} m (the plan must end in T10)"
        )
    if planner.target_heading >= sup.heading_enter:
        problems.append(
            f"planner.target_heading = {planner.target_heading:g} rad: expected below "
            f"supervisor.heading_enter = {sup.heading_enter:g} rad"
        )
    if scenario.noise.active and scenario.simulation.integrator != "fixed":
        problems.append(
            "noise: measurement noise needs simulation.integrator: fixed (sampled-data "
            "control); got integrator: adaptive"
        )
    return problems


def format_point(point) -> str:
    """(x1, x2) with 4 significant digits, round-off below 1e-9 m shown as 0."""
    return "(" + ", ".join(f"{0.0 if abs(v) < 1e-9 else v:.4g}" for v in point) + ")"


def _start_report(scenario) -> StartReport:
    state = scenario.initial_state
    position = np.asarray(state.position, dtype=float)
    obstacles = scenario.build_obstacles()
    inside = tuple(i for i, o in enumerate(obstacles) if o.contains(position))
    obstacle_clearance = min((float(o.signed_distance(position)) for o in obstacles),
                             default=math.inf)
    workspace = scenario.build_workspace()
    if workspace is None:
        return StartReport(tuple(state.position), state.heading, state.steer, None, math.inf,
                           obstacle_clearance, inside, None)
    direction = (math.cos(state.heading), math.sin(state.heading))
    leaves = None
    for axis, (lo, hi) in enumerate((workspace.x, workspace.y)):
        if position[axis] == lo and direction[axis] < -_OUTWARD:
            leaves = f"x{axis + 1} = {lo:g}"
        if position[axis] == hi and direction[axis] > _OUTWARD:
            leaves = f"x{axis + 1} = {hi:g}"
    return StartReport(
        tuple(state.position), state.heading, state.steer, bool(workspace.contains(position)),
        float(workspace.clearance(position)), obstacle_clearance, inside, leaves,
    )


def _start_problems(start: StartReport, scenario) -> list[str]:
    where = f"start ({start.position[0]:g}, {start.position[1]:g})"
    problems = []
    if start.in_workspace is False:
        problems.append(
            f"{where} is outside the workspace (by {-start.workspace_clearance:.4g} m)"
        )
    for i in start.inside_obstacles:
        problems.append(
            f"{where} is inside obstacles[{i}] ({scenario.build_obstacles()[i].describe()})"
        )
    if start.leaves_workspace is not None:
        problems.append(
            f"{where} lies on the workspace edge {start.leaves_workspace} with heading "
            f"{start.heading:.4g} rad pointing out of the workspace: a car driving forward "
            "leaves it at once"
        )
    return problems
