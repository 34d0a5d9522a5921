"""HyRRT on the pocket start (issue 13): a start in a U of walls that needs a U-turn.

Walls (x, y, width, height) = (6, 2.5, 0.3, 3), (3, 5.5, 3.3, 0.3), (3, 2.2, 3.3, 0.3);
start (5, 4) heading 0, steer 0; the paper-sinusoid path, workspace and planner
section. N seeds (default 30) for HyRRT and, when the ``ompl`` package imports, for
OMPL's oc.RRT through our backend (the same problem, X_f and validation). Every call is
timed end to end (X_f, problem, search, validation). Prints median / p90 time, median
plan length, the number of valid plans and the ratio of median times OMPL / HyRRT.

    PYTHONPATH=src python benchmarks/pocket.py [--seeds 30] [--no-ompl]
"""

from __future__ import annotations

import argparse
import dataclasses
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


def run(algorithm: str, seeds: int) -> dict:
    car, unsafe, path, config = pocket()
    if algorithm != "hyrrt":
        config = dataclasses.replace(config, time_limit=5.0)
    times, cpu, lengths, valid, iterations = [], [], [], 0, []
    for seed in range(seeds):
        clock, cpu_clock = time.perf_counter(), time.process_time()
        result = plan_motion(car, unsafe, path, START, config, seed=seed, algorithm=algorithm)
        times.append(time.perf_counter() - clock)
        cpu.append(time.process_time() - cpu_clock)
        if result:
            lengths.append(result.plan.position_length())
            valid += bool(result.validation.valid)
        iterations.append(result.statistics.iterations)
    return {"median": float(np.median(times)), "cpu": float(np.median(cpu)),
            "p90": float(np.percentile(times, 90)),
            "best": float(np.min(times)),
            "length": float(np.median(lengths)) if lengths else float("nan"),
            "max_length": float(np.max(lengths)) if lengths else float("nan"),
            "valid": valid, "seeds": seeds, "iterations": float(np.median(iterations))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--no-ompl", action="store_true")
    args = parser.parse_args()
    car, unsafe, path, config = pocket()
    plan_motion(car, unsafe, path, START, config, seed=0)  # warm up imports
    rows = {"hyrrt": run("hyrrt", args.seeds)}
    if ompl_available() and not args.no_ompl:
        rows["oc.RRT"] = run("ompl-rrt", args.seeds)
    print(f"{'planner':8s} {'median':>8s} {'cpu med':>8s} {'p90':>8s} {'best':>7s} {'iters':>7s} "
          f"{'length':>7s} {'max len':>7s} {'valid':>6s}")
    for label, r in rows.items():
        print(f"{label:8s} {r['median']:8.3f} {r['cpu']:8.3f} {r['p90']:8.3f} {r['best']:7.3f} "
              f"{r['iterations']:7.0f} {r['length']:7.2f} {r['max_length']:7.2f} "
              f"{r['valid']:>3d}/{r['seeds']:<2d}")
    if "oc.RRT" in rows:
        ratio = rows["oc.RRT"]["median"] / rows["hyrrt"]["median"]
        cpu_ratio = rows["oc.RRT"]["cpu"] / rows["hyrrt"]["cpu"]
        print(f"median time OMPL oc.RRT / HyRRT = {ratio:.2f}x (CPU time: {cpu_ratio:.2f}x)")
    print("times [s] per planner call (X_f, problem, search, validation), wall clock and "
          "process CPU time (steadier on a shared machine); length [m]")


if __name__ == "__main__":
    main()
