"""``pathinvariant plot DIR [--animate]``: redraw the figures of a run's output folder.

Reads scenario.yaml, trajectory.csv, plan_K.csv and metrics.json of DIR (as written by
``pathinvariant run``) and writes its figures again, and with ``--animate`` the GIF,
without simulating. Exit 0, or 2 for a folder that is not a run's output.
"""

from __future__ import annotations

import argparse
import time

from pathinvariant.commands._common import (
    Console,
    add_figure_arguments,
    add_verbosity,
    frames_of,
    show_progress,
)

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "plot", help="redraw the figures of a run's output folder",
        description="Redraw scene.png, states.png (and local_*.png) of an output folder "
                    "written by `pathinvariant run`, and with --animate animation.gif.")
    parser.add_argument("folder", metavar="DIR", help="output folder of a run")
    add_figure_arguments(parser)
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.commands.run import _Steps
    from pathinvariant.pipeline import load_run
    from pathinvariant.results import FIGURE_ROWS, redraw_figures
    from pathinvariant.scenarios import ScenarioError

    console = Console("plot", args)
    clock = time.perf_counter()
    frames = frames_of(args, console)
    if frames is None:
        return 2
    try:
        run = load_run(args.folder, max_rows=FIGURE_ROWS)  # a long run: decimated
    except (ScenarioError, ValueError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    steps = _Steps("figures") if show_progress(args) else None
    names = redraw_figures(args.folder, run, animate=frames,
                           progress=steps.update if steps else None)
    if steps is not None:
        steps.close()
    console.say(f"{len(names)} file(s) redrawn in {time.perf_counter() - clock:.2f} s -> "
                f"{args.folder}: {', '.join(names)}")
    return 0
