"""``pathinvariant check SCENARIO [--tube W] [--plot FILE] [--json]``: the paper's
assumptions.

Prints the path (type, length, K_max against the car's limit), the minimum turning
radius, each obstacle's clearance from the path, the largest admissible tube, the
start pose and the thresholds of the planner and the supervisor that must agree, then
one ``problem:`` line per assumption that fails, all on stdout in that order (``--json``:
one JSON object instead). Exits 0 when every assumption holds, 1 otherwise, 2 when the
scenario itself (or an override, or the ``--plot`` file) is invalid.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np

from pathinvariant.commands._common import (
    Console,
    add_scenario_arguments,
    add_verbosity,
    scenario_from_args,
)
from pathinvariant.results import to_jsonable

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "check",
        help="check a scenario against the paper's assumptions",
        description="Check a scenario (a built-in name or a YAML file) against the paper's "
                    "assumptions: path curvature vs the car, obstacle clearances, the tube, "
                    "the start pose.",
    )
    add_scenario_arguments(parser, folder=True)
    parser.add_argument("--tube", metavar="W",
                        help="tube width to check [m] (default: the tube a run uses)")
    parser.add_argument("--plot", metavar="FILE", help="draw the scene to this PNG file")
    parser.add_argument("--json", action="store_true",
                        help="print the report as one JSON object")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.scenarios import ScenarioError, assess_scenario
    from pathinvariant.scenarios.checks import format_world

    console = Console("check", args)
    if args.plot and not _writable_file(args.plot, console):
        return 2
    try:
        tube = _tube(args.tube)
        scenario = scenario_from_args(args)
        report = assess_scenario(scenario, tube=tube)
    except ScenarioError as exc:
        console.errors(exc.problems)
        return 2
    if report.path is None:  # the path cannot be built (e.g. beyond limits.path_length)
        console.errors(report.problems)
        return 2
    from pathinvariant.scenarios.budget import estimate_budget

    notes = _path_end_note(scenario, report)
    budget = estimate_budget(scenario)
    if args.json:
        print(json.dumps(to_jsonable(report_dict(scenario, report, notes, budget)), indent=2))
    else:
        for line in format_report(scenario, report) + format_world(report) + budget.lines():
            console.say(line)
        for line in notes:
            console.say(f"note: {line}")
        for line in report.problems:
            console.say(f"problem: {line}")
    if args.plot:
        _plot(scenario, report, args.plot)
        if not args.json:
            console.say(f"scene drawn to {args.plot}")
    if not args.json:
        console.say(f"{len(report.problems)} problem(s): the assumptions do not hold"
                    if report.problems else "ok: the assumptions hold")
    return 1 if report.problems else 0


def _tube(text):
    """--tube read as a scenario file reads a number (YAML 1.2: ``1e-1``, ``.5``): the
    width [m] or None; ScenarioError naming the option otherwise."""
    from pathinvariant.scenarios import ScenarioError
    from pathinvariant.scenarios.yaml_loader import read_real

    if text is None:
        return None
    try:
        tube = read_real(text, "--tube")
    except ValueError as exc:
        raise ScenarioError([str(exc)]) from None
    if tube <= 0:
        raise ScenarioError([f"--tube = {text!r}: expected a width > 0 [m]"])
    return tube


def _writable_file(file, console) -> bool:
    """Refuse, before any work, a --plot file whose folder does not exist."""
    from pathlib import Path

    folder = Path(file).resolve().parent
    if not folder.is_dir():
        console.error(f"--plot {file!r}: the folder {str(folder)!r} does not exist")
        return False
    if Path(file).is_dir():
        console.error(f"--plot {file!r}: is a folder (expected a PNG file name)")
        return False
    return True


def report_dict(scenario, report, notes, budget) -> dict:
    """The report as plain data (``check --json``)."""
    start = report.start
    return {
        "scenario": scenario.name,
        "ok": report.ok,
        "problems": list(report.problems),
        "notes": list(notes),
        "car": {"wheelbase_m": report.car.wheelbase, "max_steer_rad": report.car.max_steer,
                "min_turning_radius_m": report.car.min_turning_radius},
        "path": None if report.path is None else {
            "type": scenario.path.type, "length_m": report.path.length,
            "max_curvature_1_m": report.max_curvature,
            "curvature_limit_1_m": report.curvature_limit,
            "closed": bool(report.path.domain.periodic)},
        "obstacles": [{"index": o.index, "description": o.description,
                       "clearance_m": o.clearance.distance,
                       "nearest_path_point": list(o.clearance.point)}
                      for o in report.obstacles],
        "workspace_clearance_m": (None if report.workspace_clearance is None
                                  else report.workspace_clearance.distance),
        "max_tube_m": report.max_tube, "max_tube_limited_by": report.max_tube_reason,
        "tube_m": report.tube,
        "start": {"position_m": list(start.position), "heading_rad": start.heading,
                  "steer_rad": start.steer, "in_workspace": start.in_workspace,
                  "workspace_clearance_m": start.workspace_clearance,
                  "obstacle_clearance_m": start.obstacle_clearance,
                  "inside_obstacles": list(start.inside_obstacles)},
        "budget": dataclasses.asdict(budget),
        **_world_dict(report),
    }


def _world_dict(report) -> dict:
    """The map, the count of shapes, the path's clearances and the free-space check."""
    grid_map, conn = report.map, report.connectivity
    return {
        "map": None if grid_map is None else {
            "file": str(grid_map.source), "cells_x_y": list(grid_map.shape[::-1]),
            "resolution_m": grid_map.resolution, "origin_m": list(grid_map.lower),
            "size_m": list(grid_map.upper - grid_map.lower), **grid_map.counts(),
            "unknown_as": "occupied" if grid_map.unknown_occupied else "free",
            "path_clearance_m": (None if report.map_clearance is None
                                 else report.map_clearance.distance)},
        "shape_count": report.shape_count,
        "path_clearance_m": (None if report.path_clearance is None
                             else report.path_clearance.distance),
        "free_space": None if conn is None else {
            "connected": conn.connected, "clearance_margin_m": report.clearance_margin,
            "cell_m": conn.cell, "cells_x_y": list(conn.shape), "cut_point": conn.cut_point,
            "path_point": conn.path_point, "gap_m": conn.gap},
    }


