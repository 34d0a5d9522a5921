"""Reverse gear in the planner (issue 9, item 1): propagation and edge checks of
reversing edges against closed forms and their forward mirror images, the validation of
reverse plans, the speed profile through a cusp, and HyRRT backing out of a corner."""

import math
from dataclasses import replace

import numpy as np
import pytest

from pathinvariant import Car
from pathinvariant.paths import Circle
from pathinvariant.planning.car_problem import CarPlanningProblem
from pathinvariant.planning.obstacles import Box, UnsafeSet, Workspace
from pathinvariant.planning.options import PlannerOptions
from pathinvariant.planning.planner import build_car_problem, plan_motion
from pathinvariant.planning.result import MotionPlan, PlannerReason
from pathinvariant.planning.shortcut import retime_plan, speed_profile
from pathinvariant.planning.target_set import TargetSet
from pathinvariant.planning.validation import resimulate_car_plan, validate_car_plan

CAR = Car(0.3, 0.6)
CIRCLE = Circle(1.5)
#: a wall 0.3 m in front of the start (closer than R_min = 0.44 m), with the margin
WALL = UnsafeSet((Box(0.5, -1.0, 0.2, 2.0),), Workspace(x=(-3, 3), y=(-3, 3)))


def _problem(world=WALL, reverse=(0.25, 0.5)):
    target = TargetSet(CIRCLE, 0.05, 0.3, CAR.max_steer)
    return CarPlanningProblem(CAR, world, target, speed_bounds=(0.5, 1.5),
                              reverse_speed_bounds=reverse, steer_rate_limit=1.5,
                              max_duration=2.0, samples_per_edge=20,
                              region=((-3, 3), (-3, 3)), goal_states=np.zeros((1, 4)))


def _plan(times, states, v, omega):
    n = len(times)
    return MotionPlan(t=np.asarray(times), j=np.zeros(n, int), states=np.asarray(states),
                      inputs=np.tile([v, omega], (n, 1)), knots=np.array([0, n - 1]))


@pytest.mark.parametrize("steer", [0.0, 0.4])
def test_a_reverse_edge_follows_its_closed_form(steer):
    """Constant steering x4 and v < 0: the heading turns at v tan(x4) / l and the car
    drives backwards round the circle of radius l / tan(x4) (a straight line for x4 = 0)."""
    problem = _problem()
    x0 = np.array([0.1, 0.2, 0.7, steer])
    v, duration = -0.4, 1.5
    times, states = problem.propagate(x0, np.array([[v, 0.0]]), np.array([duration]))
    t = times[0]
    heading = x0[2] + v * math.tan(steer) / CAR.wheelbase * t
    if steer == 0:
        x = x0[0] + v * t * math.cos(x0[2])
        y = x0[1] + v * t * math.sin(x0[2])
    else:
        radius = CAR.wheelbase / math.tan(steer)
        x = x0[0] + radius * (np.sin(heading) - math.sin(x0[2]))
        y = x0[1] - radius * (np.cos(heading) - math.cos(x0[2]))
    np.testing.assert_allclose(states[0, :, 2], heading, atol=1e-12)
    np.testing.assert_allclose(states[0, :, 0], x, atol=1e-9)
    np.testing.assert_allclose(states[0, :, 1], y, atol=1e-9)
    # and the validation's independent RK4 re-simulation agrees
    _, _, at_plan = resimulate_car_plan(_plan(t, states[0], v, 0.0), CAR)
    np.testing.assert_allclose(at_plan[:, :2], states[0, :, :2], atol=1e-9)


