"""``pathinvariant falsify SCENARIO --budget N --out DIR``: search the starts closest to
breaking Theorem 1's claims.

Differential evolution (scipy) over the start (x, y, heading) and, with
``--vary-seed``, the root seed, minimizing the robustness (the smallest claim margin,
each scaled; negative = a claim failed), evaluated on Dask like ``sweep``; then the same
number of uniform starts for comparison (``--no-compare`` skips it). Writes
falsify.md, falsify.json, optimizer.parquet, uniform.parquet and counterexamples/*.yaml,
each replayed by ``pathinvariant run FILE --out DIR``.

Exit codes: 0 done (1 with ``--expect-none`` when a counterexample was found), 2 bad
arguments.
"""

from __future__ import annotations

import argparse
import sys

from pathinvariant.commands._common import Console, add_verbosity
from pathinvariant.commands.sweep import add_engine_arguments

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "falsify", help="search the starts closest to breaking a claim (differential "
                        "evolution on Dask), compared with uniform sampling",
        description=__doc__.split("\n\n")[1].replace("\n", " "))
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    parser.add_argument("--budget", type=int, required=True, metavar="N",
                        help="candidates the optimizer evaluates (the uniform comparison "
                             "runs as many as the optimizer ran)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--claim", dest="claims", action="append", metavar="NAME",
                        help="a claim whose margin enters the robustness (repeatable; "
                             "default all)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="seed of the optimizer and of the uniform starts (default 0)")
    parser.add_argument("--vary-seed", action="store_true",
                        help="also search over the runs' root seed (planner and noise)")
    parser.add_argument("--clearance", type=float, default=0.1, metavar="M",
                        help="smallest distance of a start to the unsafe set [m]")
    parser.add_argument("--no-compare", action="store_true",
                        help="skip the uniform sampling at the same budget")
    parser.add_argument("--set", dest="settings", action="append", default=[],
                        metavar="SECTION.KEY=VALUE", help="override a field for every run")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="override simulation.duration [s]")
    add_engine_arguments(parser)
    parser.add_argument("--expect-none", action="store_true",
                        help="exit 1 if a counterexample was found (for CI)")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.commands.sweep import sweep_scenario
    from pathinvariant.scenarios import ScenarioError
    from pathinvariant.sweep.engine import Engine
    from pathinvariant.sweep.falsify import falsify

    console = Console("falsify", args)
    try:
        scenario = sweep_scenario(args)
    except (ScenarioError, ValueError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2

    def progress(method, runs, best):
        if not console.quiet:
            print(f"\r\x1b[2K{method}: {runs} runs, best robustness {best:.4g}", end="",
                  file=sys.stderr, flush=True)

    try:
        with Engine(workers=args.workers, scheduler=args.scheduler) as engine:
            result = falsify(scenario, engine=engine, budget=args.budget, out=args.out,
                             claims=args.claims, seed=args.seed, vary_seed=args.vary_seed,
                             clearance=args.clearance, compare=not args.no_compare,
                             progress=progress)
    except ValueError as exc:
        console.error(str(exc))
        return 2
    finally:
        if not console.quiet:
            print("\r\x1b[2K", end="", file=sys.stderr, flush=True)
    for method, entry in result.summary["methods"].items():
        found = ", ".join(f"{k} at run {v}" for k, v in sorted(entry["first_found"].items(),
                                                              key=lambda kv: kv[1]))
        console.say(f"{method}: {entry['runs']} runs, {entry['failing_runs']} failing, best "
                    f"robustness {entry['best_robustness']:.4g}; classes: {found}")
    console.say(f"{len(result.counterexamples)} counterexample(s) -> {args.out}/"
                "counterexamples; summary: " + f"{args.out}/falsify.md")
    return 1 if args.expect_none and result.counterexamples else 0