def _path_end_note(scenario, report) -> list[str]:
    """A warning when a run would reach the end of an open path before its end time."""
    path = report.path
    if path is None or path.domain.periodic:
        return []
    start = scenario.initial_state_vector()[:2]
    lam0 = float(path.project(start))
    lam = path.domain.lam_max
    grid = np.linspace(lam0, lam, 2001)
    points = path.point(grid)
    remaining = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
    speed = scenario.local_controller.nominal_speed
    travel = speed * scenario.simulation.duration
    if travel <= remaining:
        return []
    return [f"at the nominal speed {speed:g} m/s the car covers {travel:.3g} m in "
            f"{scenario.simulation.duration:g} s, but the path ends {remaining:.3g} m after "
            "the start's projection: the run will reach the end of the path"]


def _plot(scenario, report, file) -> None:
    from pathinvariant.viz.scene import add_legend, plot_scenario, save_figure

    tube = report.tube
    if tube is None and report.path is not None and report.max_tube > 0:
        tube = 0.9 * report.max_tube  # show the room there is
    label = "" if report.tube is not None else " = 0.9 x largest admissible"
    handles = plot_scenario(scenario, tube=tube if report.path is not None else None)
    if handles.tube is not None:
        handles.tube.set_label(f"tube {tube:.3g} m{label}")
        add_legend(handles.ax)
    save_figure(handles.ax.figure, file)


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.4g} deg"


def format_report(scenario, report) -> list[str]:
    """The lines ``check`` prints for ``report`` (see :func:`assess_scenario`)."""
    from pathinvariant.scenarios.checks import format_point

    lines = [f"scenario: {scenario.name}" + (f" - {scenario.description}"
                                             if scenario.description else "")]
    car = report.car
    lines.append(f"car: wheelbase {car.wheelbase:g} m, max_steer {car.max_steer:.4g} rad "
                 f"({_deg(car.max_steer)})")
    if report.path is not None:
        path = report.path
        lo, hi, periodic = path.domain
        closed = ", closed" if periodic else ""
        lines.append(f"path: {scenario.path.type}, length {path.length:.4f} m, "
                     f"lam in [{lo:.4g}, {hi:.4g}]{closed}")
        verdict = "ok" if report.max_curvature < report.curvature_limit else "TOO HIGH"
        lines.append(
            f"max curvature K_max: {report.max_curvature:.4f} 1/m (car limit "
            f"tan(max_steer)/wheelbase = {report.curvature_limit:.4f} 1/m): {verdict}"
        )
    lines.append(f"minimum turning radius: {car.min_turning_radius:.4f} m")
    if report.path is not None:
        if report.obstacles:
            lines.append("obstacle clearance from the path:")
        else:
            lines.append("obstacles: none")
        for item in report.obstacles:
            c = item.clearance
            lines.append(f"  [{item.index}] {item.description}: {c.distance:.4f} m "
                         f"(nearest path point {format_point(c.point)})")
        if report.workspace is not None:
            c = report.workspace_clearance
            lines.append(f"{report.workspace.describe()}: path clearance {c.distance:.4f} m")
        else:
            lines.append("workspace: unbounded")
        lines.append(f"largest admissible tube: < {report.max_tube:.4f} m "
                     f"(limited by {report.max_tube_reason})")
        if report.tube is not None:
            lines.append(f"tube: {report.tube:g} m")
    start = report.start
    lines.append(
        f"start: ({start.position[0]:g}, {start.position[1]:g}), heading {start.heading:.4g} "
        f"rad ({_deg(start.heading)}), steer {start.steer:.4g} rad"
    )
    if start.in_workspace is None:
        where = "in an unbounded workspace (no workspace given)"
    elif start.in_workspace and start.workspace_clearance == 0:
        where = "inside the workspace, on its edge"
    elif start.in_workspace:
        where = f"inside the workspace (edge {start.workspace_clearance:.4f} m away)"
    else:
        where = "OUTSIDE the workspace"
    if start.inside_obstacles:
        inside = ", ".join(f"[{i}]" for i in start.inside_obstacles)
        where += f"; INSIDE obstacle {inside}"
    elif math.isfinite(start.obstacle_clearance):
        where += f"; outside the obstacles (nearest {start.obstacle_clearance:.4f} m away)"
    lines.append(f"start is {where}")
    return lines
