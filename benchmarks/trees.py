"""A benchmark script's figures on several source trees, interleaved: each tree's run is a
child process (``script --json`` with that tree on PYTHONPATH, printing a JSON dict of
figures on its last line), the trees take turns for ``rounds`` rounds, and the least value
of each figure is kept (the figures are costs)."""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys


def tree_options(parser, rounds: int) -> None:
    """The options every tree-interleaving benchmark takes: ``--baseline-src DIR``
    (repeatable), ``--rounds`` (default ``rounds``) and the child's hidden ``--json``."""
    parser.add_argument("--baseline-src", action="append", default=[], metavar="DIR",
                        help="another source tree to measure alongside (repeatable)")
    parser.add_argument("--rounds", type=int, default=rounds,
                        help="interleaved rounds per tree (best figure kept)")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)


def trees_of(baseline_srcs, default: str) -> dict:
    """{"now": this tree (PYTHONPATH, else ``default``), "base1": ..., ...}."""
    trees = {"now": os.environ.get("PYTHONPATH", default)}
    trees.update((f"base{i + 1}", src) for i, src in enumerate(baseline_srcs))
    return trees


def interleaved(script: str, trees: dict, rounds: int) -> dict:
    """{tree name: {figure: least value over the rounds}}."""
    results: dict = {name: {} for name in trees}
    for _ in range(rounds):
        for name, src in trees.items():
            env = dict(os.environ, PYTHONPATH=src)
            done = subprocess.run([sys.executable, script, "--json"], env=env, check=True,
                                  capture_output=True, text=True)
            for key, value in json.loads(done.stdout.splitlines()[-1]).items():
                results[name][key] = min(value, results[name].get(key, math.inf))
    return results


def print_comparison(results: dict, trees: dict, width: int = 44, digits: int = 2,
                     mark=None) -> None:
    """The figures of every tree side by side, with the ratio now / base per base tree
    (NaN where a tree lacks a figure), then the trees' sources. ``mark(key, value)``: an
    optional note appended to the row (e.g. a target met or missed)."""
    keys = list(dict.fromkeys(k for figures in results.values() for k in figures))
    bases = [name for name in trees if name != "now"]
    cell = width // 5 + 1
    print(f"{'figure':<{width}s} {'now':>{cell}s}"
          + "".join(f" {b:>{cell}s} {'now/' + b:>{cell}s}" for b in bases))
    for key in keys:
        now = results["now"].get(key, math.nan)
        row = f"{key:<{width}s} {now:{cell}.{digits}f}"
        for b in bases:
            base = results[b].get(key, math.nan)
            row += f" {base:{cell}.{digits}f} {now / base:{cell}.3f}"
        note = mark(key, now) if mark else ""
        print(row + (f"  {note}" if note else ""))
    for name, src in trees.items():
        print(f"{name}: {src}")
