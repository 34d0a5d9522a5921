"""``pathinvariant plan SCENARIO [--seed S] [--algorithm A] --out DIR``: the motion planner
of kappa_1 alone (paper Problem 2).

Writes into DIR: ``plan.csv`` (t, j, x1, x2, x3, x4, v, omega), ``planner.json``
(status, reason, algorithm, seed, iterations, nodes, time_s, length_m,
min_clearance_m, end_distance_m, end_heading_error_rad, ...) and ``plan.png`` (tree,
plan, obstacles, target tube). Exit code 0 with a plan that passed the independent
validation, 1 when planning failed (the files are still written, the plan empty),
2 for an invalid scenario.
"""

from __future__ import annotations

import argparse

from pathinvariant.commands._common import (
    Console,
    add_scenario_arguments,
    add_verbosity,
    scenario_from_args,
)

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "plan",
        help="plan a motion from the start into the target set near the path",
        description="Run the motion planner (HyRRT or an OMPL control planner) of a scenario "
                    "and write plan.csv, planner.json and plan.png.",
    )
    add_scenario_arguments(parser, folder=True)
    parser.add_argument("--algorithm", choices=("hyrrt", "ompl-rrt", "ompl-kpiece", "ompl-est"),
                        help="planner (default: planner.algorithm)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--force", action="store_true",
                        help="replace DIR if it exists and is not empty")
    parser.add_argument("--no-figure", action="store_true", help="skip plan.png")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.planning.planner import plan_motion
    from pathinvariant.results import (
        OutputExistsError,
        check_output_folder,
        plan_folder_written,
        write_plan_folder,
    )
    from pathinvariant.scenarios import ScenarioError

    console = Console("plan", args)
    try:
        check_output_folder(args.out, force=args.force)
        scenario = scenario_from_args(args)
        car, path, unsafe = (scenario.build_car(), scenario.build_path(),
                             scenario.build_unsafe_set())
    except (ScenarioError, OutputExistsError, OSError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    result = plan_motion(car, unsafe, path, scenario.initial_state_vector(),
                         scenario.planner_options(),
                         algorithm=args.algorithm, tracker=scenario.tracker)
    summary = write_plan_folder(args.out, result, scenario, figure=not args.no_figure,
                                force=args.force)
    if not result:
        console.error(f"planning failed: {result.message}")
        console.say(plan_folder_written(args.out, figure=not args.no_figure))
        return 1
    console.say(
        f"{result.algorithm}: {result.status.value} in {result.statistics.time_s:.3f} s, "
        f"{result.statistics.iterations} iterations, {result.statistics.vertices} nodes; "
        f"plan {summary['duration_s']:.2f} s, {summary['length_m']:.2f} m, min clearance "
        f"{summary['min_clearance_m']:.3f} m, ends {summary['end_distance_m']:.4f} m from "
        f"the path (heading error {summary['end_heading_error_rad']:.3f} rad)")
    report = result.postprocess
    if report is not None:
        console.say(f"shortcut pass: {report.length_before:.2f} m -> {report.length_after:.2f} m "
                    f"in {report.time_s:.3f} s, ends at {report.end_speed:.3g} m/s "
                    f"({report.message})")
    console.say(f"written to {args.out}")
    return 0
