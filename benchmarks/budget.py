"""The costs behind ``pathinvariant check``'s budget estimate, measured beside the figures
the estimate uses (pathinvariant.scenarios.budget), and the ratio of the two.

    python benchmarks/budget.py

- wall time per integrator step: two runs of one scenario whose durations differ, the
  difference divided by the extra steps (imports and planning cancel out);
- memory per stored sample: the same difference of tracemalloc peaks (a separate run,
  tracemalloc slows the code);
- planner time per propagated state and memory per node: one plan whose budget is spent.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
import tracemalloc

from pathinvariant.cli import main
from pathinvariant.scenarios import Scenario, load_scenario
from pathinvariant.scenarios import budget as estimate


def _run(name: str, duration: float) -> None:
    out = tempfile.mkdtemp() + "/out"
    # held in memory: the cost per stored sample of a run that does not stream
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        main(["run", name, "--out", out, "--duration", str(duration), "--no-figures",
              "--no-progress", "--set", "simulation.stream=false"])


def step_and_sample(name: str, short: float, long: float) -> tuple[float, float]:
    _run(name, 1.0)  # warm: imports, compiled formulas
    walls, peaks = [], []
    for duration in (short, long):
        start = time.perf_counter()
        _run(name, duration)
        walls.append(time.perf_counter() - start)
        tracemalloc.start()
        _run(name, duration)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    sim = load_scenario(name).simulation
    extra = long - short
    return ((walls[1] - walls[0]) / (extra / sim.step),
            (peaks[1] - peaks[0]) / (extra / sim.output_dt))


def planner_costs() -> tuple[float, float]:
    from pathinvariant.planning import plan_scenario

    data = load_scenario("paper-sinusoid").resolved_dict()
    # a target tighter than the planner can reach: the whole budget is spent
    data["planner"].update(max_iterations=3000, target_distance=1e-6, target_heading=1e-4)
    scenario = Scenario.from_dict(data)
    planner = scenario.planner
    tracemalloc.start()
    start = time.perf_counter()
    result = plan_scenario(scenario)
    wall = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    stats = result.statistics
    states = stats.iterations * planner.candidates * planner.samples_per_edge
    # time measured under tracemalloc: measure again without it
    start = time.perf_counter()
    plan_scenario(scenario)
    wall = time.perf_counter() - start
    return wall / states, peak / (max(stats.vertices, 1) * planner.samples_per_edge)


def main_() -> None:
    print(f"{'figure':44s} {'measured':>12s} {'estimate uses':>14s} {'ratio':>7s}")
    rows = []
    for name, short, long in (("paper-circle-outside", 20.0, 200.0),
                              ("paper-sinusoid", 20.0, 40.0),
                              ("paper-local-circle", 20.0, 200.0)):
        step, sample = step_and_sample(name, short, long)
        rows.append((f"{name}: wall per step [us]", step * 1e6, estimate.STEP_SECONDS * 1e6))
        rows.append((f"{name}: memory per stored sample [B]", sample,
                     estimate.SAMPLE_BYTES))
    per_state, per_node = planner_costs()
    rows.append(("planner: wall per propagated state [us]", per_state * 1e6,
                 estimate.PLANNER_SAMPLE_SECONDS * 1e6))
    rows.append(("planner: memory per node and edge sample [B]", per_node,
                 estimate.PLANNER_NODE_BYTES))
    for label, measured, used in rows:
        print(f"{label:44s} {measured:12.3g} {used:14.3g} {measured / used:7.2f}")


if __name__ == "__main__":
    main_()
