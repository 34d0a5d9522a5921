"""Independent plan validation: the vectorized RK4 against a step-by-step loop, and
every way a plan can be wrong is caught."""

from dataclasses import replace

import numpy as np

from pathinvariant.planning.result import MotionPlan
from pathinvariant.planning.validation import _rk4_edge, _rk4_edges, validate_car_plan


def test_vectorized_rk4_equals_loop(sinusoid_problem):
    car = sinusoid_problem.car
    x0 = np.array([1.0, 2.0, 0.4, -0.3])
    v, omega, h, n = 1.3, 0.9, 0.004, 200
    fast = _rk4_edge(x0, v, omega, h, n, car.wheelbase)
    x = x0.copy()
    for k in range(n):
        k1 = car.kinematic_rhs(x, v, omega)
        k2 = car.kinematic_rhs(x + 0.5 * h * k1, v, omega)
        k3 = car.kinematic_rhs(x + 0.5 * h * k2, v, omega)
        k4 = car.kinematic_rhs(x + h * k3, v, omega)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        np.testing.assert_allclose(fast[k + 1], x, rtol=0, atol=1e-12)


def test_edges_integrated_together_equal_edge_by_edge():
    """_rk4_edges (edges of equal step counts integrated together, the start values
    chained in edge order) gives _rk4_edge from each previous end, bit for bit: edges
    of 1 to 60 steps in random order, repeated counts, both gears, steering either way."""
    rng = np.random.default_rng(7)
    counts = rng.choice([1, 2, 17, 40, 40, 60], size=80)
    edges = [(float(rng.choice([-1, 1]) * rng.uniform(0.2, 1.5)),
              float(rng.uniform(-0.8, 0.8)), float(rng.uniform(1e-3, 5e-3)), int(n))
             for n in counts]
    x = np.array([1.0, -2.0, 0.7, 0.05])
    together = _rk4_edges(x, edges, 0.3)
    for (v, omega, h, n), piece in zip(edges, together, strict=True):
        alone = _rk4_edge(x, v, omega, h, n, 0.3)
        np.testing.assert_array_equal(piece[1:], alone[1:])
        x = alone[-1]
    assert _rk4_edges(x, [], 0.3) == []


def straight_plan(x0, v, duration, samples=10):
    """A straight constant-speed plan (its exact solution), one edge."""
    t = np.linspace(0, duration, samples + 1)
    states = np.tile(np.asarray(x0, float), (samples + 1, 1))
    states[:, 0] += v * t * np.cos(x0[2])
    states[:, 1] += v * t * np.sin(x0[2])
    inputs = np.tile([v, 0.0], (samples + 1, 1))
    return MotionPlan(t=t, j=np.zeros(samples + 1, int), states=states, inputs=inputs,
                      knots=np.array([0, samples]))


def check(problem, plan):
    return validate_car_plan(plan, problem.car, problem.unsafe_set, problem.target,
                             speed_bounds=problem.speed_bounds,
                             steer_rate_limit=problem.steer_rate_limit)


def test_good_plan_passes(sinusoid_problem):
    # drive along y = 0 ... onto the sinusoid at the origin with heading pi/4
    plan = straight_plan([-0.5, -0.5, np.pi / 4, 0.0], 1.0, 0.5 * np.sqrt(2) + 0.02)
    result = check(sinusoid_problem, plan)
    assert result.valid, result.message
    assert result.max_spacing <= 0.002 and result.max_deviation < 1e-9
    assert result.end_distance < 0.05


def test_collision_is_caught(sinusoid_problem):
    # straight through the box (1, 2, 0.5, 0.5)
    plan = straight_plan([0.5, 2.25, 0.0, 0.0], 1.0, 2.0)
    result = check(sinusoid_problem, plan)
    assert not result.valid and not result.safe
    assert "touches X_u" in result.message and result.min_clearance < 0


def test_corner_clip_between_coarse_samples_is_caught(sinusoid_problem):
    # passes 1 mm inside the corner (1.5, 2.5) of a box, with samples 0.4 m apart
    y = 2.499
    plan = straight_plan([1.3, y - 0.2, np.pi / 4, 0.0], 1.0, 0.6, samples=1)
    result = check(sinusoid_problem, plan)
    assert not result.safe, result.message


def test_tampered_plan_is_caught(sinusoid_problem):
    plan = straight_plan([-0.5, -0.5, np.pi / 4, 0.0], 1.0, 0.72)
    states = plan.states.copy()
    states[5, 0] += 0.01
    result = check(sinusoid_problem, replace(plan, states=states))
    assert not result.valid and "differs from its re-simulation" in result.message


def test_input_bounds_and_target_are_enforced(sinusoid_problem):
    fast = straight_plan([-0.5, -0.5, np.pi / 4, 0.0], 3.0, 0.24)
    result = check(sinusoid_problem, fast)
    assert not result.valid and "speed outside" in result.message
    short = straight_plan([-0.5, -0.5, np.pi / 4, 0.0], 1.0, 0.3)
    result = check(sinusoid_problem, short)
    assert result.safe and not result.reached and "misses X_f" in result.message
