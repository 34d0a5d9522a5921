"""A 20 m x 20 m occupancy-grid map at 5 cm (400 x 400 = 160,000 cells; issue 15):
load, check and plan, each timed, every plan checked against the true occupied cells.

The map (written to a temporary folder as map_server PGM + YAML): outer walls, four rows
of shelves with gaps, 600 random clutter blobs (occupied or unknown, 1-4 cells) kept
0.8 m from the corridor, an unmapped corner. The path y2 = 10 + sin(y1), y1 in [1, 19];
the start (2, 5) heading 0 lies in an aisle between two shelf rows, below the path. The
baseline, measured in the same process, is the same path and start in the empty
workspace of the map's size (no map).

    PYTHONPATH=src python benchmarks/occupancy_map.py [--seeds 7]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

from pathinvariant.planning.planner import plan_scenario
from pathinvariant.planning.validation import resimulate_car_plan
from pathinvariant.scenarios import Scenario, assess_scenario, load_scenario

RES = 0.05  # [m]
SIZE = 20.0  # [m]
SCENARIO = """\
name: map-20m
path: {{type: sinusoid, amplitude: 1.0, wavenumber: 1.0, offset: 10.0, x_range: [1.0, 19.0]}}
obstacles: {{map: {map}}}
initial_state: {{position: [2.0, 5.0], heading: 0.0}}
"""


def write_map(folder: Path, seed: int = 0) -> Path:
    n = int(round(SIZE / RES))
    img = np.full((n, n), 254, np.uint8)

    def fill(x0, y0, x1, y1, value):
        c0, c1 = int(round(x0 / RES)), int(round(x1 / RES))
        r0, r1 = n - int(round(y1 / RES)), n - int(round(y0 / RES))
        img[max(r0, 0):r1, max(c0, 0):c1] = value

    fill(0, 0, SIZE, 0.2, 0), fill(0, SIZE - 0.2, SIZE, SIZE, 0)
    fill(0, 0, 0.2, SIZE, 0), fill(SIZE - 0.2, 0, SIZE, SIZE, 0)
    for y in (2.5, 6.5, 13.0, 16.5):
        for x in np.arange(1.0, 19.0, 3.0):
            fill(x, y, x + 2.0, y + 0.8, 0)
    fill(17.5, 17.5, 19.8, 19.8, 205)  # not mapped
    rng = np.random.default_rng(seed)
    xs = np.linspace(1.0, 19.0, 400)
    corridor = np.column_stack([xs, 10.0 + np.sin(xs)])
    placed = 0
    while placed < 600:
        x, y = rng.uniform(0.5, 19.5, 2)
        near_path = np.min(np.hypot(corridor[:, 0] - x, corridor[:, 1] - y)) < 0.8
        near_start = abs(y - 5.0) < 0.8 or (2.0 < x < 4.0 and 5 < y < 10.5)
        if near_path or near_start:
            continue
        k = int(rng.integers(1, 5))
        fill(x, y, x + k * RES, y + k * RES, 0 if rng.random() < 0.7 else 205)
        placed += 1
    Image.fromarray(img).save(folder / "big.pgm")
    (folder / "big.yaml").write_text(
        f"image: big.pgm\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (folder / "scenario.yaml").write_text(SCENARIO.format(map="big.yaml"))
    return folder / "scenario.yaml"


def on_free_cells(scenario, plan) -> bool:
    """The plan's 2 mm re-simulation in free cells of the map (raster lookup)."""
    grid_map = scenario.build_map()
    _, states, _ = resimulate_car_plan(plan, scenario.build_car())
    row, col = grid_map.cell_of(states[:, :2])
    ny, nx = grid_map.shape
    if not np.all((row >= 0) & (row < ny) & (col >= 0) & (col < nx)):
        return False
    return not grid_map.occupied[row, col].any()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        file = write_map(Path(tmp))
        warm = load_scenario(file)  # imports outside the timings
        assess_scenario(warm)
        loads, checks, cpu = [], [], {"load": [], "check": [], "plan": []}
        for _ in range(3):
            clock, cpu_clock = time.perf_counter(), time.process_time()
            scenario = load_scenario(file)
            loads.append(time.perf_counter() - clock)
            cpu["load"].append(time.process_time() - cpu_clock)
            clock, cpu_clock = time.perf_counter(), time.process_time()
            report = assess_scenario(scenario)
            checks.append(time.perf_counter() - clock)
            cpu["check"].append(time.process_time() - cpu_clock)
        plans, valid, oracle, iterations = [], 0, 0, []
        for seed in range(args.seeds):
            clock, cpu_clock = time.perf_counter(), time.process_time()
            result = plan_scenario(scenario, seed=seed)
            plans.append(time.perf_counter() - clock)
            cpu["plan"].append(time.process_time() - cpu_clock)
            iterations.append(result.statistics.iterations)
            if result:
                valid += bool(result.validation.valid)
                oracle += on_free_cells(scenario, result.plan)
    data = scenario.resolved_dict()
    empty = Scenario.from_dict({**data, "obstacles": [],
                                "workspace": {"x": [0.0, SIZE], "y": [0.0, SIZE]}})
    base, base_cpu = [0.0] * args.seeds, [0.0] * args.seeds
    for seed in range(args.seeds):
        clock, cpu_clock = time.perf_counter(), time.process_time()
        plan_scenario(empty, seed=seed)
        base[seed] = time.perf_counter() - clock
        base_cpu[seed] = time.process_time() - cpu_clock
    grid_map = scenario.build_map()
    load_s, check_s, plan_s = min(loads), min(checks), statistics.median(plans)
    print(grid_map.describe())
    print(f"rectangles in the index: {scenario.build_unsafe_set().obstacle_count}; "
          f"check ok: {report.ok}; connected: {report.connectivity.connected}")
    print(f"load {load_s:.3f} s, check {check_s:.3f} s (best of 3); plan median "
          f"{plan_s:.3f} s (max {max(plans):.3f} s, median {statistics.median(iterations):.0f} "
          f"iterations) over {args.seeds} seeds")
    print(f"load + check + plan = {load_s + check_s + plan_s:.3f} s (target <= 2 s); "
          f"worst seed {load_s + check_s + max(plans):.3f} s")
    cpu_total = min(cpu["load"]) + min(cpu["check"]) + statistics.median(cpu["plan"])
    print(f"CPU time (steadier on a shared machine): load {min(cpu['load']):.3f} s, check "
          f"{min(cpu['check']):.3f} s, plan median {statistics.median(cpu['plan']):.3f} s "
          f"(max {max(cpu['plan']):.3f} s); load + check + plan = {cpu_total:.3f} s; "
          f"map / empty = {statistics.median(cpu['plan']) / statistics.median(base_cpu):.2f}x")
    print(f"plans valid {valid}/{args.seeds}, on free cells (raster oracle) {oracle}/{args.seeds}")
    print(f"baseline without the map (empty {SIZE:g} m workspace): plan median "
          f"{statistics.median(base):.3f} s; ratio map / empty = "
          f"{plan_s / statistics.median(base):.2f}x")


if __name__ == "__main__":
    main()
