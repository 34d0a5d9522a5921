"""Scenario section ``actuators`` and its use by ``run`` (issue 10)."""

import json
import math

import pytest

from pathinvariant.cli import main
from pathinvariant.scenarios import Scenario, ScenarioError

BASE = {"path": {"type": "circle", "radius": 1.7},
        "initial_state": {"position": [1.7, 0.0], "heading": math.pi / 2,
                          "steer": math.atan(0.27 / 1.7)},
        "car": {"wheelbase": 0.27, "max_steer": 0.35}}


def test_defaults_are_the_ideal_actuator():
    act = Scenario.from_dict(BASE).actuators
    assert act.interface == "steer_rate" and act.latency == 0 and act.servo() is None
    assert act.delay(0.05) == 0.0


def test_angle_interface_builds_the_servo():
    data = {**BASE, "actuators": {"interface": "steer_angle", "steer_time_constant": 0.08,
                                  "steer_rate_limit": 4.0, "steer_step_deg": 1.0,
                                  "latency": 1.5}}
    act = Scenario.from_dict(data).actuators
    servo = act.servo()
    assert (servo.time_constant, servo.rate_limit) == (0.08, 4.0)
    assert servo.quantum == pytest.approx(math.radians(1.0))
    assert act.delay(0.05) == pytest.approx(0.075)


@pytest.mark.parametrize("section, message", [
    ({"steer_time_constant": 0.1}, r"steer_time_constant = 0.1: only used with interface: "
                                   r"steer_angle"),
    ({"steer_step_deg": 1}, r"steer_step_deg = 1: only used with interface: steer_angle"),
    ({"latency": -1}, r"latency"),
    ({"interface": "throttle"}, r"interface"),
])
def test_actuators_section_errors(section, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict({**BASE, "actuators": section})


def test_latency_needs_the_fixed_integrator():
    data = {**BASE, "actuators": {"latency": 1}, "simulation": {"integrator": "adaptive"}}
    with pytest.raises(ScenarioError, match=r"actuators.latency = 1: expected 0 with "):
        Scenario.from_dict(data)


@pytest.mark.parametrize("sampled", ["emulation", "prediction"])
def test_run_drives_the_quantized_servo_car(tmp_path, sampled):
    import yaml

    data = {**BASE, "local_controller": {"nominal_speed": 0.1, "sampled": sampled},
            "simulation": {"duration": 30.0, "control_rate": 20},
            "actuators": {"interface": "steer_angle", "steer_rate_limit": 5.0,
                          "steer_step_deg": 1.0}}
    file = tmp_path / "s.yaml"
    file.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    main(["run", str(file), "--out", str(out), "--no-figures"])
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["termination_cause"] == "t_end"
    assert metrics["max_distance_after_capture"] < 1e-4  # 1-degree steps: ~1e-5 m


def test_closed_loop_runs_refuse_what_they_do_not_use_yet(tmp_path, capsys):
    import yaml

    data = {"path": {"type": "circle", "radius": 1.5},
            "initial_state": {"position": [3.0, 0.0]}, "actuators": {"latency": 1}}
    file = tmp_path / "s.yaml"
    file.write_text(yaml.safe_dump(data))
    assert main(["run", str(file), "--out", str(tmp_path / "out"), "--no-figures"]) == 2
    assert "used by local runs only" in capsys.readouterr().err
