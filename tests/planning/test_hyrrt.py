"""HyRRT on the car (flow-only) and on the actuated bouncing ball (jumps): plans reach
X_f, pass the independent validation, are reproducible per seed; every failure mode
reports its reason."""

import math

import numpy as np
import pytest

from pathinvariant.planning.bouncing_ball import ActuatedBouncingBall, BouncingBallProblem
from pathinvariant.planning.hyrrt import HyRRTOptions, hyrrt
from pathinvariant.planning.planner import plan_motion, plan_scenario
from pathinvariant.planning.result import PlannerReason, PlannerStatus
from pathinvariant.scenarios import load_scenario


@pytest.mark.parametrize("name", ["paper-sinusoid", "paper-circle-center", "paper-circle-outside"])
def test_paper_scenarios_plan_valid(name):
    scenario = load_scenario(name)
    start = scenario.initial_state_vector()
    for seed in range(3):
        result = plan_scenario(scenario, seed=seed)
        assert result and result.status is PlannerStatus.EXACT, result.message
        plan, check = result.plan, result.validation
        assert check.valid and check.reached and check.min_clearance >= 0
        np.testing.assert_array_equal(plan.states[0], start)
        assert plan.t[0] == 0 and np.all(np.diff(plan.t) > 0) and np.all(plan.j == 0)
        v, omega = plan.inputs[:, 0], plan.inputs[:, 1]
        lo, hi = scenario.planner.resolved_speed_bounds(scenario.local_controller.nominal_speed)
        assert np.all((v >= lo) & (v <= hi))
        assert np.all(np.abs(omega) <= scenario.planner.steer_rate_limit)
        assert np.max(np.abs(plan.states[:, 3])) <= scenario.car.max_steer
        assert check.end_distance <= scenario.planner.target_distance
        assert check.end_heading_error <= scenario.planner.target_heading


def test_same_seed_same_plan_other_seed_other_plan(sinusoid_scenario):
    a = plan_scenario(sinusoid_scenario, seed=7)
    b = plan_scenario(sinusoid_scenario, seed=7)
    c = plan_scenario(sinusoid_scenario, seed=8)
    np.testing.assert_array_equal(a.plan.states, b.plan.states)
    np.testing.assert_array_equal(a.plan.inputs, b.plan.inputs)
    assert a.statistics.iterations == b.statistics.iterations
    assert a.plan.states.shape != c.plan.states.shape or not np.array_equal(
        a.plan.states, c.plan.states)


def test_tree_statistics_are_consistent(sinusoid_scenario):
    result = plan_scenario(sinusoid_scenario, seed=2)
    stats = result.statistics
    vertices, parents = result.tree
    assert stats.vertices == len(vertices) == len(parents)
    assert parents[0] == -1 and np.all(parents[1:] < np.arange(1, len(parents)))
    assert stats.flow_extensions <= stats.iterations and stats.jump_extensions == 0
    assert stats.time_s > 0


def _world(sinusoid_scenario):
    s = sinusoid_scenario
    return s.build_car(), s.build_unsafe_set(), s.build_path()


def test_start_in_obstacle_or_outside_workspace(sinusoid_scenario):
    car, unsafe, path = _world(sinusoid_scenario)
    where = {(1.2, 2.2): "inside obstacles[0] (box x=1 y=2 width=0.5 height=0.5)",
             (30.0, 0.0): "outside the workspace x in [-1, 26], y in [-3, 6]"}
    for (x, y), place in where.items():
        result = plan_motion(car, unsafe, path, [x, y, 0.0, 0.0])
        assert not result and result.status is PlannerStatus.FAILED
        assert result.reason is PlannerReason.START_UNSAFE
        assert result.message == (f"the start ({x:g}, {y:g}) m lies {place}: move the start "
                                  "(initial_state.position for the first plan) into the "
                                  "free space")