def test_a_reverse_edge_is_checked_like_its_forward_mirror_image():
    """Reversing at heading x3 traces the positions of driving forward at x3 + pi with the
    steering mirrored: the edge checks must cut both at the same sample (here the
    reversing car backs into the workspace edge x = -3)."""
    problem = _problem()
    back = np.array([-2.4, 0.3, 0.2, 0.3])
    ahead = np.array([-2.4, 0.3, 0.2 + math.pi, -0.3])
    inputs_back = np.array([[-0.5, 0.1]])
    inputs_ahead = np.array([[0.5, -0.1]])
    tb, sb = problem.propagate(back, inputs_back, np.array([2.0]))
    ta, sa = problem.propagate(ahead, inputs_ahead, np.array([2.0]))
    np.testing.assert_allclose(sb[..., :2], sa[..., :2], atol=1e-12)
    last = np.array([sb.shape[1] - 1])
    cut_back = problem.safe_prefix(tb, sb, inputs_back, last)
    cut_ahead = problem.safe_prefix(ta, sa, inputs_ahead, last)
    assert cut_back[0] == cut_ahead[0] < last[0]  # cut before the edge x = -3
    assert np.all(sb[0, :cut_back[0] + 1, 0] > -3.0)


def test_validation_rejects_a_reverse_plan_that_hits_an_obstacle():
    problem = _problem()
    x0 = np.array([1.2, 0.0, 0.0, 0.0])  # backing into the wall at x in [0.5, 0.7]
    times, states = problem.propagate(x0, np.array([[-0.5, 0.0]]), np.array([2.0]))
    plan = _plan(times[0], states[0], -0.5, 0.0)
    check = problem.validate(plan)
    assert not check.safe and "touches X_u" in check.message and check.min_clearance < 0


def test_validation_accepts_reverse_only_with_reverse_gear_and_never_at_the_end():
    problem = _problem(world=UnsafeSet((), Workspace(x=(-3, 3), y=(-3, 3))))
    x0 = np.array([0.0, 0.0, 0.0, 0.0])
    times, states = problem.propagate(x0, np.array([[-0.5, 0.0]]), np.array([1.0]))
    plan = _plan(times[0], states[0], -0.5, 0.0)
    check = problem.validate(plan)
    assert check.safe and not check.valid
    assert "plan ends reversing: kappa_0 takes over a car moving forward" in check.message
    forward_only = validate_car_plan(plan, CAR, problem.unsafe_set, problem.target,
                                     speed_bounds=(0.5, 1.5), steer_rate_limit=1.5)
    assert not forward_only.safe and forward_only.message == "speed outside (0, 1.5] m/s"
    too_fast = validate_car_plan(plan, CAR, problem.unsafe_set, problem.target,
                                 speed_bounds=(0.5, 1.5), steer_rate_limit=1.5,
                                 reverse_speed_bounds=(0.1, 0.3))
    assert too_fast.message == "speed outside (0, 1.5] or [-0.3, 0) m/s"


def test_only_forward_edges_may_end_a_plan():
    problem = _problem()
    np.testing.assert_array_equal(problem.ends_allowed(np.array([[0.5, 0.0], [-0.5, 0.1]])),
                                  [True, False])
    inputs, _ = problem.sample_flow_inputs(np.random.default_rng(1), 4000)
    back = inputs[:, 0] < 0
    assert 0.45 < back.mean() < 0.55  # reverse_fraction 0.5
    assert np.all((-inputs[back, 0] >= 0.25) & (-inputs[back, 0] <= 0.5))
    assert np.all((inputs[~back, 0] >= 0.5) & (inputs[~back, 0] <= 1.5))


