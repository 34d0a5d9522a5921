"""Two parts of a sweep's cost, each beside its baseline in the same process:

- the tracking-error metric, ``distance_to_polyline`` (blocks of segments in bounding
  balls) against the search over every segment (the code before issue 13, stop 4) on a
  run-sized problem: M car positions under kappa_1 near a plan of N vertices;
- kappa_1 over a batch, ``TrackerBatch.commands`` for R rows (each its own plan) against
  a loop of ``PurePursuit.command`` (what the batch did before), per row.

CPU time, the best of 5 loops.

    PYTHONPATH=src python benchmarks/batch_parts.py [--rows 1000]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from pathinvariant.analysis import metrics
from pathinvariant.car import Car
from pathinvariant.control.pure_pursuit import PurePursuit
from pathinvariant.control.pure_pursuit_batch import TrackerBatch


def best(fun, repeat=5) -> float:
    """CPU seconds of one call, the best of ``repeat``."""
    out = math.inf
    for _ in range(repeat):
        start = time.process_time()
        fun()
        out = min(out, time.process_time() - start)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=1000, help="rows of the kappa_1 batch")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    for m, n in ((500, 2500), (3000, 3500)):
        t = np.linspace(0.0, 2.0 * np.pi, n)
        plan = np.column_stack([3.0 * np.cos(t), 2.0 * np.sin(t)])
        cars = plan[rng.integers(0, n, m)] + rng.normal(0.0, 0.05, (m, 2))
        a, d = plan[:-1], np.diff(plan, axis=0)
        length2 = np.maximum(np.sum(d * d, axis=1), 1e-300)
        every = best(lambda c=cars, a=a, d=d, w=length2: metrics._all_segments(c, a, d, w, 256))
        blocks = best(lambda c=cars, p=plan: metrics.distance_to_polyline(c, p))
        print(f"distance_to_polyline M = {m:4d}, N = {n:4d}: {blocks * 1e3:7.2f} ms, every "
              f"segment {every * 1e3:7.2f} ms (ratio {blocks / every:.3f})")
    car = Car(0.3, 0.6)
    trackers = []
    for k in range(50):
        t = np.linspace(0.0, 1.0, 1500)
        plan = np.column_stack([(3.0 + 0.02 * k) * np.cos(2.0 * t), 2.0 * np.sin(2.0 * t)])
        trackers.append(PurePursuit(car, plan, np.ones(len(plan)), speed_preview=0.4))
    batch = TrackerBatch(trackers)
    index = rng.integers(0, len(trackers), args.rows)
    x, progress = np.zeros((args.rows, 6)), np.empty(args.rows)
    for r, k in enumerate(index):
        tr = trackers[k]
        i = int(rng.integers(0, len(tr.points) - 300))
        x[r, :2] = tr.points[i] + rng.normal(0.0, 0.05, 2)
        x[r, 2] = math.atan2(tr.seg[i, 1], tr.seg[i, 0])
        progress[r] = tr.arc[i]
    packed = best(lambda: batch.commands(index, x, progress))
    alone = best(lambda: [trackers[k].command(x[r], float(progress[r]))
                          for r, k in enumerate(index)])
    left = int(batch.commands(index, x, progress)["fallback"].sum())
    print(f"kappa_1, {args.rows} rows of 50 plans: TrackerBatch {packed / args.rows * 1e6:6.2f}"
          f" us a row, command() loop {alone / args.rows * 1e6:6.2f} us a row (ratio "
          f"{packed / alone:.3f}); rows left to command(): {left}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
