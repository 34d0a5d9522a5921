"""Noise-shaped angle commands (control/sampled.py, ``steer_schedule: noise_shaping``).

Oracles: the telescoping sums of second-order error feedback (the commands' error sums
to n_{k-1} - n_k, its double sum to -n_k), the servo's grid, and the paper's car on its
circle, where the lateral error is the double integral of the steering error: its floor
v^2 kappa' T^2 q / 2 (docs/sampled_data.md, "The paper's car").
"""

import math

import numpy as np
import pytest

import pathinvariant as pi
from pathinvariant.car import Car, SteeringServo
from pathinvariant.control import LocalController
from pathinvariant.control.sampled import SampledLocalController, noise_shaped_command
from pathinvariant.paths import Circle
from pathinvariant.scenarios import Scenario, ScenarioError
from pathinvariant.supervisor import Memory

Q = math.radians(1.0)
SERVO = SteeringServo(0.05, 5.0, Q)
WHEELBASE, RADIUS = 0.27, 1.7
ANGLE = math.atan(WHEELBASE / RADIUS)  # 9.025 deg: not a command value


@pytest.mark.parametrize("wanted", [
    np.full(400, ANGLE),
    ANGLE + 0.1 * np.sin(0.07 * np.arange(400)),  # a varying plan
])
def test_the_commands_error_and_its_sum_stay_within_the_quantum(wanted):
    memory, commands = (0.0, 0.0), []
    for angle in wanted:
        command, memory = noise_shaped_command(SERVO, float(angle), 0.35, memory)
        commands.append(command)
        assert abs(memory[0]) <= Q / 2 + 1e-15
    commands = np.array(commands)
    np.testing.assert_allclose(commands / Q, np.round(commands / Q), atol=1e-9)  # the grid
    error = np.cumsum(commands - wanted)  # n_{k-1} - n_k
    assert np.abs(error).max() <= Q + 1e-12
    assert np.abs(np.cumsum(error)).max() <= Q / 2 + 1e-12  # -n_k
    # the nearest grid angle instead: 9 deg for ever, the double sum grows as k^2
    nearest = np.array([SERVO.command(float(a), 0.35) for a in wanted])
    assert np.abs(np.cumsum(np.cumsum(nearest - wanted))).max() > 100 * Q


def test_at_the_steering_limit_the_clip_is_not_carried():
    memory = (0.0, 0.0)
    for _ in range(20):
        command, memory = noise_shaped_command(SERVO, 0.5, 0.35, memory)
        assert command == 0.35 and abs(memory[0]) <= Q / 2
    command, memory = noise_shaped_command(SERVO, math.nan, 0.35, memory)
    assert math.isnan(command) and abs(memory[0]) <= Q / 2  # passed on, memory kept


def test_bad_schedules_are_refused():
    k0 = LocalController(Car(WHEELBASE, 0.35), Circle(RADIUS), 1.0)
    with pytest.raises(ValueError, match=r"steer_schedule = 'dither': expected one of"):
        SampledLocalController(k0, 0.05, servo=SERVO, steer_schedule="dither")
    with pytest.raises(ValueError, match=r"expected 'nearest' without a quantized servo"):
        SampledLocalController(k0, 0.05, servo=SteeringServo(0.05),
                               steer_schedule="noise_shaping")


BASE = {"car": {"wheelbase": WHEELBASE, "max_steer": 0.35},
        "path": {"type": "circle", "radius": RADIUS},
        "initial_state": {"position": [RADIUS, 0.0], "heading": math.pi / 2, "steer": ANGLE},
        "actuators": {"interface": "steer_angle", "steer_time_constant": 0.05,
                      "steer_rate_limit": 5.0, "steer_step_deg": 1.0}}


@pytest.mark.parametrize("actuators, message", [
    ({"interface": "steer_angle", "steer_schedule": "nearest"},
     r"steer_schedule = 'nearest': only used with steer_step_deg > 0"),
])
def test_a_schedule_without_steps_is_refused(actuators, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict({**BASE, "actuators": actuators})


def test_the_schedule_defaults_to_noise_shaping_and_needs_the_sampled_design():
    assert Scenario.from_dict(BASE).actuators.resolved_steer_schedule() == "noise_shaping"
    data = {**BASE, "local_controller": {"sampled": "emulation"},
            "actuators": {**BASE["actuators"], "steer_schedule": "noise_shaping"}}
    with pytest.raises(ScenarioError, match=r"only used with local_controller.sampled: "
                                            r"prediction"):
        Scenario.from_dict(data)


def _paper_car_run(schedule, latency=0.0, duration=14.0):
    data = {**BASE, "local_controller": {"nominal_speed": 1.0},
            "simulation": {"duration": duration, "control_rate": 20, "dt": 0.001,
                           "output_dt": 0.001},
            "actuators": {**BASE["actuators"], "steer_schedule": schedule,
                          "latency": latency}}
    run = pi.run(Scenario.from_dict(data))
    assert run.metrics.initial_mode == "kappa_0" and run.metrics.jumps == 0
    return run


#: v^2 kappa' T^2 q / 2 at 1 m/s: the lateral error the shaped quantization error leaves
FLOOR = 1.0 / (WHEELBASE * math.cos(ANGLE) ** 2) * 0.05 ** 2 * Q / 2  # 8.3e-5 m


@pytest.mark.parametrize("latency", [0.0, 1.0])
def test_the_paper_car_reaches_the_shaped_floor(latency):
    """1 m/s, 20 Hz, 1-degree steps: within 3x the floor (measured 1.5e-4 m = 1.8x),
    with one sample of latency compensated too; the nearest command is 4 mm off."""
    run = _paper_car_run("noise_shaping", latency)
    m = run.metrics
    assert m.max_distance_final_window < 3 * FLOOR, m.max_distance_final_window
    # the memory is the closed loop's state: at each instant n2 is the n1 before it
    # (under a latency, one instant later; the first command, held two periods there,
    # leaves it off once: skipped)
    sol = run.solution
    instants = np.flatnonzero(np.isclose(sol.t / 0.05, np.round(sol.t / 0.05), atol=1e-9))
    memory = sol.x[instants][3:, Memory.COMMAND_MEMORY:Memory.COMMAND_MEMORY + 2]
    assert np.abs(memory).max() <= Q / 2 + 1e-12 and np.abs(memory).max() > Q / 10
    np.testing.assert_allclose(memory[1:, 1], memory[:-1, 0], rtol=0, atol=1e-13)
    # the mean curvature over the final window is the path's, to the grid's step over
    # the window's periods
    late = run.table["t"] >= m.final_window_start
    curvature = np.tan(run.table["x4"][late]).mean() / WHEELBASE
    step = (math.tan(math.radians(10.0)) - math.tan(math.radians(9.0))) / WHEELBASE
    periods = (run.table["t"][-1] - m.final_window_start) / 0.05
    assert abs(curvature - 1.0 / RADIUS) < 2 * step / periods


def test_without_the_schedule_the_paper_car_is_far_above_the_floor():
    m = _paper_car_run("nearest").metrics
    assert m.max_distance_final_window > 10 * 3 * FLOOR  # 4 mm measured
