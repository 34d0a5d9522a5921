"""End-to-end cost of a closed-loop run of each built-in paper scenario.

For every scenario: build (load + checks + controllers), plan (first plan and any
replans, ``Metrics.planner_time``), simulate, and the trajectory table + metrics; no
figures. Each scenario runs ``--repeat`` times (default 3) and the median
is printed, next to the target (<= 2 s end to end per paper scenario).

Baselines measured in the same process, for the simulation part:

- ``floor``: the fixed-step simulator with a zero controller on a trivial 14-state
  hybrid system (the closed loop's state size: x1..x6, q, plan memory), zero flow,
  two jump guards that never fire; same dt and horizon as the scenario. The cost of
  the simulator's loop alone.
- ``bare RK4``: a plain Python loop of :func:`pathinvariant.hybrid.fixed_step.rk4_step`
  on the same zero flow.

``x floor`` = the scenario's simulation time per step / the floor's time per step: how
much the controllers (kappa_0, pure pursuit, supervisor guards) cost on top of the loop.

``paper-local-circle`` starts where Lemma 1 holds: the same closed loop starts in
kappa_0 and never jumps.

Run:

    PYTHONPATH=src python benchmarks/closed_loop.py [--repeat 3] [SCENARIO ...]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pathinvariant
from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.hybrid.fixed_step import rk4_step
from pathinvariant.supervisor.closed_loop import HYBRID_STATE_DIM

SCENARIOS = ("paper-sinusoid", "paper-circle-center", "paper-circle-outside",
             "paper-local-circle")
TARGET_S = 2.0  # [s] end to end per paper scenario (issue 5, item 6)


class ZeroLoop(HybridSystem):
    """The closed loop's state size, u = 0 sampled and held, zero flow, two guards that
    never fire."""

    _guards = np.array([-1.0, -1.0])

    def feedback(self, t, z):
        return np.zeros(3)

    def flow_map_with_input(self, t, z, u):
        return np.zeros_like(z)

    def jump_guards(self, t, z):
        return self._guards

    def in_jump_set(self, t, z):
        return False


def floor_per_step(dt: float, duration: float) -> tuple[float, float]:
    """(simulator floor, bare RK4 loop) [s per step] for ``duration`` s at step ``dt``."""
    z0 = np.zeros(HYBRID_STATE_DIM)
    clock = time.perf_counter()
    solution = simulate(ZeroLoop(), z0, (0.0, duration), max_jumps=0, integrator="fixed",
                        dt=dt, output_dt=dt)
    floor = (time.perf_counter() - clock) / solution.n_steps

    def zero(t, z):
        return np.zeros_like(z)

    steps = round(duration / dt)
    z = z0
    clock = time.perf_counter()
    for k in range(steps):
        z, _ = rk4_step(zero, k * dt, z, dt)
    bare = (time.perf_counter() - clock) / steps
    return floor, bare


def time_closed_loop(name: str) -> dict:
    """One end-to-end run of a built-in scenario through ``pathinvariant.run``, with the
    breakdown of its :class:`~pathinvariant.pipeline.Timings` [s]."""
    clock = time.perf_counter()
    run = pathinvariant.run(name)
    end = time.perf_counter()
    m, timings = run.metrics, run.timings
    replanning = m.planner_time - timings.first_plan if m.plans else 0.0
    return {
        "total": end - clock,
        "build": timings.build,
        "plan": m.planner_time,
        "measure": timings.measure,
        "simulate": timings.simulate - max(replanning, 0.0),
        "samples": m.samples,
        "steps": run.solution.n_steps,
        "plans": m.plans,
        "jumps": m.jumps,
        "converged": m.converged,
        "dt": run.scenario.simulation.step,
        "duration": m.duration,
        "integrator": run.scenario.simulation.integrator,
    }


def median_of(records: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in records)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenarios", nargs="*", default=list(SCENARIOS), metavar="SCENARIO")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)

    print(f"closed loop end to end (build + plan + simulate + metrics, no figures), "
          f"median of {args.repeat}; target <= {TARGET_S:g} s per paper scenario")
    head = (f"{'scenario':<22s} {'total [s]':>9s} {'target':>6s} {'build':>6s} {'plan':>6s} "
            f"{'sim':>6s} {'metrics':>7s} {'sim. time':>9s} {'dt [s]':>7s} {'samples':>7s} "
            f"{'steps':>6s} {'steps/s':>8s} {'us/step':>7s} {'floor':>6s} {'x floor':>7s} "
            f"{'bareRK4':>7s} {'plans':>5s} {'jumps':>5s} {'conv':>5s}")
    print(head)
    rows = []
    for name in args.scenarios:
        time_closed_loop(name)  # warm-up: imports, first-call costs
        records = [time_closed_loop(name) for _ in range(args.repeat)]
        r = records[len(records) // 2]
        total = median_of(records, "total")
        sim = median_of(records, "simulate")
        dt = r["dt"]
        if dt is not None:
            floor, bare = floor_per_step(dt, r["duration"])
        else:
            floor = bare = float("nan")
        per_step = sim / r["steps"]
        mark = "ok" if total <= TARGET_S else "MISS"
        print(f"{name:<22s} {total:9.3f} {mark:>6s} {median_of(records, 'build'):6.3f} "
              f"{median_of(records, 'plan'):6.3f} {sim:6.3f} {median_of(records, 'measure'):7.3f} "
              f"{r['duration']:7.1f} s {dt if dt else float('nan'):7.4f} {r['samples']:7d} "
              f"{r['steps']:6d} {r['steps'] / sim:8.0f} {1e6 * per_step:7.1f} "
              f"{1e6 * floor:6.1f} {per_step / floor:7.1f} {1e6 * bare:7.1f} "
              f"{r['plans']:5d} {r['jumps']:5d} {str(r['converged']):>5s}")
        rows.append((name, total))
    print("columns: build = load + checks + controllers; plan = planner time (all plans); "
          "sim = the simulation without replanning; metrics = trajectory table + metrics; "
          "floor = zero-controller fixed-step simulator on the closed loop's 14 states "
          "[us/step]; bareRK4 = plain rk4_step loop [us/step]")
    missed = [name for name, total in rows if total > TARGET_S]
    print(f"target {TARGET_S:g} s: " + ("all met" if not missed else f"missed by {missed}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
