"""The hysteresis logic of the uniting supervisor H_K, as pure functions of what the
supervisor measures (distance to the path, heading alignment, speed).

Paper eqs. (T10) and (Hyb-control): with the tube n_c (the paper's delta_y) and
0 < c10 < c0 < 1,

    U0  = {dist <  c0  n_c}          T10 = {dist <= c10 n_c}
    C_0 = closure(U0)                C_1 = closure(complement of T10)
    D_0 = closure(complement of U0)  D_1 = T10
    q+  = 1 - q                      (the plant state does not jump)

Lemma 1 needs, besides dist < n_c, the heading condition <grad pi, (cos x3, sin x3)> > 0
and v_r + x5 > delta when kappa_0 takes over. The paper's D_1 ignores them; here the
switch into kappa_0 requires them too, each with its own hysteresis band so that noise
cannot make the supervisor chatter:

    D_1 = T10 n {cos(heading error) >= cos(heading_enter)}
              n {speed_enter <= speed <= speed_enter_max} n {|x4| <= steer_enter_max}
    D_0 = closure(complement of U0) u {cos(heading error) <= cos(heading_exit)}
                                    u {speed <= speed_exit} u {speed >= speed_exit_max}

The upper speed bound keeps kappa_0 from taking over a car that a plan drives at several
times the nominal speed: the overshoot of the transverse chain grows with the speed at
entry (docs/mathematics.md, "The entry set"). ``speed_exit_max`` defaults to infinity:
kappa_0 then follows its own speed reference, which may be faster than the entry band.
The steering bound leaves kappa_0 steering authority: a car handed over with the
steering at its limit cannot follow kappa_0's u2, the linearization no longer holds and
the speed chain collapses (the issue's class C). It gates the entry only.

The guard functions are signed (>= 0 exactly on the jump set) so that the simulator can
locate switches exactly.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

__all__ = ["SwitchingRule", "threshold_problems", "Measurement", "Mode", "LOCAL", "GLOBAL",
           "TERMINAL"]


class Mode(IntEnum):
    """The supervisor's logic variable q (paper eq. (Hyb-control))."""

    LOCAL = 0  #: q = 0: kappa_0, the local path-invariant controller
    GLOBAL = 1  #: q = 1: kappa_1, plan + pure pursuit
    TERMINAL = 2  #: q = 2: kappa_end, the stop at the end of an open path (not the paper's)

    @property
    def controller(self) -> str:
        """The controller's name: "kappa_0" or "kappa_1" as in the paper, "kappa_end"."""
        return "kappa_end" if self is Mode.TERMINAL else f"kappa_{self.value}"


LOCAL = Mode.LOCAL
GLOBAL = Mode.GLOBAL
TERMINAL = Mode.TERMINAL


def _least(*values):
    """min of floats, or entrywise of arrays (a batch of runs)."""
    if type(values[0]) is np.ndarray:
        return np.minimum.reduce(np.broadcast_arrays(*values))
    return min(values)


def _greatest(*values):
    """max of floats, or entrywise of arrays (a batch of runs)."""
    if type(values[0]) is np.ndarray:
        return np.maximum.reduce(np.broadcast_arrays(*values))
    return max(values)


@dataclass(frozen=True)
class Measurement:
    """What the supervisor looks at.

    Attributes
    ----------
    distance : float
        Euclidean distance from the (measured) position to the path [m].
    heading_alignment : float
        cos of the angle between the heading and grad pi (the direction of travel).
    speed : float
        v_r + x5 [m/s].
    steer : float, default 0
        |x4| [rad].
    room : float, default inf
        Arc length [m] from the foot point to the end of an open path, less the end
        room that kappa_0 needs to settle before the terminal stop (see
        :class:`~pathinvariant.planning.target_set.TargetSet`); inf on a closed path
        or without a terminal stop. D_1 and the start in kappa_0 need room >= 0.
    """

    distance: float
    heading_alignment: float
    speed: float
    steer: float = 0.0
    room: float = math.inf