def test_invalid_start(sinusoid_scenario):
    car, unsafe, path = _world(sinusoid_scenario)
    result = plan_motion(car, unsafe, path, [1.0, 5.0, 0.0])
    assert result.reason is PlannerReason.INVALID_START and "expected 4 finite" in result.message
    result = plan_motion(car, unsafe, path, [1.0, 5.0, 0.0, 0.7])
    assert result.reason is PlannerReason.INVALID_START and "max_steer" in result.message
    result = plan_motion(car, unsafe, path, [1.0, math.nan, 0.0, 0.0])
    assert result.reason is PlannerReason.INVALID_START


def test_start_in_target_gives_trivial_plan(sinusoid_scenario):
    car, unsafe, path = _world(sinusoid_scenario)
    start = [10.0, math.sin(10.0), math.atan(math.cos(10.0)), 0.0]
    result = plan_motion(car, unsafe, path, start)
    assert result and result.reason is PlannerReason.START_IN_TARGET
    assert len(result.plan.t) == 1 and result.validation.valid


def test_target_unreachable_when_the_path_is_outside_the_workspace():
    from pathinvariant import Car
    from pathinvariant.paths import Circle
    from pathinvariant.planning.obstacles import UnsafeSet, Workspace

    world = UnsafeSet((), Workspace(x=(10.0, 12.0), y=(10.0, 12.0)))
    result = plan_motion(Car(0.3, 0.6), world, Circle(1.5), [11, 11, 0, 0])
    assert not result and result.reason is PlannerReason.TARGET_UNREACHABLE


def test_budget_exhausted_is_not_success(sinusoid_scenario):
    cfg = sinusoid_scenario.planner.model_copy(update={"max_iterations": 3})
    s = sinusoid_scenario.model_copy(update={"planner": cfg})
    result = plan_scenario(s, seed=0)
    assert not result and result.status in (PlannerStatus.APPROXIMATE, PlannerStatus.FAILED)
    assert result.reason is PlannerReason.ITERATION_BUDGET
    assert result.statistics.iterations == 3
    if result.status is PlannerStatus.APPROXIMATE:
        assert result.validation.safe and not result.validation.reached


def test_time_budget(sinusoid_scenario):
    cfg = sinusoid_scenario.planner.model_copy(update={"time_limit": 1e-9})
    s = sinusoid_scenario.model_copy(update={"planner": cfg})
    result = plan_scenario(s, seed=0)
    assert not result and result.reason is PlannerReason.TIME_BUDGET


def test_unknown_algorithm(sinusoid_scenario):
    car, unsafe, path = _world(sinusoid_scenario)
    with pytest.raises(ValueError, match=r"algorithm = 'rrt\*': expected one of hyrrt"):
        plan_motion(car, unsafe, path, [1, 5, 0, 0], algorithm="rrt*")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"max_iterations": 0}, r"max_iterations = 0: expected an integer >= 1"),
        ({"time_limit": -1.0}, r"time_limit = -1\.0: expected a time > 0"),
        ({"flow_probability": 1.5}, r"flow_probability = 1\.5: expected a probability"),
        ({"goal_bias": 1.0}, r"goal_bias = 1\.0: expected a probability in \[0, 1\)"),
        ({"candidates": 0}, r"candidates = 0: expected an integer >= 1"),
        ({"retire_after": 0}, r"retire_after = 0: expected an integer >= 1 or None"),
    ],
)
def test_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HyRRTOptions(**kwargs)


# -- the jump regime: actuated bouncing ball -------------------------------------------


