"""Planner failures in the user's words: where the start is, the budget spent, the
fields to change."""

import re
from pathlib import Path

from pathinvariant import Car
from pathinvariant.paths import Circle
from pathinvariant.planning.obstacles import Box, UnsafeSet, Workspace
from pathinvariant.planning.options import PlannerOptions
from pathinvariant.planning.planner import plan_motion, plan_scenario
from pathinvariant.planning.result import PlannerReason
from pathinvariant.scenarios import load_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "warehouse" / "warehouse-run.yaml"
CAR, CIRCLE = Car(0.3, 0.6), Circle(1.5)
OPEN = UnsafeSet((), Workspace(x=(-3, 3), y=(-3, 3)))


def test_a_start_on_an_unknown_map_cell_names_the_cell_and_the_field():
    scenario = load_scenario(EXAMPLE)
    result = plan_scenario(scenario, start=[11.5, 7.5, 0.0, 0.0])  # the unmapped corner
    assert result.reason is PlannerReason.START_UNSAFE
    assert result.message == (
        f"the start (11.5, 7.5) m lies on an unknown cell (counted as occupied: "
        f"obstacles.unknown) of the map {EXAMPLE.parent / 'warehouse.yaml'}: move the start "
        "(initial_state.position for the first plan) into the free space")


def test_time_budget_names_planner_time_limit():
    result = plan_motion(CAR, OPEN, CIRCLE, [0, 0, 0, 0], PlannerOptions(time_limit=1e-9))
    assert result.reason is PlannerReason.TIME_BUDGET
    assert re.match(r"no motion into the target set .*: the planner spent its time budget of "
                    r"planner\.time_limit = 1e-09 s \(0 iterations\); its 1 tree vertex "
                    r"came within 1\.5 m of the path, heading 90 deg off, at \(0, 0\) m; "
                    r"raise planner\.time_limit, or give", result.message), result.message


def test_a_path_inside_an_obstacle_leaves_no_goal():
    # the whole path lies inside a square obstacle; the start is outside it
    square = UnsafeSet((Box(-1.55, -1.55, 3.1, 3.1),), Workspace(x=(-3, 3), y=(-3, 3)))
    result = plan_motion(CAR, square, CIRCLE, [2.5, 2.5, 0, 0])
    assert result.reason is PlannerReason.TARGET_UNREACHABLE
    assert result.message == (
        "no point of the path is free: all of it lies within planner.clearance_margin = "
        "0.1 m of an obstacle or outside the workspace, so no plan can end on it; move the "
        "path or the obstacles, or lower planner.clearance_margin")


def test_the_same_seed_gives_the_same_message():
    # no times in the message: sweep rows are replayed bit for bit
    options = PlannerOptions(max_iterations=5)
    first, again = (plan_motion(CAR, OPEN, CIRCLE, [2.5, 2.5, 0, 0], options, seed=3)
                    for _ in range(2))
    assert first.reason is PlannerReason.ITERATION_BUDGET
    assert first.message == again.message and " s)" not in first.message


def test_a_start_facing_a_wall_reports_every_tree_it_grew():
    """0.3 m from a 2 m wall (grown by the margin), closer than the turning radius: every
    tree retires all its vertices, and after its restarts the search says so with the
    turning radius (the free space itself is connected, the budget is not the cause)."""
    world = UnsafeSet((Box(0.5, -1.0, 0.2, 2.0),), Workspace(x=(-3, 3), y=(-3, 3)))
    result = plan_motion(CAR, world, CIRCLE, [0.1, 0, 0, 0], PlannerOptions(reverse_speed=0.0))
    assert result.reason is PlannerReason.TREE_EXHAUSTED and result.statistics.restarts == 3
    assert result.statistics.iterations < 1000
    assert "the search got stuck after " in result.message
    assert "iterations, in each of 4 search trees grown anew from the start: from none of " \
        "the " in result.message
    assert "places the tree that came closest reached could the car drive on" in result.message
    assert result.message.endswith(
        "give the car room to turn (it drives forward only (planner.reverse_speed = 0), on "
        "circles of radius >= 0.439 m): "
        "move obstacles or the start (initial_state.position, initial_state.heading), or "
        "lower planner.clearance_margin = 0.1 m")
