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
import sys

import numpy as np

__all__ = ["add_parser", "execute", "planner_summary"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "plan",
        help="plan a motion from the start into the target set near the path",
        description="Run the motion planner (HyRRT or an OMPL control planner) of a scenario "
                    "and write plan.csv, planner.json and plan.png.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    parser.add_argument("--seed", type=int, help="planner seed (default: planner.seed)")
    parser.add_argument("--algorithm", choices=("hyrrt", "ompl-rrt", "ompl-kpiece", "ompl-est"),
                        help="planner (default: planner.algorithm)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--no-figure", action="store_true", help="skip plan.png")
    return parser


def planner_summary(result, scenario) -> dict:
    """The fields of planner.json for a PlannerResult."""
    check = result.validation
    plan = result.plan
    stats = result.statistics
    return {
        "status": result.status.value,
        "success": bool(result),
        "reason": result.reason.value,
        "message": result.message,
        "algorithm": result.algorithm,
        "seed": result.seed,
        "iterations": stats.iterations,
        "nodes": stats.vertices,
        "pruned": stats.pruned,
        "collisions": stats.collisions,
        "time_s": stats.time_s,
        "duration_s": plan.duration if plan is not None else None,
        "length_m": plan.position_length() if plan is not None else None,
        # against the real obstacles; the planner kept planner.clearance_margin from them
        "min_clearance_m": (float(np.min(scenario.build_unsafe_set().clearance(
            plan.states[:, :2]))) if plan is not None else None),
        "min_clearance_planning_m": getattr(check, "min_clearance", None),
        "end_distance_m": getattr(check, "end_distance", None),
        "end_heading_error_rad": getattr(check, "end_heading_error", None),
        "max_abs_steer_rad": getattr(check, "max_abs_steer", None),
        "validation": getattr(check, "message", None),
        "target_distance_m": scenario.planner.target_distance,
        "target_heading_rad": scenario.planner.target_heading,
        "speed_bounds_m_s": list(scenario.planner.speed_bounds),
        "steer_rate_limit_rad_s": scenario.planner.steer_rate_limit,
        "scenario": scenario.name,
    }


def execute(args: argparse.Namespace) -> int:
    import numpy as np

    from pathinvariant import __version__
    from pathinvariant.analysis.outputs import atomic_output_dir, write_csv, write_json
    from pathinvariant.planning.planner import plan_scenario
    from pathinvariant.scenarios import ScenarioError, load_scenario

    try:
        scenario = load_scenario(args.scenario)
        path = scenario.build_path()
        unsafe = scenario.build_unsafe_set()
    except ScenarioError as exc:
        for line in exc.problems:
            print(f"pathinvariant plan: error: {line}", file=sys.stderr)
        return 2
    result = plan_scenario(scenario, seed=args.seed, algorithm=args.algorithm)
    summary = planner_summary(result, scenario)
    summary["version"] = __version__
    with atomic_output_dir(args.out) as out:
        plan = result.plan if result else None
        if plan is not None:
            data = np.column_stack([plan.t, plan.j, plan.states, plan.inputs])
        else:
            data = np.zeros((0, 8))
        write_csv(out / "plan.csv", ["t", "j", "x1", "x2", "x3", "x4", "v", "omega"], data)
        write_json(out / "planner.json", summary)
        (out / "scenario.yaml").write_text(
            scenario.to_yaml(header=f"pathinvariant {__version__} plan, seed {result.seed}"),
            encoding="utf-8")
        if not args.no_figure:
            from pathinvariant.viz.plan_plot import plot_plan
            from pathinvariant.viz.scene import save_figure

            handles = plot_plan(result, path, unsafe,
                                target_distance=scenario.planner.target_distance,
                                title=f"{scenario.name}: {result.algorithm}, seed {result.seed}")
            save_figure(handles["ax"].figure, out / "plan.png")
    if not result:
        print(f"pathinvariant plan: planning failed: {result.message}", file=sys.stderr)
        return 1
    print(f"{result.algorithm}: {result.status.value} in {result.statistics.time_s:.3f} s, "
          f"{result.statistics.iterations} iterations, {result.statistics.vertices} nodes; "
          f"plan {summary['duration_s']:.2f} s, {summary['length_m']:.2f} m, min clearance "
          f"{summary['min_clearance_m']:.3f} m, ends {summary['end_distance_m']:.4f} m from "
          f"the path (heading error {summary['end_heading_error_rad']:.3f} rad)")
    print(f"written to {args.out}")
    return 0
