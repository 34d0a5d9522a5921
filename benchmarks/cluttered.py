"""Cluttered worlds (issue 15): planner and check cost against the number of obstacles.

The paper-sinusoid world (path, workspace, start (1, 5) heading 0, planner section) with
n random boxes (sides 0.1-0.4 m) kept at least 0.9 m from a guaranteed corridor: the
path and the segment from the start to the path point at y1 = 2.5. For each n, S seeds:
the median plan time (plan_motion on the world's unsafe set, built once as a run does:
X_f, problem with its clearance grid, search, validation); the median cost of one search
iteration (search loop time without validation / iterations: the iteration count varies
with the world, the cost per iteration is what the index bounds); every plan checked
twice, by the planner's own validation and by an independent oracle (its 2 mm re-
simulation against every box by brute force); the time to load the world from YAML and
to run ``check`` (assess_scenario). The 3-box world is the baseline: ratios are to it,
measured in the same process.

    PYTHONPATH=src python benchmarks/cluttered.py [--seeds 7] [--sizes 3 30 100 300 1000]
        [--world-seed 0] [--max-iterations N]

``--world-seed`` draws another clutter (the boxes), ``--max-iterations`` caps the
planner's budget (the scenario's is 20,000). All times are process CPU times (steadier than the wall
clock on a shared machine). The search time is timed from outside, as the CPU time in
``hyrrt`` less the time in the problem's ``validate``, so the script measures the same
quantities on older trees of the package (the issue's baseline c5af49e).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import shapely

from pathinvariant.planning.planner import plan_motion, plan_scenario
from pathinvariant.planning.validation import resimulate_car_plan
from pathinvariant.scenarios import Scenario, assess_scenario, load_scenario


def cluttered_world(n: int, seed: int = 0, clearance: float = 0.9) -> Scenario:
    """paper-sinusoid with n random boxes at least ``clearance`` from the corridor."""
    base = load_scenario("paper-sinusoid").resolved_dict()
    path = load_scenario("paper-sinusoid").build_path()
    lam = np.linspace(0, 25, 2000)
    corridor = shapely.union_all(
        [
            shapely.LineString(path.point(lam)),
            shapely.LineString([(1.0, 5.0), (2.5, float(np.sin(2.5)))]),
        ]
    )
    rng = np.random.default_rng(seed)
    boxes = []
    while len(boxes) < n:
        w, h = rng.uniform(0.1, 0.4, 2)
        x, y = rng.uniform(-1.0, 26.0 - w), rng.uniform(-3.0, 6.0 - h)
        if shapely.distance(corridor, shapely.box(x, y, x + w, y + h)) >= clearance:
            boxes.append(
                {"type": "box", "x": float(x), "y": float(y), "width": float(w), "height": float(h)}
            )
    return Scenario.from_dict({**base, "name": f"cluttered-{n}", "obstacles": boxes})


def independent_check(scenario, plan) -> bool:
    """The plan's 2 mm re-simulation outside every box (brute force) and the workspace."""
    _, states, _ = resimulate_car_plan(plan, scenario.build_car())
    p = states[:, :2]
    for chunk in np.array_split(p, max(len(p) // 2000, 1)):
        for b in scenario.obstacles:
            inside = (
                (chunk[:, 0] >= b.x)
                & (chunk[:, 0] <= b.x + b.width)
                & (chunk[:, 1] >= b.y)
                & (chunk[:, 1] <= b.y + b.height)
            )
            if inside.any():
                return False
    ws = scenario.workspace
    return bool(
        np.all(
            (p[:, 0] >= ws.x[0])
            & (p[:, 0] <= ws.x[1])
            & (p[:, 1] >= ws.y[0])
            & (p[:, 1] <= ws.y[1])
        )
    )


def load_and_check(n: int, folder: Path, world_seed: int = 0) -> tuple[float, float]:
    """Seconds to load the world from its YAML file and to check it (best of 3)."""
    file = folder / f"cluttered-{n}.yaml"
    file.write_text(cluttered_world(n, world_seed).to_yaml())
    loads, checks = [], []
    for _ in range(3):
        clock = CLOCK()
        scenario = load_scenario(file)
        loads.append(CLOCK() - clock)
        clock = CLOCK()
        assess_scenario(scenario)
        checks.append(CLOCK() - clock)
    return min(loads), min(checks)


CLOCK = time.process_time  # [s] CPU time of this process
_SEARCH: list[float] = []  # CPU time of each hyrrt call less its validations


def _time_the_search_from_outside() -> None:
    """Record each hyrrt call's CPU time less its validations in ``_SEARCH``."""
    from pathinvariant.planning import car_problem, planner

    spent = [0.0]
    validate, search = car_problem.CarPlanningProblem.validate, planner.hyrrt

    def timed_validate(self, plan):
        clock = CLOCK()
        try:
            return validate(self, plan)
        finally:
            spent[0] += CLOCK() - clock

    def timed_hyrrt(*args, **kwargs):
        spent[0] = 0.0
        clock = CLOCK()
        result = search(*args, **kwargs)
        _SEARCH.append(CLOCK() - clock - spent[0])
        return result

    car_problem.CarPlanningProblem.validate = timed_validate
    planner.hyrrt = timed_hyrrt


def measure(n: int, seeds: int, folder: Path, world_seed: int = 0,
            max_iterations: int | None = None) -> dict:
    scenario = cluttered_world(n, world_seed)
    if max_iterations is not None:
        data = scenario.resolved_dict()
        data["planner"]["max_iterations"] = max_iterations
        scenario = Scenario.from_dict(data)
    load_s, check_s = load_and_check(n, folder, world_seed)
    clock = CLOCK()
    world = scenario.build_unsafe_set()  # once per world, as a run does
    build_s = CLOCK() - clock
    car, path, start = scenario.build_car(), scenario.build_path(), scenario.initial_state_vector()
    options = scenario.planner.options(scenario.local_controller.nominal_speed)
    times, per_iteration, iterations, valid, oracle = [], [], [], 0, 0
    for seed in range(seeds):
        clock = CLOCK()
        result = plan_motion(car, world, path, start, options, seed=seed)
        times.append(CLOCK() - clock)
        stats = result.statistics
        iterations.append(stats.iterations)
        if stats.iterations:
            per_iteration.append(_SEARCH[-1] / stats.iterations)
        if result:
            valid += bool(result.validation.valid)
            oracle += independent_check(scenario, result.plan)
    tracemalloc.start()  # peak memory of one plan and one check, in a separate pass
    plan_motion(car, world, path, start, options, seed=0)
    plan_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.reset_peak()
    assess_scenario(scenario)
    check_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return {
        "n": n,
        "plan_mb": plan_mb,
        "check_mb": check_mb,
        "plan": statistics.median(times),
        "iteration": statistics.median(per_iteration),
        "iterations": statistics.median(iterations),
        "valid": valid,
        "oracle": oracle,
        "seeds": seeds,
        "check": check_s,
        "load": load_s,
        "build": build_s,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=7)
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 30, 100, 300, 1000])
    parser.add_argument(
        "--check-sizes",
        type=int,
        nargs="*",
        default=[3000],
        help="worlds only loaded and checked (no planning)",
    )
    parser.add_argument("--world-seed", type=int, default=0, help="seed of the clutter")
    parser.add_argument("--max-iterations", type=int, default=None,
                        help="planner budget (default: the scenario's)")
    args = parser.parse_args()
    _time_the_search_from_outside()
    warm = cluttered_world(3)
    plan_scenario(warm, seed=0)  # warm up imports
    assess_scenario(warm)
    sizes = sorted(set([3, *args.sizes]))
    with tempfile.TemporaryDirectory() as folder:
        rows = [measure(n, args.seeds, Path(folder), args.world_seed, args.max_iterations)
                for n in sizes]
        big = [(n, *load_and_check(n, Path(folder), args.world_seed))
               for n in args.check_sizes]
    base = rows[0]
    print(
        f"{'boxes':>6s} {'plan [s]':>9s} {'x3-box':>7s} {'iter [ms]':>10s} {'x3-box':>7s} "
        f"{'iters':>6s} {'valid':>6s} {'oracle':>6s} {'X_u [s]':>8s} {'load [s]':>9s} "
        f"{'check [s]':>9s} {'plan MB':>8s} {'check MB':>8s}"
    )
    for r in rows:
        print(
            f"{r['n']:>6d} {r['plan']:9.3f} {r['plan'] / base['plan']:7.2f} "
            f"{1e3 * r['iteration']:10.3f} {r['iteration'] / base['iteration']:7.2f} "
            f"{r['iterations']:6.0f} {r['valid']:>3d}/{r['seeds']:<2d} "
            f"{r['oracle']:>3d}/{r['seeds']:<2d} {r['build']:8.3f} {r['load']:9.3f} "
            f"{r['check']:9.3f} {r['plan_mb']:8.1f} {r['check_mb']:8.1f}"
        )
    for n, load_s, check_s in big:
        print(
            f"{n:>6d} {'':9s} {'':7s} {'':10s} {'':7s} {'':6s} {'':6s} {'':6s} {'':8s} "
            f"{load_s:9.3f} {check_s:9.3f}"
        )
    print(
        "plan: median over seeds of plan_motion on the world's unsafe set (X_f, problem "
        "and its clearance grid, search, validation); X_u: building the unsafe set and "
        "its index once; iter: median search time per iteration "
        "(search loop without validation / iterations); oracle: plans whose 2 mm "
        "re-simulation avoids every box by brute force; load: load_scenario of the "
        "world's YAML file, check: assess_scenario (both best of 3); MB: peak traced "
        "memory (tracemalloc) of one plan / one check; all times CPU time of this process"
    )


if __name__ == "__main__":
    main()
