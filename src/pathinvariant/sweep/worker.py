"""One sample -> one result row: one :func:`pathinvariant.run`, judged.

This is what the engine's workers execute, a batch at a time (:func:`run_batch`; with
``pathinvariant sweep --lockstep``, :func:`run_batch_lockstep`, the same rows from the
batch's runs simulated together). The
run is exactly ``run(scenario, start=..., seed=..., settings=...)`` of the sample
(:meth:`Sample.run_arguments`), the same call as ``pathinvariant run --start --seed``.
A run that cannot start (no first plan, a start the scenario refuses) or that raises is a
row with its class, never a crash of the sweep.
"""

from __future__ import annotations

import json
import time

__all__ = ["evaluate", "failure_row", "run_batch", "run_batch_lockstep", "run_row",
           "sample_row"]


def sample_row(sample, outcome, *, metrics=None, lemma1=None, wall_time: float = 0.0) -> dict:
    """The row of a sample (see :func:`pathinvariant.sweep.store.result_schema`)."""
    from pathinvariant.analysis.metrics import Metrics

    x, y, heading, steer = (tuple(sample.start) + (0.0,))[:4]
    row = {"sample": sample.index, "seed": sample.seed, "x": x, "y": y,
           "heading": heading, "steer": steer,
           "settings": json.dumps(dict(sample.settings)) if sample.settings else "",
           "outcome": outcome.outcome, "reason": outcome.reason,
           "claims_met": outcome.met, "claims_failed": outcome.failed,
           **{f"claim_{k}": v for k, v in outcome.claims.items()},
           **{f"margin_{k}": v for k, v in outcome.margins.items()},
           "lemma1_at_start": None if lemma1 is None else all(h.holds for h in lemma1),
           "lemma1_failed": None if lemma1 is None else [h.name for h in lemma1
                                                          if not h.holds],
           "wall_time": wall_time}
    values = metrics.to_dict() if metrics is not None else dict.fromkeys(Metrics.describe())
    for name, value in values.items():
        row[name] = list(value) if isinstance(value, tuple) else value
    return row


def evaluate(scenario, sample) -> tuple[dict, object]:
    """Run one sample and judge it; returns (row, the Run or None)."""
    from pathinvariant.pipeline import run

    clock = time.perf_counter()
    try:
        result = run(scenario, **sample.run_arguments())
    except Exception as exc:  # noqa: BLE001 - reported as the row's class
        return failure_row(scenario, sample, exc, time.perf_counter() - clock), None
    return run_row(sample, result, time.perf_counter() - clock), result


def run_row(sample, result, wall_time: float) -> dict:
    """The row of a sample whose run finished (judged: :func:`judge_run`)."""
    from pathinvariant.sweep.outcome import judge_run

    return sample_row(sample, judge_run(result), metrics=result.metrics,
                      lemma1=result.setup.lemma1, wall_time=wall_time)


def failure_row(scenario, sample, exc: Exception, wall_time: float) -> dict:
    """The row of a sample whose run could not start (no first plan, a start the
    scenario refuses) or raised: its class, never a crash of the sweep."""
    from pathinvariant.pipeline import PlanningError
    from pathinvariant.sweep.outcome import judge_failure

    outcome = judge_failure(exc, scenario.simulation.duration)
    if isinstance(exc, PlanningError):
        row = sample_row(sample, outcome, lemma1=exc.setup.lemma1, wall_time=wall_time)
        row["planner_message"] = exc.result.message
        return row
    return sample_row(sample, outcome, wall_time=wall_time)


def run_batch(scenario_data: dict, samples: list) -> list[dict]:
    """The rows of a batch of samples of one scenario (a resolved scenario dict)."""
    from pathinvariant.scenarios.scenario import Scenario

    scenario = Scenario.from_dict(scenario_data, source="sweep")
    return [evaluate(scenario, sample)[0] for sample in samples]


def run_batch_lockstep(scenario_data: dict, samples: list) -> list[dict]:
    """:func:`run_batch` with the batch's runs simulated together
    (:func:`pathinvariant.pipeline.run_many`): the same rows, but ``wall_time`` is
    the run's planning, its share of the batch's simulation and its metrics (a failed
    start: its share of the rest of the batch's time)."""
    from pathinvariant.pipeline import run_many
    from pathinvariant.scenarios.scenario import Scenario

    scenario = Scenario.from_dict(scenario_data, source="sweep")
    clock = time.perf_counter()
    results = run_many(scenario, [sample.run_arguments() for sample in samples])
    elapsed = time.perf_counter() - clock
    finished = [r for r in results if not isinstance(r, Exception)]
    failed = len(results) - len(finished)
    rest = max(elapsed - sum(r.timings.total for r in finished), 0.0) / max(failed, 1)
    return [failure_row(scenario, sample, result, rest) if isinstance(result, Exception)
            else run_row(sample, result, result.timings.total)
            for sample, result in zip(samples, results, strict=True)]
