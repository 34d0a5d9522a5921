"""Scenario section ``actuators``: how the car's commands reach its wheels.

The default is the ideal actuator of the paper's model (the extended car driven by a
steering rate and a jerk, commands acting at once).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem

__all__ = ["ActuatorsConfig"]


class ActuatorsConfig(StrictModel):
    """``actuators``: the steering and speed command interfaces and the commands' latency.

    ``interface: steer_rate`` (default) commands the steering rate x4' directly.
    ``steer_angle`` commands an angle through a servo: first-order lag
    ``steer_time_constant``, rate limit ``steer_rate_limit``, commands in steps of
    ``steer_step_deg`` degrees (the paper's packet: 1). ``steer_schedule`` says how the
    sampled-data kappa_0 (``local_controller.sampled: prediction``) picks a command on
    that grid: ``noise_shaping`` (the default with steps) feeds the quantization's error
    back (second order: the car's lateral error then sees a bounded quantization error
    instead of its growing sum; docs/sampled_data.md, "The paper's car"), ``nearest``
    sends the grid angle nearest to the plan's. Emulation sends the nearest.

    ``speed_interface: jerk`` (default) drives the extended car's jerk x6' directly;
    ``speed`` commands a speed through the drive's speed loop, critically damped with
    ``speed_time_constant`` tau (default 0.2 s; :class:`~pathinvariant.car.SpeedLoop`):
    v'' = (c - v) / tau^2 - 2 v' / tau, so speed and acceleration stay states.
    ``interface: steer_angle`` with ``speed_interface: speed`` is the Ackermann drive
    command (angle, speed).

    ``braking_time_constant`` tau_b (default 0.1 s; speed_interface: jerk only): kappa_1's
    speed servo (tau 0.2 s) brakes with this lag where its command stops or reverses the
    car (:class:`~pathinvariant.car.SpeedLoop`), and the planner's check that a moving
    start can stop before it reverses uses the same law. Braking from v0 to -r peaks at
    (v0 + r) / (e tau_b): 3.7 m/s^2 from 0.5 to -0.5 m/s. With ``speed_interface: speed``
    the drive's loop brakes as it tracks, with ``speed_time_constant``.

    ``latency`` is in control periods, whole or fractional (1.5: a command computed at
    t_k acts from t_k + 1.5 T). The sampled-data kappa_0 (``local_controller.sampled:
    prediction``) predicts the car over it and so compensates it; the emulated one
    does not.
    """

    interface: Literal["steer_rate", "steer_angle"] = "steer_rate"
    steer_time_constant: Real | None = Field(
        None, gt=0, description="servo lag [s] (steer_angle only; default 0.05)")
    steer_rate_limit: Real | None = Field(
        None, gt=0, description="servo rate limit [rad/s] (steer_angle only; default none)")
    steer_step_deg: Real = Field(0.0, ge=0, description="step of the angle commands [deg] "
                                                       "(steer_angle only; 0: none)")
    steer_schedule: Literal["nearest", "noise_shaping"] | None = Field(
        None, description="how the sampled kappa_0 picks a command on the steps' grid "
                          "(steer_step_deg > 0 only; default noise_shaping)")
    latency: Real = Field(0.0, ge=0, description="delay of the commands [control periods]")
    speed_interface: Literal["jerk", "speed"] = "jerk"
    speed_time_constant: Real | None = Field(
        None, gt=0, description="speed-loop lag tau [s] (speed_interface: speed only; "
                                "default 0.2)")
    braking_time_constant: Real | None = Field(
        None, gt=0, le=0.2, description="kappa_1's speed servo brakes (its command stops "
        "or reverses the car) with this lag [s], at most its tracking lag 0.2 s "
        "(speed_interface: jerk only; default 0.1)")

    @model_validator(mode="after")
    def _servo_fields_need_the_angle_interface(self):
        if self.interface == "steer_rate":
            for name in ("steer_time_constant", "steer_rate_limit"):
                if getattr(self, name) is not None:
                    raise field_problem(name, getattr(self, name),
                                        "only used with interface: steer_angle")
            if self.steer_step_deg:
                raise field_problem("steer_step_deg", self.steer_step_deg,
                                    "only used with interface: steer_angle")
        if self.steer_schedule is not None and not self.steer_step_deg:
            raise field_problem("steer_schedule", self.steer_schedule,
                                "only used with steer_step_deg > 0")
        if self.speed_interface == "jerk" and self.speed_time_constant is not None:
            raise field_problem("speed_time_constant", self.speed_time_constant,
                                "only used with speed_interface: speed")
        if self.speed_interface == "speed" and self.braking_time_constant is not None:
            raise field_problem("braking_time_constant", self.braking_time_constant,
                                "only used with speed_interface: jerk (the drive's loop "
                                "brakes with speed_time_constant)")
        return self

    def braking_lag(self) -> float:
        """tau_b [s]: the lag with which kappa_1's speed brakes the car (the drive's
        loop lag with ``speed_interface: speed``)."""
        if self.speed_interface == "speed":
            return self.speed_loop().time_constant
        return 0.1 if self.braking_time_constant is None else float(self.braking_time_constant)

    def delay(self, control_period: float | None) -> float:
        """The latency in seconds for ``control_period`` [s] (0 without one)."""
        return 0.0 if control_period is None else float(self.latency) * control_period

    def servo(self):
        """The :class:`~pathinvariant.car.SteeringServo` (steer_angle), or None."""
        if self.interface != "steer_angle":
            return None
        from pathinvariant.car import SteeringServo

        tau = 0.05 if self.steer_time_constant is None else float(self.steer_time_constant)
        rate = math.inf if self.steer_rate_limit is None else float(self.steer_rate_limit)
        return SteeringServo(tau, rate, math.radians(float(self.steer_step_deg)))

    def resolved_steer_schedule(self) -> str:
        """``steer_schedule``, or its default: noise_shaping with steps, else nearest."""
        if self.steer_schedule is not None:
            return self.steer_schedule
        return "noise_shaping" if self.steer_step_deg else "nearest"

    def speed_loop(self):
        """The :class:`~pathinvariant.car.SpeedLoop` (speed_interface: speed), or None."""
        if self.speed_interface != "speed":
            return None
        from pathinvariant.car import SpeedLoop

        tau = 0.2 if self.speed_time_constant is None else float(self.speed_time_constant)
        return SpeedLoop(tau)
