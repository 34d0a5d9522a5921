"""The motion planner's options, owned by the planner (the scenario's ``planner``
section converts to them: :meth:`pathinvariant.scenarios.planner_config.PlannerConfig.options`).

Lengths in metres, times in seconds, angles in radians. The defaults solve the built-in
paper scenarios.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PlannerOptions", "PLANNER_ALGORITHMS"]

#: The planners ``PlannerOptions.algorithm`` may name.
PLANNER_ALGORITHMS = ("hyrrt", "ompl-rrt", "ompl-kpiece", "ompl-est")


@dataclass(frozen=True)
class PlannerOptions:
    """Options of Problem 2's motion planner (HyRRT or an OMPL control planner).

    The target set X_f is {distance to the path <= target_distance, heading error to
    the direction of travel <= target_heading, |x4| <= max_steer}. Car inputs: forward
    speed in ``speed_bounds``, reverse speed up to ``reverse_speed`` and steering rate
    within ``steer_rate_limit``.

    Attributes
    ----------
    algorithm : str
        hyrrt | ompl-rrt | ompl-kpiece | ompl-est.
    seed : int
        Root seed of the planner's random numbers.
    max_iterations : int
        Iteration budget (HyRRT).
    time_limit : float or None
        Wall-clock budget [s]; None: none (OMPL then uses 10 s).
    speed_bounds : (float, float)
        [v_min, v_max] forward speed of the search [m/s]; the retimed plan drives at
        ``cruise_speed`` / ``end_speed``.
    reverse_speed : float
        Largest reverse speed |v| [m/s] (>= 0; 0: forward only, the paper's car). HyRRT
        (not the OMPL backends) searches with reverse gear when the forward-only search
        finds no plan (cusps are slow and harder to track: reverse is the last resort),
        drawing |v| in [min(v_min, reverse_speed), reverse_speed]; the retimed plan
        reverses at min(reverse_speed, cruise speed) and passes each cusp through a stop.
    start_speed : float
        Forward speed [m/s] of the car when the plan starts (>= 0; the scenario's
        planner section uses v_r; ``plan_motion(start_speed=)`` overrides it). A plan
        that begins in reverse is refused unless the car's roll forward while its speed
        servo brakes and reverses it (:func:`~pathinvariant.planning.escape.
        reversal_roll`, time constant ``braking_time_constant`` [s]) keeps out of X_u.
    braking_time_constant : float
        tau_b [s] of kappa_1's speed servo while it stops or reverses the car
        (:class:`~pathinvariant.car.SpeedLoop`; the actuators section's, default 0.1 s).
    cusp_speed : float
        Speed |v| [m/s] of the retimed plan at a cusp, on both sides of it (> 0; a
        tracker commanding 0 would stop short of it): the plan brakes to it at
        ``deceleration`` and accelerates from it at the same rate.
    steer_rate_limit : float
        |omega| bound [rad/s].
    target_distance : float
        X_f: distance to the path [m].
    target_heading : float
        X_f: heading error to the path [rad].
    max_duration : float
        T_m, longest flow edge [s].
    samples_per_edge : int
        Samples along each edge.
    candidates : int
        Random inputs tried per extension.
    goal_bias : float
        Probability of sampling X_f.
    goal_lookahead : float or None
        Goal samples within this arc length [m] ahead of the start's projection on the
        path; None: the whole path.
    clearance_margin : float
        Plans keep this far from the obstacles [m]: room for the tracker's error.
    prune_cell : (float, float)
        Reached-set cell: [position m, heading rad].
    end_speed : float or None
        Speed [m/s] the plan ends at: the speed kappa_0 takes over at (v_r, in the
        supervisor's entry band), clipped into ``speed_bounds``. None keeps the
        planner's speeds.
    cruise_speed : float or None
        Speed [m/s] before the plan brakes to ``end_speed`` (clipped into
        ``speed_bounds``); None: ``end_speed`` all along.
    deceleration : float
        Braking from the cruise speed to the end speed [m/s^2].
    end_hold : float
        The end speed is held for the plan's last ``end_hold`` seconds [s].
    shortcut : bool
        Shorten and smooth the plan for pure pursuit
        (:func:`pathinvariant.planning.shortcut.shortcut_plan`); False: the planner's
        plan (retimed to ``end_speed``).
    shortcut_attempts : int
        Random chords tried per round of the shortcut pass.
    end_room : float
        Arc length [m] at the end of an open path left out of X_f (at most half the
        path): a plan ends where kappa_0 still has path to settle on before the
        terminal phase stops the car; 0: none.
    """

    algorithm: str = "hyrrt"
    seed: int = 0
    max_iterations: int = 20000
    time_limit: float | None = None
    speed_bounds: tuple[float, float] = (0.5, 1.5)
    reverse_speed: float = 0.5
    start_speed: float = 0.0
    braking_time_constant: float = 0.1
    cusp_speed: float = 0.05
    steer_rate_limit: float = 1.5
    target_distance: float = 0.05
    target_heading: float = 0.2
    max_duration: float = 2.0
    samples_per_edge: int = 20
    candidates: int = 40
    goal_bias: float = 0.6
    goal_lookahead: float | None = 8.0
    clearance_margin: float = 0.1
    prune_cell: tuple[float, float] = (0.05, 0.15)
    end_speed: float | None = None
    cruise_speed: float | None = None
    deceleration: float = 0.5
    end_hold: float = 1.0
    shortcut: bool = True
    shortcut_attempts: int = 150
    end_room: float = 0.0

    def __post_init__(self) -> None:
        if self.algorithm not in PLANNER_ALGORITHMS:
            raise ValueError(f"algorithm = {self.algorithm!r}: expected one of "
                             f"{', '.join(PLANNER_ALGORITHMS)}")
        if not 0 < self.target_heading < math.pi:
            raise ValueError(f"target_heading = {self.target_heading!r}: expected an angle "
                             "in (0, pi) [rad]")
        if not (math.isfinite(self.reverse_speed) and self.reverse_speed >= 0):
            raise ValueError(f"reverse_speed = {self.reverse_speed!r}: expected a speed "
                             ">= 0 [m/s] (0: forward only)")
        if not (math.isfinite(self.start_speed) and self.start_speed >= 0):
            raise ValueError(f"start_speed = {self.start_speed!r}: expected a speed >= 0 [m/s]")
        if not (math.isfinite(self.braking_time_constant) and self.braking_time_constant > 0):
            raise ValueError(f"braking_time_constant = {self.braking_time_constant!r}: "
                             "expected a time > 0 [s]")
        if not (math.isfinite(self.cusp_speed) and self.cusp_speed > 0):
            raise ValueError(f"cusp_speed = {self.cusp_speed!r}: expected a speed > 0 [m/s]")
        for name in ("end_speed", "cruise_speed"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a speed > 0 [m/s] or None")
        if not (math.isfinite(self.deceleration) and self.deceleration > 0):
            raise ValueError(f"deceleration = {self.deceleration!r}: expected > 0 [m/s^2]")
        if not (math.isfinite(self.end_room) and self.end_room >= 0):
            raise ValueError(f"end_room = {self.end_room!r}: expected an arc length >= 0 [m]")
        if not (math.isfinite(self.end_hold) and self.end_hold >= 0):
            raise ValueError(f"end_hold = {self.end_hold!r}: expected a time >= 0 [s]")
