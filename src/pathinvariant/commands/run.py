"""``pathinvariant run SCENARIO --out DIR``: simulate a scenario and write its results.

Any start in the workspace. Algorithm 1 decides how the run begins:

- the start meets Lemma 1's hypotheses (inside the supervisor's tube C_0, heading
  condition, speed) and there is no measurement noise: kappa_0 alone drives the car
  (Theorem 1: such a solution never jumps). The outputs are the local ones
  (``trajectory.csv`` with t, x1..x6, distance, xi, eta, u1, u2; Fig.-3-like figures).
- otherwise the whole closed loop runs: plan, pure pursuit, hysteresis supervisor,
  kappa_0 (``trajectory.csv`` with t, j, q, x1..x6, v, omega, distance, xi, eta, u1, u2;
  Fig.-4-like ``scene.png`` and ``states.png``; ``animation.gif`` with ``--animate``).

Both write to DIR atomically (nothing on failure): ``metrics.json``, ``trajectory.csv``,
``scenario.yaml`` (fully resolved, with the package version; seeds are in it).
Exit codes: 0 success, 1 the run failed (planner, collision, not converged for a local
run), 2 a bad scenario.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

__all__ = ["add_parser", "execute", "execute_local", "execute_closed_loop",
           "TRAJECTORY_COLUMNS", "CLOSED_LOOP_COLUMNS", "trajectory_table",
           "write_local_outputs", "write_closed_loop_outputs"]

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
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: when stderr is a terminal)")
    parser.add_argument("--animate", action="store_true",
                        help="also write animation.gif (closed-loop runs)")
    parser.add_argument("--frames", type=int, default=150, metavar="N",
                        help="frames of the animation (default 150)")
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.scenarios import ScenarioError, load_scenario

    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as exc:
        for line in exc.problems:
            print(f"pathinvariant run: error: {line}", file=sys.stderr)
        return 2
    if args.progress is None:
        args.progress = sys.stderr.isatty()
    if args.frames < 1:
        print(f"pathinvariant run: error: --frames = {args.frames}: expected at least 1",
              file=sys.stderr)
        return 2
    scenario = _resolved(scenario, args.duration)
    from pathinvariant.analysis.closed_loop_run import build_closed_loop
    from pathinvariant.supervisor.closed_loop import Memory
    from pathinvariant.supervisor.switching import LOCAL

    try:
        setup = build_closed_loop(scenario)
    except ScenarioError as exc:
        for line in exc.problems:
            print(f"pathinvariant run: error: {line}", file=sys.stderr)
        return 2
    if int(setup.z0[Memory.MODE]) == LOCAL and setup.system.noise is None:
        return execute_local(scenario, args)
    act = scenario.actuators
    if act.interface != "steer_rate" or act.latency or scenario.local_controller.sampled != (
            "emulation"):  # issue 10: not in the closed loop yet
        print("pathinvariant run: error: actuators.interface / actuators.latency / "
              "local_controller.sampled are used by local runs only (a start that meets "
              "Lemma 1, no noise) for now", file=sys.stderr)
        return 2
    return execute_closed_loop(setup, args)


def _resolved(scenario, duration):
    """The scenario as run: ``--duration`` applied, the tube's default made explicit, so
    that the scenario.yaml written with the results repeats the run exactly."""
    updates = {}
    if duration is not None:
        updates["simulation"] = scenario.simulation.model_copy(
            update={"duration": float(duration)})
    if scenario.local_controller.tube is None:
        try:
            tube = scenario.local_controller.resolved_tube(scenario.build_car(),
                                                           scenario.build_path())
        except ValueError:  # reported with the other problems when the run is built
            tube = None
        if tube is not None:
            updates["local_controller"] = scenario.local_controller.model_copy(
                update={"tube": tube})
    return scenario.model_copy(update=updates) if updates else scenario


CLOSED_LOOP_COLUMNS = ("t", "j", "q", "x1", "x2", "x3", "x4", "x5", "x6", "v", "omega",
                       "distance", "xi1", "xi2", "xi3", "eta1", "eta2", "eta3", "u1", "u2")


def execute_closed_loop(setup, args) -> int:
    """The closed loop of Algorithm 1 from any start."""
    from pathinvariant.analysis.closed_loop_run import PlanningError, run_closed_loop

    scenario = setup.scenario
    duration = scenario.simulation.duration
    progress, bar = _progress(duration) if args.progress else (None, None)
    try:
        run = run_closed_loop(setup, progress=progress)
    except PlanningError as exc:
        print(f"pathinvariant run: error: {exc}", file=sys.stderr)
        return 1
    finally:
        if bar is not None:
            bar.close()
    write_closed_loop_outputs(args.out, run, figures=not args.no_figures,
                              animate=args.frames if args.animate else 0)
    m = run.metrics
    capture = m["capture_time"]
    print(f"{scenario.name or args.scenario}: {m['termination_cause']}, "
          f"{m['jumps']} jump(s), converged {m['converged']}, capture at "
          f"{'never' if capture is None else f'{capture:.2f} s'}, final distance "
          f"{m['final_distance']:.3g} m, min clearance {m['min_obstacle_clearance']:.3g} m, "
          f"wall {m['wall_time_s']:.2f} s -> {args.out}")
    for line in _why_not(m, run.setup):
        print(f"pathinvariant run: {line}", file=sys.stderr)
    # with measurement noise the true distance settles at the noise level, never at
    # 1e-6 m: there, ending in kappa_0 (never having left U0 again) is the success
    on_path = m["converged"] or (m["noise"] and m["final_mode"] == "kappa_0")
    return 0 if run.success and on_path else 1


def _why_not(m, setup) -> list[str]:
    """One line per reason a closed-loop run did not end on the path."""
    lines = []
    if m["path_end_reached"]:
        lines.append("the car reached the end of the (open) path: shorten "
                     "simulation.duration or lengthen the path")
    if m["planner"]["failed"]:
        lines.append(f"{m['planner']['failed']} plan(s) failed: {m['planner']['message']}")
    if m["collision"]:
        lines.append(f"collision: min obstacle clearance {m['min_obstacle_clearance']:.3g} m"
                     + (", left the workspace" if m["left_workspace"] else ""))
    if m["overdue_replans"]:
        lines.append(f"{m['overdue_replans']} overdue replan(s): kappa_1 did not bring the car "
                     "into T10 by its plan's end (the paper's Assumption 3 failed)")
    if (not m["converged"] and m["final_mode"] == "kappa_0" and not m["noise"]
            and not m["path_end_reached"]):
        rate = 1.0 / setup.dt if setup.dt else None
        lines.append(f"not converged: final distance {m['final_distance']:.3g} m > 1e-06 m"
                     + (f" (held kappa_0 at {rate:g} Hz leaves a residual where the curvature "
                        "varies: raise simulation.control_rate)" if rate else ""))
    return lines


def closed_loop_table(run) -> np.ndarray:
    """The rows of a closed-loop trajectory.csv, shape (N, len(CLOSED_LOOP_COLUMNS))."""
    sol, d = run.solution, run.diagnostics
    x = sol.x[:, :6]
    omega = run.setup.car.saturated_steer_rate(x[:, 3], d["u"][:, 1])
    return np.column_stack([sol.t, sol.j, d["q"], x, d["speed"], omega, d["distance"],
                            d["xi"], d["eta"], d["u"]])


def write_closed_loop_outputs(out, run, *, figures=True, animate: int = 0) -> None:
    """metrics.json, trajectory.csv, plans, scenario.yaml and figures, atomically;
    ``animate`` > 0 also writes animation.gif with that many frames."""
    from pathinvariant import __version__
    from pathinvariant.analysis.outputs import atomic_output_dir, write_csv, write_json

    scenario = run.setup.scenario
    metrics = dict(run.metrics)
    metrics["scenario"] = scenario.name
    metrics["version"] = __version__
    with atomic_output_dir(out) as staging:
        write_json(staging / "metrics.json", metrics)
        write_csv(staging / "trajectory.csv", CLOSED_LOOP_COLUMNS, closed_loop_table(run))
        for k, result in enumerate(run.plans):
            if result and result.plan is not None:
                plan = result.plan
                write_csv(staging / f"plan_{k}.csv", ("t", "j", "x1", "x2", "x3", "x4", "v",
                                                      "omega"),
                          np.column_stack([plan.t, plan.j, plan.states, plan.inputs]))
        (staging / "scenario.yaml").write_text(
            scenario.to_yaml(header=f"pathinvariant {__version__}: resolved scenario"),
            encoding="utf-8")
        if figures or animate:
            from pathinvariant.viz.closed_loop_plots import (
                animate_closed_loop,
                save_closed_loop_figures,
            )

            if figures:
                save_closed_loop_figures(run, staging)
            if animate:
                animate_closed_loop(run, staging / "animation.gif", max_frames=animate)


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
        period, servo = scenario.simulation.step, scenario.actuators.servo()
        controller = config.build(car, path, period, scenario.actuators.delay(period),
                                  servo)
    except (ScenarioError, PathError) as exc:
        print(f"pathinvariant run: error: {exc}", file=sys.stderr)
        return 2
    x0 = extended_start(scenario.initial_state_vector(), controller.nominal_speed)
    failed = [h for h in check_lemma1(controller, x0, tube) if not h.holds]
    if failed:
        for h in failed:
            print(f"pathinvariant run: the start does not meet Lemma 1's {h.name} "
                  f"hypothesis: {h.message}", file=sys.stderr)
        return 1
    sim = scenario.simulation
    duration = sim.duration
    progress, bar = _progress(duration) if args.progress else (None, None)
    try:
        run = run_local(controller, x0, duration, tube=tube, progress=progress, servo=servo,
                        **sim.simulate_options(scenario.actuators.delay(sim.step)))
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