def test_bouncing_ball_needs_and_uses_jumps():
    """From rest at 1 m the ball can only reach 3.9-4.1 m through kicked impacts:
    with lam = 0.8 and u <= 3 m/s one kick is not enough (the apex after one impact
    is at most (lam sqrt(2 g) + 3)^2 / (2 g) = 2.65 m)."""
    ball = ActuatedBouncingBall(gravity=9.81, restitution=0.8)
    problem = BouncingBallProblem(ball, band=(3.9, 4.1), max_kick=3.0)
    one_kick_apex = (0.8 * math.sqrt(2 * 9.81) + 3.0) ** 2 / (2 * 9.81)
    assert one_kick_apex < 3.9
    result = hyrrt(problem, [1.0, 0.0], HyRRTOptions(max_iterations=5000, goal_bias=0.1,
                                                       candidates=1), seed=0)
    assert result, result.message
    plan = result.plan
    jumps = int(plan.j[-1])
    assert jumps >= 2 and result.statistics.jump_extensions >= jumps
    assert plan.jump_inputs.shape == (jumps, 1)
    assert np.all((plan.jump_inputs >= 0) & (plan.jump_inputs <= 3.0))
    assert 3.9 <= plan.states[-1, 0] <= 4.1 and result.validation.valid
    # oracle: replay the impacts in closed form; apex energy bookkeeping
    v = -math.sqrt(2 * 9.81 * 1.0)
    for u in plan.jump_inputs[:, 0]:
        post = -0.8 * v + u
        v = -post  # symmetric flight back down
    pre_jump = np.flatnonzero(np.diff(plan.j) == 1)
    post_v = plan.states[pre_jump + 1, 1]
    expect = []
    v = -math.sqrt(2 * 9.81)
    for u in plan.jump_inputs[:, 0]:
        expect.append(-0.8 * v + u)
        v = -expect[-1]
    np.testing.assert_allclose(post_v, expect, rtol=1e-9)
    assert np.all(plan.states[:, 0] >= -1e-12)  # never below the floor (in C)
    np.testing.assert_array_equal(plan.t[pre_jump], plan.t[pre_jump + 1])  # jumps take no time


def test_walled_in_start_exhausts_the_tree():
    """A start boxed in by obstacles: every extension collides, the vertices retire and
    the search stops early with its reason (not a success)."""
    from pathinvariant import Car
    from pathinvariant.paths import Circle
    from pathinvariant.planning.obstacles import Box, UnsafeSet, Workspace

    walls = (Box(-0.3, -0.3, 0.6, 0.05), Box(-0.3, 0.25, 0.6, 0.05),
             Box(-0.3, -0.3, 0.05, 0.6), Box(0.25, -0.3, 0.05, 0.6))
    world = UnsafeSet(walls, Workspace(x=(-3, 3), y=(-3, 3)))
    result = plan_motion(Car(0.3, 0.6), world, Circle(1.5), [0, 0, 0, 0])
    assert not result and result.reason is PlannerReason.TREE_EXHAUSTED
    # stopped long before the budget (20000); the statistics are those of the search
    # with reverse gear, which tries twice the inputs of the forward-only one first
    assert result.statistics.iterations < 2000


def test_without_workspace_and_with_a_circular_obstacle():
    from pathinvariant import Car
    from pathinvariant.paths import Sinusoid
    from pathinvariant.planning.obstacles import CircleObstacle, UnsafeSet

    world = UnsafeSet((CircleObstacle((3.0, 2.0), 0.5),), None)
    result = plan_motion(Car(0.3, 0.6), world, Sinusoid(1.0, 1.0, x_range=(0.0, 25.0)),
                         [0.0, 4.0, -1.0, 0.0], seed=3)
    assert result and result.validation.valid and result.validation.min_clearance > 0


def _pocket():
    """A start in a U of walls that needs a U-turn (benchmarks/pocket.py)."""
    from pathinvariant.planning.obstacles import Box, UnsafeSet

    s = load_scenario("paper-sinusoid")
    walls = (Box(6.0, 2.5, 0.3, 3.0), Box(3.0, 5.5, 3.3, 0.3), Box(3.0, 2.2, 3.3, 0.3))
    return (s.build_car(), UnsafeSet(walls, s.build_workspace()), s.build_path(),
            s.planner.options(s.local_controller.nominal_speed))


def _pocket_problem():
    from pathinvariant.planning.planner import build_car_problem

    car, unsafe, path, config = _pocket()
    start = np.array([5.0, 4.0, 0.0, 0.0])
    problem = build_car_problem(car, unsafe.inflated(config.clearance_margin), path, start,
                                config)
    return problem, start, config


