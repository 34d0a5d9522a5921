"""Cost of the local controller kappa_0 (linearization + QP), scalar and batched, and the
wall time of a 60 s local simulation. Prints figures against the targets of issue 3
(<= 10 us per scalar call, <= 1 us per state batched, <= 0.5 s per 60 s simulation).

    PYTHONPATH=src python benchmarks/local_controller.py
"""

from __future__ import annotations

import math
import time
import timeit

import numpy as np

from pathinvariant.analysis.local_run import run_local
from pathinvariant.car import Car
from pathinvariant.control import LocalController
from pathinvariant.paths import Circle, Sinusoid


def best_us(fun, number, repeat=5):
    return min(timeit.repeat(fun, number=number, repeat=repeat)) / number * 1e6


def main() -> None:
    car = Car(0.3, 0.6)
    cases = {
        "circle, eta2_ref sin(t)": (LocalController(car, Circle(1.0), 1.0, reference="sin(t)"),
                                    np.array([1.1, 0.05, 1.6, 0.2, 0.1, 0.0])),
        "sinusoid, 0.5 m/s": (LocalController(car, Sinusoid(1.0, 1.0, x_range=(0, 25)), 0.5),
                              np.array([1.0, 0.9, 0.5, 0.1, 0.0, 0.0])),
    }
    baseline = best_us(lambda: math.cos(0.3) * 2.0 + 1.0, 200000)
    print(f"baseline: math.cos + 2 flops: {baseline:.3f} us (machine speed reference)")
    for name, (k, x) in cases.items():
        jets = best_us(lambda k=k, x=x: k.path.jets(x[:2]), 5000)
        tfl = best_us(lambda k=k, x=x: k.linearization(x), 5000)
        scalar = best_us(lambda k=k, x=x: k(0.3, x), 5000)
        rng = np.random.default_rng(0)
        states = np.tile(x, (10000, 1)) + rng.normal(scale=0.01, size=(10000, 6))
        batched = best_us(lambda k=k, s=states: k(0.3, s), 5, repeat=3) / len(states)
        print(f"{name}: scalar kappa_0 {scalar:.1f} us/call (target 10; of which path.jets "
              f"{jets:.1f} us, linearization total {tfl:.1f} us); batched {batched:.3f} "
              f"us/state over 10000 states (target 1)")
    k = cases["circle, eta2_ref sin(t)"][0]
    x0 = np.array([1.2, 0.0, math.pi / 2, 0.0, 0.0, 0.0])
    for label, options in (("adaptive RK45 rtol 1e-8", {}),
                           ("fixed RK4 dt 0.01 (100 Hz sampled)", {"integrator": "fixed",
                                                                   "dt": 0.01})):
        started = time.perf_counter()
        run = run_local(k, x0, 60.0, tube=0.4, output_dt=0.01, **options)
        wall = time.perf_counter() - started
        print(f"60 s local simulation, {label}: {wall:.2f} s wall (target 0.5), "
              f"{run.solution.t.size} samples, final distance "
              f"{run.metrics['final_distance']:.2e} m, {run.metrics['termination_cause']}")


if __name__ == "__main__":
    main()
