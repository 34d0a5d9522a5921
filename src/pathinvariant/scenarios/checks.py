"""The paper's standing assumptions, checked on a scenario before anything runs.

- Assumption 2: the path's largest curvature K_max is below the car's limit
  tan(max_steer) / wheelbase.
- The tube (Lemma 1's neighbourhood, the paper's delta_y) is below the minimum turning
  radius and 1 / K_max, free of obstacles and inside the workspace: every obstacle's
  clearance from the path exceeds the tube width.
- The start lies in the workspace and outside every (closed) obstacle and occupied map
  cell, and does not point out of the workspace from its edge.
- The path can be reached from the start through the free space that the planner may
  use (clearance > ``planner.clearance_margin``), on a grid of cells: a path that is cut
  off is reported before planning, with where the reachable space ends.

Every clearance goes through the unsafe set's spatial index, so a world with thousands
of obstacles or a large occupancy map is checked at a cost set by the path's length and
the grid, not by the number of obstacles. With many shapes only the nearest ones (and
all within the tube) are listed one by one.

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
           "check_scenario", "format_point", "format_world"]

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
    in_occupied_cell: bool = False  # inside an occupied (or unknown-as-occupied) map cell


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
    shape_count: int = 0  # number of obstacle shapes (``obstacles`` lists the nearest)
    path_clearance: object = None  # PathClearance of the path from every obstacle and the map
    map: object = None  # the OccupancyMap, if any
    map_clearance: object = None  # PathClearance of the path from the map's occupied cells
    connectivity: object = None  # planning.free_space.Connectivity, or None (not checked)
    clearance_margin: float = 0.0  # [m], the planner's, used for the connectivity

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
                    spacing: float = 1e-3, listed: int = 20) -> ScenarioReport:
    """Measure ``scenario`` against the paper's assumptions (see the module docstring).

    ``spacing`` [m] is the arc-length step of the search for the obstacles' clearance
    from the path (refined afterwards; see
    :func:`pathinvariant.planning.obstacles.min_along_path`); with more than ``listed``
    shapes only the ``listed`` nearest (and those within the tube) are reported one by
    one.
    """
    from pathinvariant.paths import PathError
    from pathinvariant.planning.obstacles import min_along_path

    problems: list[str] = []
    car = scenario.build_car()
    unsafe = scenario.build_unsafe_set()
    start = _start_report(scenario, unsafe)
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

    shapes = unsafe.obstacles
    obstacles = []
    for i in _nearest_shapes(path, shapes, tube, listed):
        clearance = min_along_path(path, shapes[i].signed_distance, spacing=spacing)
        obstacles.append(ObstacleReport(i, shapes[i].describe(), clearance))
        where = f"at path point {format_point(clearance.point)}"
        if clearance.distance <= 0:
            problems.append(
                f"obstacles[{i}] ({shapes[i].describe()}) touches or crosses the path: "
                f"clearance {clearance.distance:.4g} m {where}"
            )
        elif tube is not None and clearance.distance <= tube:
            problems.append(
                f"obstacles[{i}] ({shapes[i].describe()}) is {clearance.distance:.4g} m from "
                f"the path, within the tube {tube:g} m ({where})"
            )
    obstacles.sort(key=lambda o: o.index)
    grid_map = unsafe.occupancy_map
    map_clearance = None
    if grid_map is not None:
        from pathinvariant.planning.obstacles import UnsafeSet

        map_clearance = min_along_path(path, UnsafeSet(occupancy_map=grid_map).obstacle_clearance,
                                       spacing=spacing)
        where = f"at path point {format_point(map_clearance.point)}"
        cells = "occupied" + (" or unknown" if grid_map.unknown_occupied else "")
        if map_clearance.distance <= 0:
            problems.append(f"the path crosses {cells} cells of the map {where}")
        elif tube is not None and map_clearance.distance <= tube:
            problems.append(f"the path comes within {map_clearance.distance:.4g} m of {cells} "
                            f"cells of the map, within the tube {tube:g} m ({where})")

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

    # the nearest shape is among the listed ones (they include every shape within 1 cm of
    # the nearest coarse distance), so the clearance from all obstacles is their minimum
    nearest = [o.clearance for o in obstacles] + ([map_clearance] if map_clearance else [])
    path_clearance = min(nearest, key=lambda c: c.distance, default=None)
    limits = [(car.min_turning_radius, "minimum turning radius")]
    if path.max_curvature > 0:
        limits.append((1.0 / path.max_curvature, "1/K_max"))
    limits += [(o.clearance.distance, f"obstacles[{o.index}]") for o in obstacles]
    if map_clearance is not None:
        limits.append((map_clearance.distance, "the map's occupied cells"))
    if ws_clearance is not None:
        limits.append((ws_clearance.distance, "workspace edge"))
    max_tube, reason = min(limits, key=lambda item: item[0])
    margin = float(scenario.planner.clearance_margin)
    connectivity = _connectivity(unsafe, start, path, margin)
    if connectivity is not None and not connectivity.connected:
        problems.append(
            "the path cannot be reached from the start: the free space with clearance > "
            f"{margin:g} m (planner.clearance_margin) reachable from the start ends at "
            f"{format_point(connectivity.cut_point)}, {connectivity.gap:.3g} m from the path "
            f"at {format_point(connectivity.path_point)}"
        )
    if tube is not None:
        problems += _threshold_problems(scenario, tube)
    return ScenarioReport(
        name=scenario.name, path=path, car=car, max_curvature=path.max_curvature,
        curvature_limit=car.max_path_curvature, min_turning_radius=car.min_turning_radius,
        obstacles=tuple(obstacles), workspace=workspace, workspace_clearance=ws_clearance,
        max_tube=max(max_tube, 0.0), max_tube_reason=reason, tube=tube, start=start,
        problems=tuple(problems), shape_count=len(shapes), path_clearance=path_clearance,
        map=grid_map, map_clearance=map_clearance, connectivity=connectivity,
        clearance_margin=margin,
    )


def _nearest_shapes(path, shapes, tube, listed: int) -> list[int]:
    """Indices of the shapes to report one by one: all of them when there are at most
    ``listed``, else the ``listed`` nearest to the path and every one that may lie
    within the tube.

    Coarse distances from shapely (the curve sampled every 5 cm: its chords stay within
    K_max (5 cm)^2 / 8 < 1 mm of it for any path the car can follow), only for the
    shapes an STRtree finds within a search radius that doubles until it holds
    ``listed`` of them; widened by 1 cm before choosing.
    """
    if len(shapes) <= listed:
        return list(range(len(shapes)))
    import shapely

    from pathinvariant.planning.target_set import sample_path

    line = shapely.LineString(sample_path(path, 5e-2)[1])
    geometries = [o.geometry() for o in shapes]
    tree = shapely.STRtree(geometries)
    radius = max(tube or 0.0, 0.0) + 0.05
    while True:
        found = tree.query(line, predicate="dwithin", distance=radius)
        if len(found) >= listed or len(found) == len(shapes):
            break
        radius *= 2.0
    coarse = shapely.distance(line, np.asarray(geometries, dtype=object)[found])
    order = np.argsort(coarse, kind="stable")
    chosen = set(found[order[:listed]].tolist())
    # anything within the listed ones' reach (+ 1 cm) or within the tube is refined too
    reach = coarse[order[min(listed, len(order)) - 1]] + 0.01
    if tube is not None:
        reach = max(reach, tube + 0.01)
    chosen |= set(found[coarse <= reach].tolist())
    return sorted(chosen)


def _connectivity(unsafe, start: StartReport, path, margin: float):
    from pathinvariant.planning.free_space import path_connectivity

    if start.inside_obstacles or start.in_occupied_cell or start.in_workspace is False:
        return None
    return path_connectivity(unsafe, start.position, path, margin=margin)


def format_world(report: ScenarioReport) -> list[str]:
    """The lines ``check`` prints about the map, the nearest obstacles and the free
    space (beyond the per-obstacle lines)."""
    lines = []
    grid_map = report.map
    if grid_map is not None:
        counts = grid_map.counts()
        unknown = "occupied" if grid_map.unknown_occupied else "free"
        lines.append(f"{grid_map.describe()}; {counts['occupied']} occupied, "
                     f"{counts['unknown']} unknown (as {unknown}), {counts['free']} free cells")
        if report.map_clearance is not None:
            lines.append(_clearance_line("the map's occupied cells", report.map_clearance))
    if report.shape_count > len(report.obstacles):
        lines.append(f"obstacle shapes: {report.shape_count} (listed: the "
                     f"{len(report.obstacles)} nearest to the path)")
    if report.path_clearance is not None:
        lines.append(_clearance_line("all obstacles", report.path_clearance))
    conn = report.connectivity
    if conn is not None:
        nx, ny = conn.shape
        grid = f"on a {nx} x {ny} grid of {conn.cell:g} m cells"
        if conn.connected:
            lines.append(f"free space (clearance > {report.clearance_margin:g} m): the path is "
                         f"reachable from the start {grid} (necessary, not sufficient for "
                         "the car)")
        else:
            lines.append(f"free space (clearance > {report.clearance_margin:g} m): the path is "
                         f"CUT OFF from the start {grid}; reachable space ends at "
                         f"{format_point(conn.cut_point)}, {conn.gap:.3g} m from the path")
    return lines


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


def _start_report(scenario, unsafe) -> StartReport:
    state = scenario.initial_state
    position = np.asarray(state.position, dtype=float)
    inside = ()
    if unsafe.index.contains(position):  # which shapes: only then look at each
        inside = tuple(i for i, o in enumerate(unsafe.obstacles) if o.contains(position))
    obstacle_clearance = float(unsafe.obstacle_clearance(position))
    in_cell = False
    if unsafe.occupancy_map is not None:
        from pathinvariant.planning.obstacles import UnsafeSet

        in_cell = bool(UnsafeSet(occupancy_map=unsafe.occupancy_map).contains(position))
    workspace = scenario.build_workspace()
    if workspace is None:
        return StartReport(tuple(state.position), state.heading, state.steer, None, math.inf,
                           obstacle_clearance, inside, None, in_cell)
    direction = (math.cos(state.heading), math.sin(state.heading))
    leaves = None
    for axis, (lo, hi) in enumerate((workspace.x, workspace.y)):
        if position[axis] == lo and direction[axis] < -_OUTWARD:
            leaves = f"x{axis + 1} = {lo:g}"
        if position[axis] == hi and direction[axis] > _OUTWARD:
            leaves = f"x{axis + 1} = {hi:g}"
    return StartReport(
        tuple(state.position), state.heading, state.steer, bool(workspace.contains(position)),
        float(workspace.clearance(position)), obstacle_clearance, inside, leaves, in_cell,
    )


def _start_problems(start: StartReport, scenario) -> list[str]:
    where = f"start ({start.position[0]:g}, {start.position[1]:g}) m"
    move = ": move initial_state.position into the free space"
    problems = []
    if start.in_workspace is False:
        problems.append(
            f"{where} is outside the workspace (by {-start.workspace_clearance:.4g} m){move}"
        )
    for i in start.inside_obstacles:
        problems.append(
            f"{where} is inside obstacles[{i}] ({scenario.build_obstacles()[i].describe()})"
            f"{move}"
        )
    if start.in_occupied_cell:
        problems.append(f"{where} is in an occupied (or unknown-as-occupied) cell of the "
                        f"map{move}")
    if start.leaves_workspace is not None:
        problems.append(
            f"{where} lies on the workspace edge {start.leaves_workspace} with heading "
            f"{start.heading:.4g} rad pointing out of the workspace: a car driving forward "
            "leaves it at once (change initial_state.heading or initial_state.position)"
        )
    return problems


def _clearance_line(what: str, clearance) -> str:
    """One line of a PathClearance: its distance and where on the path it is."""
    return (f"path clearance from {what}: {clearance.distance:.4f} m "
            f"(at path point {format_point(clearance.point)})")
