"""The OMPL backend: same problem, same validation, same PlannerResult (skipped without
OMPL)."""

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("ompl.control")

from pathinvariant.planning.ompl_backend import _flow_step, plan_with_ompl  # noqa: E402
from pathinvariant.planning.planner import plan_scenario  # noqa: E402
from pathinvariant.planning.result import PlannerReason, PlannerStatus  # noqa: E402
from pathinvariant.scenarios import load_scenario  # noqa: E402


@pytest.fixture(scope="module")
def easy_circle():
    scenario = load_scenario("paper-circle-center")
    planner = scenario.planner.model_copy(update={"target_heading": 0.3, "time_limit": 20.0})
    return scenario.model_copy(update={"planner": planner})


@pytest.mark.parametrize("algorithm", ["ompl-rrt", "ompl-kpiece", "ompl-est"])
def test_ompl_planners_give_validated_plans(easy_circle, algorithm):
    result = plan_scenario(easy_circle, seed=1, algorithm=algorithm)
    assert result.algorithm == algorithm
    if result.status is PlannerStatus.EXACT:
        assert result and result.validation.valid
        np.testing.assert_array_equal(result.plan.states[0], easy_circle.initial_state_vector())
        assert result.validation.end_distance <= 0.05
    else:  # OMPL's own plan clipped an obstacle between its steps: reported, not hidden
        assert not result and result.reason in (PlannerReason.INVALID_PLAN,
                                                PlannerReason.TIME_BUDGET)


def test_invalid_ompl_plan_is_never_a_success(easy_circle, monkeypatch):
    from pathinvariant.planning.planner import build_car_problem

    s = easy_circle
    problem = build_car_problem(s.build_car(), s.build_unsafe_set(), s.build_path(),
                                s.initial_state_vector(),
                                s.planner.options(s.local_controller.nominal_speed))
    real = problem.validate

    def clipped(plan):
        check = real(plan)
        return replace(check, valid=False, safe=False, message="touches X_u (simulated)")

    monkeypatch.setattr(problem, "validate", clipped)
    result = plan_with_ompl(problem, s.initial_state_vector(), "ompl-rrt", seed=2,
                            time_limit=20.0)
    assert not result and result.plan is None
    if result.validation is not None:  # OMPL found a plan, which the check rejected
        assert result.reason is PlannerReason.INVALID_PLAN
        assert "touches X_u (simulated)" in result.message


def test_flow_step_stops_steering_at_its_limit():
    from pathinvariant import Car

    car = Car(0.3, 0.6)
    pieces = _flow_step((0.0, 0.0, 0.0, 0.5), 1.0, 1.0, 0.3, car)
    assert len(pieces) == 2
    (end1, w1, dt1), (end2, w2, dt2) = pieces
    assert dt1 == pytest.approx(0.1) and w1 == 1.0 and end1[3] == pytest.approx(0.6)
    assert dt2 == pytest.approx(0.2) and w2 == 0.0 and end2[3] == pytest.approx(0.6)


def test_unknown_ompl_algorithm(easy_circle):
    from pathinvariant.planning.planner import build_car_problem

    s = easy_circle
    problem = build_car_problem(s.build_car(), s.build_unsafe_set(), s.build_path(),
                                s.initial_state_vector(),
                                s.planner.options(s.local_controller.nominal_speed))
    with pytest.raises(ValueError, match=r"algorithm = 'ompl-sst': expected one of ompl-rrt"):
        plan_with_ompl(problem, s.initial_state_vector(), "ompl-sst")
