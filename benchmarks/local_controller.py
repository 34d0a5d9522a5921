"""Cost of the local controller kappa_0 (linearization + QP) per call on a circle, the
paper sinusoid, an ellipse and a 25-waypoint spline: one state alone, one state with the
step's shared foot, the parts of a call, and batched over many states.

Targets (issue 13): <= 5 us a call on the circle and the sinusoid, <= 15 us on the
25-waypoint spline; batched <= 1 us per state (issue 3).

Every figure is printed with its ratio to baselines measured in the same process, so
runs on different (or busy) machines compare:

- ``flop``: one ``math.cos`` and two float operations (the cost unit of float code);
- ``numpy``: one small numpy ufunc call (``np.cos`` of a 6-vector), the unit of
  per-call numpy overhead.

Times are CPU times of this process (``time.process_time``), best of 7 repeats. The
closed loop around kappa_0 (simulator, guards, a local run) is measured by
``benchmarks/closed_loop.py`` (its ``paper-local-circle`` row) and
``benchmarks/hot_path.py``.

    PYTHONPATH=src python benchmarks/local_controller.py [--calls 2000] [--batch 10000]
"""

from __future__ import annotations

import argparse
import math
import time
import timeit

import numpy as np

from pathinvariant.car import Car
from pathinvariant.control import LocalController
from pathinvariant.control._backend import SCALAR
from pathinvariant.control.finite_time import transverse_law
from pathinvariant.control.speed_filter import speed_filter
from pathinvariant.paths import Circle, Ellipse, Sinusoid, Spline

TARGETS_US = {"circle": 5.0, "sinusoid": 5.0, "spline25": 15.0}  # [us] a call, issue 13


def best_us(fun, number, repeat=7):
    """Best of ``repeat`` CPU times of ``number`` calls, per call [us]."""
    return min(timeit.repeat(fun, number=number, repeat=repeat,
                             timer=time.process_time)) / number * 1e6


def kappa_0_cases() -> dict:
    """name -> (kappa_0, a state near its path): the paths of the issue's targets."""
    car = Car(0.3, 0.6)
    xs = np.linspace(0.0, 25.0, 25)
    sinusoid = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    near_sinusoid = np.array([1.0, 0.9, 0.5, 0.1, 0.0, 0.0])
    return {
        "circle": (LocalController(car, Circle(1.0), 1.0, reference="sin(t)"),
                   np.array([1.1, 0.05, 1.6, 0.2, 0.1, 0.0])),
        "sinusoid": (LocalController(car, sinusoid, 0.5), near_sinusoid),
        "ellipse": (LocalController(car, Ellipse(2.0, 1.0, rotation=0.4), 0.5),
                    np.array([1.9, 0.9, 2.2, 0.1, 0.0, 0.0])),
        "spline25": (LocalController(car, Spline(np.column_stack([xs, np.sin(xs)])), 0.5),
                     near_sinusoid),
    }


def breakdown(k, x, calls: int) -> dict:
    """label -> [us] of one call of kappa_0 and of its parts, one state (floats)."""
    _, _, q = k.linearization.quantities(x)
    reference = k.reference(0.3, k.path, q.eta1, q.eta2, q.eta3)
    y1, y2 = x[:2].tolist()
    foot = k.path.foot(x[:2])
    parts = {
        "kappa_0(t, x)": lambda: k(0.3, x),
        "kappa_0(t, x, foot=shared)": lambda: k(0.3, x, foot=foot),
        "  path.foot (cold)": lambda: k.path.foot(x[:2]),
        "  path.jet_components": lambda: k.path.jet_components(y1, y2),
        "  linearization (jets + Lie derivatives)": lambda: k.linearization.quantities(x),
        "  speed reference": lambda: k.reference(0.3, k.path, q.eta1, q.eta2, q.eta3),
        "  kappa_xi": lambda: transverse_law(SCALAR, k._gains, k._exponents, q.xi1, q.xi2,
                                             q.xi3),
        "  kappa_eta (QP)": lambda: speed_filter(SCALAR, k.speed_filter, q.eta2, q.eta3,
                                                 *reference),
        "evaluate (with diagnostic objects)": lambda: k.evaluate(0.3, x),
    }
    return {label: best_us(fun, calls) for label, fun in parts.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=2000, help="calls per timed loop")
    parser.add_argument("--batch", type=int, default=10000, help="states per batched call")
    args = parser.parse_args(argv)
    flop = best_us(lambda: math.cos(0.3) * 2.0 + 1.0, 100 * args.calls)
    six = np.linspace(0.0, 1.0, 6)
    numpy_call = best_us(lambda: np.cos(six), 50 * args.calls)
    print(f"baselines (same process, CPU time): flop = math.cos + 2 flops {flop:.3f} us; "
          f"numpy = np.cos(6-vector) {numpy_call:.3f} us")
    rng = np.random.default_rng(0)
    for name, (k, x) in kappa_0_cases().items():
        figures = breakdown(k, x, args.calls)
        total = figures["kappa_0(t, x)"]
        target = TARGETS_US.get(name)
        mark = "" if target is None else (f"  target {target:g} us: "
                                          + ("ok" if total <= target else "MISS"))
        print(f"{name}:{mark}")
        for label, cost in figures.items():
            print(f"    {label:<42s} {cost:7.2f} us  {cost / flop:6.0f} flop  "
                  f"{cost / numpy_call:6.1f} numpy  {100 * cost / total:4.0f}% of a call")
        states = np.tile(x, (args.batch, 1)) + rng.normal(scale=0.01, size=(args.batch, 6))
        batched = best_us(lambda k=k, s=states: k(0.3, s), 1, repeat=3) / len(states)
        print(f"    batched over {args.batch} states: {batched:.3f} us/state = "
              f"{batched / numpy_call:.2f} numpy calls (target 1 us)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
