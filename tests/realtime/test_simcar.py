"""simcar's plant and actuators against closed forms (no network)."""

import math

import numpy as np
import pytest

from pathinvariant import Car
from pathinvariant.realtime import Command, CommandMode, SimCarSettings
from pathinvariant.realtime.simcar import SimCar

CAR = Car(wheelbase=0.3, max_steer=0.6)
DT = 1e-3


def _drive(settings, command, start=(0.0, 0.0, 0.0, 0.0), steps=1000):
    plant = SimCar(CAR, start, settings)
    plant.apply(command, 0.0)
    steer = []
    for k in range(steps):
        plant.advance(k * DT, DT)
        steer.append(plant.x[3])
    return plant, np.array(steer)


def test_ideal_actuators_drive_the_exact_circle():
    delta, v = 0.3, 0.8
    plant, _ = _drive(SimCarSettings(), Command(0, 0.0, CommandMode.KAPPA_0, delta, speed=v),
                      start=(0.0, 0.0, 0.0, delta), steps=2000)
    radius = CAR.wheelbase / math.tan(delta)
    theta = v * 2.0 / radius  # 2 s
    np.testing.assert_allclose(plant.x[:3], [radius * math.sin(theta),
                                             radius * (1 - math.cos(theta)), theta],
                               atol=1e-10)
    assert plant.speed == v


def test_held_rates_follow_the_commands_ramp():
    cmd = Command(0, 0.0, CommandMode.KAPPA_1, 0.1, steering_angle_velocity=0.2, speed=0.5,
                  acceleration=0.1, jerk=0.2)
    plant, steer = _drive(SimCarSettings(), cmd, start=(0, 0, 0, 0.1), steps=300)
    t = 0.3
    assert steer[-1] == pytest.approx(0.1 + 0.2 * t, abs=1e-12)
    assert plant.speed == pytest.approx(0.5 + 0.1 * t + 0.5 * 0.2 * t**2, abs=1e-12)


def test_servo_lag_is_first_order():
    tau = 0.05
    _, steer = _drive(SimCarSettings(steer_lag=tau),
                      Command(0, 0.0, CommandMode.KAPPA_0, 0.3, speed=0.5), steps=200)
    k = np.arange(1, 201)
    np.testing.assert_allclose(steer, 0.3 * (1 - np.exp(-k * DT / tau)), atol=1e-12)


def test_rate_limit_quantization_and_steering_limit():
    _, steer = _drive(SimCarSettings(steer_rate_limit=2.0),
                      Command(0, 0.0, CommandMode.KAPPA_0, 0.3, speed=0.5), steps=200)
    np.testing.assert_allclose(steer, np.minimum(2.0 * DT * np.arange(1, 201), 0.3),
                               atol=1e-12)
    step = math.radians(1.0)
    _, steer = _drive(SimCarSettings(steer_step=step),
                      Command(0, 0.0, CommandMode.KAPPA_0, 0.2, speed=0.5), steps=5)
    assert steer[-1] == pytest.approx(round(0.2 / step) * step)  # 11 degrees
    _, steer = _drive(SimCarSettings(), Command(0, 0.0, CommandMode.KAPPA_0, 1.0, speed=0.5),
                      steps=5)
    assert steer[-1] == CAR.max_steer


def test_stop_and_speed_lag():
    """The speed loop is the model's (SpeedLoop, critically damped): a step of the set
    point gives v = 1 - (1 + t / tau) exp(-t / tau); the command's acceleration and jerk
    are not extrapolated (the speed is the set point)."""
    tau = 0.1
    plant, _ = _drive(SimCarSettings(speed_lag=tau),
                      Command(0, 0.0, CommandMode.KAPPA_0, 0.0, speed=1.0, acceleration=0.5,
                              jerk=0.3), steps=100)
    assert plant.speed == pytest.approx(1 - 2 * math.exp(-1.0), abs=1e-10)
    assert plant.accel == pytest.approx(0.1 / tau**2 * math.exp(-1.0), abs=1e-8)  # RK4
    plant.apply(Command.stop(1, 0.0), 0.0)
    for k in range(3000):  # the double pole: (1 + t / tau) exp(-t / tau) after the stop
        plant.advance(0.1 + k * DT, DT)
    assert plant.speed < 1e-8


@pytest.mark.parametrize("field, value, match", [
    ("loss", 1.0, "loss = 1.0: expected a probability"),
    ("latency", -0.1, "latency = -0.1: expected a number >= 0"),
    ("pose_rate", 0.0, "pose_rate = 0.0: expected a rate > 0"),
    ("pose_format", "xml", "pose_format = 'xml'"),
])
def test_bad_settings(field, value, match):
    with pytest.raises(ValueError, match=match):
        SimCarSettings(**{field: value})
