"""Theorem 1 of the paper, checked on the built-in scenarios and on sampled starts.

Claims: every solution is complete; at most two mode switches without noise; after
the last switch into kappa_0 the distance reaches <= 1e-6 m in finite time and stays
(invariance) without leaving U0; obstacles are never touched; |x4| <= x4_max;
v_r + x5 > 0 under kappa_0.
"""

import math

import numpy as np
import pytest

from pathinvariant.analysis.metrics import CAPTURE_TOLERANCE
from pathinvariant.car import State
from pathinvariant.pipeline import run as run_algorithm_1
from pathinvariant.scenarios import Scenario, load_scenario
from pathinvariant.scenarios.assembly import build_closed_loop
from pathinvariant.supervisor.switching import LOCAL


def _variant(name, position, heading, duration=25.0):
    data = load_scenario(name).resolved_dict()
    data["initial_state"] = {"position": list(position), "heading": heading, "steer": 0.0}
    data["simulation"]["duration"] = duration
    data["name"] = f"{name}@{position},{heading:.2f}"
    return Scenario.from_dict(data)


CASES = {
    "paper-sinusoid": lambda: load_scenario("paper-sinusoid"),
    "paper-circle-center": lambda: load_scenario("paper-circle-center"),
    "paper-circle-outside": lambda: load_scenario("paper-circle-outside"),
    # behind the boxes of the sinusoid scene, heading away from the path
    "behind-obstacles": lambda: _variant("paper-sinusoid", (3.25, 3.6), math.pi / 2, 30.0),
    # on the circle, inside the tube, heading the wrong way (clockwise)
    "wrong-way-in-tube": lambda: _variant("paper-circle-center", (0.0, -1.5), math.pi),
    # outside the circle heading away from it, towards the workspace edge
    "heading-away": lambda: _variant("paper-circle-center", (-2.4, 0.0), math.pi),
}


def _sampled_starts(name, count, seed):
    """Random starts in the workspace (0.6 m from its edge, 0.25 m from obstacles),
    random headings; a fixed seed, so each sample can be replayed by its name."""
    base = load_scenario(name)
    unsafe = base.build_unsafe_set()
    lo, hi = (np.array(v) for v in zip(base.workspace.x, base.workspace.y, strict=True))
    rng = np.random.default_rng(seed)
    starts = []
    while len(starts) < count:
        p = rng.uniform(lo + 0.6, hi - 0.6)
        if float(unsafe.obstacle_clearance(p)) >= 0.25:
            starts.append((tuple(np.round(p, 3)), float(rng.uniform(-math.pi, math.pi))))
    return starts


for _k, (_p, _h) in enumerate(_sampled_starts("paper-circle-center", 8, seed=2026)):
    CASES[f"sampled-{_k}"] = (lambda p=_p, h=_h: _variant("paper-circle-center", p, h))


@pytest.fixture(scope="module", params=sorted(CASES))
def run(request):
    return run_algorithm_1(CASES[request.param]())


def test_solution_is_complete_and_switches_at_most_twice(run):
    m = run.metrics
    assert m.termination_cause == "t_end", m.message
    assert m.mode_switches <= 2
    assert m.overdue_replans == 0, "kappa_1 missed T10 by its plan's end (Assumption 3)"
    assert m.failed_plans == 0


def test_converges_in_finite_time_and_stays_on_the_path(run):
    m = run.metrics
    assert m.converged and m.final_mode == "kappa_0"
    last_switch = 0.0 if not m.switches_into_local else m.switches_into_local[-1]
    assert m.settle_time is not None
    assert m.settle_time - last_switch < 10.0  # finite-time convergence (Lemma 1)
    t = run.solution.t
    distance = run.table["distance"]
    after = t >= m.settle_time
    assert np.all(distance[after] <= CAPTURE_TOLERANCE)
    # after the last switch into kappa_0 the car never leaves U0 (no further jump)
    assert m.max_distance_after_capture < run.setup.rule.leave_distance


def test_safety_steering_and_speed(run):
    m = run.metrics
    assert m.min_obstacle_clearance > 0 and not m.left_workspace
    x = run.solution.x
    assert np.max(np.abs(x[:, State.STEER])) <= run.setup.car.max_steer + 1e-12
    local = run.table["q"] == LOCAL
    assert np.all(run.table["v"][local] > 0)
    assert m.non_finite_inputs == 0


def test_mode_is_kappa_1_until_the_first_switch(run):
    q = run.table["q"]
    if run.metrics.initial_mode == "kappa_1":
        first = run.solution.jump_indices[0]
        assert np.all(q[: first + 1] == 1) and q[first + 1] == LOCAL


def test_the_target_set_must_lie_inside_the_switching_set():
    from pathinvariant.scenarios import ScenarioError

    data = load_scenario("paper-circle-center").resolved_dict()
    data["planner"]["target_distance"] = 0.15  # c10 * tube = 0.1
    data["planner"]["target_heading"] = 0.6  # heading_enter = 0.5
    with pytest.raises(ScenarioError) as info:
        build_closed_loop(Scenario.from_dict(data))
    problems = info.value.problems
    assert any("planner.target_distance = 0.15 m: expected below supervisor.c10 * tube = 0.1 m"
               in p for p in problems)
    assert any("planner.target_heading = 0.6 rad" in p for p in problems)


def test_the_end_of_an_open_path_is_named_when_a_run_reaches_it():
    # the paper's curves have no end; a sinusoid of 25 m does: with path_end: fail
    # kappa_0 drives on to it, and that is reported, not hidden
    scenario = _variant("paper-sinusoid", (16.0, 3.5), 0.1, 80.0)
    run = run_algorithm_1(scenario, settings={"supervisor.path_end": "fail"})
    assert run.metrics.path_end_reached and not run.metrics.converged
    assert run.metrics.terminal_time is None and not run.metrics.stopped_at_end
