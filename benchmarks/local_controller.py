"""Cost of the local controller kappa_0 (linearization + QP), scalar and batched, and the
wall time of a 60 s local simulation, against the targets of issue 3 (<= 10 us per scalar
call, <= 1 us per state batched, <= 0.5 s per 60 s simulation).

Every figure is printed with its ratio to a baseline measured in the same process, so
runs on different (or busy) machines compare:

- ``flop``: one ``math.cos`` and two float operations (the cost unit of float code);
- ``numpy``: one small numpy ufunc call (``np.cos`` of a 6-vector), the unit of
  per-call numpy overhead;
- ``floor``: the same 60 s simulation with a zero controller (simulator + plant alone).

    PYTHONPATH=src python benchmarks/local_controller.py
"""

from __future__ import annotations

import math
import time
import timeit

import numpy as np
from pathinvariant.analysis.local_run import LocalClosedLoop, run_local

from pathinvariant.car import Car
from pathinvariant.control import LocalController
from pathinvariant.control._backend import SCALAR
from pathinvariant.control.finite_time import transverse_law
from pathinvariant.control.speed_filter import speed_filter
from pathinvariant.hybrid import simulate
from pathinvariant.paths import Circle, Sinusoid


def best_us(fun, number, repeat=7):
    return min(timeit.repeat(fun, number=number, repeat=repeat)) / number * 1e6


def wall(fun, repeat=2):
    best = math.inf
    for _ in range(repeat):
        started = time.perf_counter()
        out = fun()
        best = min(best, time.perf_counter() - started)
    return best, out


class ZeroController:
    """u = 0 with kappa_0's interface: the simulator and plant cost alone."""

    def __init__(self, controller):
        self.car, self.path = controller.car, controller.path
        self.nominal_speed = controller.nominal_speed

    def __call__(self, t, x):
        return 0.0, 0.0


def scalar_breakdown(name, k, x, flop):
    """Per-call cost of kappa_0 and of its parts, one state (float formulas)."""
    xp, _, q = k.linearization.quantities(x)
    eta2, eta3 = q[4], q[5]
    ref = k.reference(0.3, k.path, q[3], eta2, eta3)
    y1, y2 = x[:2].tolist()
    parts = {
        "path.jet_components (floats)": lambda: k.path.jet_components(y1, y2),
        "path.jets (numpy Jets, not used)": lambda: k.path.jets(x[:2]),
        "linearization (jets + Lie derivatives)": lambda: k.linearization.quantities(x),
        "speed reference": lambda: k.reference(0.3, k.path, q[3], eta2, eta3),
        "kappa_xi": lambda: transverse_law(SCALAR, k._gains, k._exponents, *q[:3]),
        "kappa_eta (QP)": lambda: speed_filter(SCALAR, k.speed_filter, eta2, eta3, *ref),
        "evaluate (with diagnostic objects)": lambda: k.evaluate(0.3, x),
    }
    total = best_us(lambda: k(0.3, x), 5000)
    print(f"{name}: scalar kappa_0(t, x) {total:.1f} us/call = {total / flop:.0f} flop "
          f"(target 10 us)")
    for label, fun in parts.items():
        cost = best_us(fun, 5000)
        print(f"    {label:<40s} {cost:6.1f} us  ({cost / flop:4.0f} flop, "
              f"{100 * cost / total:3.0f}% of a call)")
    return total


def main() -> None:
    flop = best_us(lambda: math.cos(0.3) * 2.0 + 1.0, 200000)
    six = np.linspace(0.0, 1.0, 6)
    numpy_call = best_us(lambda: np.cos(six), 100000)
    print(f"baselines: flop = math.cos + 2 flops {flop:.3f} us; numpy = np.cos(6-vector) "
          f"{numpy_call:.3f} us")
    car = Car(0.3, 0.6)
    cases = {
        "circle, eta2_ref sin(t)": (LocalController(car, Circle(1.0), 1.0, reference="sin(t)"),
                                    np.array([1.1, 0.05, 1.6, 0.2, 0.1, 0.0])),
        "sinusoid, 0.5 m/s": (LocalController(car, Sinusoid(1.0, 1.0, x_range=(0, 25)), 0.5),
                              np.array([1.0, 0.9, 0.5, 0.1, 0.0, 0.0])),
    }
    for name, (k, x) in cases.items():
        scalar_breakdown(name, k, x, flop)
        rng = np.random.default_rng(0)
        states = np.tile(x, (10000, 1)) + rng.normal(scale=0.01, size=(10000, 6))
        batched = best_us(lambda k=k, s=states: k(0.3, s), 3, repeat=3) / len(states)
        print(f"    batched over 10000 states: {batched:.3f} us/state = "
              f"{batched / numpy_call:.2f} numpy calls (target 1 us)")

    k = cases["circle, eta2_ref sin(t)"][0]
    x0 = np.array([1.2, 0.0, math.pi / 2, 0.0, 0.0, 0.0])
    floor, _ = wall(lambda: simulate(LocalClosedLoop(ZeroController(k), 1e9), x0, (0.0, 60.0),
                                     max_jumps=0, integrator="fixed", dt=0.01, output_dt=0.01))
    print(f"60 s simulation floor (zero controller, fixed RK4 dt 0.01): {floor:.2f} s "
          f"= {floor / 6000 * 1e6:.0f} us/step")
    runs = [("fixed RK4 dt 0.01 (kappa_0 sampled at 100 Hz)", {"integrator": "fixed",
                                                             "dt": 0.01})]
    runs += [(f"adaptive RK45 rtol {rtol:g} atol {atol:g}", {"rtol": rtol, "atol": atol})
             for rtol, atol in ((1e-8, 1e-10), (1e-6, 1e-8), (1e-4, 1e-6))]
    for label, options in runs:
        seconds, run = wall(lambda o=options: run_local(k, x0, 60.0, tube=0.4, output_dt=0.01,
                                                        **o), repeat=1)
        sim = run.metrics["wall_time_s"]
        if options.get("integrator") == "fixed":  # kappa_0 once a step, 4 plant stages
            per_eval = f", {sim / 6000 * 1e6:.0f} us/step ({floor / 6000 * 1e6:.0f} floor)"
        else:  # kappa_0 and the plant in every flow-map call
            nfev = run.solution.nfev
            per_eval = (f", {run.solution.n_steps} steps, {sim / nfev * 1e6:.0f} us per "
                        f"flow-map call ({nfev} calls)")
        print(f"60 s local simulation, {label}: {sim:.2f} s integration (target 0.5) "
              f"= {sim / floor:.1f} x floor, {seconds:.2f} s with diagnostics{per_eval}; "
              f"final distance {run.metrics['final_distance']:.1e} m, settle "
              f"{run.metrics['settle_time']} s")


if __name__ == "__main__":
    main()
