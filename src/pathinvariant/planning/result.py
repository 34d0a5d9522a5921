"""What a motion planner returns: the plan as a hybrid arc, a status with a reason, and
statistics of the search tree."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

__all__ = ["PlannerStatus", "PlannerReason", "MotionPlan", "TreeStatistics", "PlannerResult"]


class PlannerStatus(Enum):
    """Outcome of a planning call; truthy only for an exact solution (ends in X_f)."""

    EXACT = "exact"
    APPROXIMATE = "approximate"  # a valid motion that does not reach X_f (budget spent)
    FAILED = "failed"

    def __bool__(self) -> bool:
        return self is PlannerStatus.EXACT


class PlannerReason(Enum):
    """Why the planner stopped."""

    REACHED_TARGET = "reached target set"
    START_IN_TARGET = "start already in target set"
    INVALID_START = "invalid start state"
    START_UNSAFE = "start in unsafe set X_u"
    #: moving forward, the car cannot stop before X_u (no roll keeps clear)
    CANNOT_STOP = "the car cannot stop before X_u"
    #: the only plan reverses first, and its roll touches X_u with the steering held
    ROLL_NOT_PLANNED = "the roll before reversing touches X_u"
    TARGET_UNREACHABLE = "target set has no point in the free workspace"
    ITERATION_BUDGET = "iteration budget exhausted"
    TIME_BUDGET = "time budget exhausted"
    INVALID_PLAN = "plan failed the independent validation"
    TREE_EXHAUSTED = "every vertex of the search tree is retired"
    PLANNER_ERROR = "planner backend error"


@dataclass(frozen=True)
class MotionPlan:
    """A motion plan as a hybrid arc sampled at its knots and inside its edges.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Flow time [s], non-decreasing.
    j : ndarray of int, shape (N,)
        Jump counter; at a jump the pre- and post-jump states share ``t``.
    states : ndarray, shape (N, n)
        For the car (x1, x2, x3, x4).
    inputs : ndarray, shape (N, m)
        Input held from sample k to sample k + 1 (the last row repeats the last input;
        at a jump sample it is the jump input). For the car (v [m/s], omega [rad/s]).
    knots : ndarray of int, shape (E + 1,)
        Indices of the tree vertices along the plan; edge e spans
        ``knots[e] .. knots[e + 1]`` with one constant input (a jump edge spans the
        pre- and post-jump samples).
    jump_inputs : ndarray, shape (J, m_jump)
        Input of each jump, in order (empty for flow-only systems such as the car).
    """

    t: np.ndarray
    j: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    knots: np.ndarray
    jump_inputs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def duration(self) -> float:
        """Total flow time [s]."""
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    @property
    def end_state(self) -> np.ndarray:
        return self.states[-1]

    def states_with_speed(self) -> np.ndarray:
        """(x1, x2, x3, x4, v) at each sample, (N, 5): the car's states and the speed of
        the edge from the sample on (v < 0 reversing), e.g. for figures."""
        return np.column_stack([self.states, np.asarray(self.inputs)[:, 0]])

    def cusps(self) -> np.ndarray:
        """Sample indices (knots) where the flow speed changes sign, a gear change of the
        car (input 0 is its speed v) [ints, increasing]; empty for a forward-only plan."""
        knots = np.asarray(self.knots)
        if len(knots) < 3:
            return np.zeros(0, dtype=np.int64)
        gear = np.sign(np.asarray(self.inputs)[knots[:-1], 0])
        return knots[1:-1][gear[1:] != gear[:-1]]

    def with_sample_knots(self) -> MotionPlan:
        """The same plan with a knot at every sample: each interval between samples is an
        edge of its own (the input is constant along an edge, so this is exact)."""
        return MotionPlan(t=self.t, j=self.j, states=self.states, inputs=self.inputs,
                          knots=np.arange(len(self.t), dtype=np.int64),
                          jump_inputs=self.jump_inputs)

    def split(self, knot: int) -> tuple[MotionPlan, MotionPlan]:
        """(head, tail): the plan up to sample ``knot`` (a knot) and from it, the tail's
        time starting at 0."""
        knots = np.asarray(self.knots)
        if knot not in knots[1:-1]:
            raise ValueError(f"knot = {knot!r}: expected an inner knot of the plan "
                             f"({knots[1:-1].tolist()})")
        inputs = np.array(self.inputs)
        head_inputs = inputs[:knot + 1].copy()
        head_inputs[-1] = head_inputs[-2]  # the last row repeats the last edge's input
        head = MotionPlan(t=self.t[:knot + 1], j=self.j[:knot + 1],
                          states=self.states[:knot + 1], inputs=head_inputs,
                          knots=knots[knots <= knot], jump_inputs=self.jump_inputs)
        tail = MotionPlan(t=self.t[knot:] - self.t[knot], j=self.j[knot:],
                          states=self.states[knot:], inputs=inputs[knot:],
                          knots=knots[knots >= knot] - knot, jump_inputs=self.jump_inputs)
        return head, tail

    def joined(self, tail: MotionPlan) -> MotionPlan:
        """This plan followed by ``tail``, which starts at this plan's end state."""
        knots = np.asarray(self.knots)
        return MotionPlan(
            t=np.concatenate([self.t, self.t[-1] + tail.t[1:] - tail.t[0]]),
            j=np.concatenate([self.j, tail.j[1:]]),
            states=np.concatenate([self.states, tail.states[1:]]),
            inputs=np.concatenate([self.inputs[:-1], tail.inputs]),
            knots=np.concatenate([knots, knots[-1] + np.asarray(tail.knots)[1:]]),
            jump_inputs=self.jump_inputs)

    def position_length(self) -> float:
        """Length of the (x1, x2) polyline [m] (for car-like states)."""
        if len(self.t) < 2:
            return 0.0
        return float(np.sum(np.hypot(*np.diff(self.states[:, :2], axis=0).T)))


