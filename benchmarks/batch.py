"""The batched closed loop (issue 13, item 5): cost per start and plant step, and a
whole set of runs batched against the same runs one at a time, in one process.

Random starts of a scenario (``pathinvariant.sweep.sampling.sample_starts``, the sweep's
own sampler and per-sample seeds) are prepared and planned once; then

- ``alone``: each start's ``simulate`` (the single run), the baseline;
- ``batch N``: :func:`pathinvariant.supervisor.batch.simulate_batch` over the first N
  starts (N from ``--sizes``), detached starts not counted (they are printed);

cost per start and plant step [us] = simulation wall time / (starts x plant steps).
With ``--runs``, also ``pathinvariant.run_many`` on the starts, batched and not (planning,
simulation and metrics: what a sweep's worker does), with the ratio. Agreement: the
largest |z_batch - z_alone| and |u_batch - u_alone| over the batched starts.

    PYTHONPATH=src python benchmarks/batch.py [--scenario paper-circle-center]
        [--sizes 10,100,1000] [--planned 100] [--runs 0] [--seed 0]

Equality to the last bit needs numpy's tan, pow and atan2 to be libm's: on an AVX-512
machine run with ``NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL"`` (numpy >= 2.4 names).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def prepared(scenario_name: str, count: int, seed: int):
    from pathinvariant.pipeline import _prepare
    from pathinvariant.scenarios.overrides import as_scenario
    from pathinvariant.sweep.sampling import cross, sample_starts

    scenario = as_scenario(scenario_name)
    samples = cross(sample_starts(scenario, count * 2, seed=seed, clearance=0.05), seed=seed)
    out, arguments = [], []
    for sample in samples:
        try:
            out.append(_prepare(scenario, **sample.run_arguments()))
        except Exception:  # noqa: BLE001 - no plan: not a run to time
            continue
        arguments.append(sample.run_arguments())
        if len(out) == count:
            break
    return scenario, out, arguments


def results(run) -> dict:
    """A run's metrics without the wall-clock ones."""
    return {k: v for k, v in run.metrics.to_dict().items()
            if k not in ("planner_time", "shortcut_time")}


def main(argv=None) -> int:
    from pathinvariant.pipeline import _simulate, run_many
    from pathinvariant.supervisor.batch import simulate_batch

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-circle-center")
    parser.add_argument("--sizes", default="10,100,1000")
    parser.add_argument("--runs", type=int, default=0,
                        help="also run_many on this many starts, batched and alone")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planned", type=int, default=None,
                        help="plan only this many starts and repeat them up to the "
                             "largest size (planning 1000 starts takes minutes)")
    args = parser.parse_args(argv)
    sizes = [int(v) for v in args.sizes.split(",")]
    clock = time.perf_counter()
    scenario, runs, arguments = prepared(args.scenario, args.planned or max(sizes), args.seed)
    print(f"{len(runs)} starts prepared and planned in {time.perf_counter() - clock:.1f} s")
    runs = [runs[i % len(runs)] for i in range(max(sizes))]
    resolved = runs[0][0]
    sim = resolved.simulation
    options = dict(sim.simulate_options(), max_jumps=sim.max_jumps)
    span = (0.0, float(sim.duration))
    baseline = min(sizes)
    clock = time.perf_counter()
    alone = [_simulate(r[0], r[1], None) for r in runs[:baseline]]
    elapsed = time.perf_counter() - clock
    steps = alone[0].n_steps
    per_alone = elapsed / (baseline * steps) * 1e6
    print(f"plant steps per run: {steps}")
    print(f"alone     N = {baseline:5d}: {per_alone:7.3f} us per start and step "
          f"({elapsed / baseline:.3f} s per run)")
    for n in sizes:
        clock = time.perf_counter()
        batch = simulate_batch([r[1].system for r in runs[:n]], [r[1].z0 for r in runs[:n]],
                               span, **options)
        elapsed = time.perf_counter() - clock
        kept = [i for i, s in enumerate(batch) if s is not None]
        per = elapsed / (max(len(kept), 1) * steps) * 1e6
        dz = du = 0.0
        for i in kept[:baseline]:
            if i < len(alone):
                dz = max(dz, float(np.abs(batch[i].x - alone[i].x).max()))
                du = max(du, float(np.abs(batch[i].u - alone[i].u).max()))
        print(f"batch     N = {n:5d}: {per:7.3f} us per start and step, ratio to alone "
              f"{per / per_alone:.3f}; detached {n - len(kept)}; "
              f"max |dz| {dz:.2e}, max |du| {du:.2e} (first {baseline})")
        del batch
    if args.runs:
        subset = arguments[: args.runs]
        clock = time.perf_counter()
        ones = run_many(scenario, subset, batch=False)
        t_alone = time.perf_counter() - clock
        clock = time.perf_counter()
        many = run_many(scenario, subset)
        t_batch = time.perf_counter() - clock
        same = sum(results(a) == results(b) for a, b in zip(many, ones, strict=True)
                   if not isinstance(a, Exception) and not isinstance(b, Exception))
        print(f"run_many {len(subset)} starts (planning + simulation + metrics): alone "
              f"{t_alone:.1f} s, batched {t_batch:.1f} s, ratio {t_batch / t_alone:.3f}; "
              f"metrics identical (wall-clock times aside) in {same}/{len(subset)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
