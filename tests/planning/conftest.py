"""Worlds shared by the planning tests."""

import pytest

from pathinvariant.planning.planner import build_car_problem
from pathinvariant.scenarios import load_scenario


@pytest.fixture(scope="session")
def sinusoid_scenario():
    return load_scenario("paper-sinusoid")


@pytest.fixture(scope="session")
def sinusoid_problem(sinusoid_scenario):
    s = sinusoid_scenario
    return build_car_problem(s.build_car(), s.build_unsafe_set(), s.build_path(),
                             s.initial_state_vector(),
                             s.planner.options(s.local_controller.nominal_speed))


@pytest.fixture(scope="session")
def circle_problem():
    s = load_scenario("paper-circle-center")
    return build_car_problem(s.build_car(), s.build_unsafe_set(), s.build_path(),
                             s.initial_state_vector(),
                             s.planner.options(s.local_controller.nominal_speed))
