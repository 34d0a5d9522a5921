"""The planner and tracker scenario sections."""

import math

import pytest

from pathinvariant.scenarios import ScenarioError
from pathinvariant.scenarios.planner_config import PlannerConfig, TrackerConfig
from pathinvariant.scenarios.scenario import Scenario

BASE = {"path": {"type": "circle", "radius": 1.5},
        "initial_state": {"position": [0.0, 0.0], "heading": 0.0}}


def test_defaults_and_degrees():
    config = PlannerConfig()
    assert config.algorithm == "hyrrt" and config.time_limit is None
    assert config.speed_bounds is None and config.target_distance == 0.05
    # relative to v_r by default: plans end at v_r, inside the supervisor's entry band
    assert config.resolved_speed_bounds(0.1) == pytest.approx((0.1, 0.3))
    options = config.options(0.5)
    assert options.speed_bounds == pytest.approx((0.5, 1.5)) and options.end_speed == 0.5
    assert options.shortcut is True
    # the absolute override wins
    fixed = PlannerConfig(speed_bounds=[0.5, 1.5]).options(0.1)
    assert fixed.speed_bounds == (0.5, 1.5) and fixed.end_speed == 0.1
    assert PlannerConfig(target_heading_deg=18.0).target_heading == pytest.approx(math.pi / 10)


@pytest.mark.parametrize(
    ("section", "match"),
    [
        ({"algorithm": "rrt"}, r"planner.algorithm = 'rrt'"),
        ({"speed_bounds": [0.0, 1.0]}, r"planner.speed_bounds = \[0, 1\]: expected \[v_min"),
        ({"speed_bounds_relative": [2.0, 1.0]},
         r"planner.speed_bounds_relative = \[2, 1\]: expected \[v_min, v_max\] .* \(times v_r\)"),
        ({"shortcut": "yes"}, r"planner.shortcut"),
        ({"shortcut_attempts": -1}, r"planner.shortcut_attempts = -1"),
        ({"target_distance": -0.1}, r"planner.target_distance = -0.1"),
        ({"target_heading_deg": 200}, r"planner.target_heading_deg = 200: expected an angle"),
        ({"max_iterations": 0}, r"planner.max_iterations = 0"),
        ({"prune_cell": [0.05, 0.0]}, r"planner.prune_cell = \[0.05, 0\]: expected \[position"),
        ({"goal_bias": 1.0}, r"planner.goal_bias = 1: expected < 1"),
    ],
)
def test_bad_planner_section(section, match):
    with pytest.raises(ScenarioError, match=match):
        Scenario.from_dict({**BASE, "planner": section}, source="s")


def test_tracker_section_reaches_pure_pursuit():
    import numpy as np

    from pathinvariant import Car
    from pathinvariant.control.pure_pursuit import PurePursuit
    from pathinvariant.planning.result import MotionPlan

    plan = MotionPlan(t=np.array([0.0, 1.0]), j=np.zeros(2, int),
                      states=np.array([[0, 0, 0, 0], [1, 0, 0, 0]], float),
                      inputs=np.array([[1.0, 0.0], [1.0, 0.0]]), knots=np.array([0, 1]))
    config = TrackerConfig(lookahead_gain=1.2, min_lookahead=0.4, steer_gain=5.0)
    tracker = PurePursuit.from_plan(Car(0.3, 0.6), plan, config)
    assert (tracker.lookahead_gain, tracker.min_lookahead, tracker.steer_gain) == (1.2, 0.4, 5.0)
    with pytest.raises(ScenarioError, match=r"tracker.min_lookahead = 0"):
        Scenario.from_dict({**BASE, "tracker": {"min_lookahead": 0}}, source="s")
