"""``pathinvariant run SCENARIO --out DIR``: Algorithm 1 from the scenario's start.

One closed loop for every start (a start that meets Lemma 1 begins in kappa_0 and,
by Theorem 1, never jumps). SCENARIO is a built-in name, a YAML file or the output
folder of an earlier run (its scenario.yaml is run again). DIR receives, atomically:
``metrics.json``, ``trajectory.csv``, ``plan_K.csv``, ``scenario.yaml`` (resolved: it
repeats the run), the figures (``scene.png``, ``states.png``, and ``local_*.png`` when
kappa_0 ran) and with ``--animate`` ``animation.gif``. An existing non-empty DIR is
replaced only with ``--force``. A first plan that fails writes ``planner.json``,
``plan.png`` and ``scenario.yaml`` instead. The trajectory is streamed to DIR while the
simulation goes (``simulation.stream: auto``), so a long run's memory stays a few MB; an
interrupted run (Ctrl-C, an error) leaves DIR as it was.

Exit codes: 0 success, 1 the run failed (one line each says why), 2 a bad scenario,
override or output folder, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import sys
import time

from pathinvariant.commands._common import (
    Console,
    add_figure_arguments,
    add_scenario_arguments,
    add_verbosity,
    frames_of,
    scenario_from_args,
    show_progress,
)

__all__ = ["add_parser", "execute", "why_not"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "run",
        help="simulate a scenario and write metrics, trajectory and figures",
        description="Simulate Algorithm 1 on a scenario (built-in name, YAML file or the "
                    "output folder of a run) and write metrics.json, trajectory.csv, "
                    "scenario.yaml and figures to --out.",
    )
    add_scenario_arguments(parser, folder=True)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--force", action="store_true",
                        help="replace DIR if it exists and is not empty")
    parser.add_argument("--duration", metavar="S",
                        help="override simulation.duration [s]")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_figure_arguments(parser)
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.pipeline import PlanningError, run
    from pathinvariant.results import (
        OutputExistsError,
        check_output_folder,
        plan_folder_written,
        write_plan_folder,
    )
    from pathinvariant.scenarios import ScenarioError

    console = Console("run", args)
    clock = time.perf_counter()
    frames = frames_of(args, console)
    if frames is None:
        return 2
    try:
        check_output_folder(args.out, force=args.force)
        scenario = scenario_from_args(args, duration=args.duration)
    except (ScenarioError, OutputExistsError, OSError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    progress = show_progress(args)
    bar = _Progress(scenario.simulation.duration) if progress else None
    figure_bar = _Steps("figures") if progress else None

    def figure_step(item: str) -> None:
        if bar is not None:
            bar.close()  # the simulation is over
        figure_bar.update(item)

    try:
        result = run(scenario, progress=bar.update if bar else None, out=args.out,
                     force=args.force, figures=not args.no_figures, animate=frames,
                     figure_progress=figure_step if figure_bar else None)
    except ScenarioError as exc:
        console.errors(exc.problems)
        return 2
    except PlanningError as exc:
        console.error(f"no first plan: {exc.result.message}")
        write_plan_folder(args.out, exc.result, exc.setup.scenario,
                          figure=not args.no_figures, force=args.force)
        console.say(plan_folder_written(args.out, figure=not args.no_figures))
        return 1
    except KeyboardInterrupt:
        console.error(f"interrupted: {args.out} left as it was (nothing half-written)")
        return 130
    finally:
        if bar is not None:
            bar.close()
        if figure_bar is not None:
            figure_bar.close()
    m = result.metrics
    total = time.perf_counter() - clock
    console.say(summary_line(scenario.name or args.scenario, m, result.timings, total,
                             args.out))
    for name, (unit, _) in type(m).describe().items():
        console.detail(f"  {name} = {getattr(m, name)!r} [{unit}]")
    for line in why_not(m, result.setup):
        console.warn(line)
    return 0 if result.success else 1


def summary_line(name, m, timings, total: float, out) -> str:
    """One line: the verdict, the jumps, capture and settling, clearance and times."""
    def when(value):
        return "never" if value is None else f"{value:.2f} s"

    switches = f"{m.mode_switches} switch" + ("" if m.mode_switches == 1 else "es")
    verdict = "converged" if m.converged else ("on the path (noise)" if m.success
                                               else "NOT converged")
    return (f"{name}: {verdict}, {switches} ({m.jumps} jump{'' if m.jumps == 1 else 's'}), "
            f"capture {when(m.capture_time)}, settled {when(m.settle_time)}, final distance "
            f"{m.final_distance:.3g} m, "
            + (f"final window {_sampled(m.max_distance_at_samples)} at / "
               f"{_sampled(m.max_distance_between_samples)} between samples "
               f"({1.0 / m.control_period:g} Hz), " if m.control_period else "")
            + (f"min clearance {m.min_obstacle_clearance:.3g} m; "
               if m.min_obstacle_clearance != float("inf") else "no obstacles; ") +
            f"simulation {timings.simulate:.2f} s, total {total:.2f} s -> {out}")


def _sampled(value) -> str:
    return "-" if value is None else f"{value:.2g} m"


def why_not(m, setup) -> list[str]:
    """One line per reason a run did not end on the path, each with a remedy."""
    lines = []
    if m.path_end_reached:
        lines.append("the car reached the end of the (open) path: shorten "
                     "simulation.duration or lengthen the path")
    if m.failed_plans:
        lines.append(f"{m.failed_plans} plan(s) failed: {m.planner_message}")
    if m.collision:
        lines.append(f"collision: min obstacle clearance {m.min_obstacle_clearance:.3g} m"
                     + (", left the workspace" if m.left_workspace else ""))
    if m.overdue_replans:
        lines.append(f"{m.overdue_replans} overdue replan(s): kappa_1 did not bring the car "
                     "into T10 by its plan's end (the paper's Assumption 3 failed)")
    if m.termination_cause != "t_end":
        lines.append(f"the simulation stopped early ({m.termination_cause}): {m.message}")
    if not m.converged and not m.noise and m.final_mode == "kappa_0" and not m.path_end_reached:
        lines.append(_not_converged(m, setup))
    if not m.converged and m.final_mode == "kappa_1" and not m.failed_plans:
        lines.append("the run ended in kappa_1: the car did not reach the path in time "
                     "(raise simulation.duration)")
    return lines


def _not_converged(m, setup) -> str:
    """Why a run that ended in kappa_0 was not judged converged, and what helps: a
    distance that came below the tolerance and rose above it again is the residual of
    the held (sampled-data) kappa_0; one that came down only late needs a longer run."""
    head = (f"not converged: the distance exceeded {m.capture_tolerance:g} m in the final "
            f"window from t = {m.final_window_start:.3g} s (largest "
            f"{m.max_distance_final_window:.3g} m)")
    sim = setup.scenario.simulation
    if (sim.integrator == "fixed" and m.returns_above_tolerance
            and setup.scenario.local_controller.sampled == "emulation"):
        return (head + f": it rose above the tolerance {m.returns_above_tolerance} time(s) "
                f"after reaching it; the continuous kappa_0 emulated over {sim.step * 1e3:g} "
                "ms holds leaves a residual where the curvature varies; the design for the "
                "hold: --set local_controller.sampled=prediction")
    if sim.integrator == "fixed" and m.returns_above_tolerance:
        lift = "simulation.integrator=adaptive" + (
            " --set simulation.dt=null" if sim.dt is not None else "") + (
            " --set simulation.control_rate=null" if sim.control_rate is not None else "")
        return (head + f": it rose above the tolerance {m.returns_above_tolerance} time(s) "
                f"after reaching it; kappa_0 held over {sim.step * 1e3:g} ms steps leaves a "
                f"residual where the curvature varies; continuous control: --set {lift}")
    return head + ": the car came onto the path late; raise simulation.duration"


class _Progress:
    """A tqdm bar over simulated time."""

    def __init__(self, duration: float):
        from tqdm import tqdm

        self.duration = float(duration)
        self.bar = tqdm(total=self.duration, unit="s", file=sys.stderr, desc="simulating",
                        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s "
                                   "[{elapsed}<{remaining}]")

    def update(self, t) -> None:
        self.bar.n = min(float(t), self.duration)
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


class _Steps:
    """Progress of figure and frame writing, one status line on stderr."""

    def __init__(self, what: str):
        self.what = what
        self.shown = False

    def update(self, item: str) -> None:
        print(f"\r\x1b[2Kwriting {item}", end="", file=sys.stderr, flush=True)
        self.shown = True

    def close(self) -> None:
        if self.shown:
            print("\r\x1b[2K", end="", file=sys.stderr, flush=True)
            self.shown = False
