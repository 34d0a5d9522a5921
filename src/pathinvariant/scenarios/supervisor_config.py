"""Scenario sections ``supervisor`` (hysteresis of the uniting controller) and ``noise``
(measurement noise seen by the controllers, never applied to the true state)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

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
    the speed falls to ``speed_exit`` (each its own hysteresis band). The switch into
    kappa_0 also needs the speed at most ``speed_enter_max`` (default 1.25 x
    ``local_controller.nominal_speed``): inside U0 kappa_1 slows the car to the nominal
    speed, so that kappa_0 takes over a car it can hold in U0 (docs/mathematics.md,
    "The entry set"), and |x4| at most ``steer_enter_max`` (default 0.8 x
    ``car.max_steer``), so that kappa_0 has steering authority when it takes over.

    ``tracking_bound`` enforces Assumption 3: when the car strays that far from the
    plan it tracks, the supervisor plans again from where it is (counted with the
    overdue replans).

    ``max_replans`` bounds the replans of a plan that did not bring the car into T10
    (Assumption 3 failed) or that could not be made: past it the supervisor stops
    replanning, kappa_1 brakes the car to rest and the run reports a replan loop.

    ``path_end`` says what happens at the end of an open path: ``stop`` (a terminal
    phase brings the car to rest at the end point, on the path) or ``fail`` (kappa_0
    drives on to the end, and the run fails there). A closed path never ends.
    ``stop_rate`` is p [1/s] of the terminal phase (docs/mathematics.md, "The end of an
    open path").
    """

    # the bands between them (0 < c10 < c0 < 1, ...) are checked once, by the rule
    c0: Real = Field(0.9, description="outer (leave kappa_0) fraction of the tube")
    c10: Real = Field(0.5, description="inner (enter kappa_0) fraction of the tube")
    heading_enter: Real = Field(0.5, description="[rad]")
    heading_exit: Real = Field(1.2, description="[rad]")
    speed_enter: Real = Field(0.05, description="[m/s]")
    speed_exit: Real = Field(0.02, description="[m/s]; above 0, so that kappa_0 hands over "
                             "before its decoupling matrix turns singular")
    speed_enter_max: Real | None = Field(None, gt=0, description="[m/s]; default 1.25 x "
                                         "local_controller.nominal_speed")
    steer_enter_max: Real | None = Field(None, gt=0, lt=math.pi / 2, description="[rad] "
                                         "largest |x4| at the switch into kappa_0; default "
                                         "0.8 x car.max_steer")
    replan_after: Real = Field(3.0, gt=0, description="[s] past a plan's end before "
                                "kappa_1 plans again (Assumption 3 failed)")
    tracking_bound: Real | None = Field(None, gt=0, description="[m] largest distance "
                                        "between the car and the plan it tracks before "
                                        "the supervisor plans again; default 0.8 x "
                                        "planner.clearance_margin (none without a margin)")
    max_replans: Count = Field(3, ge=0, description="replans of an overdue or failed plan "
                             "before the supervisor stops and reports a replan loop")
    path_end: Literal["stop", "fail"] = Field("stop", description="at the end of an open "
                                              "path: stop there, or fail")
    stop_rate: Real = Field(1.0, gt=0, description="p [1/s] of the terminal phase: the "
                             "car stops within about 20/p seconds")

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
        if self.speed_enter_max is not None and not self.speed_enter < self.speed_enter_max:
            raise field_problem("speed_enter_max", self.speed_enter_max,
                                f"a speed > speed_enter = {self.speed_enter} [m/s]")
        return self

    def resolved_steer_enter_max(self, max_steer: float) -> float:
        """``steer_enter_max``, or 0.8 x the steering limit when not given [rad]."""
        if self.steer_enter_max is not None:
            return float(self.steer_enter_max)
        return 0.8 * float(max_steer)

    def resolved_tracking_bound(self, clearance_margin: float) -> float:
        """``tracking_bound``, or 0.8 x the planner's clearance margin when not given
        (inf without a margin) [m]: a car within it of a plan that keeps the margin
        from X_u keeps 0.2 x the margin from X_u (docs/mathematics.md, section 6)."""
        if self.tracking_bound is not None:
            return float(self.tracking_bound)
        return 0.8 * float(clearance_margin) if clearance_margin > 0 else math.inf

    def resolved_speed_enter_max(self, nominal_speed: float) -> float:
        """``speed_enter_max``, or 1.25 x the nominal speed v_r when not given [m/s]."""
        if self.speed_enter_max is not None:
            return float(self.speed_enter_max)
        return 1.25 * float(nominal_speed)


class NoiseConfig(StrictModel):
    """Gaussian measurement noise (standard deviations) on what the controllers see."""

    position: Real = Field(0.0, ge=0, description="[m], each coordinate")
    heading: Real = Field(0.0, ge=0, description="[rad]")
    steer: Real = Field(0.0, ge=0, description="[rad]")
    seed: Count = Field(0, ge=0)

    @property
    def active(self) -> bool:
        return self.position > 0 or self.heading > 0 or self.steer > 0
