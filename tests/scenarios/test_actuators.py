"""Scenario section ``actuators`` and its use by ``run`` (issue 10)."""

import json
import math

import numpy as np
import pytest

import pathinvariant as pi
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
    ({"speed_time_constant": 0.1}, r"speed_time_constant = 0.1: only used with "
                                   r"speed_interface: speed"),
    ({"speed_interface": "speed", "speed_time_constant": 0}, r"speed_time_constant"),
    ({"speed_interface": "throttle"}, r"speed_interface"),
    ({"braking_time_constant": 0.3}, r"braking_time_constant"),
    ({"braking_time_constant": 0}, r"braking_time_constant"),
    ({"speed_interface": "speed", "braking_time_constant": 0.1},
     r"braking_time_constant = 0.1: only used with speed_interface: jerk"),
])
def test_actuators_section_errors(section, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict({**BASE, "actuators": section})


def test_speed_interface_builds_the_speed_loop():
    act = Scenario.from_dict(BASE).actuators
    assert act.speed_interface == "jerk" and act.speed_loop() is None
    act = Scenario.from_dict({**BASE, "actuators": {"speed_interface": "speed"}}).actuators
    assert act.speed_loop().time_constant == 0.2  # the default lag
    act = Scenario.from_dict({**BASE, "actuators": {"speed_interface": "speed",
                                                    "speed_time_constant": 0.35}}).actuators
    assert act.speed_loop().time_constant == 0.35


def test_plans_are_made_within_the_servo_rate_limit():
    section = {"interface": "steer_angle", "steer_rate_limit": 1.0}
    with pytest.raises(ScenarioError, match=r"planner.steer_rate_limit = 1.5: expected <= "
                                            r"actuators.steer_rate_limit = 1 rad/s"):
        Scenario.from_dict({**BASE, "actuators": section})
    fine = Scenario.from_dict({**BASE, "actuators": section,
                               "planner": {"steer_rate_limit": 1.0}})
    assert fine.planner.steer_rate_limit == 1.0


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


OFF_PATH = {"path": {"type": "circle", "radius": 1.5},
            "initial_state": {"position": [3.0, 0.0], "heading": math.pi / 2},
            "simulation": {"duration": 30.0, "control_rate": 20}}


@pytest.mark.parametrize("actuators", [
    {"interface": "steer_angle", "steer_rate_limit": 5.0},
    {"latency": 1.0},
    {"interface": "steer_angle", "steer_rate_limit": 5.0, "latency": 1.5},
    {"interface": "steer_angle", "steer_step_deg": 1.0},
    {"interface": "steer_angle", "steer_step_deg": 1.0, "latency": 1.0},
    {"speed_interface": "speed"},
    {"interface": "steer_angle", "steer_rate_limit": 5.0, "speed_interface": "speed",
     "speed_time_constant": 0.3, "latency": 1.0},
])
def test_kappa_1_and_the_supervisor_drive_the_same_actuators(actuators):
    """A start off the path (kappa_1, then kappa_0) at 20 Hz: pure pursuit commands the
    servo (in whole degrees too), the latency is predicted over in both modes, and the run
    converges (Theorem 1's verdict) with one switch; with 1-degree steps the car stays
    within the quantization's limit cycle instead (1.25e-3 m measured at 1 m/s)."""
    run = pi.run(Scenario.from_dict({**OFF_PATH, "actuators": actuators}), seed=3)
    m, table = run.metrics, run.table
    assert m.initial_mode == "kappa_1" and m.mode_switches == 1 and m.final_mode == "kappa_0"
    quantized = actuators.get("steer_step_deg", 0) > 0
    if quantized:
        assert not m.converged and m.max_distance_final_window < 2e-3
    else:
        assert m.success and m.max_distance_final_window < 1e-9, m
    if actuators.get("interface") == "steer_angle":
        servo = run.setup.system.servo
        assert np.abs(table["u2"]).max() <= 0.6 + 1e-12  # angles, in both modes
        if quantized:
            commands = np.degrees(table["u2"])
            np.testing.assert_allclose(commands, np.round(commands), atol=1e-9)
        # omega is the servo's rate, not the angle command
        np.testing.assert_allclose(table["omega"], servo.steer_rate(table["x4"], table["u2"]))
    loop = run.setup.system.speed_loop
    if actuators.get("speed_interface") == "speed":  # u1 is a speed command, in both modes
        assert loop is not None and np.all(np.abs(table["u1"] - table["v"]) < 1.0)
    else:
        assert loop is None


@pytest.mark.parametrize("rate, actuators", [
    (20, {}),
    # a fast servo: the closed loop's model over the latency must resolve its lag (at
    # 10 ms steps it was 7.7x the error without latency; SteeringServo.model_step)
    (100, {"interface": "steer_angle", "steer_time_constant": 0.02, "steer_rate_limit": 5.0}),
])
def test_one_sample_of_latency_is_compensated_in_a_run(rate, actuators):
    """One sample of latency on the ellipse, through run: predicted over, the error at
    the plant's resolution stays within 2x of no latency (issue 10's target)."""
    x, y, heading, steer = on_ellipse()
    data = {"path": {"type": "ellipse", "a": 3.0, "b": 1.5, "rotation": 0.3},
            "initial_state": {"position": [x, y], "heading": heading, "steer": steer},
            "simulation": {"duration": 20.0, "control_rate": rate, "output_dt": 0.001},
            "actuators": actuators}
    plain = pi.run(Scenario.from_dict(data)).metrics
    late = pi.run(Scenario.from_dict({**data, "actuators": {**actuators, "latency": 1}})
                  ).metrics
    for m in (plain, late):  # 4.4e-6 m at 20 Hz: above capture_tolerance, not converged
        assert m.final_mode == "kappa_0" and m.mode_switches == 0
        assert max(m.max_distance_at_samples, m.max_distance_between_samples) < 1e-5
    worst = max(late.max_distance_at_samples, late.max_distance_between_samples)
    assert worst <= 2.0 * max(plain.max_distance_at_samples,
                              plain.max_distance_between_samples)


def on_ellipse():
    from pathinvariant.paths import Ellipse

    path = Ellipse(3.0, 1.5, rotation=0.3)
    p, d1 = path.point(0.0), path.point(0.0, 1)
    return (float(p[0]), float(p[1]), math.atan2(d1[1], d1[0]),
            math.atan(float(path.curvature(0.0)) * 0.3))


def test_braking_lag_reaches_kappa_1_servo_and_the_planner():
    """One law: kappa_1's servo brakes with the lag the planner's roll assumes."""
    from pathinvariant.scenarios.assembly import build_closed_loop

    for section, lag in (({}, 0.1), ({"braking_time_constant": 0.05}, 0.05)):
        scenario = Scenario.from_dict({**BASE, "actuators": section})
        assert scenario.actuators.braking_lag() == lag
        assert scenario.planner_options().braking_time_constant == lag
        servo = build_closed_loop(scenario).system.speed_servo
        assert (servo.time_constant, servo.braking) == (0.2, lag)
    drive = Scenario.from_dict({**BASE, "actuators": {"speed_interface": "speed",
                                                      "speed_time_constant": 0.3}})
    assert drive.planner_options().braking_time_constant == 0.3  # the drive's own loop
