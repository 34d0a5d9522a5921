"""``pathinvariant report DIR``: the report of a sweep folder (also written at the end of
``pathinvariant sweep``): report.md and report.json (rates per claim and per class with
95 % Wilson intervals, replay commands, throughput), start_map.png and histograms.png.

Exit codes: 0 written, 2 not a sweep folder.
"""

from __future__ import annotations

import argparse

from pathinvariant.commands._common import Console, add_verbosity

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "report", help="summarize a sweep folder: rates, start map, replays",
        description="Write report.md, report.json, start_map.png and histograms.png of a "
                    "sweep folder.")
    parser.add_argument("folder", metavar="DIR", help="the --out folder of a sweep")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.sweep.report import write_report

    console = Console("report", args)
    try:
        summary = write_report(args.folder, figures=not args.no_figures)
    except ValueError as exc:
        console.error(str(exc))
        return 2
    held = summary["all_claims_held"]
    low, high = held["ci95"]
    console.say(f"{summary['scenario']}: {summary['rows']} of {summary['samples']} samples; "
                f"every claim held in {100 * held['rate']:.1f} % [{100 * low:.1f}, "
                f"{100 * high:.1f}] -> {args.folder}/report.md")
    for name, entry in summary["outcomes"].items():
        console.detail(f"  {name}: {entry['count']} ({100 * entry['rate']:.1f} %)")
    if not summary["finished"]:
        console.warn("the sweep is unfinished: run the same sweep command again to resume")
    return 0
