"""HyRRT on the pocket start (issue 13): a start in a U of walls that needs a U-turn.

Walls (x, y, width, height) = (6, 2.5, 0.3, 3), (3, 5.5, 3.3, 0.3), (3, 2.2, 3.3, 0.3);
start (5, 4) heading 0, steer 0; the paper-sinusoid path, workspace and planner
section. N seeds (default 30) for HyRRT and, when the ``ompl`` package imports, for
OMPL's oc.RRT through our backend (the same problem, X_f and validation). Every call is
timed end to end (X_f, problem, search, validation). Prints median / p90 time, median
plan length, the number of valid plans and the ratio of median times OMPL / HyRRT.

With ``--baseline-src DIR`` (repeatable) HyRRT also runs on other source trees (e.g.
main: ``git worktree add /tmp/base main`` and ``--baseline-src /tmp/base/src``), each
tree in a child process, the trees interleaved over ``--rounds`` rounds (median of
each seed's best time), and the table gains the ratios now / baseline.

    PYTHONPATH=src python benchmarks/pocket.py [--seeds 30] [--no-ompl]
                                               [--baseline-src DIR ...] [--rounds 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time

import numpy as np

from pathinvariant.planning.obstacles import Box, UnsafeSet
from pathinvariant.planning.ompl_backend import ompl_available
from pathinvariant.planning.planner import plan_motion
from pathinvariant.scenarios import load_scenario

WALLS = ((6.0, 2.5, 0.3, 3.0), (3.0, 5.5, 3.3, 0.3), (3.0, 2.2, 3.3, 0.3))
START = (5.0, 4.0, 0.0, 0.0)


def pocket():
    scenario = load_scenario("paper-sinusoid")
    unsafe = UnsafeSet(tuple(Box(*w) for w in WALLS), scenario.build_workspace())
    return scenario.build_car(), unsafe, scenario.build_path(), scenario.planner.options(
        scenario.local_controller.nominal_speed)


def per_seed(algorithm: str, seeds: int) -> dict:
    """Wall and CPU time [s], plan length [m] (NaN without a plan), validity and
    iterations of each seed."""
    car, unsafe, path, config = pocket()
    if algorithm != "hyrrt":
        config = dataclasses.replace(config, time_limit=5.0)
    out = {"wall": [], "cpu": [], "length": [], "valid": [], "iterations": []}
    for seed in range(seeds):
        clock, cpu_clock = time.perf_counter(), time.process_time()
        result = plan_motion(car, unsafe, path, START, config, seed=seed, algorithm=algorithm)
        out["wall"].append(time.perf_counter() - clock)
        out["cpu"].append(time.process_time() - cpu_clock)
        out["length"].append(result.plan.position_length() if result else float("nan"))
        out["valid"].append(bool(result) and bool(result.validation.valid))
        out["iterations"].append(result.statistics.iterations)
    return out


def summary(r: dict) -> dict:
    lengths = np.array(r["length"], dtype=float)
    lengths = lengths[np.isfinite(lengths)]
    return {"median": float(np.median(r["wall"])), "cpu": float(np.median(r["cpu"])),
            "p90": float(np.percentile(r["wall"], 90)), "best": float(np.min(r["wall"])),
            "iterations": float(np.median(r["iterations"])),
            "length": float(np.median(lengths)) if lengths.size else float("nan"),
            "max_length": float(np.max(lengths)) if lengths.size else float("nan"),
            "valid": int(np.sum(r["valid"])), "seeds": len(r["wall"])}


def _child(src: str, seeds: int) -> dict:
    env = dict(os.environ, PYTHONPATH=src)
    done = subprocess.run([sys.executable, __file__, "--json", "--seeds", str(seeds)],
                          env=env, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.splitlines()[-1])


def _best_of(runs: list) -> dict:
    """Per seed the best wall and CPU time over the rounds (the plans are the same)."""
    out = dict(runs[0])
    for key in ("wall", "cpu"):
        out[key] = np.min([r[key] for r in runs], axis=0).tolist()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--no-ompl", action="store_true")
    parser.add_argument("--baseline-src", action="append", default=[], metavar="DIR",
                        help="another source tree to run HyRRT on alongside (repeatable)")
    parser.add_argument("--rounds", type=int, default=2,
                        help="interleaved rounds per tree with --baseline-src")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    car, unsafe, path, config = pocket()
    plan_motion(car, unsafe, path, START, config, seed=0)  # warm up imports
    if args.json:  # a child run: HyRRT on this tree
        print(json.dumps(per_seed("hyrrt", args.seeds)))
        return
    rows = {}
    if args.baseline_src:
        trees = {"hyrrt": os.environ.get("PYTHONPATH", "src")}
        trees.update((f"base{i + 1}", src) for i, src in enumerate(args.baseline_src))
        runs: dict = {name: [] for name in trees}
        for _ in range(args.rounds):
            for name, src in trees.items():
                runs[name].append(_child(src, args.seeds))
        rows = {name: summary(_best_of(r)) for name, r in runs.items()}
    else:
        rows["hyrrt"] = summary(per_seed("hyrrt", args.seeds))
    if ompl_available() and not args.no_ompl:
        rows["oc.RRT"] = summary(per_seed("ompl-rrt", args.seeds))
    print(f"{'planner':8s} {'median':>8s} {'cpu med':>8s} {'p90':>8s} {'best':>7s} {'iters':>7s} "
          f"{'length':>7s} {'max len':>7s} {'valid':>6s}")
    for label, r in rows.items():
        print(f"{label:8s} {r['median']:8.3f} {r['cpu']:8.3f} {r['p90']:8.3f} {r['best']:7.3f} "
              f"{r['iterations']:7.0f} {r['length']:7.2f} {r['max_length']:7.2f} "
              f"{r['valid']:>3d}/{r['seeds']:<2d}")
    now = rows["hyrrt"]
    for label, r in rows.items():
        if label != "hyrrt":
            print(f"median time {label} / HyRRT = {r['median'] / now['median']:.2f}x "
                  f"(CPU time: {r['cpu'] / now['cpu']:.2f}x)")
    for i, src in enumerate(args.baseline_src):
        print(f"base{i + 1}: {src} (best of {args.rounds} interleaved rounds per seed)")
    print("times [s] per planner call (X_f, problem, search, validation), wall clock and "
          "process CPU time (steadier on a shared machine); length [m]")


if __name__ == "__main__":
    main()