def threshold_problems(c0, c10, heading_enter, heading_exit, speed_enter, speed_exit, *,
                       hysteresis: bool = True) -> list[tuple[str, float, str]]:
    """(name, value, expected) for each band the thresholds do not form; empty if they do.

    The one check of the thresholds, for :class:`SwitchingRule` and the scenario's
    ``supervisor`` section (whose fields carry these names): 0 < c10 < c0 < 1 (c10 = c0
    for the plain threshold), 0 < heading_enter < heading_exit < pi/2 [rad] and
    0 <= speed_exit < speed_enter [m/s]. NaN fails every comparison and is refused.
    """
    problems = []
    if not hysteresis:
        if not 0 < c10 == c0 < 1:
            problems.append(("c10", c10, "a plain threshold (hysteresis=False) expects "
                                         f"0 < c10 = c0 < 1 (c0 = {c0:g})"))
    elif not 0 < c0 < 1:
        problems.append(("c0", c0, f"expected 0 < c10 < c0 < 1 (c10 = {c10:g})"))
    elif not 0 < c10 < c0:
        problems.append(("c10", c10, f"expected 0 < c10 < c0 = {c0:g} (the hysteresis band)"))
    if not 0 < heading_exit < math.pi / 2:
        problems.append(("heading_exit", heading_exit, "expected 0 < heading_enter < "
                         f"heading_exit < pi/2 (heading_enter = {heading_enter:.4g}) [rad]"))
    elif not 0 < heading_enter < heading_exit:
        problems.append(("heading_enter", heading_enter, "expected 0 < heading_enter < "
                         f"heading_exit = {heading_exit:.4g} [rad]"))
    if not 0 < speed_enter:
        problems.append(("speed_enter", speed_enter, "expected 0 <= speed_exit < "
                         f"speed_enter (speed_exit = {speed_exit:g}) [m/s]"))
    elif not 0 <= speed_exit < speed_enter:
        problems.append(("speed_exit", speed_exit, "expected 0 <= speed_exit < speed_enter "
                         f"= {speed_enter:g} [m/s]"))
    return problems


