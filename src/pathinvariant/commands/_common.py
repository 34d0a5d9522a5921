"""What every command shares: the scenario argument with its overrides, the verbosity
flags, and one way of printing (messages to stdout, in order; errors to stderr)."""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_scenario_arguments", "add_verbosity", "add_figure_arguments", "frames_of",
           "show_progress", "scenario_from_args", "Console"]


def add_verbosity(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true",
                       help="print only errors (the exit code tells the verdict)")
    group.add_argument("-v", "--verbose", action="store_true",
                       help="print more: timings, every metric, every plan")


def add_figure_arguments(parser: argparse.ArgumentParser) -> None:
    """--animate, --frames and --progress (run and plot)."""
    parser.add_argument("--animate", action="store_true", help="also write animation.gif")
    parser.add_argument("--frames", type=int, default=150, metavar="N",
                        help="frames of the animation (default 150)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress on stderr (default: when stderr is a terminal)")


def frames_of(args, console) -> int | None:
    """The number of frames to animate (0: no animation), None after an error."""
    if args.frames < 1:
        console.error(f"--frames = {args.frames}: expected at least 1")
        return None
    return args.frames if args.animate else 0


def show_progress(args) -> bool:
    return sys.stderr.isatty() if args.progress is None else bool(args.progress)


def add_scenario_arguments(parser: argparse.ArgumentParser, *, folder: bool = False) -> None:
    what = "built-in name, YAML file" + (" or output folder of a run" if folder else "")
    parser.add_argument("scenario", metavar="SCENARIO", help=what)
    parser.add_argument("--set", dest="settings", action="append", default=[],
                        metavar="SECTION.KEY=VALUE",
                        help="override one field, validated like the file (repeatable), "
                             "e.g. --set simulation.control_rate=50")
    parser.add_argument("--start", metavar="X,Y,HEADING[,STEER]",
                        help="override initial_state [m, m, rad, rad]")
    parser.add_argument("--seed", type=int, metavar="N",
                        help="root seed of the planner and the measurement noise")


def scenario_from_args(args, *, duration: float | None = None):
    """The scenario of ``args.scenario`` with --set, --start, --seed (and ``duration``)
    applied; ScenarioError with one line per problem."""
    from pathinvariant.scenarios.overrides import (
        apply_overrides,
        as_scenario,
        parse_setting,
        parse_start,
    )

    scenario = as_scenario(args.scenario)
    settings = dict(parse_setting(text) for text in args.settings)
    start = parse_start(args.start) if args.start is not None else None
    return apply_overrides(scenario, settings=settings, start=start, seed=args.seed,
                           duration=duration)


class Console:
    """Prints for one command: ``say`` to stdout unless --quiet, ``detail`` only with
    --verbose, ``error`` and ``warn`` to stderr, each line prefixed with the command."""

    def __init__(self, command: str, args):
        self.command = command
        self.quiet = bool(getattr(args, "quiet", False))
        self.verbose = bool(getattr(args, "verbose", False))

    def say(self, line: str = "") -> None:
        if not self.quiet:
            print(line, flush=True)

    def detail(self, line: str) -> None:
        if self.verbose:
            print(line, flush=True)

    def warn(self, line: str) -> None:
        print(f"pathinvariant {self.command}: {line}", file=sys.stderr, flush=True)

    def error(self, line: str) -> None:
        print(f"pathinvariant {self.command}: error: {line}", file=sys.stderr, flush=True)

    def errors(self, lines) -> None:
        for line in lines:
            self.error(line)
