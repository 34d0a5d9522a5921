"""The car's planning problem: closed-form propagation against RK4 and a circular-arc
closed form, steering cut at the limit, conservative collision checks against dense
sampling."""

import math

import numpy as np
import pytest

from pathinvariant.car import State
from pathinvariant.planning.car_problem import ClearanceGrid


def rk4_loop(car, x0, v, omega, duration, n=500):
    """Step-by-step RK4 of Car.kinematic_rhs (the oracle)."""
    x = np.array(x0, dtype=float)
    h = duration / n
    for _ in range(n):
        k1 = car.kinematic_rhs(x, v, omega)
        k2 = car.kinematic_rhs(x + 0.5 * h * k1, v, omega)
        k3 = car.kinematic_rhs(x + 0.5 * h * k2, v, omega)
        k4 = car.kinematic_rhs(x + h * k3, v, omega)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_propagation_matches_rk4(sinusoid_problem):
    problem = sinusoid_problem
    x0 = np.array([2.0, 4.0, 0.3, -0.2])
    inputs = np.array([[1.0, 1.2], [0.5, -0.7], [1.5, 0.0], [0.8, 1e-13]])
    durations = np.array([0.5, 0.5, 2.0, 1.0])  # none reaches the steering limit
    times, states = problem.propagate(x0, inputs, durations)
    assert times.shape == (4, problem.samples_per_edge + 1)
    for k in range(4):
        ref = rk4_loop(problem.car, x0, inputs[k, 0], inputs[k, 1], times[k, -1])
        np.testing.assert_allclose(states[k, -1], ref, atol=2e-6)
        np.testing.assert_allclose(states[k, 0], x0, atol=0)


def test_constant_steer_gives_circular_arc(sinusoid_problem):
    problem = sinusoid_problem
    steer = 0.4
    x0 = np.array([0.0, 0.0, 0.0, steer])
    radius = problem.car.wheelbase / math.tan(steer)
    times, states = problem.propagate(x0, np.array([[1.0, 0.0]]), np.array([2.0]))
    phi = times[0] / radius  # heading = arc length / radius at v = 1
    np.testing.assert_allclose(states[0, :, State.HEADING], phi, atol=1e-12)
    np.testing.assert_allclose(states[0, :, State.PX], radius * np.sin(phi), atol=1e-7)
    np.testing.assert_allclose(states[0, :, State.PY], radius * (1 - np.cos(phi)), atol=1e-7)


def test_edge_stops_at_steering_limit(sinusoid_problem):
    problem = sinusoid_problem
    limit = problem.car.max_steer
    times, states = problem.propagate(np.array([0, 0, 0, 0.5]), np.array([[1.0, 1.0]]),
                                      np.array([2.0]))
    assert times[0, -1] == pytest.approx(limit - 0.5)
    assert np.max(np.abs(states[..., State.STEER])) <= limit + 1e-15
    # already at the limit and pushing on: an empty edge, of which nothing is kept
    times, states = problem.propagate(np.array([0, 0, 0, limit]), np.array([[1.0, 1.0]]),
                                      np.array([1.0]))
    assert times[0, -1] == 0.0
    assert problem.safe_prefix(times, states, np.array([[1.0, 1.0]]), np.array([20]))[0] == 0


def _like(p, **changes):
    """A new CarPlanningProblem with the settings of ``p``, some of them changed."""
    from pathinvariant.planning.car_problem import CarPlanningProblem

    settings = dict(speed_bounds=p.speed_bounds, steer_rate_limit=p.steer_rate_limit,
                    max_duration=p.max_duration, samples_per_edge=p.samples_per_edge,
                    region=p.region, goal_states=p.goal_states)
    return CarPlanningProblem(p.car, p.unsafe_set, p.target, **{**settings, **changes})


def test_safe_prefix_is_conservative(sinusoid_problem):
    """No part of an edge kept by safe_prefix touches X_u under dense (1 mm) sampling,
    and edges that touch X_u are cut, not only refused."""

    p = sinusoid_problem
    dense = _like(p, samples_per_edge=3000)
    rng = np.random.default_rng(3)
    whole = cut = refused_touching = 0
    for _ in range(30):
        x0 = np.array([rng.uniform(0.5, 5.0), rng.uniform(0.5, 3.5), rng.uniform(-3, 3), 0.0])
        if p.unsafe_set.contains(x0[:2]):
            continue
        inputs, durations = p.sample_flow_inputs(rng, 32)
        times, states = p.propagate(x0, inputs, durations)
        last = np.full(32, states.shape[1] - 1)
        prefix = p.safe_prefix(times, states, inputs, last)
        assert np.all((prefix >= 0) & (prefix <= last))
        fine_t, fine = dense.propagate(x0, inputs, times[:, -1])
        kept = fine_t <= times[np.arange(32), prefix][:, None] * (1 + 1e-12)
        touches = p.unsafe_set.contains(fine[..., :2])
        assert not np.any(touches & kept)
        whole += int(np.sum(prefix == last))
        cut += int(np.sum((prefix > 0) & (prefix < last)))
        refused_touching += int(np.sum((prefix < last) & touches.any(axis=1)))
    assert whole > 100 and cut > 10 and refused_touching > 10


