"""Scenario section ``simulation``: the two clocks (issue 10)."""

import math

import pytest

import pathinvariant as pi
from pathinvariant.scenarios import Scenario, ScenarioError
from pathinvariant.scenarios.simulation_config import SimulationConfig

CIRCLE = {"path": {"type": "circle", "radius": 1.0},
          "initial_state": {"position": [1.0, 0.0], "heading": math.pi / 2,
                            "steer": math.atan(0.3)}}


@pytest.mark.parametrize("simulation, message", [
    ({"integrator": "adaptive", "dt": 0.01}, r"dt = 0.01: only used with integrator: fixed"),
    ({"integrator": "adaptive", "control_rate": 50},
     r"control_rate = 50: only used with integrator: fixed"),
    ({"dt": 0.05, "control_rate": 50}, r"dt = 0.05: at most the control period "
                                        r"1/control_rate = 0.02 s"),
    ({"dt": 0.02}, r"dt = 0.02: at most the control period 1/control_rate = 0.01 s"),
])
def test_simulation_section_errors(simulation, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict({**CIRCLE, "simulation": simulation})


def test_control_rate_sets_the_sampling_period():
    assert SimulationConfig().step == 0.01  # fixed-step sampled data at 100 Hz by default
    assert SimulationConfig(control_rate=50).step == pytest.approx(0.02)
    assert SimulationConfig(integrator="adaptive").step is None


def test_simulation_section_maps_onto_simulate_with_two_clocks():
    """simulate_options() is the one mapping; control_rate: 20 alone works (issue 10)."""
    options = SimulationConfig(control_rate=20).simulate_options()
    assert options == {"integrator": "fixed", "dt": 0.001, "control_period": 0.05,
                       "output_dt": 0.01}
    assert SimulationConfig(control_rate=30, dt=0.002).simulate_options(0.01) == {
        "integrator": "fixed", "dt": 0.002, "control_period": pytest.approx(1 / 30),
        "output_dt": 0.01, "control_delay": 0.01}
    assert SimulationConfig(control_rate=2000).plant_step == pytest.approx(0.0005)
    assert SimulationConfig(integrator="adaptive").simulate_options()["integrator"] == "adaptive"


@pytest.mark.parametrize("rate", [20, 30, 47])
def test_any_control_rate_runs_with_the_default_output_spacing(rate):
    run = pi.run(Scenario.from_dict({**CIRCLE, "simulation": {"control_rate": rate,
                                                              "duration": 3.0}}))
    m = run.metrics
    assert m.termination_cause == "t_end" and m.samples == 301  # 3 s at output_dt = 0.01
    assert m.control_period == pytest.approx(1.0 / rate)
    # on a circle started on it the sampled kappa_0 keeps it at rounding level
    assert m.max_distance_at_samples < 1e-9 and m.max_distance_between_samples < 1e-9


def test_at_and_between_samples_are_the_control_instants_and_the_rest():
    """output_dt 1 ms, 20 Hz: every 50th stored sample is a control instant; the two
    figures split the final window's maximum between them."""
    run = pi.run(Scenario.from_dict({**CIRCLE, "simulation": {"control_rate": 20,
                                                              "duration": 2.0,
                                                              "output_dt": 0.001}}))
    m, table = run.metrics, run.table
    window = table["t"] >= m.final_window_start
    assert max(m.max_distance_at_samples, m.max_distance_between_samples) == (
        m.max_distance_final_window)
    at = window & (abs(table["t"] / 0.05 - (table["t"] / 0.05).round()) < 1e-9)
    assert at.sum() == 41  # t = 0, 0.05, ..., 2.0
    assert m.max_distance_at_samples == table["distance"][at].max()
    assert m.max_distance_between_samples == table["distance"][window & ~at].max()


def test_adaptive_runs_have_no_samples():
    run = pi.run(Scenario.from_dict({**CIRCLE, "simulation": {"integrator": "adaptive",
                                                              "duration": 1.0}}))
    assert run.metrics.control_period is None
    assert run.metrics.max_distance_at_samples is None
    assert run.metrics.max_distance_between_samples is None
