"""Cost of one step of the sampled-data kappa_0 (control/sampled.py) at 100 and 20 Hz,
against the target of issue 10 (<= 100 us a step at 100 Hz), beside the continuous
kappa_0 call measured in the same process (the baseline) and the unit ``flop`` (one
``math.cos`` and two float operations), so that runs on busy machines compare.

The states are those of a settled run (on the path, at the nominal speed), where the
chord-Newton iteration takes its usual number of iterations.

    PYTHONPATH=src python benchmarks/sampled_controller.py
"""

from __future__ import annotations

import math
import timeit

import numpy as np

from pathinvariant.car import Car
from pathinvariant.control import LocalController
from pathinvariant.control.sampled import SampledLocalController
from pathinvariant.paths import Circle, Ellipse, Sinusoid

CAR = Car(0.3, 0.6)


def best_us(fun, number, repeat=7):
    return min(timeit.repeat(fun, number=number, repeat=repeat)) / number * 1e6


def on_path(path, lam):
    p, d1 = path.point(lam), path.point(lam, 1)
    return np.array([p[0], p[1], math.atan2(d1[1], d1[0]),
                     math.atan(float(path.curvature(lam)) * CAR.wheelbase), 0.0, 0.0])


def main() -> None:
    x = 0.3
    flop = best_us(lambda: math.cos(x) * 1.5 + 0.25, 20000)
    print(f"flop (cos + 2 ops): {flop:.3f} us")
    print(f"{'path':10s} {'rate':>6s} {'continuous':>11s} {'sampled':>9s} {'ratio':>6s} "
          f"{'flops':>7s} {'iter':>5s}  target <= 100 us at 100 Hz")
    for name, path, lam in (("circle", Circle(1.5), 0.3),
                            ("sinusoid", Sinusoid(1.0, 1.0, x_range=(0.0, 60.0)), 1.0),
                            ("ellipse", Ellipse(3.0, 1.5, rotation=0.3), 0.3)):
        k0 = LocalController(CAR, path, 1.0)
        state = on_path(path, lam)
        state[0] += 1e-7  # a settled run's residual
        number = 20 if name == "ellipse" else 200
        continuous = best_us(lambda k0=k0, s=state: k0(0.0, s), number)
        for rate in (100, 20):
            kappa = SampledLocalController(k0, 1.0 / rate)
            sampled = best_us(lambda kappa=kappa, s=state: kappa(0.0, s), number)
            iterations = kappa.evaluate(0.0, state).iterations
            verdict = ("ok" if sampled <= 100 else "over") if rate == 100 else ""
            print(f"{name:10s} {rate:4d}Hz {continuous:9.1f}us {sampled:7.1f}us "
                  f"{sampled / continuous:6.1f} {sampled / flop:7.0f} {iterations:5d}  {verdict}")


if __name__ == "__main__":
    main()
