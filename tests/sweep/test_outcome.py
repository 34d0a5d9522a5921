"""Each run judged against Theorem 1 and Lemma 1: claims, margins and classes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import pathinvariant as pi
from pathinvariant.sweep.outcome import CLAIMS, OUTCOMES, judge_failure, judge_run
from pathinvariant.sweep.sampling import Sample
from pathinvariant.sweep.worker import evaluate


@pytest.fixture(scope="module")
def on_path():
    """A start on the path meeting Lemma 1, continuous kappa_0: every claim holds."""
    return pi.run("paper-local-circle", duration=10.0)


def _with(run, **metrics):
    return dataclasses.replace(run, metrics=dataclasses.replace(run.metrics, **metrics))


def test_a_run_that_meets_lemma_1_meets_every_claim(on_path):
    outcome = judge_run(on_path)
    assert outcome.outcome == "ok", outcome.reason
    assert outcome.failed == []
    assert outcome.claims["inside_workspace"] is None  # this scene has no workspace
    assert set(outcome.met) == set(CLAIMS) - {"inside_workspace"}
    for name in outcome.met:
        assert outcome.margins[name] >= 0, name
    m = on_path.metrics
    assert outcome.margins["at_most_two_jumps"] == 2 - m.jumps == 2
    assert outcome.margins["speed_positive_local"] == m.min_speed_local
    assert outcome.margins["steer_within_limit"] == m.steer_limit - m.max_abs_steer
    assert outcome.margins["converged"] == math.log10(1e-6 / m.max_distance_final_window)


@pytest.mark.parametrize(("change", "name", "claim", "words"), [
    ({"min_obstacle_clearance": -0.01, "collision": True}, "collision", "no_collision",
     "-0.01 m"),
    ({"overdue_replans": 2, "jumps": 4}, "assumption3", "at_most_two_jumps",
     "Assumption 3"),
    ({"jumps": 3}, "too_many_jumps", "at_most_two_jumps", "Theorem 1's bound"),
    ({"max_abs_steer": 0.7}, "steer_limit", "steer_within_limit", "0.7 > 0.6 rad"),
    ({"min_speed_local": -0.1}, "speed", "speed_positive_local", "velocity condition"),
    ({"termination_cause": "max_jumps"}, "incomplete", "complete", "max_jumps"),
    ({"non_finite_inputs": 3}, "numerical", None, "3 non-finite inputs"),
    ({"path_end_reached": True}, "path_end", None, "Assumption 1"),
    ({"failed_plans": 1, "planner_message": "budget"}, "replan_failed", None, "budget"),
    ({"overdue_replans": 2, "off_plan_replans": 1, "jumps": 4}, "assumption3",
     "at_most_two_jumps", "1 of them because the car strayed supervisor.tracking_bound"),
    ({"overdue_replans": 1, "off_plan_replans": 1, "jumps": 3}, "too_many_jumps",
     "at_most_two_jumps", "3 jumps"),
])
def test_each_failure_gets_its_class_its_hypothesis_and_a_failed_claim(
        on_path, change, name, claim, words):
    outcome = judge_run(_with(on_path, **change))
    assert outcome.outcome == name and words in outcome.reason
    hypothesis = OUTCOMES[name][1]
    assert f"[violated: {hypothesis}]" in outcome.reason
    if claim is not None:
        assert outcome.claims[claim] is False and outcome.margins[claim] <= 0


def test_a_stop_at_the_end_that_did_not_come_to_rest_on_the_path_says_so(on_path):
    """paper-sinusoid (23.8318, -2.837, -3.067), seed 4038831694: captured 1.94 s before
    the end of the path, the terminal phase took over and the car came to rest 4.7e-6 m
    from the end point; it was reported as kappa_0 settling late ("settled at None s")."""
    outcome = judge_run(_with(on_path, final_mode="kappa_end", stopped_at_end=False,
                              distance_at_rest=4.68e-6, speed_at_end=1e-14,
                              final_distance=4.68e-6, terminal_time=5.85, capture_time=3.91,
                              converged=False))
    assert outcome.outcome == "not_stopped"
    assert "4.68e-06 m from the end point" in outcome.reason
    assert "1.94 s after the capture" in outcome.reason


def test_invariance_is_judged_from_the_moment_the_car_is_on_the_path(on_path):
    # oracle: once xi = 0, a distance of 1e-5 m later breaks invariance by one decade
    table = dict(on_path.table)
    xi = np.abs(np.column_stack([table["xi1"], table["xi2"], table["xi3"]]))
    on = int(np.flatnonzero(np.all(xi <= 1e-6, axis=1))[0])
    assert on < len(xi) - 2
    distance = table["distance"].copy()
    distance[-1] = 1e-5
    table["distance"] = distance
    outcome = judge_run(dataclasses.replace(on_path, table=table))
    assert outcome.claims["invariant"] is False
    assert outcome.margins["invariant"] == pytest.approx(-1.0, abs=1e-12)
    assert outcome.outcome == "residual" and "1e-05 m" in outcome.reason
    # a crossing of the path (distance ~0 but xi2 != 0) is not being on it
    table["xi2"] = np.full_like(table["xi2"], 0.1)
    assert judge_run(dataclasses.replace(on_path, table=table)).claims["invariant"] is None


EDGE_START = Sample(0, (0.305375, 1.74029, 1.984566, 0.0), 3141116543)


def _forward_only(scenario):
    return scenario.model_copy(
        update={"planner": scenario.planner.model_copy(update={"reverse_speed": 0.0})})


def test_no_first_plan_is_a_class_not_a_crash():
    # a start 0.26 m below the workspace edge, heading at it: a forward-only car with
    # turning radius 0.44 m has nowhere to go
    scenario = _forward_only(pi.load_scenario("paper-circle-center"))
    row, run = evaluate(scenario, EDGE_START)
    assert run is None and row["outcome"] == "no_plan_exists"
    assert row["claim_complete"] is False and row["margin_complete"] == -30.0
    assert "every branch retired" in row["reason"] and "Problem 2" in row["reason"]
    assert row["lemma1_at_start"] is False and "tube" in row["lemma1_failed"]
    assert row["jumps"] is None and row["planner_message"].startswith(
        "no motion into the target set") and "the search got stuck" in row["planner_message"]


def test_with_reverse_gear_the_start_facing_the_edge_meets_every_claim():
    # issue 9, item 1: the car backs away from the edge, then drives to the path
    row, run = evaluate(pi.load_scenario("paper-circle-center"), EDGE_START)
    assert row["outcome"] == "ok", row["reason"]
    assert any(np.any(states[:, 4] < 0) for states in run.plan_states)  # it reversed
    assert run.metrics.min_speed < 0 < run.metrics.min_speed_local


def test_a_start_the_scenario_refuses_is_classified():
    scenario = pi.load_scenario("paper-circle-center")
    row, _ = evaluate(scenario, Sample(0, (1.1, 0.1, 0.0, 0.0), 1))  # inside box 0
    assert row["outcome"] == "invalid_start" and "obstacle" in row["reason"]
    assert all(row[f"claim_{name}"] is None for name in CLAIMS)


def test_an_exception_is_reported_as_an_error_with_its_message():
    outcome = judge_failure(ZeroDivisionError("division by zero"), 30.0)
    assert outcome.outcome == "error"
    assert outcome.reason.endswith("ZeroDivisionError: division by zero")