def test_pocket_same_seed_same_plan():
    """Seeded determinism with cut edges and the dynamic domain's redrawn samples."""
    problem, start, config = _pocket_problem()
    options = HyRRTOptions(goal_bias=config.goal_bias, candidates=config.candidates)
    a, b = (hyrrt(problem, start, options, seed=4) for _ in range(2))
    assert a and a.validation.valid and a.statistics.redrawn_samples > 0
    assert a.statistics.iterations == b.statistics.iterations
    np.testing.assert_array_equal(a.plan.states, b.plan.states)
    np.testing.assert_array_equal(a.tree[0], b.tree[0])


def test_dynamic_domain_spends_fewer_extensions_in_the_pocket():
    """The pocket is a bug trap: X_f lies behind the wall the start faces. With the
    dynamic domain the vertices at that wall stop taking the extensions of samples far
    behind it, and the search needs fewer extensions (over the same seeds)."""
    problem, start, config = _pocket_problem()
    extensions = {}
    for domain in (True, False):
        options = HyRRTOptions(goal_bias=config.goal_bias, candidates=config.candidates,
                               dynamic_domain=domain)
        results = [hyrrt(problem, start, options, seed=seed) for seed in range(3)]
        assert all(r and r.validation.valid for r in results)
        extensions[domain] = sum(r.statistics.flow_extensions for r in results)
    assert extensions[True] < 0.6 * extensions[False]


def test_cut_edges_end_before_the_obstacle(sinusoid_problem):
    """A piece driven into a box is kept up to its last safe sample."""
    p = sinusoid_problem
    x0 = np.array([0.0, 2.25, 0.0, 0.0])  # facing box (1, 2, 0.5 x 0.5), 1 m ahead
    times, states = p.propagate(x0, np.array([[1.0, 0.0]]), np.array([2.0]))
    prefix = int(p.safe_prefix(times, states, np.array([[1.0, 0.0]]), np.array([20]))[0])
    end = states[0, prefix, 0]
    assert 0 < prefix < 20 and 1.0 - 0.1 - 0.1 <= end < 1.0  # within one 0.1 m step


def _corner_start():
    """Issue 9, class A: paper-circle-center start in the corner above box 3; the way
    out is a 0.3 m corridor between the box (grown by the margin) and the edge."""
    return load_scenario("paper-circle-center"), np.array([2.6340, 1.0771, 0.5055, 0.0])


def test_a_tree_that_retires_every_vertex_is_restarted_not_given_up():
    """Seed 0 retires every vertex of its first tree (it never finds the corridor); the
    search starts a new tree within the same budget and plans. Without restarts the
    same seed gives up, with the reason in the user's words."""
    from dataclasses import replace

    import pathinvariant.planning.planner as planner

    scenario, start = _corner_start()
    # forward only: with reverse gear a failed search would be searched again
    scenario = scenario.model_copy(
        update={"planner": scenario.planner.model_copy(update={"reverse_speed": 0.0})})
    result = plan_scenario(scenario, seed=0, start=start)
    assert result and result.validation.valid and result.statistics.restarts >= 1
    again = plan_scenario(scenario, seed=0, start=start)
    np.testing.assert_array_equal(result.plan.states, again.plan.states)

    def no_restarts(problem, start, options, seed=None):
        return hyrrt(problem, start, replace(options, max_restarts=0), seed=seed)

    original = planner.hyrrt
    planner.hyrrt = no_restarts
    try:
        stuck = plan_scenario(scenario, seed=0, start=start)
    finally:
        planner.hyrrt = original
    assert not stuck and stuck.reason is PlannerReason.TREE_EXHAUSTED
    assert stuck.statistics.iterations < result.statistics.iterations
    assert "the search got stuck after" in stuck.message


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_the_corner_start_plans_with_other_seeds(seed):
    scenario, start = _corner_start()
    result = plan_scenario(scenario, seed=seed, start=start)
    assert result and result.validation.valid, result.message
