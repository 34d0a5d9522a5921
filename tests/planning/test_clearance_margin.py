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


def test_a_start_within_the_margin_is_refused_with_the_numbers():
    data = load_scenario("paper-sinusoid").resolved_dict()
    data["initial_state"]["position"] = [1.25, 2.6]  # 0.1 m above box 0
    data["planner"]["clearance_margin"] = 0.15
    result = plan_scenario(Scenario.from_dict(data))
    assert not result
    assert result.message == (
        "the start (1.25, 2.6) m is only 0.1 m from the nearest obstacle, closer than the "
        "planner.clearance_margin = 0.15 m its plans keep: move the start "
        "(initial_state.position for the first plan) away from it or lower "
        "planner.clearance_margin")
