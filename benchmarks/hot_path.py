"""Per-call cost of the paths and kappa_0, per-step cost of the closed loop, and the CLI
as a process (issue 13, items 1, 3 and 6), with a baseline in the same run.

Figures (per call: best of 7 repeats of a timed loop, CPU time of this process,
``time.process_time``, so that other processes on a shared machine count less; runs:
best of 3 wall times after a warm-up):

- projection of one point, cold (``path.foot(y)``) and warm-started
  (``path.foot(y, near=previous)``, the point moving 2.5 mm a call as at 0.5 m/s and
  200 Hz), on the paper sinusoid, an ellipse and a 25-waypoint spline;
- kappa_0 one call on a circle, the paper sinusoid and the 25-waypoint spline: alone
  (projecting for itself where pi is a projection) and with the step's shared foot;
- paths + kappa_0 per closed-loop step under kappa_0: the guards' projection plus
  kappa_0 (warm projection + kappa_0 given the foot; the tree before: a cold projection
  + kappa_0 projecting again);
- closed-loop step [us] = simulation time / steps of ``paper-sinusoid`` and of the
  spline scene (benchmarks/data/spline-scene.yaml: paper-sinusoid with the path a spline
  through 25 waypoints of sin), and the same run's total;
- ``pathinvariant run paper-sinusoid --no-figures`` as a process (best of 5 wall
  times) and ``python -c "import pathinvariant.cli"``.

Baselines measured in the same process: ``flop`` (math.cos and two float operations),
``numpy`` (np.cos of a 6-vector). With ``--baseline-src DIR`` the whole script also runs
on another source tree (e.g. a checkout of the commit before issue 13:
``git worktree add /tmp/base c5af49e`` and ``--baseline-src /tmp/base/src``), the two
interleaved, and a table of all with the ratios is printed (``--baseline-src`` may be
repeated: e.g. c5af49e and main before a merge).

    PYTHONPATH=src python benchmarks/hot_path.py [--baseline-src DIR ...] [--rounds 2]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPLINE_SCENE = HERE / "data" / "spline-scene.yaml"


def best_us(fun, number, repeat=7):
    """Best of ``repeat`` CPU times of ``number`` calls, per call [us]."""
    return min(timeit.repeat(fun, number=number, repeat=repeat,
                             timer=time.process_time)) / number * 1e6


def accepts(fun, keyword):
    import inspect

    try:
        return keyword in inspect.signature(fun).parameters
    except (TypeError, ValueError):
        return False


def measure_calls() -> dict:
    import numpy as np
    from local_controller import kappa_0_cases  # benchmarks/: the same kappa_0 cases

    from pathinvariant.paths import Ellipse, Sinusoid, Spline

    out = {}
    six = np.linspace(0.0, 1.0, 6)
    out["baseline flop [us]"] = best_us(lambda: math.cos(0.3) * 2.0 + 1.0, 200000)
    out["baseline numpy call [us]"] = best_us(lambda: np.cos(six), 100000)
    xs = np.linspace(0.0, 25.0, 25)
    spline = Spline(np.column_stack([xs, np.sin(xs)]))
    sinusoid = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    ellipse = Ellipse(2.0, 1.0, rotation=0.4)
    # a point 5 cm off the path, moving 2.5 mm per call along it
    for name, path, lam in (("sinusoid", sinusoid, 3.0), ("ellipse", ellipse, 0.4),
                            ("spline25", spline, 3.0)):
        y = path.point(lam) + 0.05 * path.normal(lam)
        step = 0.0025 * path.tangent(lam)
        out[f"projection cold {name} [us]"] = best_us(lambda p=path, q=y: p.foot(q), 500)
        if accepts(path.foot, "near"):
            near = path.foot(y, near=path.foot(y))
            moved = y + step
            out[f"projection warm {name} [us]"] = best_us(
                lambda p=path, q=moved, n=near: p.foot(q, near=n), 500)
    for name, (kappa_0, x) in kappa_0_cases().items():
        out[f"kappa_0 {name} alone [us]"] = best_us(lambda k=kappa_0, s=x: k(0.3, s), 2000)
        if accepts(kappa_0.__call__, "foot"):
            foot = kappa_0.path.foot(x[:2])
            out[f"kappa_0 {name} with shared foot [us]"] = best_us(
                lambda k=kappa_0, s=x, f=foot: k(0.3, s, foot=f), 2000)
    return out


def timed_run(source: str) -> tuple[float, float, int]:
    """(simulation time without planning [s], total in process [s], steps) of one run
    through ``pathinvariant.run`` (wall times: the pipeline's ``Timings``); a baseline
    tree before the pipeline (c5af49e) runs the same scenario through its
    ``analysis.closed_loop_run`` instead."""
    import pathinvariant

    clock = time.perf_counter()
    if hasattr(pathinvariant, "run"):
        run = pathinvariant.run(source)
        end = time.perf_counter()
        replanning = run.metrics.planner_time - run.timings.first_plan
        return run.timings.simulate - replanning, end - clock, run.solution.n_steps
    from pathinvariant.analysis.closed_loop_run import build_closed_loop, run_closed_loop

    from pathinvariant.scenarios import load_scenario

    setup = build_closed_loop(load_scenario(source))
    built = time.perf_counter()
    run = run_closed_loop(setup)
    end = time.perf_counter()
    simulate = end - built - run.metrics["planner"]["time_s"]
    return simulate, end - clock, run.solution.n_steps


def measure_closed_loop(repeat: int = 3) -> dict:
    out = {}
    for label, source in (("paper-sinusoid", "paper-sinusoid"),
                          ("spline scene", str(SPLINE_SCENE))):
        sims, totals, steps = [], [], 0
        for _ in range(repeat + 1):  # the first is a warm-up
            simulate, total, steps = timed_run(source)
            sims.append(simulate)
            totals.append(total)
        out[f"closed-loop step {label} [us]"] = 1e6 * min(sims[1:]) / steps
        out[f"closed-loop run {label} in process [s]"] = min(totals[1:])
    return out


def measure_process(src: str, repeat: int = 5) -> dict:
    env = dict(os.environ, PYTHONPATH=src)

    def wall(args):
        times = []
        for _ in range(repeat):
            # a fresh output folder each time (no --force: the baseline tree lacks it)
            with tempfile.TemporaryDirectory(prefix="hot-path-") as tmp:
                command = [a.replace("{out}", str(Path(tmp) / "run")) for a in args]
                clock = time.perf_counter()
                subprocess.run([sys.executable, *command], env=env, check=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                times.append(time.perf_counter() - clock)
        return min(times)

    return {
        "process: import pathinvariant.cli [s]": wall(["-c", "import pathinvariant.cli"]),
        "process: run paper-sinusoid --no-figures [s]": wall(
            ["-m", "pathinvariant", "run", "paper-sinusoid", "--no-figures", "--out", "{out}"]),
    }


def per_step(figures: dict) -> dict:
    """What paths and kappa_0 cost a closed-loop step under kappa_0: the guards' foot and
    kappa_0. With a shared foot: one warm projection and kappa_0 given it; without (the
    tree before): a cold projection for the guards and kappa_0 projecting again."""
    out = {}
    for name in ("sinusoid", "spline25"):
        warm = figures.get(f"projection warm {name} [us]")
        shared = figures.get(f"kappa_0 {name} with shared foot [us]")
        if warm is not None and shared is not None:
            total = warm + shared
        else:
            total = figures[f"projection cold {name} [us]"] + figures[f"kappa_0 {name} alone [us]"]
        out[f"paths + kappa_0 per step {name} [us]"] = total
    return out


def collect(src: str) -> dict:
    figures = measure_calls()
    figures.update(per_step(figures))
    figures.update(measure_closed_loop())
    figures.update(measure_process(src))
    return figures


def main(argv=None) -> int:
    from trees import interleaved, print_comparison, tree_options, trees_of  # benchmarks/

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    tree_options(parser, rounds=2)
    args = parser.parse_args(argv)
    if args.json:  # a child run: print the figures of this tree
        print(json.dumps(collect(os.environ["PYTHONPATH"])))
        return 0

    trees = trees_of(args.baseline_src, str(HERE.parent / "src"))
    results = interleaved(__file__, trees, args.rounds)
    print(f"best of {args.rounds} interleaved rounds; CPU time per call (best of 7), wall "
          f"time of runs (best of 3) and processes (best of 5)")
    print_comparison(results, trees, width=48, digits=3)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
