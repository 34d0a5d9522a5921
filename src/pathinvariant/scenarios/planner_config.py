"""Scenario sections ``planner`` (the motion planner of kappa_1) and ``tracker`` (the pure
pursuit that follows its plan).

Lengths in metres, times in seconds, angles in radians (``target_heading_deg`` also
accepted). The defaults solve the built-in paper scenarios.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from pathinvariant.planning.options import PLANNER_ALGORITHMS, PlannerOptions
from pathinvariant.scenarios.base import Pair, Real, StrictModel, field_problem, resolve_degrees

__all__ = ["PlannerConfig", "TrackerConfig", "PLANNER_ALGORITHMS"]

Count = Annotated[int, Field(strict=True)]

_DEFAULT = PlannerOptions()
_OPTION_NAMES = tuple(f.name for f in dataclasses.fields(PlannerOptions))


class PlannerConfig(StrictModel):
    """``planner``: Problem 2's motion planner (HyRRT or an OMPL control planner).

    The target set X_f is {distance to the path <= target_distance, heading error to
    the direction of travel <= target_heading, |x4| <= max_steer}. Car inputs: forward
    speed in ``speed_bounds`` (by default ``speed_bounds_relative`` times the nominal
    speed v_r, its low end at most ``agile_speed``), reverse speed up to
    ``reverse_speed`` (the search reverses only where no forward plan exists) and
    steering rate within ``steer_rate_limit``. Found plans are
    shortcut and smoothed for pure pursuit (``shortcut``), driven at
    ``cruise_speed_relative`` v_r and braked to v_r, the speed kappa_0 takes over at.
    """

    degree_fields = ("target_heading",)

    algorithm: Literal["hyrrt", "ompl-rrt", "ompl-kpiece", "ompl-est"] = Field(
        _DEFAULT.algorithm, description="hyrrt | ompl-rrt | ompl-kpiece | ompl-est"
    )
    seed: Count = Field(
        _DEFAULT.seed, ge=0, description="root seed of the planner's random numbers"
    )
    max_iterations: Count = Field(
        _DEFAULT.max_iterations, ge=1, description="iteration budget (HyRRT)"
    )
    time_limit: Real | None = Field(
        _DEFAULT.time_limit,
        gt=0,
        description="wall-clock budget [s]; null: none (OMPL then uses 10 s)",
    )
    speed_bounds: Pair | None = Field(
        None, description="[v_min, v_max] forward speed [m/s]; null: "
        "speed_bounds_relative times local_controller.nominal_speed"
    )
    speed_bounds_relative: Pair = Field(
        (1.0, 3.0), description="[v_min, v_max] / v_r, used when speed_bounds is null "
        "(v_min at most agile_speed): plans end at v_r, inside the supervisor's entry band"
    )
    agile_speed: Real = Field(
        0.5, gt=0, description="with speed_bounds null, the search's slowest speed is at "
        "most this [m/s]: it turns as tightly per metre as a car driven this slowly "
        "(omega is bounded in time; retiming sets the driven speed, so the search's is free)"
    )
    reverse_speed: Real = Field(
        _DEFAULT.reverse_speed, ge=0, description="largest reverse speed [m/s]; 0: forward "
        "only. Reverse gear is searched when no forward plan exists (HyRRT only)"
    )
    cusp_speed: Real = Field(
        _DEFAULT.cusp_speed, gt=0, description="speed [m/s] of a plan at a cusp (where it "
        "changes gear), braked to and accelerated from at `deceleration`"
    )
    steer_rate_limit: Real = Field(
        _DEFAULT.steer_rate_limit, gt=0, description="|omega| bound [rad/s]"
    )
    target_distance: Real = Field(
        _DEFAULT.target_distance, gt=0, description="X_f: distance to the path [m]"
    )
    target_heading: Real = Field(
        _DEFAULT.target_heading,
        gt=0,
        lt=math.pi,
        description="X_f: heading error to the path [rad]",
    )
    max_duration: Real = Field(
        _DEFAULT.max_duration, gt=0, description="T_m, longest flow edge [s]"
    )
    samples_per_edge: Count = Field(
        _DEFAULT.samples_per_edge, ge=2, description="samples along each edge"
    )
    candidates: Count = Field(
        _DEFAULT.candidates, ge=1, description="random inputs tried per extension"
    )
    goal_bias: Real = Field(
        _DEFAULT.goal_bias, ge=0, lt=1, description="probability of sampling X_f"
    )
    goal_lookahead: Real | None = Field(
        _DEFAULT.goal_lookahead,
        gt=0,
        description="goal samples within this arc length [m] ahead of the "
        "start's projection on the path; null: the whole path",
    )
    clearance_margin: Real = Field(
        _DEFAULT.clearance_margin,
        ge=0,
        description="plans keep this far from the obstacles [m]: room for the "
        "tracker's error (the executed trajectory is not the plan)",
    )
    prune_cell: Pair = Field(
        _DEFAULT.prune_cell, description="reached-set cell: [position m, heading rad]"
    )
    end_room_time: Real = Field(
        10.0, ge=0, description="on an open path, X_f leaves out the last end_room_time x "
        "v_r metres (at most half the path): kappa_0 settles on the path before the stop "
        "at its end begins; 0: plans may end anywhere on the path"
    )
    cruise_speed_relative: Real = Field(
        1.5, gt=0, description="plans drive at this times v_r (within the speed bounds), "
        "then brake to v_r and hold it for their last end_hold seconds"
    )
    deceleration: Real = Field(
        _DEFAULT.deceleration, gt=0, description="braking from the cruise speed to v_r "
        "[m/s^2]"
    )
    end_hold: Real = Field(
        _DEFAULT.end_hold, ge=0, description="a plan holds v_r for its last end_hold "
        "seconds [s] (kappa_1's speed servo settles before the switch into kappa_0)"
    )
    shortcut: bool = Field(
        _DEFAULT.shortcut, strict=True,
        description="shorten and smooth each plan for pure pursuit (chords re-checked "
        "against X_u, the tracker rolled out along them, the result validated); false: "
        "the planner's plan, retimed to end at v_r"
    )
    shortcut_attempts: Count = Field(
        _DEFAULT.shortcut_attempts, ge=0, description="random chords tried per round of "
        "the shortcut pass (seeded by seed)"
    )

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data):
        return resolve_degrees(data, cls.degree_fields, {"target_heading": (0.0, math.pi)})

    @model_validator(mode="after")
    def _check(self):
        for name in ("speed_bounds", "speed_bounds_relative"):
            bounds = getattr(self, name)
            if bounds is not None and not 0 < bounds[0] <= bounds[1]:
                raise field_problem(
                    name,
                    list(bounds),
                    "expected [v_min, v_max] with 0 < v_min <= v_max"
                    + (" [m/s]" if name == "speed_bounds" else " (times v_r)"),
                )
        if not (self.prune_cell[0] > 0 and self.prune_cell[1] > 0):
            raise field_problem(
                "prune_cell", list(self.prune_cell), "expected [position > 0 m, heading > 0 rad]"
            )
        return self

    def resolved_speed_bounds(self, nominal_speed: float) -> tuple[float, float]:
        """[v_min, v_max] [m/s]: ``speed_bounds``, or ``speed_bounds_relative`` times
        v_r = ``nominal_speed`` with v_min at most ``agile_speed`` (a faster search turns
        less per metre: on a scene with v_r = 1 m/s, [1, 3] m/s lost the plan of a start
        0.3 m from the edge that [0.5, 3] keeps)."""
        if self.speed_bounds is not None:
            return tuple(float(v) for v in self.speed_bounds)
        low, high = (float(k) * float(nominal_speed) for k in self.speed_bounds_relative)
        return min(low, float(self.agile_speed)), high

    def options(self, nominal_speed: float,
                braking_time_constant: float | None = None) -> PlannerOptions:
        """The planner's own :class:`~pathinvariant.planning.options.PlannerOptions`
        for the nominal speed v_r [m/s] (``local_controller.nominal_speed``): the
        speed bounds resolved, and plans ending at v_r; ``braking_time_constant``
        [s], the lag of kappa_1's servo braking (None: PlannerOptions' default;
        :meth:`Scenario.planner_options` passes the actuators')."""
        values = {name: getattr(self, name) for name in _OPTION_NAMES
                  if name not in ("speed_bounds", "end_speed", "cruise_speed", "start_speed",
                                  "braking_time_constant", "end_room")}
        if braking_time_constant is not None:
            values["braking_time_constant"] = float(braking_time_constant)
        return PlannerOptions(**values, speed_bounds=self.resolved_speed_bounds(nominal_speed),
                              end_speed=float(nominal_speed), start_speed=float(nominal_speed),
                              cruise_speed=self.cruise_speed_relative * float(nominal_speed),
                              end_room=self.end_room_time * float(nominal_speed))


