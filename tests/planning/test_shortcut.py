"""The shortcut pass (planning.shortcut): its plans pass the independent validation, are
never longer than the planner's, end at the hand-over speed in X_f; on a free workspace a
wiggly plan shortens to the straight distance; retiming keeps the positions."""

import math
from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from pathinvariant import Car
from pathinvariant.paths import Polynomial
from pathinvariant.planning.obstacles import Box, UnsafeSet, Workspace
from pathinvariant.planning.options import PlannerOptions
from pathinvariant.planning.planner import build_car_problem, plan_motion
from pathinvariant.planning.shortcut import (
    ShortcutOptions,
    retime_plan,
    shortcut_plan,
    speed_profile,
)
from pathinvariant.planning.validation import validate_car_plan
from pathinvariant.scenarios import load_scenario

CAR = Car(0.3, 0.6)
#: an open straight path from (5, 0) to (10, 0), heading +x; X_f starts 0.05 m before it
LINE = Polynomial([0.0], x_range=(5.0, 10.0))
FREE = UnsafeSet((), Workspace(x=(-5.0, 15.0), y=(-5.0, 5.0)))
ORIGIN = np.array([0.0, 0.0, 0.0, 0.0])


def _raw_plan(world, path, start, seed, **options):
    """The planner's own plan (no pass) and its planning problem (X_u with the margin)."""
    config = PlannerOptions(shortcut=False, **options)
    result = plan_motion(CAR, world, path, start, config, seed=seed)
    assert result, result.message
    problem = build_car_problem(CAR, world.inflated(config.clearance_margin,
                                                    config.clearance_margin),
                                path, start, config)
    return result.plan, problem


def _independent_check(plan, problem):
    return validate_car_plan(plan, problem.car, problem.unsafe_set, problem.target,
                             speed_bounds=problem.speed_bounds,
                             steer_rate_limit=problem.steer_rate_limit, start=plan.states[0])


@pytest.mark.parametrize("seed", [0, 1, 3, 5])
def test_wiggly_plan_on_a_free_workspace_shortens_to_the_straight_distance(seed):
    """From the origin heading +x, X_f begins 5 - 0.05 m ahead: every plan into it is at
    least 4.95 m long, and the straight one is. HyRRT's plans are 8-17 m."""
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, seed)
    assert raw.position_length() > 6.0  # wiggly: the oracle is not met by the input
    plan, report = shortcut_plan(raw, problem, LINE, speed=1.0, seed=seed)
    assert report.applied, report.message
    assert _independent_check(plan, problem).valid
    assert 4.95 - 1e-9 <= plan.position_length() <= 4.95 * 1.005
    assert report.length_after == pytest.approx(plan.position_length())
    assert report.length_before == pytest.approx(raw.position_length())


@pytest.mark.parametrize(("name", "seed"), [("paper-circle-center", 0), ("paper-circle-center", 1),
                                            ("paper-circle-outside", 2), ("paper-sinusoid", 0)])
def test_shortcut_plans_are_valid_not_longer_and_end_at_the_handover_speed(name, seed):
    scenario = load_scenario(name)
    v_r = scenario.local_controller.nominal_speed
    config = scenario.planner.options(v_r)
    car, world, path = scenario.build_car(), scenario.build_unsafe_set(), scenario.build_path()
    start = scenario.initial_state_vector()
    raw = plan_motion(car, world, path, start, replace(config, shortcut=False, end_speed=None),
                      seed=seed)
    result = plan_motion(car, world, path, start, config, seed=seed)
    assert raw and result
    report, plan = result.postprocess, result.plan
    # the same search: the pass starts from the raw plan
    assert report.length_before == pytest.approx(raw.plan.position_length())
    assert plan.position_length() <= raw.plan.position_length() + 1e-12
    # re-validated by the validator, against the real world grown by the margin
    margin = config.clearance_margin
    edge = float(world.workspace.clearance(start[:2]))
    problem = build_car_problem(car, world.inflated(margin, min(margin, 0.5 * edge)), path,
                                start, config)
    check = _independent_check(plan, problem)
    assert check.valid, check.message
    # ends in X_f, heading along the path, at v_r (inside the entry band <= 1.25 v_r)
    assert check.end_distance <= config.target_distance
    assert check.end_heading_error <= config.target_heading
    assert plan.inputs[plan.knots[-2], 0] == pytest.approx(v_r)
    assert np.all(np.abs(plan.inputs[:, 1]) <= config.steer_rate_limit + 1e-12)
    # curvature within the car's: |x4| <= x4_max at every sample
    assert np.max(np.abs(plan.states[:, 3])) <= car.max_steer


def test_same_seed_same_plan():
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, 2)
    a, _ = shortcut_plan(raw, problem, LINE, speed=1.0, seed=4)
    b, _ = shortcut_plan(raw, problem, LINE, speed=1.0, seed=4)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.inputs, b.inputs)


#: issue 13's pocket: walls (x, y, width, height) round a start that must turn back
POCKET = ((6.0, 2.5, 0.3, 3.0), (3.0, 5.5, 3.3, 0.3), (3.0, 2.2, 3.3, 0.3))


