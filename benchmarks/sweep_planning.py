"""A sweep's planning (issue 13): the first plan of each start, timed, with a digest of
every plan so that two source trees can be shown to plan the same bits.

For each scene, N starts of ``pathinvariant sweep SCENE --samples N --seed S
--clearance C`` (the sweep's starts and per-sample seeds) are prepared as a sweep's
worker prepares them (:func:`pathinvariant.pipeline._prepare`: the scenario, the closed
loop and its first plan); with ``--pocket K`` also HyRRT on the pocket start of
``benchmarks/pocket.py`` for seeds 0 .. K-1. Prints per scene the mean, median and p90
CPU time of a start, the plans found, and, with ``--baseline-src DIR`` (repeatable; each
tree in a child process, interleaved over ``--rounds`` rounds, the best time of each
start kept), the ratios now / baseline and how many plans are the same bit for bit
(times, states, inputs, knots, status and the search's iterations).

    PYTHONPATH=src python benchmarks/sweep_planning.py [--scene paper-circle-center ...]
        [--samples 60] [--seed 5] [--clearance 0.05] [--pocket 30]
        [--baseline-src DIR ...] [--rounds 1]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from trees import tree_options, trees_of  # noqa: E402


def digest(result) -> str:
    """SHA-256 of what a planner call decided: status, reason, iterations, the plan."""
    h = hashlib.sha256(f"{result.status.value}|{result.reason.value}|"
                       f"{result.statistics.iterations}".encode())
    if result.plan is not None:
        for array in (result.plan.t, result.plan.states, result.plan.inputs,
                      result.plan.knots):
            h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()[:16]


def scene_rows(scene: str, samples: int, seed: int, clearance: float) -> list:
    """(CPU time [s], planned?, digest) of each start's preparation."""
    from pathinvariant.pipeline import PlanningError, _prepare
    from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve
    from pathinvariant.supervisor.closed_loop import Memory
    from pathinvariant.supervisor.switching import GLOBAL
    from pathinvariant.sweep.sampling import cross, sample_starts

    scenario = resolve(apply_overrides(as_scenario(scene, {}), settings={}))
    runs = [s.run_arguments() for s in cross(
        sample_starts(scenario, samples, seed=seed, clearance=clearance), seed=seed)]
    _prepare(scenario, **runs[0])  # warm up: imports, first-call costs
    rows = []
    for arguments in runs:
        clock = time.process_time()
        try:
            _, setup, _, _ = _prepare(scenario, **arguments)
            result = setup.system.plans.result_of(setup.z0) if int(
                setup.z0[Memory.MODE]) == GLOBAL else None
        except PlanningError as exc:
            result = exc.result
        cpu = time.process_time() - clock
        rows.append((cpu, bool(result) if result is not None else None,
                     digest(result) if result is not None else "kappa_0"))
    return rows


def pocket_rows(seeds: int) -> list:
    from pocket import START, pocket

    from pathinvariant.planning.planner import plan_motion

    car, unsafe, path, config = pocket()
    plan_motion(car, unsafe, path, START, config, seed=0)  # warm up
    rows = []
    for seed in range(seeds):
        clock = time.process_time()
        result = plan_motion(car, unsafe, path, START, config, seed=seed)
        rows.append((time.process_time() - clock, bool(result) and bool(
            result.validation.valid), digest(result)))
    return rows


def measure(args) -> dict:
    out = {scene: scene_rows(scene, args.samples, args.seed, args.clearance)
           for scene in args.scene}
    if args.pocket:
        out["pocket"] = pocket_rows(args.pocket)
    return out


def _child(src: str, args) -> dict:
    command = [sys.executable, __file__, "--json", "--samples", str(args.samples), "--seed",
               str(args.seed), "--clearance", str(args.clearance), "--pocket",
               str(args.pocket)]
    for scene in args.scene:
        command += ["--scene", scene]
    done = subprocess.run(command, env=dict(os.environ, PYTHONPATH=src), check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", action="append", default=[])
    parser.add_argument("--samples", type=int, default=60)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--clearance", type=float, default=0.05)
    parser.add_argument("--pocket", type=int, default=0, metavar="K")
    tree_options(parser, rounds=1)
    args = parser.parse_args()
    args.scene = args.scene or ["paper-circle-center"]
    if args.json:
        print(json.dumps(measure(args)))
        return
    trees = trees_of(args.baseline_src, "src")
    best: dict = {}
    for _ in range(args.rounds):
        for name, src in trees.items():
            for key, rows in _child(src, args).items():
                old = best.setdefault(name, {}).get(key)
                best[name][key] = rows if old is None else [
                    (min(a[0], b[0]), a[1], a[2]) for a, b in zip(old, rows, strict=True)]
    print(f"{args.samples} sweep starts per scene (seed {args.seed}, clearance >= "
          f"{args.clearance} m); CPU [s] per start, best of {args.rounds} round(s)")
    for key in best["now"]:
        for name in trees:
            rows = best[name][key]
            cpu = np.array([r[0] for r in rows])
            planned = [r[1] for r in rows if r[1] is not None]
            line = (f"{key:22s} {name:6s} mean {cpu.mean():.4f} median {np.median(cpu):.4f} "
                    f"p90 {np.percentile(cpu, 90):.4f} total {cpu.sum():7.2f}  plans "
                    f"{sum(planned)}/{len(planned)}")
            if name != "now":
                now = best["now"][key]
                same = sum(a[2] == b[2] for a, b in zip(now, rows, strict=True))
                ratio = sum(r[0] for r in now) / max(cpu.sum(), 1e-12)
                line += f"  now/{name} total {ratio:.2f}  same plans {same}/{len(rows)}"
            print(line)
    for name, src in trees.items():
        print(f"{name}: {src}")


if __name__ == "__main__":
    main()
