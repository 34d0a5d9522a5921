"""One sample -> one result row: one :func:`pathinvariant.run`, judged.

This is what the engine's workers execute, a batch at a time (:func:`run_batch`). The
run is exactly ``run(scenario, start=..., seed=..., settings=...)`` of the sample
(:meth:`Sample.run_arguments`), the same call as ``pathinvariant run --start --seed``.
A run that cannot start (no first plan, a start the scenario refuses) or that raises is a
row with its class, never a crash of the sweep.
"""

from __future__ import annotations

import json
import time

__all__ = ["evaluate", "run_batch", "sample_row"]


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
    from pathinvariant.pipeline import PlanningError, run
    from pathinvariant.scenarios.base import ScenarioError
    from pathinvariant.sweep.outcome import judge_failure, judge_run

    clock = time.perf_counter()
    try:
        result = run(scenario, **sample.run_arguments())
    except PlanningError as exc:
        outcome = judge_failure(exc, scenario.simulation.duration)
        row = sample_row(sample, outcome, lemma1=exc.setup.lemma1,
                         wall_time=time.perf_counter() - clock)
        row["planner_message"] = exc.result.message
        return row, None
    except ScenarioError as exc:
        outcome = judge_failure(exc, scenario.simulation.duration)
        return sample_row(sample, outcome, wall_time=time.perf_counter() - clock), None
    except Exception as exc:  # noqa: BLE001 - reported as the row's class "error"
        outcome = judge_failure(exc, scenario.simulation.duration)
        return sample_row(sample, outcome, wall_time=time.perf_counter() - clock), None
    outcome = judge_run(result)
    row = sample_row(sample, outcome, metrics=result.metrics, lemma1=result.setup.lemma1,
                     wall_time=time.perf_counter() - clock)
    return row, result


def run_batch(scenario_data: dict, samples: list) -> list[dict]:
    """The rows of a batch of samples of one scenario (a resolved scenario dict)."""
    from pathinvariant.scenarios.scenario import Scenario

    scenario = Scenario.from_dict(scenario_data, source="sweep")
    return [evaluate(scenario, sample)[0] for sample in samples]
