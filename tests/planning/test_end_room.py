"""The end room of an open path: X_f and the switch into kappa_0 leave out the path's
last ``end_room`` metres, so that kappa_0 settles before the terminal phase stops the
car at the end (issue 9: starts near the end of paper-sinusoid reached it under
kappa_0, or came to rest off the path)."""

import math

import numpy as np
import pytest

from pathinvariant.paths import Circle, Sinusoid
from pathinvariant.planning.target_set import TargetSet, end_room_used
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, Measurement, SwitchingRule


def _on_path(path, lam):
    """Car states on the path at ``lam``, heading along it, steering 0."""
    lam = np.atleast_1d(np.asarray(lam, dtype=float))
    p = np.asarray(path.point(lam), dtype=float).reshape(-1, 2)
    t = np.asarray(path.tangent(lam), dtype=float).reshape(-1, 2)
    return np.column_stack([p, np.arctan2(t[:, 1], t[:, 0]), np.zeros(len(lam))])


def _arc(path, lo, hi, n=20001):
    lam = np.linspace(lo, hi, n)
    return float(np.sum(np.hypot(*np.diff(np.asarray(path.point(lam)), axis=0).T)))


def test_x_f_leaves_out_the_last_metres_of_an_open_path():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    target = TargetSet(path, 0.05, 0.2, 0.6, end_room=5.0)
    # the cut lies 5 m of arc length before the end (quadrature oracle, 1 mm)
    assert _arc(path, target.lam_limit, 25.0) == pytest.approx(5.0, abs=1e-3)
    lam = np.array([target.lam_limit - 0.02, target.lam_limit + 0.02, 24.9, 3.0])
    states = _on_path(path, lam)
    expected = [True, False, False, True]
    assert target.contains(states).tolist() == expected
    assert target.contains_approx(states).tolist() == expected
    # without the room the whole path is X_f
    assert TargetSet(path, 0.05, 0.2, 0.6).contains(states).all()


def test_end_room_is_capped_at_half_an_open_path_and_ignored_on_a_closed_one():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 4.0))
    half = 0.5 * _arc(path, 0.0, 4.0)
    assert end_room_used(path, 100.0) == pytest.approx(half, rel=1e-4)
    assert end_room_used(path, 1.0) == 1.0
    assert end_room_used(Circle(1.0), 5.0) == 0.0
    circle = TargetSet(Circle(1.0), 0.05, 0.2, 0.6, end_room=5.0)
    assert circle.contains(_on_path(Circle(1.0), np.linspace(0, 6.2, 9))).all()
    with pytest.raises(ValueError, match=r"end_room = -1\.0: expected an arc length >= 0"):
        end_room_used(path, -1.0)


def test_no_switch_into_kappa_0_without_room_before_the_end():
    rule = SwitchingRule(tube=0.35, c0=0.5, c10=0.2, heading_enter=0.5, heading_exit=1.0,
                         speed_enter=0.1, speed_exit=0.05)
    on_path = dict(distance=0.0, heading_alignment=1.0, speed=0.5, steer=0.0)
    assert rule.enter_guard(Measurement(**on_path)) > 0  # closed path: room inf
    assert rule.enter_guard(Measurement(**on_path, room=0.3)) > 0
    assert rule.enter_guard(Measurement(**on_path, room=-0.3)) == -0.3
    assert rule.initial_mode(Measurement(**on_path, room=0.3)) == LOCAL
    assert rule.initial_mode(Measurement(**on_path, room=-0.3)) == GLOBAL
    assert any("too close to the end" in p
               for p in rule.describe_failed_entry(Measurement(**on_path, room=-0.3)))
    assert math.isinf(Measurement(**on_path).room)


def test_a_start_near_the_end_plans_back_and_meets_every_claim():
    """paper-sinusoid, `sweep --samples 100 --seed 41 --clearance 0.05 --duration 40`
    sample 4 (replay: ``pathinvariant run paper-sinusoid --start=24.052468,-2.473658,
    1.665181 --seed 2406318577``): without the end room it was captured 1 m before the
    end, reached it under kappa_0 and ran 3 jumps."""
    from pathinvariant.pipeline import run as run_algorithm_1
    from pathinvariant.sweep.outcome import judge_run

    run = run_algorithm_1("paper-sinusoid", start=(24.052468, -2.473658, 1.665181),
                          seed=2406318577, duration=40.0)
    outcome, m = judge_run(run), run.metrics
    assert outcome.outcome == "ok", outcome.reason
    assert m.jumps <= 2 and not m.path_end_reached
    path = run.setup.path
    room = run.setup.system.end_room
    assert room == pytest.approx(10.0 * 0.5)
    # the switch into kappa_0 happened with at least the room left before the end
    k = int(np.argmax(run.table["t"] >= m.switches_into_local[0]))
    lam = float(path.project(np.array([run.table["x1"][k], run.table["x2"][k]])))
    assert _arc(path, lam, path.domain.lam_max) >= room


def test_goals_of_a_start_in_the_end_room_end_where_the_room_begins():
    from pathinvariant.planning.car_problem import CarPlanningProblem
    from pathinvariant.scenarios import load_scenario

    scenario = load_scenario("paper-sinusoid")
    car, path, unsafe = scenario.build_car(), scenario.build_path(), scenario.build_unsafe_set()
    target = TargetSet(path, 0.05, 0.2, car.max_steer, end_room=5.0)
    goals = CarPlanningProblem.goal_states_along(path, car, unsafe, (24.0, 2.0, 0.0, 0.0),
                                                 8.0, lam_limit=target.lam_limit)
    lam = np.asarray(path.project(goals[:, :2]))
    assert lam.max() <= target.lam_limit
    # the 8 m window ahead of the start moved back to end at the room (within 2 cm)
    assert _arc(path, lam.min(), target.lam_limit) == pytest.approx(8.0, abs=0.03)
    assert target.contains(goals).all()
