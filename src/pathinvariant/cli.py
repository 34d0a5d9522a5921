"""Command-line interface: parse, load, call the library, write outputs.

Thin on purpose: every subcommand lives in :mod:`pathinvariant.commands`.
Errors in the user's input print one line (a traceback only with ``--debug``)
and give a non-zero exit code.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from pathinvariant import __version__

#: subcommand name -> module in pathinvariant.commands
COMMANDS = {
    "scenarios": "scenarios",
    "check": "check",
    "show": "show",
    "run": "run",
    "plan": "plan",
    "plot": "plot",
    "sweep": "sweep",
    "report": "report",
    "falsify": "falsify",
    "drive": "drive",
    "simcar": "simcar",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pathinvariant",
        description="Drive a car-like robot onto a path from anywhere and keep it there.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in COMMANDS.values():
        try:
            mod = importlib.import_module(f"pathinvariant.commands.{module}")
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name != f"pathinvariant.commands.{module}":
                raise
            continue
        sub_parser = mod.add_parser(sub)
        sub_parser.set_defaults(execute=mod.execute)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pathinvariant`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.execute(args) or 0)
    except (ValueError, TypeError, OSError) as exc:
        if args.debug:
            raise
        # a ScenarioError carries one line per problem; give each line the prefix
        for line in getattr(exc, "problems", None) or str(exc).splitlines() or [repr(exc)]:
            print(f"pathinvariant {args.command}: error: {line}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
