"""A replan loop is cut after max_replans overdue replans: no more jumps, the car brakes
to rest, and the cause is reported (issue 9, class C's endless replanning)."""

from types import SimpleNamespace

import numpy as np
import pytest

from pathinvariant.car import Car, State
from pathinvariant.control import LocalController
from pathinvariant.hybrid import simulate
from pathinvariant.paths import Circle
from pathinvariant.supervisor import HYBRID_STATE_DIM, ClosedLoop, Memory, PlanBook, SwitchingRule
from pathinvariant.supervisor.switching import GLOBAL

CAR = Car(0.3, 0.6)


class _Failed(SimpleNamespace):
    def __bool__(self):
        return False


def _loop(max_replans):
    calls = []

    def planner(start, index, speed):
        calls.append(index)
        return _Failed(message="no plan (test)", plan=None,
                       statistics=SimpleNamespace(time_s=0.0))

    far_path = Circle(0.5, center=(50.0, 50.0))  # never reached: kappa_1 throughout
    system = ClosedLoop(CAR, far_path, LocalController(CAR, far_path, 1.0),
                        PlanBook(planner, lambda plan: None), SwitchingRule(tube=0.1), 1.0,
                        replan_after=2.0, max_replans=max_replans)
    z0 = np.zeros(HYBRID_STATE_DIM)
    z0[Memory.MODE] = GLOBAL
    z0[State.SPEED_OFFSET] = -0.5  # moving at 0.5 m/s
    return system, z0, calls


@pytest.mark.parametrize("max_replans", [0, 3])
def test_after_max_replans_no_more_replans(max_replans):
    system, z0, calls = _loop(max_replans)
    solution = simulate(system, z0, (0.0, 20.0), integrator="fixed", dt=0.01, max_jumps=50)
    assert solution.termination_cause.name == "T_END"
    # a failed plan is overdue replan_after = 2 s after it was made: jumps at 2, 4, 6 s
    np.testing.assert_allclose(solution.jump_times, 2.0 * np.arange(1, max_replans + 1),
                               atol=1e-9)
    assert sorted(set(calls)) == list(range(max_replans + 1))
    assert system.replans_exhausted(solution.x[-1])
    speed = 1.0 + solution.x[:, State.SPEED_OFFSET]
    assert abs(speed[-1]) < 1e-6  # braked to rest


def test_the_metrics_report_the_loop_and_its_cause():
    from pathinvariant.analysis.metrics import measure, trajectory_table

    system, z0, _ = _loop(3)
    solution = simulate(system, z0, (0.0, 12.0), integrator="fixed", dt=0.01, max_jumps=50)
    # the controllers run at every step here: no control period of their own
    setup = SimpleNamespace(system=system, car=CAR, path=system.path, tube=0.1,
                            scenario=SimpleNamespace(simulation=SimpleNamespace(step=None)),
                            local_controller=system.local_controller,
                            unsafe_set=SimpleNamespace(
                                workspace=None,
                                obstacle_clearance=lambda p: np.full(len(p), np.inf)))
    plans = system.plan_records(solution)
    metrics = measure(setup, solution, trajectory_table(setup, solution), plans)
    assert metrics.replan_loop and metrics.overdue_replans == 3
    assert metrics.replan_loop_cause == "replanning failed: no plan (test)"
    assert not metrics.success