def test_safe_prefix_needs_the_exact_clearance_only_where_the_grid_cannot_decide(
        sinusoid_problem):
    """Grid bounds first and exact clearances where they cannot decide give the same
    prefixes as the exact clearance at every sample (a grid with no information)."""

    class NoGrid:
        def bounds(self, points):
            shape = np.shape(points)[:-1]
            return np.full(shape, -np.inf), np.full(shape, np.inf)

    p = sinusoid_problem
    exact = _like(p)
    exact.clearance_grid = NoGrid()
    rng = np.random.default_rng(5)
    for _ in range(40):
        x0 = np.array([rng.uniform(0.5, 5.0), rng.uniform(0.5, 3.5), rng.uniform(-3, 3), 0.0])
        if p.unsafe_set.contains(x0[:2]):
            continue
        inputs, durations = p.sample_flow_inputs(rng, 32)
        times, states = p.propagate(x0, inputs, durations)
        last = rng.integers(1, states.shape[1], 32)
        np.testing.assert_array_equal(p.safe_prefix(times, states, inputs, last),
                                      exact.safe_prefix(times, states, inputs, last))


def test_workspace_boundary_start_can_leave_inwards(circle_problem):
    problem = circle_problem
    x0 = np.array([3.5, -1.2, math.pi, 0.0])  # on the closed workspace's edge
    assert problem.state_safe(x0)
    inputs = np.array([[1.0, 0.0], [1.0, 0.5]])
    times, states = problem.propagate(x0, inputs, np.array([0.5, 0.5]))
    last = np.array([20, 20])
    np.testing.assert_array_equal(problem.safe_prefix(times, states, inputs, last), last)
    outwards = np.array([3.5, -1.2, 0.0, 0.0])
    times, states = problem.propagate(outwards, inputs, np.array([0.5, 0.5]))
    np.testing.assert_array_equal(problem.safe_prefix(times, states, inputs, last), 0)


def test_clearance_grid_is_a_lower_bound(sinusoid_problem):
    unsafe = sinusoid_problem.unsafe_set
    grid = ClearanceGrid(unsafe, 0.1)
    rng = np.random.default_rng(4)
    pts = np.column_stack([rng.uniform(-1, 26, 20000), rng.uniform(-3, 6, 20000)])
    exact = unsafe.obstacle_clearance(pts)
    bound = grid.lower_bound(pts)
    assert np.all(bound <= exact + 1e-12)
    near = exact < 0.5
    assert np.all(exact[near] - bound[near] <= 0.1 * math.sqrt(2) + 1e-12)  # tight near
    lower, upper = grid.bounds(pts)
    np.testing.assert_array_equal(lower, bound)
    assert np.all(exact <= upper + 1e-12)
    assert np.all(upper[near] - exact[near] <= 0.2 * math.sqrt(2) + 1e-12)
    for p in pts[:200]:
        assert grid.lower_bound_at(*p) == pytest.approx(grid.lower_bound(p[None])[0], abs=1e-12)


def test_clearance_grid_bounds_inside_the_grid_equal_the_masked_ones(sinusoid_problem):
    """A batch wholly inside the grid (one flat index) gets the same bits as the same
    points in a batch with a point outside the grid (the masked branch)."""
    grid = ClearanceGrid(sinusoid_problem.unsafe_set, 0.1)
    rng = np.random.default_rng(5)
    nx, ny = grid.values.shape
    pts = grid.origin + rng.uniform(0, 1, (3000, 2)) * np.array([nx, ny]) * grid.cell
    pts[:4] = grid.origin + np.array([[0.0, 0.0], [1.0, 1.0], [2.5, 3.0], [nx - 1, 0.5]]) \
        * grid.cell  # cell corners and edges
    outside = grid.origin - 1.0
    for got, masked in zip(grid.bounds(pts.reshape(30, 100, 2)),
                           grid.bounds(np.vstack([pts, outside])), strict=True):
        np.testing.assert_array_equal(got.reshape(-1), masked[:-1])
    for p in pts[:50]:
        assert grid.lower_bound_at(*p) == pytest.approx(grid.lower_bound(p), abs=1e-12)


def test_clearance_grid_bounds_on_a_map_world():
    """Occupancy map whose outside is occupied: bounds hold everywhere, -inf outside."""
    from pathlib import Path

    from pathinvariant.scenarios import load_scenario

    scenario = load_scenario(Path(__file__).resolve().parents[2] / "examples" / "warehouse"
                             / "warehouse-run.yaml")
    unsafe = scenario.build_unsafe_set().inflated(0.1)
    grid = ClearanceGrid(unsafe, 0.1)
    rng = np.random.default_rng(8)
    pts = rng.uniform(-1.0, 13.0, (20000, 2))
    exact = unsafe.obstacle_clearance(pts)
    lower, upper = grid.bounds(pts)
    assert np.all(lower <= exact + 1e-12) and np.all(exact <= upper + 1e-12)
    outside = (pts < 0).any(axis=1) | (pts[:, 0] > 12) | (pts[:, 1] > 8)
    assert np.all(np.isneginf(lower[outside]))


def test_bad_problem_parameters(sinusoid_problem):
    from pathinvariant.planning.car_problem import CarPlanningProblem

    p = sinusoid_problem
    base = dict(speed_bounds=(0.5, 1.0), steer_rate_limit=1.0, max_duration=1.0,
                samples_per_edge=8, region=p.region, goal_states=p.goal_states)
    cases = [
        ({"speed_bounds": (1.0, 0.5)}, r"speed_bounds = \(1\.0, 0\.5\): expected 0 < v_min"),
        ({"steer_rate_limit": 0.0}, r"steer_rate_limit = 0\.0: expected > 0"),
        ({"max_duration": -1.0}, r"max_duration = -1\.0: expected > 0"),
        ({"samples_per_edge": 1}, r"samples_per_edge = 1: expected an integer >= 2"),
        ({"grid_cell": 0.0}, r"grid_cell = 0\.0: expected a size > 0"),
    ]
    for change, match in cases:
        with pytest.raises(ValueError, match=match):
            CarPlanningProblem(p.car, p.unsafe_set, p.target, **{**base, **change})