class TrackerConfig(StrictModel):
    """``tracker``: pure pursuit kappa_1 of the plan's positions.

    Look-ahead l_d = max(lookahead_gain * v, min_lookahead); the steering rate
    drives x4 towards the pure-pursuit angle at ``steer_gain`` (1/s), within
    ``steer_rate_limit`` and the car's steering limit.
    """

    lookahead_gain: Real = Field(0.6, gt=0, description="k in l_d = k v [s]")
    min_lookahead: Real = Field(0.3, gt=0, description="smallest l_d [m]")
    steer_gain: Real = Field(10.0, gt=0, description="x4 -> delta rate gain [1/s]")
    steer_rate_limit: Real = Field(3.0, gt=0, description="|omega| bound [rad/s]")
    path_extension: Real = Field(
        3.0,
        ge=0,
        description="after the plan's end, pure pursuit follows the path for "
        "this arc length [m] (the paper's plan x' is defined on [0, inf))",
    )
    search_window: Real = Field(
        1.0,
        gt=0,
        description="how far ahead of the carried progress the nearest plan point is searched [m]",
    )
    speed_preview: Real = Field(
        0.4, ge=0, description="on a leg that ends in a cusp (reverse gear), the speed "
        "commanded is the plan's this long ahead [s] (plan time, never past the cusp): "
        "kappa_1's speed servo (time constant 0.2 s) lags its command by about 0.4 s, falls "
        "behind the plan and overshoots the stop")