def test_the_speed_profile_passes_a_cusp_through_a_stop():
    """Two straight legs, 1 m forward then 1 m back, with a knot every 5 cm: at each
    edge's middle, |v| = min(cruise, sqrt(v_c^2 + 2 a d)) with d the distance to the cusp
    (or the end's braking curve), and the sign of the edge's gear."""
    n, h = 20, 0.05
    s = np.arange(2 * n + 1) * h
    x = np.where(s <= 1.0, s, 2.0 - s)
    states = np.column_stack([x, np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)])
    v = np.where(np.arange(2 * n + 1) < n, 1.0, -1.0)
    plan = MotionPlan(t=s.copy(), j=np.zeros(2 * n + 1, int), states=states,
                      inputs=np.column_stack([v, np.zeros_like(v)]),
                      knots=np.arange(2 * n + 1))
    np.testing.assert_array_equal(plan.cusps(), [n])
    cruise, end, a, v_c = 0.8, 0.5, 0.5, 0.05
    profile = speed_profile(plan, cruise, end, a, 0.0, reverse_cruise=0.3, cusp_speed=v_c)
    middle = (np.arange(2 * n) + 0.5) * h
    to_cusp = np.abs(middle - 1.0)
    cusp_curve = np.sqrt(v_c**2 + 2 * a * to_cusp)
    braking = np.sqrt(end**2 + 2 * a * (2.0 - (np.arange(2 * n) + 1) * h))
    expect = np.where(middle < 1.0, np.minimum(np.minimum(cruise, braking), cusp_curve),
                      -np.minimum(np.minimum(0.3, braking), cusp_curve))
    np.testing.assert_allclose(profile, expect, rtol=1e-12)
    assert abs(profile[n - 1]) == abs(profile[n]) == pytest.approx(math.sqrt(v_c**2 + a * h))
    # retimed: the same positions, each edge in its own gear at the profile's speed
    retimed = retime_plan(plan, profile, 1.5)
    np.testing.assert_array_equal(retimed.states, plan.states)
    np.testing.assert_allclose(retimed.inputs[:-1, 0], profile)
    np.testing.assert_allclose(np.diff(retimed.t), h / np.abs(profile))


def test_hyrrt_backs_out_of_a_wall_closer_than_the_turning_radius():
    """The start 0.3 m from a wall (0.2 m with the margin), heading at it: no forward plan
    exists (tests/planning/test_failure.py); with reverse gear the plan backs away, has a
    cusp, ends forward in X_f, keeps the margin, and is the same for the same seed."""
    result = plan_motion(CAR, WALL, CIRCLE, [0.1, 0, 0, 0], PlannerOptions(), seed=3)
    assert result and result.validation.valid, result.message
    plan = result.plan
    assert len(plan.cusps()) >= 1 and plan.inputs[0, 0] < 0 and plan.inputs[-1, 0] > 0
    assert "with reverse gear" in result.message
    assert np.min(WALL.obstacle_clearance(plan.states[:, :2])) > 0.1
    again = plan_motion(CAR, WALL, CIRCLE, [0.1, 0, 0, 0], PlannerOptions(), seed=3)
    np.testing.assert_array_equal(plan.states, again.plan.states)
    # every speed within its gear's limit, and the cusps at the cusp speed
    assert np.all(plan.inputs[:, 0] <= 1.5) and np.all(plan.inputs[:, 0] >= -0.5)


def test_reverse_speed_is_validated_with_the_field_name():
    with pytest.raises(ValueError, match=r"reverse_speed = -0\.1: expected a speed >= 0"):
        PlannerOptions(reverse_speed=-0.1)
    with pytest.raises(ValueError, match=r"cusp_speed = 0\.0: expected a speed > 0"):
        PlannerOptions(cusp_speed=0.0)
    with pytest.raises(ValueError, match=r"reverse_speed_bounds = \(0\.5, 0\.2\): expected "
                                         r"0 < r_min <= r_max"):
        _problem(reverse=(0.5, 0.2))


def test_the_scenario_section_sets_the_reverse_speed():
    from pathinvariant.scenarios import load_scenario

    scenario = load_scenario("paper-circle-center")
    options = scenario.planner.options(0.5)
    assert options.reverse_speed == 0.5 and options.cusp_speed == 0.05
    problem = build_car_problem(scenario.build_car(), scenario.build_unsafe_set(),
                                scenario.build_path(), scenario.initial_state_vector(),
                                options, reverse=True)
    assert problem.reverse_speed_bounds == (0.5, 0.5)


@pytest.mark.parametrize(("v0", "r", "tau_b"), [(0.5, 0.5, 0.2), (1.0, 0.5, 0.2),
                                               (0.8, 0.2, 0.2), (0.5, 0.5, 0.1)])
