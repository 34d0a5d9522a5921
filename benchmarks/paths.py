"""Cost of path jets and distances, one point and 10^4 points, for every path type.

Run: PYTHONPATH=src python benchmarks/paths.py

Prints microseconds per call (one point) and per point (batched), and the ratio of the
one-point jets(y) cost to a baseline in the same process: a plain numpy closed-form
circle jet (s and pi of a unit circle, three np.array calls, no validation). The
``comp 1pt`` column is ``jet_components(y1, y2)`` on two floats (the controllers' hot
path, no arrays built), with its ratio to the same baseline.
"""

from __future__ import annotations

import argparse
import math
import timeit

import numpy as np

from pathinvariant.paths import Circle, Ellipse, Expression, Polynomial, Sinusoid, Spline

BATCH = 10_000  # points per vectorized call


def _baseline_circle_jets(y):
    """The floor: closed-form unit-circle jets of s and pi with bare numpy."""
    d1, d2 = y
    r2 = d1 * d1 + d2 * d2
    g = np.array([-d2, d1]) / r2
    h = np.array([[2 * d1 * d2, d2 * d2 - d1 * d1], [d2 * d2 - d1 * d1, -2 * d1 * d2]]) / r2**2
    return (r2 - 1.0, np.array([2 * d1, 2 * d2])), (math.atan2(d2, d1), g, h)


def _per_call(fn, number):
    return min(timeit.repeat(fn, number=number, repeat=5)) / number


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args(argv)
    paths = {
        "Circle": Circle(1.5),
        "Sinusoid": Sinusoid(1.0, 1.0, x_range=(0.0, 25.0)),
        "Polynomial": Polynomial([0.1, -0.3, 0.5, 0.2], x_range=(-1.0, 2.0)),
        "Ellipse": Ellipse(2.0, 1.0, rotation=0.4),
        "Expression": Expression(("2*cos(lam)", "sin(lam)"), (-math.pi, math.pi),
                                 periodic=True),
        "Spline": Spline([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)]),
    }
    rng = np.random.default_rng(0)
    y_one = np.array([1.2, 0.7])
    base = _per_call(lambda: _baseline_circle_jets(y_one), 20000)
    print(f"baseline (bare numpy unit-circle jets, one point): {base * 1e6:8.2f} us")
    print(f"{'path':<11} {'jets 1pt':>10} {'ratio':>7} {'comp 1pt':>10} {'ratio':>7} "
          f"{'jets/pt':>10} {'dist 1pt':>10} {'dist/pt':>10}   (us; batched over {BATCH} "
          f"points)")
    for name, path in paths.items():
        lam = rng.uniform(*path.domain[:2], BATCH)
        ys = path.point(lam) + rng.normal(scale=0.1, size=(BATCH, 2))
        y = ys[0]
        path.jets(ys[:4])
        path.distance(ys[:4])  # build the sample tree outside the timing
        fast = name in ("Circle", "Sinusoid", "Polynomial")
        one = _per_call(lambda p=path, q=y: p.jets(q), 20000 if fast else 200)
        y1, y2 = y.tolist()
        comp = _per_call(lambda p=path, a=y1, b=y2: p.jet_components(a, b),
                         20000 if fast else 200)
        batch = _per_call(lambda p=path, q=ys: p.jets(q), 5 if fast else 1) / BATCH
        d_one = _per_call(lambda p=path, q=y: p.distance(q), 20000 if name == "Circle" else 200)
        d_batch = _per_call(lambda p=path, q=ys: p.distance(q), 1) / BATCH
        print(f"{name:<11} {one * 1e6:10.2f} {one / base:7.2f} {comp * 1e6:10.2f} "
              f"{comp / base:7.3f} {batch * 1e6:10.3f} "
              f"{d_one * 1e6:10.2f} {d_batch * 1e6:10.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
