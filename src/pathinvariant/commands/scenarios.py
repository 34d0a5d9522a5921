"""``pathinvariant scenarios``: list the built-in scenarios, one line each."""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    from pathinvariant.commands._common import add_verbosity

    parser = subparsers.add_parser(
        "scenarios",
        help="list the built-in scenarios",
        description="List the built-in scenarios (name and description), one per line.",
    )
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    """Print ``name  description`` per built-in; exit 1 if one of them does not load."""
    from pathinvariant.scenarios import ScenarioError, builtin_names, load_scenario

    names = builtin_names()
    width = max((len(n) for n in names), default=0)
    status = 0
    for name in names:
        try:
            line = load_scenario(name).description
        except ScenarioError as exc:
            line = f"(invalid: {exc.problems[0]})"
            status = 1
        print(f"{name:<{width}}  {line}".rstrip())
    if not names:
        print("no built-in scenarios found", file=sys.stderr)
        status = 1
    return status