def test_the_roll_before_reversing_matches_the_servo_integrated(v0, r, tau_b):
    """The closed loop's servo u1 = -(v - v_cmd)/tau_b^2 - 2 x6/tau_b while it brakes,
    from (v0, x6 = 0) towards v_cmd = -r, integrated finely: the distance until v = 0;
    kappa_1's SpeedLoop (tracking lag 0.2 s, braking lag tau_b) gives that jerk."""
    from pathinvariant.car import SpeedLoop
    from pathinvariant.planning.escape import reversal_roll

    servo, h = SpeedLoop(0.2, tau_b), 1e-5
    v, a, s = v0, 0.0, 0.0
    while v > 0:
        u = -(v + r) / tau_b**2 - 2 * a / tau_b
        assert servo.jerk(v, a, -r) == pytest.approx(u, rel=1e-12)
        s += v * h
        v, a = v + a * h, a + u * h
    assert reversal_roll(v0, r, tau_b) == pytest.approx(s, abs=1e-4)
    assert reversal_roll(0.0, r, tau_b) == 0.0


def test_a_reverse_first_plan_is_refused_when_the_roll_would_touch_the_wall():
    # 0.15 m from the wall (inside the margin), moving at 1 m/s and braking with the
    # servo's tracking lag 0.2 s: it rolls 0.24 m
    start = [0.35, 0.0, 0.0, 0.0]
    soft = PlannerOptions(start_speed=1.0, braking_time_constant=0.2)
    moving = plan_motion(CAR, WALL, CIRCLE, start, soft, seed=3)
    assert not moving and "rolls 0.241 m on while its speed servo brakes (time constant " \
        "0.2 s) and reverses it" in moving.message and "touches X_u" in moving.message
    # head-on, 0.15 m away: a roll of 0.24 m turned at full lock still reaches the wall
    assert moving.reason is PlannerReason.CANNOT_STOP
    assert "no roll keeps clear" in moving.message
    at_rest = plan_motion(CAR, WALL, CIRCLE, start, replace(soft, start_speed=0.0), seed=3)
    assert at_rest and at_rest.plan.inputs[0, 0] < 0
    # the plan's start speed overrides the option's
    assert plan_motion(CAR, WALL, CIRCLE, start, soft, seed=3, start_speed=0.0)


def test_braking_harder_plans_the_moving_start_out():
    """The default braking lag 0.1 s: the roll from 1 m/s towards the plan's first
    reverse speed (-0.5 m/s) is reversal_roll(1, 0.5, 0.1) = 0.12 m < 0.15 m: planned,
    and the plan reverses at once."""
    from pathinvariant.planning.escape import reversal_roll

    assert reversal_roll(1.0, 0.5, 0.1) == pytest.approx(0.5 * reversal_roll(1.0, 0.5, 0.2))
    assert reversal_roll(1.0, 0.5, 0.1) < 0.15
    hard = plan_motion(CAR, WALL, CIRCLE, [0.35, 0.0, 0.0, 0.0],
                       PlannerOptions(start_speed=1.0), seed=3)
    assert hard and hard.plan.inputs[0, 0] == pytest.approx(-0.5)


def test_the_roll_positions_follow_the_servo_and_the_steering():
    """Steering held: a straight roll of reversal_roll's length, 2 mm apart at most;
    turned at the full rate: shorter forward reach, the heading turned that way."""
    from pathinvariant.planning.escape import reversal_roll, roll_positions

    straight = roll_positions(CAR, [0.0, 0.0, 0.0, 0.0], 1.0, 0.5, 0.2, 0.0)
    steps = np.hypot(*np.diff(straight, axis=0).T)
    assert steps.max() <= 0.002 + 1e-12
    assert steps.sum() == pytest.approx(reversal_roll(1.0, 0.5, 0.2), rel=1e-9)
    np.testing.assert_allclose(straight[:, 1], 0.0, atol=1e-15)
    left = roll_positions(CAR, [0.0, 0.0, 0.0, 0.0], 1.0, 0.5, 0.2, 2.0)
    assert left[-1, 1] > 0 and left[-1, 0] < straight[-1, 0]
