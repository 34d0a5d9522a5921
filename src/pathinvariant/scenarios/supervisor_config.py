"""Scenario sections ``supervisor`` (hysteresis of the uniting controller) and ``noise``
(measurement noise seen by the controllers, never applied to the true state)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem, resolve_degrees

__all__ = ["SupervisorConfig", "NoiseConfig"]

Count = Annotated[int, Field(strict=True)]


class SupervisorConfig(StrictModel):
    """Hysteresis thresholds of the supervisor H_K (paper eqs. (T10), (Hyb-control)).

    The distance sets are U0 = {dist < c0 tube} and T10 = {dist <= c10 tube}, with the
    tube from ``local_controller.tube``. The switch into kappa_0 also needs the heading
    within ``heading_enter`` of the path's direction of travel and the speed at least
    ``speed_enter``; kappa_0 is left when the heading error exceeds ``heading_exit`` or
    the speed falls to ``speed_exit`` (each its own hysteresis band).
    """

    # the bands between them (0 < c10 < c0 < 1, ...) are checked once, by the rule
    c0: Real = Field(0.9, description="outer (leave kappa_0) fraction of the tube")
    c10: Real = Field(0.5, description="inner (enter kappa_0) fraction of the tube")
    heading_enter: Real = Field(0.5, description="[rad]")
    heading_exit: Real = Field(1.2, description="[rad]")
    speed_enter: Real = Field(0.05, description="[m/s]")
    speed_exit: Real = Field(0.0, description="[m/s]")
    replan_after: Real = Field(3.0, gt=0, description="[s] past a plan's end before "
                                "kappa_1 plans again (Assumption 3 failed)")

    degree_fields = ("heading_enter", "heading_exit")

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data):
        return resolve_degrees(data, cls.degree_fields)

    @model_validator(mode="after")
    def _bands(self):
        from pathinvariant.supervisor.switching import threshold_problems

        for name, value, expected in threshold_problems(
                self.c0, self.c10, self.heading_enter, self.heading_exit, self.speed_enter,
                self.speed_exit):
            raise field_problem(name, value, expected)
        return self


class NoiseConfig(StrictModel):
    """Gaussian measurement noise (standard deviations) on what the controllers see."""

    position: Real = Field(0.0, ge=0, description="[m], each coordinate")
    heading: Real = Field(0.0, ge=0, description="[rad]")
    steer: Real = Field(0.0, ge=0, description="[rad]")
    seed: Count = Field(0, ge=0)

    @property
    def active(self) -> bool:
        return self.position > 0 or self.heading > 0 or self.steer > 0
