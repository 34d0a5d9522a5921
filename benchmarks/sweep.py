"""Throughput of ``pathinvariant sweep``: runs/s on Dask workers, and the engine's
overhead against the same runs in one plain loop.

For each scene (paper-circle-center, paper-sinusoid and the spline warehouse-loop of
examples/scenarios), the same N uniform samples (seed 0) are run

- ``loop``: one plain loop of :func:`pathinvariant.sweep.worker.run_batch` in this
  process (after one warm-up run), the baseline;
- ``dask K``: :func:`pathinvariant.sweep.sweep.run_sweep` on a LocalCluster of K
  workers (K = 1 and --workers), timed from the first submit to the last part on disk
  (cluster start-up timed apart; each worker's first run pays its imports).

Figures: runs/s of each; ``overhead`` = dask-1 elapsed / loop elapsed - 1 (the whole
cost of the engine: scheduling, serialization, Parquet parts, worker warm-up); ``busy``
= sum of the runs' wall times / (elapsed x K) (the share of worker time spent in runs);
the time 10,000 starts would take at the dask-K rate. On a shared machine, compare the
ratios of one invocation, not figures across invocations.

Run:

    PYTHONPATH=src python benchmarks/sweep.py [--samples 24] [--workers 2] [SCENE ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from pathinvariant.scenarios.overrides import as_scenario, resolve
from pathinvariant.sweep.engine import Engine, default_batch_size
from pathinvariant.sweep.sampling import cross, sample_starts
from pathinvariant.sweep.store import read_results
from pathinvariant.sweep.sweep import batches_of, run_sweep
from pathinvariant.sweep.worker import run_batch

ROOT = Path(__file__).resolve().parents[1]
SCENES = ["paper-circle-center", "paper-sinusoid",
          str(ROOT / "examples" / "scenarios" / "warehouse-loop.yaml")]


def _loop(scenario, samples, batch: int) -> tuple[float, float]:
    data = scenario.resolved_dict()
    run_batch(data, samples[:1])  # warm-up: imports and first-call costs
    clock = time.perf_counter()
    rows = [r for b in batches_of(samples, batch).values() for r in run_batch(data, b)]
    return time.perf_counter() - clock, sum(r["wall_time"] for r in rows)


def _dask(scenario, samples, workers: int, batch: int) -> tuple[float, float, float]:
    clock = time.perf_counter()
    with Engine(workers=workers) as engine, tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        result = run_sweep(scenario, samples, Path(tmp) / "s", engine=engine,
                           batch_size=batch)
        busy = sum(read_results(result.folder).column("wall_time").to_pylist())
    return started - clock, result.elapsed, busy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", default=SCENES)
    parser.add_argument("--samples", type=int, default=24)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    print(f"{'scene':<22} {'N':>4} {'loop r/s':>9} {'dask1 r/s':>10} "
          f"{'dask' + str(args.workers) + ' r/s':>10} {'overhead':>9} {'busy':>6} "
          f"{'start-up':>9} {'10k starts':>11}")
    for scene in args.scenes:
        scenario = resolve(as_scenario(scene))
        samples = cross(sample_starts(scenario, args.samples, seed=0), seed=0)
        batch = default_batch_size(len(samples), args.workers)
        loop, _ = _loop(scenario, samples, batch)
        _, one, _ = _dask(scenario, samples, 1, batch)
        startup, many, busy = _dask(scenario, samples, args.workers, batch)
        n = len(samples)
        name = Path(scene).stem if scene.endswith(".yaml") else scene
        print(f"{name:<22} {n:>4} {n / loop:>9.2f} {n / one:>10.2f} {n / many:>10.2f} "
              f"{100 * (one / loop - 1):>8.1f}% {busy / (many * args.workers):>6.2f} "
              f"{startup:>8.1f}s {10000 / (n / many) / 60:>9.1f} min", flush=True)


if __name__ == "__main__":
    main()
