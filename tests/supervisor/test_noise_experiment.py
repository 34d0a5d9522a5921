"""The core of examples/noise_hysteresis.py: scenario variants, the plain threshold,
the switch count and the distance after the last capture."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from pathinvariant.scenarios import ScenarioError, load_scenario
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, SwitchingRule

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "noise_hysteresis.py"


@pytest.fixture(scope="module")
def experiment():
    spec = importlib.util.spec_from_file_location("noise_hysteresis", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_noisy_scenario_sets_noise_seed_and_rate(experiment):
    base = load_scenario("paper-circle-center")
    s = experiment.noisy_scenario(base, position=0.02, heading=0.03, seed=5, duration=4.0,
                                  control_rate=50.0)
    assert (s.noise.position, s.noise.heading, s.noise.steer, s.noise.seed) == (
        0.02, 0.03, 0.0, 5)
    assert s.simulation.duration == 4.0
    assert s.simulation.step == pytest.approx(0.02)
    assert s.path == base.path and s.obstacles == base.obstacles
    assert base.noise.position == 0.0  # the base scenario is unchanged


def test_noisy_scenario_is_validated(experiment):
    base = load_scenario("paper-circle-center")
    with pytest.raises(ScenarioError, match=r"noise\.position.*-0\.1"):
        experiment.noisy_scenario(base, position=-0.1, heading=0.0, seed=0)


def test_plain_threshold_keeps_the_other_bands(experiment):
    rule = SwitchingRule(tube=0.2, c0=0.9, c10=0.5, heading_enter=0.4, heading_exit=1.0,
                         speed_enter=0.1, speed_exit=0.02)
    plain = experiment.plain_threshold(rule, 0.7)
    assert not plain.hysteresis
    assert plain.enter_distance == plain.leave_distance == pytest.approx(0.14)
    assert (plain.heading_enter, plain.heading_exit, plain.speed_enter, plain.speed_exit,
            plain.tube) == (0.4, 1.0, 0.1, 0.02, 0.2)
    with pytest.raises(ValueError, match="plain threshold"):
        experiment.plain_threshold(rule, 1.2)


def test_distance_after_last_capture(experiment):
    q = np.array([GLOBAL, GLOBAL, LOCAL, LOCAL, GLOBAL, LOCAL, LOCAL])
    distance = np.array([1.0, 0.5, 0.1, 0.3, 0.2, 0.1, 0.05])
    run = SimpleNamespace(table={"q": q, "distance": distance})
    assert experiment.distance_after_last_capture(run).tolist() == [0.1, 0.05]
    run.table["q"] = np.array([LOCAL] * 7)
    assert len(experiment.distance_after_last_capture(run)) == 7
    run.table["q"] = q.copy()
    run.table["q"][-1] = GLOBAL
    assert len(experiment.distance_after_last_capture(run)) == 0


def test_without_noise_both_variants_switch_once(experiment):
    """Theorem 1 without noise: from the circle's centre, one switch into kappa_0 for the
    hysteresis and for a plain threshold alike (chattering needs noise)."""
    base = load_scenario("paper-circle-center")
    s = experiment.noisy_scenario(base, position=0.0, heading=0.0, seed=0, duration=10.0)
    hysteresis = experiment.run_once(s)
    rule = hysteresis["run"].setup.rule
    plain = experiment.run_once(s, experiment.plain_threshold(rule, rule.c0))
    for record in (hysteresis, plain):
        q = record["run"].table["q"]
        assert record["switches"] == int(np.sum(np.diff(q) != 0)) == 1
        assert record["replans"] == 0 and record["final_mode"] == "kappa_0"
        assert record["after_max"] <= record["max_in_local"] < rule.leave_distance
    assert plain["run"].setup.rule.hysteresis is False


def _summary(switches, local_max=0.1):
    records = [{"switches": n, "jumps": n, "replans": n // 2, "termination": "t_end",
                "final_mode": "kappa_0", "after_min": 0.0, "after_median": 0.0,
                "after_max": 0.1, "max_in_local": local_max, "final_distance": 0.0,
                "converged": False, "min_clearance": 1.0, "wall_s": 1.0} for n in switches]
    return records


def test_verdict_reads_the_numbers(experiment):
    def verdict(hyst, plain, local_max=0.1):
        summaries = {"hysteresis": experiment.summarize(_summary(hyst, local_max)),
                     "plain c=0.5": experiment.summarize(_summary(plain))}
        return experiment.verdict(summaries, leave_distance=0.18, position_noise=0.02)

    assert verdict([1, 1, 1], [1, 9, 20]).startswith("VERDICT: hysteresis stays bounded")
    assert "2 of 3 runs" in verdict([1, 1, 1], [1, 9, 20])
    assert verdict([1, 1], [1, 1]).startswith("VERDICT: NOT shown")
    partly = verdict([1, 3], [9, 20], local_max=0.15)
    assert partly.startswith("VERDICT: only partly shown")
    assert "0.030 m = 1.5 noise std" in partly
