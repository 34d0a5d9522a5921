"""Falsification: differential evolution over starts, uniform comparison, replayable
counterexamples. Evaluated through an in-process engine with the Engine's interface
(the Dask engine itself is tested in test_sweep_resume.py)."""

from __future__ import annotations

import math

import pytest

import pathinvariant as pi
from pathinvariant.scenarios import load_scenario
from pathinvariant.scenarios.overrides import apply_overrides, resolve
from pathinvariant.sweep.falsify import falsify, margin_scales, robustness
from pathinvariant.sweep.outcome import judge_run


class InProcessEngine:
    """The Engine's map, one batch after another in this process."""

    worker_count = 1

    def map(self, function, batches, *arguments):
        for key, batch in batches.items():
            yield key, function(*arguments, batch)


SCENE = resolve(apply_overrides(load_scenario("paper-circle-outside"), duration=1.0))


@pytest.fixture(scope="module")
def found(tmp_path_factory):
    out = tmp_path_factory.mktemp("falsify")
    return out, falsify(SCENE, engine=InProcessEngine(), budget=30, out=out, seed=2)


def test_the_optimizer_spends_its_budget_and_uniform_sampling_the_same_runs(found):
    out, result = found
    s = result.summary
    assert s["optimizer"]["candidates"] == 30 and s["optimizer"]["generations"] == 2
    runs = s["methods"]["optimizer"]["runs"]
    assert 0 < runs <= 30 and s["methods"]["uniform"]["runs"] == runs
    assert [r["sample"] for r in result.rows["optimizer"]] == list(range(runs))
    scales = margin_scales(SCENE)
    best = min(robustness(r, scales, s["claims"]) for r in result.rows["optimizer"])
    assert s["optimizer"]["best_robustness"] <= best  # DE keeps the best it evaluated
    assert (out / "falsify.md").read_text().count("| `") >= len(s["claims"])
    assert (out / "optimizer.parquet").is_file() and (out / "uniform.parquet").is_file()


def test_every_counterexample_replays_to_its_class(found):
    out, result = found
    assert result.counterexamples, "a 1 s horizon leaves starts off the path"
    for file in result.counterexamples:
        method, name, sample = file.stem.split("-", 2)
        row = next(r for r in result.rows[method] if r["sample"] == int(sample))
        assert row["outcome"] == name
        if name.startswith("no_plan") or name.startswith("planner"):
            with pytest.raises(pi.pipeline.PlanningError):
                pi.run(file)
            continue
        replay = pi.run(file)
        assert judge_run(replay).outcome == name
        assert replay.metrics.final_distance == row["final_distance"]


def test_robustness_is_the_smallest_scaled_margin():
    scales = margin_scales(SCENE)
    assert scales["no_collision"] == SCENE.local_controller.tube
    row = {"margin_no_collision": 0.05, "margin_converged": -2.0, "margin_invariant": None}
    claims = ["no_collision", "converged", "invariant"]
    assert robustness(row, scales, claims) == -2.0
    assert robustness(row, scales, ["no_collision"]) == 0.05 / SCENE.local_controller.tube
    assert robustness(row, scales, ["invariant"]) == math.inf


def test_bad_falsify_arguments_are_named(tmp_path):
    with pytest.raises(ValueError, match="budget = 10: expected at least 30"):
        falsify(SCENE, engine=InProcessEngine(), budget=10, out=tmp_path)
    with pytest.raises(ValueError, match="--claim 'convergd': expected one of complete"):
        falsify(SCENE, engine=InProcessEngine(), budget=30, out=tmp_path,
                claims=["convergd"])
