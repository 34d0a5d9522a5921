"""Pure pursuit's tracking error against its plan (issue 9, item 2): measured per plan,
exact against a closed form, and inside the planner's clearance margin on the paper's
worlds (Assumption 3 in practice: no overdue plan)."""

import numpy as np
import pytest

from pathinvariant.analysis import metrics
from pathinvariant.analysis.metrics import distance_to_polyline
from pathinvariant.pipeline import run as run_algorithm_1
from pathinvariant.sweep.outcome import judge_run


def test_distance_to_polyline_matches_the_closed_form():
    """An L-shaped polyline (0,0) -> (2,0) -> (2,2): distance to the nearer leg, or to
    the corner or an end point where the foot falls off both legs."""
    corner = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.0, 3.0, (500, 2))
    # closed form: each leg is a clamped coordinate
    leg1 = np.hypot(points[:, 0] - np.clip(points[:, 0], 0, 2), points[:, 1])
    leg2 = np.hypot(points[:, 0] - 2.0, points[:, 1] - np.clip(points[:, 1], 0, 2))
    np.testing.assert_allclose(distance_to_polyline(points, corner, chunk=7),
                               np.minimum(leg1, leg2), rtol=0, atol=1e-12)


@pytest.mark.parametrize("shape", ["walk", "loop", "long legs"])
def test_distance_to_polyline_with_a_tree_equals_every_segment_bit_for_bit(shape):
    """The k-d tree search (many points and segments) gives what the search over every
    segment gives, to the bit: on a random walk with steps of many lengths, a loop that
    crosses itself many times, and a polyline with a few very long segments."""
    rng = np.random.default_rng(11)
    if shape == "walk":
        steps = rng.normal(size=(400, 2)) * rng.choice([0.001, 0.05, 0.3], (400, 1))
        vertices = np.cumsum(steps, axis=0)
    elif shape == "loop":
        t = np.linspace(0.0, 6.0 * np.pi, 700)
        vertices = np.column_stack([np.cos(3.1 * t) + 0.2 * t, np.sin(2.3 * t)])
    else:
        vertices = np.concatenate([np.linspace([0.0, 0.0], [1.0, 0.0], 300),
                                   [[40.0, 3.0], [-20.0, 5.0]],
                                   np.linspace([-20.0, 5.0], [-19.0, 6.0], 200)])
    lo, hi = vertices.min(axis=0) - 1.0, vertices.max(axis=0) + 1.0
    points = np.concatenate([rng.uniform(lo, hi, (1500, 2)),
                             vertices[rng.integers(0, len(vertices), 500)]
                             + rng.normal(0.0, 1e-3, (500, 2))])
    a, d = vertices[:-1], np.diff(vertices, axis=0)
    every = metrics._all_segments(points, a, d, np.maximum(np.sum(d * d, axis=1), 1e-300),
                                  256)
    fast = distance_to_polyline(points, vertices)
    np.testing.assert_array_equal(fast, every)
    np.testing.assert_array_equal(distance_to_polyline(points[:3], vertices), every[:3])


@pytest.mark.parametrize(("scenario", "start"), [
    ("paper-circle-center", None),
    ("paper-circle-center", (-1.3462, 1.0461, 0.1334)),   # issue 9, class D
    ("paper-circle-outside", (2.9149, -0.7917, 2.2175)),  # issue 9, class D
])
def test_tracking_error_stays_inside_the_clearance_margin(scenario, start):
    run = run_algorithm_1(scenario, start=start, duration=30.0)
    m, planner = run.metrics, run.setup.scenario.planner
    assert m.plans >= 1 and len(m.tracking_errors) == m.plans - m.failed_plans
    assert m.max_tracking_error == max(m.tracking_errors)
    assert m.max_tracking_error < planner.clearance_margin
    assert m.overdue_replans == 0 and m.converged
    assert all(a <= b + 1e-12 for a, b in zip(m.plan_lengths, m.plan_lengths_before,
                                               strict=True))


def test_a_car_past_the_tracking_bound_is_replanned_and_the_replan_counted():
    """Assumption 3 enforced: with supervisor.tracking_bound below the first plan's
    tracking error (0.034 m on the default start), the supervisor plans again from where
    the car is once it strays that far; the replan is counted, recorded with its cause
    and the verdict says so. A batched (lockstep) run gives the same plans."""
    from pathinvariant.pipeline import run_many
    from pathinvariant.sweep.outcome import judge_run

    free = run_algorithm_1("paper-circle-center", duration=25.0)
    assert free.setup.system.tracking_bound == pytest.approx(
        0.8 * free.setup.scenario.planner.clearance_margin)
    assert free.metrics.off_plan_replans == 0 and free.metrics.max_tracking_error > 0.03
    settings = {"supervisor.tracking_bound": 0.03}
    bound = run_algorithm_1("paper-circle-center", duration=25.0, settings=settings)
    m = bound.metrics
    assert m.off_plan_replans == 1 == m.overdue_replans
    assert [p.cause for p in bound.plans] == ["start", "off_plan"]
    # the guard is checked at the control instants: past the bound by one period at most
    assert 0.03 <= m.tracking_errors[0] < 0.03 + 0.01 * 1.5 * 0.5
    assert m.tracking_errors[1] < 0.03
    # Assumption 3 enforced, every claim held (one replan, one switch): ok, and it says so
    outcome = judge_run(bound)
    assert m.jumps == 2 and outcome.outcome == "ok" and "strayed" in outcome.reason
    many, = run_many("paper-circle-center", [dict(duration=25.0, settings=settings)])
    assert [p.cause for p in many.plans] == ["start", "off_plan"]
    assert many.metrics.jump_times == m.jump_times


def test_the_roll_past_a_short_first_leg_is_not_counted_as_off_plan():
    """`sweep paper-circle-center --samples 200 --seed 61 --clearance 0.05` sample 4
    (replay: ``pathinvariant run paper-circle-center --start=3.0554,1.8807,2.2537 --seed
    1800731034``): its plan begins with a 2.5 cm forward leg, then reverses; the braking
    roll (0.095 m at 0.5 m/s) carried the car 0.082 m from the plan, the off-plan guard
    fired, and every replan from the moving car was refused (a replan loop)."""
    run = run_algorithm_1("paper-circle-center", start=(3.0554, 1.8807, 2.2537),
                          seed=1800731034, duration=25.0)
    tracker = run.setup.system.plans.tracker(run.setup.z0)
    assert tracker.speeds[0] > 0 > tracker.speeds[tracker.leg_start[1]]  # the case
    m = run.metrics
    assert m.off_plan_replans == 0 and m.overdue_replans == 0 and m.replan_loop is False
    assert judge_run(run).outcome == "ok"
