import numpy as np
import pytest

from pathinvariant.planning.planner import plan_scenario
from pathinvariant.scenarios import Scenario, load_scenario


def _with(name, **planner):
    data = load_scenario(name).resolved_dict()
    data["planner"].update(planner)
    return Scenario.from_dict(data)


@pytest.mark.parametrize("margin", [0.0, 0.15])
def test_plans_keep_the_clearance_margin_from_obstacles(margin):
    scenario = _with("paper-sinusoid", clearance_margin=margin)
    result = plan_scenario(scenario, seed=2)
    assert result, result.message
    positions = result.plan.states[:, :2]
    clearance = np.asarray(scenario.build_unsafe_set().obstacle_clearance(positions))
    assert clearance.min() > margin


def _sinusoid_start_above_box_0(heading, **planner):
    data = load_scenario("paper-sinusoid").resolved_dict()
    data["initial_state"]["position"] = [1.25, 2.6]  # 0.1 m above box 0
    data["initial_state"]["heading"] = heading
    data["planner"].update(clearance_margin=0.15, **planner)
    return Scenario.from_dict(data)


def _leaves_the_margin_for_good(clearance, start_clearance, margin):
    """The plan's clearances: never below the start's (to within the checks' 2 mm), and
    above the margin from the first sample that reaches it on."""
    assert clearance.min() >= start_clearance - 2e-3
    out = int(np.argmax(clearance > margin))
    assert out > 0 and clearance[out:].min() > margin


@pytest.mark.parametrize("heading", [0.0, -np.pi / 2])
def test_a_start_within_the_margin_is_planned_out_of_it(heading):
    # along the box (0) and facing it (-pi/2: the way out is in reverse)
    scenario = _sinusoid_start_above_box_0(heading)
    result = plan_scenario(scenario)
    assert result and result.validation.valid, result.message
    assert "out of the clearance margin first" in result.message
    world = scenario.build_unsafe_set()
    clearance = np.asarray(world.obstacle_clearance(result.plan.states[:, :2]))
    _leaves_the_margin_for_good(clearance, 0.1, 0.15)
    assert result.plan.inputs[-1, 0] > 0  # it ends driving forward


def test_a_start_near_the_edge_keeps_the_full_edge_margin_once_out():
    """Issue 9, class E: a start 1.7 mm from the workspace edge used to get a 0.85 mm edge
    margin for its whole plan (the car then left the workspace by 0.125 m)."""
    scenario = load_scenario("paper-circle-outside")
    start = [3.4983, 0.2617, -1.6112, 0.0]
    result = plan_scenario(scenario, start=start)
    assert result and result.validation.valid, result.message
    edge = np.asarray(scenario.build_unsafe_set().workspace.clearance(result.plan.states[:, :2]))
    _leaves_the_margin_for_good(edge, 3.5 - 3.4983, scenario.planner.clearance_margin)


def test_a_start_within_the_margin_without_a_way_out_is_refused_with_the_numbers():
    # facing the box, forward only: every short motion comes closer
    result = plan_scenario(_sinusoid_start_above_box_0(-np.pi / 2, reverse_speed=0.0))
    assert not result
    assert result.message == (
        "the start (1.25, 2.6) m is only 0.1 m from the nearest obstacle or edge, closer "
        "than the planner.clearance_margin = 0.15 m its plans keep, and no short motion "
        "(forward or in reverse, steering left, right or straight) leads out of it without "
        "coming closer: move the start (initial_state.position for the first plan) away "
        "from it or lower planner.clearance_margin")
