"""Cost of one call of the sampled-data kappa_0 (control/sampled.py) at 200, 100 and 20 Hz,
against the target of issues 10 and 13 (<= 100 us a call at 100 Hz), with baselines
measured in the same process: the continuous kappa_0 call and the unit ``flop`` (one
``math.cos`` and two float operations), so that runs on busy machines compare.

Each call is timed alone (kappa_0 projects the position itself) and with the step's
shared foot (``foot=``, a :class:`FootTracker`'s, as the closed loop calls it), on a
circle, a sinusoid, an ellipse and a 25-waypoint spline (whose s is a projection at every
predicted sample; 200 Hz is paper-sinusoid's rate). The states are those of a settled
run (on the path, at the nominal speed), where the chord-Newton iteration takes its usual
number of iterations. Figures are CPU time per call, the best of 7 loops.

With ``--baseline-src DIR`` (repeatable) the script also runs on other source trees
(e.g. ``git worktree add /tmp/base 4f84a93``, ``--baseline-src /tmp/base/src``), each in
a child process, the trees interleaved over ``--rounds``, and prints the ratios.

    PYTHONPATH=src python benchmarks/sampled_controller.py [--baseline-src DIR] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
from trees import interleaved, print_comparison, tree_options, trees_of

from pathinvariant.car import Car
from pathinvariant.control import LocalController
from pathinvariant.control.sampled import SampledLocalController
from pathinvariant.paths import Circle, Ellipse, FootTracker, Sinusoid, Spline

CAR = Car(0.3, 0.6)
CASES = (("circle", lambda: Circle(1.5), 0.3),
         ("sinusoid", lambda: Sinusoid(1.0, 1.0, x_range=(0.0, 60.0)), 1.0),
         ("ellipse", lambda: Ellipse(3.0, 1.5, rotation=0.3), 0.3),
         ("spline25", lambda: Spline(np.column_stack([np.linspace(0.0, 25.0, 25),
                                                      np.sin(np.linspace(0.0, 25.0, 25))])),
          3.0))


def best_us(fun, number, repeat=7):
    """CPU time per call [us], the best of ``repeat`` loops of ``number`` calls."""
    best = math.inf
    for _ in range(repeat):
        start = time.process_time()
        for _ in range(number):
            fun()
        best = min(best, time.process_time() - start)
    return best / number * 1e6


def on_path(path, lam):
    p, d1 = path.point(lam), path.point(lam, 1)
    return np.array([p[0], p[1], math.atan2(d1[1], d1[0]),
                     math.atan(float(path.curvature(lam)) * CAR.wheelbase), 0.0, 0.0])


def collect() -> dict:
    """The figures of the tree on PYTHONPATH."""
    x = 0.3
    out = {"flop (cos + 2 ops) [us]": best_us(lambda: math.cos(x) * 1.5 + 0.25, 20000)}
    for name, make, lam in CASES:
        path = make()
        k0 = LocalController(CAR, path, 1.0)
        state = on_path(path, lam)
        state[0] += 1e-7  # a settled run's residual
        feet = FootTracker(path)  # its second foot carries the warm start's clearance
        feet(state[:2] - 1e-4)
        foot = feet(state[:2])
        out[f"{name}: continuous kappa_0 [us]"] = best_us(lambda k0=k0, s=state: k0(0.0, s), 200)
        for rate in (200, 100, 20):
            kappa = SampledLocalController(k0, 1.0 / rate)
            number = 50 if rate == 20 else 200
            out[f"{name} {rate} Hz: sampled alone [us]"] = best_us(
                lambda k=kappa, s=state: k(0.0, s), number)
            out[f"{name} {rate} Hz: sampled, step's foot [us]"] = best_us(
                lambda k=kappa, s=state, f=foot: k(0.0, s, foot=f), number)
            out[f"{name} {rate} Hz: iterations"] = kappa.evaluate(0.0, state).iterations
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    tree_options(parser, rounds=1)
    args = parser.parse_args(argv)
    if args.json:  # a child run: print the figures of this tree
        print(json.dumps(collect()))
        return 0
    trees = trees_of(args.baseline_src, str(Path(__file__).resolve().parent.parent / "src"))
    results = interleaved(__file__, trees, args.rounds)
    print(f"best of {args.rounds} interleaved round(s); CPU time per call, best of 7 "
          f"loops; target <= 100 us a call at 100 Hz")
    print_comparison(results, trees, width=44, digits=2,
                     mark=lambda key, now: ("ok" if now <= 100 else "over")
                     if "100 Hz: sampled" in key else "")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
