"""Assumption 3 enforced: the tracking-bound guard of D_replan (a replan with the cause
``off_plan``, see :mod:`pathinvariant.supervisor.closed_loop`), one rule for one run
(:meth:`ClosedLoop.off_plan_guard <pathinvariant.supervisor.closed_loop.ClosedLoop.
off_plan_guard>`) and for a batch of runs (:mod:`pathinvariant.supervisor.batch`, the
distances from :class:`~pathinvariant.control.pure_pursuit_batch.TrackerBatch`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["off_plan_margin", "roll_end"]


def roll_end(tracker) -> float:
    """Arc length [m] of a tracker's plan before which the guard does not count: the end
    of its first reverse leg if the plan reverses in its first or second leg; -inf
    otherwise.

    The roll before reversing (checked by the planner against X_u) carries the car ahead
    of a plan that reverses at once, or after a first forward leg shorter than the roll
    (it ends at a cusp the moving car overshoots); at the end of that first reverse leg
    the car is back on the plan.
    """
    for k, end in enumerate(tracker.leg_end[:2]):
        if tracker.speeds[tracker.leg_start[k]] < 0:
            return float(tracker.arc[end])
    return -math.inf


def off_plan_margin(distance, progress, until, bound):
    """>= 0 where the car is ``bound`` [m] or farther from the plan it tracks
    (``distance``, the tracker's from the carried ``progress`` [m]); -1 while the
    progress is before ``until`` (:func:`roll_end`). Floats, or arrays of one start per
    entry (numpy scalars for floats)."""
    return np.where(progress < until, -1.0, distance - bound)
