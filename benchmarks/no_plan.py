"""How often the first plan fails on random starts (issue 9, class A), per world.

N starts uniform over the free workspace (``pathinvariant.sweep.sampling.sample_starts``,
the sweep's starts: ``--clearance`` from obstacles and edges, any heading, steer 0),
each planned once with the scenario's ``planner`` section and the sweep's per-sample
seed. Prints per world the plans found, the failures by reason, and the median and
90th-percentile CPU time of a planner call. Starts that the planner refuses at once
(within planner.clearance_margin) are counted apart.

With ``--baseline-src DIR`` (repeatable) the same starts are planned on other source
trees too (e.g. main: ``git worktree add /tmp/base main``, ``--baseline-src
/tmp/base/src``), one child process per tree, and the rows are printed side by side.

    PYTHONPATH=src python benchmarks/no_plan.py [--world paper-circle-center ...]
                                                [--n 100] [--seed 9] [--clearance 0.15]
                                                [--baseline-src DIR ...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections import Counter

import numpy as np

from pathinvariant.planning.planner import plan_scenario
from pathinvariant.scenarios import load_scenario
from pathinvariant.sweep.sampling import sample_seed, sample_starts


def plan_starts(world: str, n: int, seed: int, clearance: float) -> dict:
    scenario = load_scenario(world)
    starts = sample_starts(scenario, n, seed=seed, clearance=clearance)
    plan_scenario(scenario, seed=0)  # warm up imports
    reasons: Counter = Counter()
    cpu, failed = [], []
    for i, start in enumerate(starts):
        clock = time.process_time()
        result = plan_scenario(scenario, seed=sample_seed(seed, i), start=start)
        if result.reason.name != "START_UNSAFE":
            cpu.append(time.process_time() - clock)
        if result:
            reasons["plan"] += 1
        else:
            reasons[result.reason.value] += 1
            if result.reason.name != "START_UNSAFE":
                failed.append([round(float(s), 4) for s in start[:3]])
    return {"reasons": dict(reasons), "cpu_median": float(np.median(cpu)),
            "cpu_p90": float(np.percentile(cpu, 90)), "failed": failed, "n": len(starts)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", action="append", default=[])
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--seed", type=int, default=9)
    parser.add_argument("--clearance", type=float, default=0.15)
    parser.add_argument("--baseline-src", action="append", default=[], metavar="DIR")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    worlds = args.world or ["paper-circle-center"]
    if args.json:
        print(json.dumps({w: plan_starts(w, args.n, args.seed, args.clearance)
                          for w in worlds}))
        return
    trees = {"now": os.environ.get("PYTHONPATH", "src")}
    trees.update((f"base{i + 1}", src) for i, src in enumerate(args.baseline_src))
    rows = {}
    for name, src in trees.items():
        command = [sys.executable, __file__, "--json", "--n", str(args.n), "--seed",
                   str(args.seed), "--clearance", str(args.clearance)]
        for w in worlds:
            command += ["--world", w]
        done = subprocess.run(command, env=dict(os.environ, PYTHONPATH=src), check=True,
                              capture_output=True, text=True)
        rows[name] = json.loads(done.stdout.splitlines()[-1])
    print(f"{args.n} starts per world (seed {args.seed}, clearance >= {args.clearance} m, "
          "steer 0), one planner call each; CPU time [s] of the calls not refused at once")
    for w in worlds:
        for name, r in rows.items():
            r = r[w]
            refused = r["reasons"].get("start in unsafe set X_u", 0)
            planned = r["n"] - refused
            fails = {k: v for k, v in r["reasons"].items()
                     if k not in ("plan", "start in unsafe set X_u")}
            print(f"{w:22s} {name:6s} plans {r['reasons'].get('plan', 0):>4d}/{planned:<4d} "
                  f"(refused at once: {refused})  cpu median {r['cpu_median']:.3f} "
                  f"p90 {r['cpu_p90']:.3f}  failures: {fails or 'none'}")
            for start in r["failed"]:
                print(f"{'':29s} no plan from {tuple(start)}")
    for name, src in trees.items():
        print(f"{name}: {src}")


if __name__ == "__main__":
    main()
