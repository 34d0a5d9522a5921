"""The target set X_f of the motion planning problem (paper Problem 2).

The paper defines X_f as the car states that lift to the path Gamma. A plan that ends
exactly on Gamma is neither necessary nor robust; what kappa_0 needs on arrival is a
position near the path and a heading along its direction of travel (Lemma 1's heading
condition). So X_f here is

    X_f = {x : dist(y, Gamma) <= target_distance,
               |wrap(x3 - angle(tangent(pi(y))))| <= target_heading,
               |x4| <= max_steer},

with y = (x1, x2) and the tangent taken at the globally nearest point of the path.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import State

__all__ = ["TargetSet", "wrap_angle"]


def wrap_angle(angle):
    """Angle(s) wrapped to [-pi, pi) [rad]."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


class TargetSet:
    """X_f: near the path, heading along it, steering within its limit.

    Parameters
    ----------
    path : pathinvariant.paths.Path
        The desired path Gamma.
    distance : float
        Largest distance of the position to the path [m]; > 0.
    heading : float
        Largest heading error with respect to the direction of travel [rad]; in (0, pi).
    max_steer : float
        Steering limit x4_max [rad]; > 0.
    index_spacing : float, optional
        Arc-length spacing [m] of the dense polyline used by :meth:`maybe_contains` to
        rule points out quickly; > 0.

    Examples
    --------
    >>> from pathinvariant.paths import Circle
    >>> target = TargetSet(Circle(1.0), distance=0.05, heading=0.2, max_steer=0.6)
    >>> bool(target.contains([1.0, 0.0, np.pi / 2, 0.0]))
    True
    """

    def __init__(self, path, distance: float, heading: float, max_steer: float,
                 index_spacing: float = 0.01):
        distance = _positive("target_distance", distance, "m")
        heading = _positive("target_heading", heading, "rad")
        if heading >= math.pi:
            raise ValueError(f"target_heading = {heading!r}: expected an angle in (0, pi) [rad]")
        max_steer = _positive("max_steer", max_steer, "rad")
        index_spacing = _positive("index_spacing", index_spacing, "m")
        self.path = path
        self.distance = distance
        self.heading = heading
        self.max_steer = max_steer
        self.index_spacing = index_spacing
        self.index = _polyline_index(path, index_spacing)

    # -- exact membership ------------------------------------------------------------

    def errors(self, states):
        """Distance to the path [m] and heading error [rad] of car states.

        Parameters
        ----------
        states : array_like, shape (..., >= 4)

        Returns
        -------
        distance, heading_error : ndarray, shape (...)
            heading_error is |wrap(x3 - tangent angle at the nearest path point)|.
        """
        states = np.asarray(states, dtype=float)
        y = states[..., [State.PX, State.PY]]
        lam = self.path.project(y)
        nearest = np.asarray(self.path.point(lam), dtype=float)
        distance = np.hypot(y[..., 0] - nearest[..., 0], y[..., 1] - nearest[..., 1])
        tangent = np.asarray(self.path.tangent(lam), dtype=float)
        travel = np.arctan2(tangent[..., 1], tangent[..., 0])
        heading_error = np.abs(wrap_angle(states[..., State.HEADING] - travel))
        return distance, heading_error

    def contains(self, states, margin: float = 0.0):
        """Whether states lie in X_f (closed set), shrunk by ``margin`` [m and rad].

        Parameters
        ----------
        states : array_like, shape (..., >= 4)
        margin : float
            Subtracted from both the distance and the heading bound (a planner uses a
            tiny margin so that the independent re-simulation lands inside too).

        Returns
        -------
        ndarray of bool, shape (...)
        """
        states = np.asarray(states, dtype=float)
        distance, heading_error = self.errors(states)
        steer_ok = np.abs(states[..., State.STEER]) <= self.max_steer
        return (distance <= self.distance - margin) & (heading_error <= self.heading - margin) \
            & steer_ok

    # -- fast rejection ---------------------------------------------------------------

    def maybe_contains(self, states, margin: float = 0.0):
        """A superset test of :meth:`contains`: False only where a state is surely outside.

        Uses the distance to the nearest vertex of a dense polyline of the path, which
        exceeds the true distance by at most half the polyline's largest gap.
        """
        states = np.asarray(states, dtype=float)
        _, gap, tree = self.index
        bound = self.distance - margin + 0.5 * gap + 1e-12
        d_vertex, _ = tree.query(states[..., [State.PX, State.PY]], distance_upper_bound=bound)
        return np.asarray(d_vertex <= bound)


def _positive(name: str, value, unit: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a real number [{unit}]") from None
    if not (math.isfinite(out) and out > 0):
        raise ValueError(f"{name} = {value!r}: expected a finite number > 0 [{unit}]")
    return out


def _polyline_index(path, spacing: float):
    """(points (M, 2), largest gap [m], cKDTree) of a dense polyline of ``path``."""
    from scipy.spatial import cKDTree

    dom = path.domain
    n = max(int(math.ceil(path.length / spacing)) * 2 + 1, 16)
    points = np.asarray(path.point(np.linspace(dom.lam_min, dom.lam_max, n)), dtype=float)
    gap = float(np.max(np.hypot(*np.diff(points, axis=0).T)))
    return points, gap, cKDTree(points)