@pytest.mark.parametrize(("pocket", "seed", "rollouts"), [(False, 0, 1), (True, 3, 2)])
def test_edges_checked_in_blocks_give_the_plan_of_checking_each_edge(monkeypatch, pocket,
                                                                     seed, rollouts):
    """The rollout's block of edges only saves calls: any block size gives the planner's
    plan bit for bit, with the same report, as checking each edge as it is driven
    (block 1); blocks longer than a rollout included. In the pocket (seed 3) the first
    rollout touches X_u and is repaired: the contact is found in a block too."""
    import pathinvariant.planning.planner as planner

    scenario = load_scenario("paper-sinusoid")
    config = scenario.planner.options(scenario.local_controller.nominal_speed)
    car, world, path = scenario.build_car(), scenario.build_unsafe_set(), scenario.build_path()
    start = scenario.initial_state_vector()
    if pocket:
        world = UnsafeSet(tuple(Box(*w) for w in POCKET), world.workspace)
        start = np.array([5.0, 4.0, 0.0, 0.0])
    results = []
    for block in (1, 3, 16, 10_000):
        monkeypatch.setattr(planner, "ShortcutOptions", partial(ShortcutOptions,
                                                                check_block=block))
        results.append(plan_motion(car, world, path, start, config, seed=seed))
    first = results[0]
    assert first and first.postprocess.applied and first.postprocess.rollouts == rollouts
    for result in results[1:]:
        for field in ("t", "states", "inputs", "knots"):
            np.testing.assert_array_equal(getattr(result.plan, field),
                                          getattr(first.plan, field))
        assert replace(result.postprocess, time_s=0) == replace(first.postprocess, time_s=0)


def test_retimed_plan_keeps_its_positions_and_scales_its_time():
    """(v, omega, T) -> (v', omega v'/v, T v/v') traces the same curve: the validator's
    independent RK4 re-simulation of the retimed plan reproduces the same states."""
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, 1)
    slow = retime_plan(raw, 0.25, problem.steer_rate_limit)
    np.testing.assert_array_equal(slow.states, raw.states)
    v = raw.inputs[raw.knots[:-1], 0]
    edge_time = np.diff(raw.t[raw.knots])
    assert slow.duration == pytest.approx(float(np.sum(edge_time * v / 0.25)))
    assert np.all(slow.inputs[:, 0] == 0.25)
    check = validate_car_plan(slow, CAR, problem.unsafe_set, problem.target,
                              speed_bounds=(0.25, 1.5), steer_rate_limit=problem.steer_rate_limit)
    assert check.valid, check.message


def test_retiming_faster_respects_the_steering_rate_limit():
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, 1, speed_bounds=(0.5, 1.5))
    fast = retime_plan(raw, 1.5, problem.steer_rate_limit)
    assert np.all(np.abs(fast.inputs[:, 1]) <= problem.steer_rate_limit * (1 + 1e-12))
    assert np.all(fast.inputs[:, 0] >= raw.inputs[:, 0] - 1e-12)
    assert np.all(fast.inputs[:, 0] <= 1.5 + 1e-12)
    assert _independent_check(fast, problem).valid


def test_off_switch_keeps_the_planners_plan_retimed_to_the_end_speed():
    config = PlannerOptions(shortcut=False, end_speed=0.5)
    result = plan_motion(CAR, FREE, LINE, ORIGIN, config, seed=1)
    raw = plan_motion(CAR, FREE, LINE, ORIGIN, PlannerOptions(shortcut=False), seed=1)
    assert result.postprocess.message == "shortcut off" and not result.postprocess.applied
    np.testing.assert_array_equal(result.plan.states, raw.plan.states)
    assert result.postprocess.end_speed == 0.5 and np.all(result.plan.inputs[:, 0] == 0.5)
    assert result.validation.valid


def test_planner_reports_the_pass():
    result = plan_motion(CAR, FREE, LINE, ORIGIN, PlannerOptions(end_speed=1.0), seed=0)
    report = result.postprocess
    assert result and report.applied and report.message == "ok"
    assert report.length_after < report.length_before and report.time_s > 0
    assert result.statistics.time_s >= report.time_s
    assert result.plan.position_length() == pytest.approx(report.length_after)


def test_speed_outside_the_bounds_is_refused():
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, 0)
    with pytest.raises(ValueError, match=r"speed = 2.0: expected within the planner's speed "
                                         r"bounds \[0.5, 1.5\] m/s"):
        shortcut_plan(raw, problem, LINE, speed=2.0)


@pytest.mark.parametrize(("field", "value", "match"), [
    ("attempts", -1, r"attempts = -1: expected an integer >= 0"),
    ("repairs", 0, r"repairs = 0: expected an integer >= 1"),
    ("spacing", 0.0, r"spacing = 0.0: expected a number > 0"),
    ("corridor", math.nan, r"corridor = nan: expected a distance >= 0"),
    ("check_block", 0, r"check_block = 0: expected an integer >= 1"),
])
def test_bad_options_name_the_field(field, value, match):
    with pytest.raises(ValueError, match=match):
        ShortcutOptions(**{field: value})


def test_speed_profile_brakes_to_the_end_speed_and_holds_it():
    """Closed form on the straight plan of the oracle: v = min(cruise, sqrt(v_end^2 +
    2 a (s_rem - v_end hold))) at each edge's end, v_end over the last v_end hold metres."""
    raw, problem = _raw_plan(FREE, LINE, ORIGIN, 2)
    plan, _ = shortcut_plan(raw, problem, LINE, speed=1.5, seed=0)
    cruise, end, a, hold = 1.5, 0.5, 0.5, 1.0
    v = speed_profile(plan, cruise, end, a, hold)
    xy = plan.states[:, :2]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    remaining = arc[-1] - arc[plan.knots[1:]]
    assert np.all(v[remaining <= end * hold] == end)
    braking = remaining > end * hold
    expected = np.minimum(cruise, np.sqrt(end**2 + 2 * a * (remaining[braking] - end * hold)))
    np.testing.assert_allclose(v[braking], expected, rtol=1e-15)
    assert v[0] == cruise and np.all(np.diff(v) <= 0)  # one braking, never speeding up
    timed = retime_plan(plan, v, problem.steer_rate_limit)
    np.testing.assert_array_equal(timed.states, plan.states)
    assert _independent_check(timed, problem).valid
