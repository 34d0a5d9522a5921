"""``pathinvariant check SCENARIO [--tube W] [--plot FILE]``: the paper's assumptions.

Prints the path (type, length, K_max against the car's limit), the minimum turning
radius, each obstacle's clearance from the path, the largest admissible tube and the
start pose; exits 0 when every assumption holds, 1 with one ``problem:`` line each on
stderr otherwise, 2 when the scenario itself is invalid.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "check",
        help="check a scenario against the paper's assumptions",
        description="Check a scenario (a built-in name or a YAML file) against the paper's "
                    "assumptions: path curvature vs the car, obstacle clearances, the tube, "
                    "the start pose.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    parser.add_argument("--tube", type=float, metavar="W",
                        help="tube width to check [m] (default: the tube a run uses)")
    parser.add_argument("--plot", metavar="FILE", help="draw the scene to this PNG file")
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.scenarios import ScenarioError, assess_scenario, load_scenario

    try:
        scenario = load_scenario(args.scenario)
        report = assess_scenario(scenario, tube=args.tube)
    except ScenarioError as exc:
        for line in exc.problems:
            print(f"pathinvariant check: error: {line}", file=sys.stderr)
        return 2
    from pathinvariant.scenarios.checks import format_world

    for line in format_report(scenario, report) + format_world(report):
        print(line)
    for line in _path_end_note(scenario, report):
        print(f"note: {line}")
    if args.plot:
        _plot(scenario, report, args.plot)
        print(f"scene drawn to {args.plot}")
    if report.problems:
        for line in report.problems:
            print(f"problem: {line}", file=sys.stderr)
        print(f"{len(report.problems)} problem(s): the assumptions do not hold")
        return 1
    print("ok: the assumptions hold")
    return 0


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
        where = "no workspace bound"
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