@dataclass(frozen=True)
class SwitchingRule:
    """Thresholds of the hysteresis supervisor (see the module docstring).

    Parameters
    ----------
    tube : float
        n_c, the neighbourhood width of Lemma 1 [m].
    c0, c10 : float
        Fractions of the tube, 0 < c10 < c0 < 1.
    heading_enter, heading_exit : float
        Heading-error thresholds [rad], 0 < enter < exit < pi/2.
    speed_enter, speed_exit : float
        Speed thresholds [m/s], 0 <= exit < enter.
    speed_enter_max, speed_exit_max : float, default inf
        Upper speed thresholds [m/s], speed_enter < speed_enter_max < speed_exit_max
        (or both infinite).
    steer_enter_max : float, default inf
        Largest |x4| [rad] at which kappa_0 may take over.
    hysteresis : bool, default True
        False gives the plain (non-hybrid) threshold of the paper's Fig. 1 for
        experiments: c10 = c0, a single distance threshold that noise makes chatter.
        The scenario schema never builds one.
    """

    tube: float
    c0: float = 0.9
    c10: float = 0.5
    heading_enter: float = 0.5
    heading_exit: float = 1.2
    speed_enter: float = 0.05
    speed_exit: float = 0.0
    speed_enter_max: float = math.inf
    speed_exit_max: float = math.inf
    steer_enter_max: float = math.inf
    hysteresis: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tube) and self.tube > 0):
            raise ValueError(f"tube = {self.tube!r}: expected a width > 0 [m]")
        problems = threshold_problems(self.c0, self.c10, self.heading_enter,
                                      self.heading_exit, self.speed_enter, self.speed_exit,
                                      hysteresis=self.hysteresis)
        if problems:
            name, value, expected = problems[0]
            raise ValueError(f"{name} = {value:g}: {expected}")
        if self.hysteresis and self.c0 - self.c10 < 0.1:
            warnings.warn(
                f"c0 - c10 = {self.c0 - self.c10:.3g}: a narrow hysteresis band "
                f"({(self.c0 - self.c10) * self.tube:.3g} m) lets measurement noise make the "
                "supervisor chatter", stacklevel=3)
        if not self.steer_enter_max > 0:
            raise ValueError(f"steer_enter_max = {self.steer_enter_max!r}: expected an "
                             "angle > 0 [rad]")
        upper = (self.speed_enter < self.speed_enter_max < self.speed_exit_max
                 or self.speed_enter < self.speed_enter_max == self.speed_exit_max == math.inf)
        if not upper:
            raise ValueError(
                f"speed_enter = {self.speed_enter!r}, speed_enter_max = "
                f"{self.speed_enter_max!r}, speed_exit_max = {self.speed_exit_max!r}: "
                "expected speed_enter < speed_enter_max < speed_exit_max [m/s]"
            )

    @property
    def enter_distance(self) -> float:
        """Radius of T10, c10 n_c [m]."""
        return self.c10 * self.tube

    @property
    def leave_distance(self) -> float:
        """Radius of U0, c0 n_c [m]."""
        return self.c0 * self.tube

    def enter_guard(self, m: Measurement) -> float:
        """>= 0 exactly on D_1 (switch kappa_1 -> kappa_0); floats, or arrays of one
        start per entry."""
        return _least(
            self.enter_distance - m.distance,
            m.heading_alignment - math.cos(self.heading_enter),
            m.speed - self.speed_enter,
            self.speed_enter_max - m.speed,
            self.steer_enter_max - m.steer,
            m.room,
        )

    def leave_guard(self, m: Measurement) -> float:
        """>= 0 exactly on D_0 (switch kappa_0 -> kappa_1); floats or arrays."""
        return _greatest(
            m.distance - self.leave_distance,
            math.cos(self.heading_exit) - m.heading_alignment,
            self.speed_exit - m.speed,
            m.speed - self.speed_exit_max,
        )

    def jump_guard(self, q: int, m: Measurement) -> float:
        """The guard of the jump set D_q of the current mode (none in the terminal
        phase, which the supervisor never leaves)."""
        if q == TERMINAL:
            return -1.0
        return self.enter_guard(m) if q == GLOBAL else self.leave_guard(m)

    def in_jump_set(self, q: int, m: Measurement) -> bool:
        return self.jump_guard(q, m) >= 0.0

    def in_flow_set(self, q: int, m: Measurement) -> bool:
        """C_q: the closure of the complement of D_q (guard <= 0)."""
        return self.jump_guard(q, m) <= 0.0

    def initial_mode(self, m: Measurement) -> int:
        """Algorithm 1, lines 1-4: start in kappa_0 when its hypotheses hold.

        The start is in kappa_0's flow set C_0 (dist <= c0 n_c, heading and speed not in
        D_0) and satisfies Lemma 1's entry conditions (as for D_1, but with the distance
        band of C_0 instead of T10, as Algorithm 1 allows for q = 0).
        """
        lemma1 = (m.heading_alignment >= math.cos(self.heading_enter)
                  and self.speed_enter <= m.speed <= self.speed_enter_max
                  and m.steer <= self.steer_enter_max and m.room >= 0)
        return LOCAL if lemma1 and self.leave_guard(m) < 0 else GLOBAL

    def describe_failed_entry(self, m: Measurement) -> list[str]:
        """Which of Lemma 1's entry conditions a measurement fails, in words."""
        problems = []
        if m.distance >= self.leave_distance:
            problems.append(
                f"distance to the path {m.distance:.4g} m >= c0 * tube = "
                f"{self.leave_distance:.4g} m"
            )
        if m.heading_alignment < math.cos(self.heading_enter):
            angle = math.degrees(math.acos(float(np.clip(m.heading_alignment, -1, 1))))
            problems.append(
                f"heading error {angle:.1f} deg > heading_enter "
                f"{math.degrees(self.heading_enter):.1f} deg (Lemma 1 heading condition)"
            )
        if m.speed < self.speed_enter:
            problems.append(f"speed {m.speed:.4g} m/s < speed_enter {self.speed_enter:.4g} m/s")
        if m.speed > self.speed_enter_max:
            problems.append(f"speed {m.speed:.4g} m/s > speed_enter_max "
                            f"{self.speed_enter_max:.4g} m/s")
        if m.steer > self.steer_enter_max:
            problems.append(f"|steer| {m.steer:.4g} rad > steer_enter_max "
                            f"{self.steer_enter_max:.4g} rad")
        if m.room < 0:
            problems.append(f"{-m.room:.4g} m too close to the end of the open path for "
                            "kappa_0 to settle before the stop (planner.end_room_time)")
        return problems
