"""Motion planner benchmark: HyRRT (ours) and OMPL's oc.RRT on the paper's scenarios.

For paper-sinusoid (X_f: 0.05 m, 0.2 rad) and both circle scenarios (0.05 m, 0.3 rad),
N seeds each (default 30), every planner call timed end to end (building X_f and the
planning problem, search, independent validation). Prints, per scenario and planner:
successes within 1 s and 5 s, median and 90th-percentile planning time, median plan
length before and after the shortcut pass (planning/shortcut.py) with the pass's median
share of the planning time, how many plans passed the independent validation, and the
ratio of median times OMPL / HyRRT.

    PYTHONPATH=src python benchmarks/planner.py [--seeds 30] [--no-ompl]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pathinvariant.planning.ompl_backend import ompl_available
from pathinvariant.planning.planner import plan_motion
from pathinvariant.scenarios import load_scenario

CASES = (("paper-sinusoid", 0.2), ("paper-circle-center", 0.3), ("paper-circle-outside", 0.3))


def run(name: str, heading: float, algorithm: str, seeds: int) -> dict:
    scenario = load_scenario(name)
    config = scenario.planner.model_copy(update={
        "target_distance": 0.05, "target_heading": heading, "time_limit": 5.0}).options(
        scenario.local_controller.nominal_speed)
    car, unsafe, path = scenario.build_car(), scenario.build_unsafe_set(), scenario.build_path()
    start = scenario.initial_state_vector()
    times, lengths, ok, valid, invalid_rejected = [], [], [], 0, 0
    before, shares = [], []
    for seed in range(seeds):
        clock = time.perf_counter()
        result = plan_motion(car, unsafe, path, start, config, seed=seed, algorithm=algorithm)
        elapsed = time.perf_counter() - clock
        times.append(elapsed)
        ok.append(bool(result))
        if result:
            lengths.append(result.plan.position_length())
            valid += bool(result.validation.valid)
            if result.postprocess is not None:
                before.append(result.postprocess.length_before)
                shares.append(result.postprocess.time_s / elapsed)
        elif result.reason.name == "INVALID_PLAN":
            invalid_rejected += 1
    times = np.array(times)
    ok = np.array(ok)
    return {
        "within_1s": int(np.sum(ok & (times <= 1.0))),
        "within_5s": int(np.sum(ok & (times <= 5.0))),
        "median_s": float(np.median(times)),
        "p90_s": float(np.percentile(times, 90)),
        "length_m": float(np.median(lengths)) if lengths else float("nan"),
        "before_m": float(np.median(before)) if before else float("nan"),
        "share": float(np.median(shares)) if shares else float("nan"),
        "valid": valid,
        "rejected": invalid_rejected,
        "seeds": seeds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--no-ompl", action="store_true")
    args = parser.parse_args()
    with_ompl = ompl_available() and not args.no_ompl
    # warm up imports and caches outside the timings
    plan_motion(*(lambda s: (s.build_car(), s.build_unsafe_set(), s.build_path(),
                             s.initial_state_vector()))(load_scenario("paper-circle-center")),
                seed=0)
    header = (f"{'scenario':22s} {'planner':8s} {'<=1s':>5s} {'<=5s':>5s} {'median':>8s} "
              f"{'p90':>8s} {'before':>7s} {'length':>7s} {'pass':>5s} {'valid':>6s} "
              f"{'rejected':>8s}")
    print(header)
    print("-" * len(header))
    for name, heading in CASES:
        rows = {"hyrrt": run(name, heading, "hyrrt", args.seeds)}
        if with_ompl:
            rows["oc.RRT"] = run(name, heading, "ompl-rrt", args.seeds)
        for label, r in rows.items():
            print(f"{name:22s} {label:8s} {r['within_1s']:>2d}/{r['seeds']:<2d} "
                  f"{r['within_5s']:>2d}/{r['seeds']:<2d} {r['median_s']:8.3f} {r['p90_s']:8.3f} "
                  f"{r['before_m']:7.2f} {r['length_m']:7.2f} {r['share']:5.0%} "
                  f"{r['valid']:>3d}/{r['seeds']:<2d} {r['rejected']:>8d}")
        if with_ompl:
            ratio = rows["oc.RRT"]["median_s"] / rows["hyrrt"]["median_s"]
            print(f"{'':22s} median time OMPL oc.RRT / HyRRT = {ratio:.1f}x")
    print("times [s] per planner call (X_f, problem, search, shortcut pass, validation); "
          "before / length [m]: median plan length before / after the shortcut pass; pass: "
          "its median share of the call's time; 'rejected': OMPL plans that failed the "
          "independent validation")


if __name__ == "__main__":
    main()
