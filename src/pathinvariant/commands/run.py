"""``pathinvariant run SCENARIO --out DIR``: simulate a scenario and write its results.

Local runs (this module's part): the start must meet the hypotheses of the paper's
Lemma 1 (inside the tube, heading condition, eta2 > delta with v_r + x5 > 0, a regular
linearization); kappa_0 alone then drives the car. Otherwise the command exits 1 and
names the failed hypothesis (the global part, planner + supervisor, comes later).

Writes to DIR (atomically: nothing on failure): ``metrics.json``, ``trajectory.csv``
(t, x1..x6, distance, xi1..xi3, eta1..eta3, u1, u2), ``scenario.yaml`` (resolved) and
the Fig.-3-like figures (unless ``--no-figures``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

__all__ = ["add_parser", "execute", "execute_local", "TRAJECTORY_COLUMNS",
           "trajectory_table", "write_local_outputs"]

TRAJECTORY_COLUMNS = ("t", "x1", "x2", "x3", "x4", "x5", "x6", "distance",
                      "xi1", "xi2", "xi3", "eta1", "eta2", "eta3", "u1", "u2")


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "run",
        help="simulate a scenario and write metrics, trajectory and figures",
        description="Simulate a scenario (built-in name or YAML file) and write "
                    "metrics.json, trajectory.csv, scenario.yaml and figures to --out.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="override simulation.duration [s]")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--progress", action="store_true",
                        help="show a progress bar on stderr")
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.scenarios import ScenarioError, load_scenario

    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as exc:
        for line in exc.problems:
            print(f"pathinvariant run: error: {line}", file=sys.stderr)
        return 2
    return execute_local(scenario, args)


def execute_local(scenario, args) -> int:
    """The local-only branch of ``run``: kappa_0 from a start that meets Lemma 1."""
    from pathinvariant.analysis.local_run import check_lemma1, extended_start, run_local
    from pathinvariant.paths import PathError
    from pathinvariant.scenarios import ScenarioError

    try:
        car, path = scenario.build_car(), scenario.build_path()
        path.check_feasible(car)
        config = scenario.local_controller
        tube = config.resolved_tube(car, path)
        path.check_tube(tube, car)
        controller = config.build(car, path)
    except (ScenarioError, PathError) as exc:
        print(f"pathinvariant run: error: {exc}", file=sys.stderr)
        return 2
    x0 = extended_start(scenario.initial_state_vector(), controller.nominal_speed)
    failed = [h for h in check_lemma1(controller, x0, tube) if not h.holds]
    if failed:
        for h in failed:
            print(f"pathinvariant run: the start does not meet Lemma 1's {h.name} "
                  f"hypothesis: {h.message}", file=sys.stderr)
        print("pathinvariant run: only local runs (kappa_0 from inside the tube) are "
              "supported so far", file=sys.stderr)
        return 1
    sim = scenario.simulation
    duration = sim.duration if args.duration is None else float(args.duration)
    progress, bar = _progress(duration) if args.progress else (None, None)
    try:
        run = run_local(controller, x0, duration, tube=tube, progress=progress,
                        **sim.simulate_options())
    finally:
        if bar is not None:
            bar.close()
    write_local_outputs(args.out, scenario, controller, run, tube=tube,
                        figures=not args.no_figures)
    m = run.metrics
    print(f"{scenario.name or args.scenario}: {m['termination_cause']}, "
          f"final distance {m['final_distance']:.3g} m, capture time "
          f"{m['capture_time'] if m['capture_time'] is None else round(m['capture_time'], 3)}"
          f" s, min eta2 {m['min_eta2']:.4g}, wall {m['wall_time_s']:.2f} s -> {args.out}")
    return 0 if run.success else 1


def trajectory_table(run, controller) -> np.ndarray:
    """The rows of trajectory.csv, shape (N, len(TRAJECTORY_COLUMNS))."""
    d = run.diagnostics
    return np.column_stack([run.solution.t, run.solution.x, run.distance, *d.xi, *d.eta,
                            d.u1, d.u2])


def write_local_outputs(out, scenario, controller, run, *, tube, figures=True) -> None:
    """metrics.json, trajectory.csv, scenario.yaml and figures into ``out``, atomically."""
    from pathinvariant import __version__
    from pathinvariant.analysis.outputs import atomic_output_dir, write_csv, write_json

    metrics = dict(run.metrics)
    metrics["scenario"] = scenario.name
    metrics["version"] = __version__
    metrics["controller"] = repr(controller)
    with atomic_output_dir(out) as staging:
        write_json(staging / "metrics.json", metrics)
        write_csv(staging / "trajectory.csv", TRAJECTORY_COLUMNS,
                  trajectory_table(run, controller))
        (staging / "scenario.yaml").write_text(
            scenario.to_yaml(header=f"pathinvariant {__version__}: resolved scenario"),
            encoding="utf-8")
        if figures:
            from pathinvariant.viz.local_plots import save_local_figures

            save_local_figures(run, controller, staging, tube=tube)


def _progress(duration):
    from tqdm import tqdm

    bar = tqdm(total=duration, unit="s", file=sys.stderr, desc="simulating",
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]")

    def update(t):
        bar.n = min(float(t), duration)
        bar.refresh()

    return update, bar