@dataclass(frozen=True)
class TreeStatistics:
    """Size and work of the search."""

    iterations: int
    vertices: int
    pruned: int = 0  # new vertices discarded because their reached-set cell was taken
    collisions: int = 0  # candidate edges cut (or discarded) where they would touch X_u
    flow_extensions: int = 0
    jump_extensions: int = 0
    time_s: float = 0.0
    search_time_s: float = 0.0  # the search loop alone: time_s less building and validation
    rejected_plans: int = 0  # motions into X_f that failed the independent validation
    restarts: int = 0  # new trees from the start after every vertex of a tree retired
    redrawn_samples: int = 0  # x_rand drawn again under the dynamic domain (not iterations)


@dataclass(frozen=True)
class PlannerResult:
    """Result of a planning call.

    ``bool(result)`` is True exactly when ``status`` is EXACT: the plan starts at the
    start state, respects the dynamics and the input bounds, avoids X_u and ends in X_f,
    as checked by an independent re-simulation (``validation``).

    Attributes
    ----------
    status : PlannerStatus
    reason : PlannerReason
    message : str
        One human-readable line.
    plan : MotionPlan or None
    statistics : TreeStatistics
    validation : object or None
        The independent check of the plan (``PlanValidation`` for the car).
    algorithm : str
    seed : int or None
    tree : tuple (vertices (V, n), parents (V,)) or None
        The search tree, for figures.
    postprocess : ShortcutReport or None
        What the shortcut pass did to the plan (lengths before and after, its time);
        None when no pass ran.
    """

    status: PlannerStatus
    reason: PlannerReason
    message: str
    plan: MotionPlan | None
    statistics: TreeStatistics
    validation: object | None = None
    algorithm: str = "hyrrt"
    seed: int | None = None
    tree: tuple | None = field(default=None, repr=False)
    postprocess: object | None = None

    @property
    def success(self) -> bool:
        return bool(self.status)

    def __bool__(self) -> bool:
        return self.success
