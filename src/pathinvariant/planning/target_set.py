"""The target set X_f of the motion planning problem (paper Problem 2).

The paper defines X_f as the car states that lift to the path Gamma. A plan that ends
exactly on Gamma is neither necessary nor robust; what kappa_0 needs on arrival is a
position near the path and a heading along its direction of travel (Lemma 1's heading
condition). So X_f here is

    X_f = {x : dist(y, Gamma) <= target_distance,
               |wrap(x3 - angle(tangent(pi(y))))| <= target_heading,
               |x4| <= max_steer},

with y = (x1, x2) and the tangent taken at the globally nearest point of the path.

On an open path X_f may leave out the path's last ``end_room`` metres: kappa_0 needs
path ahead of the capture to settle before the terminal phase stops the car at the end
(docs/mathematics.md, "The end of an open path"). A state whose nearest path point lies
in that stretch is not in X_f.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import State

__all__ = ["TargetSet", "wrap_angle", "sample_path", "end_room_used"]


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
    end_room : float, optional
        Arc length [m] at the end of an open path left out of X_f (see
        :func:`end_room_used`); 0: none. Ignored on a closed path.

    Examples
    --------
    >>> from pathinvariant.paths import Circle
    >>> target = TargetSet(Circle(1.0), distance=0.05, heading=0.2, max_steer=0.6)
    >>> bool(target.contains([1.0, 0.0, np.pi / 2, 0.0]))
    True
    """

    def __init__(self, path, distance: float, heading: float, max_steer: float,
                 index_spacing: float = 0.01, end_room: float = 0.0):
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
        self.index = _tube_raster(path, distance, index_spacing)
        self.polyline = _Polyline(path, 0.5 * index_spacing)
        room = end_room_used(path, end_room)
        #: largest foot parameter lam of a state in X_f (inf without an end room)
        self.lam_limit = math.inf
        if room > 0:
            arc = self.polyline.arc
            self.lam_limit = float(np.interp(arc[-1] - room, arc, self.polyline.lam))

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
        return self._errors(states)[:2]

    def _errors(self, states):
        """(distance, heading error, lam of the nearest path point)."""
        states = np.asarray(states, dtype=float)
        y = states[..., [State.PX, State.PY]]
        lam = self.path.project(y)
        nearest = np.asarray(self.path.point(lam), dtype=float)
        distance = np.hypot(y[..., 0] - nearest[..., 0], y[..., 1] - nearest[..., 1])
        tangent = np.asarray(self.path.tangent(lam), dtype=float)
        travel = np.arctan2(tangent[..., 1], tangent[..., 0])
        heading_error = np.abs(wrap_angle(states[..., State.HEADING] - travel))
        return distance, heading_error, np.asarray(lam, dtype=float)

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
        distance, heading_error, lam = self._errors(states)
        steer_ok = np.abs(states[..., State.STEER]) <= self.max_steer
        return (distance <= self.distance - margin) & (heading_error <= self.heading - margin) \
            & steer_ok & (lam <= self.lam_limit)

    # -- fast tests for planners -------------------------------------------------------

    def contains_approx(self, states, margin: float = 0.0):
        """:meth:`contains` with the exact projection replaced by the projection on a
        dense polyline of the path (spacing ``index_spacing / 2``) near its nearest vertex.

        Agrees with :meth:`contains` up to O(spacing^2 K) except where two distant parts
        of the path both come near a point; planners use it inside their loop and
        check the final plan with :meth:`contains`.
        """
        states = np.asarray(states, dtype=float).reshape(-1, states.shape[-1])
        distance, heading_error, lam = self.polyline.errors(
            states[:, [State.PX, State.PY]], states[:, State.HEADING]
        )
        steer_ok = np.abs(states[:, State.STEER]) <= self.max_steer
        return (distance <= self.distance - margin) & (heading_error <= self.heading - margin) \
            & steer_ok & (lam <= self.lam_limit)


    def maybe_contains(self, states, margin: float = 0.0):
        """A superset test of :meth:`contains`: False only where a state is surely outside.

        Looks the position up in a raster of the tube around the path (built once at
        construction): a cell is marked when it meets the square of half-width
        ``distance + polyline gap / 2`` about a vertex of a dense polyline of the path,
        so every point within ``distance`` of the path lies in a marked cell.
        ``margin`` only shrinks the exact test, so it is ignored here.
        """
        states = np.asarray(states, dtype=float)
        origin, cell, mask = self.index
        ix = np.floor((states[..., State.PX] - origin[0]) / cell).astype(np.int64)
        iy = np.floor((states[..., State.PY] - origin[1]) / cell).astype(np.int64)
        inside = (ix >= 0) & (ix < mask.shape[0]) & (iy >= 0) & (iy < mask.shape[1])
        out = np.zeros(ix.shape, dtype=bool)
        out[inside] = mask[ix[inside], iy[inside]]
        return out


def _positive(name: str, value, unit: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a real number [{unit}]") from None
    if not (math.isfinite(out) and out > 0):
        raise ValueError(f"{name} = {value!r}: expected a finite number > 0 [{unit}]")
    return out


def end_room_used(path, end_room: float) -> float:
    """The arc length [m] left out of X_f at the end of ``path``: ``end_room`` on an
    open path, at most half its length (a short path keeps a part to aim at); 0 on a
    closed one."""
    end_room = float(end_room)
    if not (math.isfinite(end_room) and end_room >= 0):
        raise ValueError(f"end_room = {end_room!r}: expected an arc length >= 0 [m]")
    if path.domain.periodic or end_room == 0:
        return 0.0
    _, points = sample_path(path, 0.01)
    length = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
    return min(end_room, 0.5 * length)


class _Polyline:
    """A dense polyline of the path with the unwrapped tangent angle, the parameter lam
    and the arc length at each vertex."""

    def __init__(self, path, spacing: float):
        from scipy.spatial import cKDTree

        lam, self.points = sample_path(path, spacing)
        self.lam = lam
        self.arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(self.points, axis=0).T))])
        tangent = np.asarray(path.tangent(lam), dtype=float)
        self.angles = np.unwrap(np.arctan2(tangent[:, 1], tangent[:, 0]))
        self.tree = cKDTree(self.points)
        # row k: the segment from vertex max(k - 1, 0) to vertex min(k, n - 1) (the
        # segments before and after vertex i are rows i and i + 1): its start, its
        # vector and squared length, and the start and change of angle and lam
        n = len(self.points)
        a = np.clip(np.arange(n + 1) - 1, 0, n - 1)
        b = np.clip(np.arange(n + 1), 0, n - 1)
        sx = self.points[b, 0] - self.points[a, 0]
        sy = self.points[b, 1] - self.points[a, 1]
        self._segments = np.column_stack([
            self.points[a, 0], self.points[a, 1], sx, sy, sx * sx + sy * sy,
            self.angles[a], self.angles[b] - self.angles[a], lam[a], lam[b] - lam[a]])

    def errors(self, points, headings):
        """Distance to the polyline, heading error against the tangent angle and lam,
        both interpolated at the foot point (local projection near the nearest vertex).

        Each coordinate is an array of its own (numpy is slow on a trailing axis of 2).
        """
        _, i = self.tree.query(points)
        px, py = points[:, 0], points[:, 1]
        best_d = np.full(len(points), np.inf)
        best_a = np.zeros(len(points))
        best_lam = np.zeros(len(points))
        for row in (i, i + 1):
            ax, ay, sx, sy, length2, angle0, turn, lam0, dlam = self._segments[row].T
            with np.errstate(divide="ignore", invalid="ignore"):
                u = np.where(length2 > 0, ((px - ax) * sx + (py - ay) * sy) / length2, 0.0)
            u = np.clip(u, 0.0, 1.0)
            d = np.hypot(px - (ax + u * sx), py - (ay + u * sy))
            better = d < best_d
            best_d = np.where(better, d, best_d)
            best_a = np.where(better, angle0 + u * turn, best_a)
            best_lam = np.where(better, lam0 + u * dlam, best_lam)
        return best_d, np.abs(wrap_angle(headings - best_a)), best_lam


def sample_path(path, spacing: float):
    """Parameters and points of the path at most about ``spacing`` [m] apart.

    Uniform in lam, with the count chosen from a first coarse sampling so that the
    largest gap between consecutive points is at most ``spacing`` (up to the change of
    |sigma'| within a coarse step). Returns lam (n,), points (n, 2).
    """
    dom = path.domain
    coarse = np.asarray(path.point(np.linspace(dom.lam_min, dom.lam_max, 1025)), dtype=float)
    widest = float(np.max(np.hypot(*np.diff(coarse, axis=0).T)))
    n = max(int(math.ceil(1024 * widest / spacing)) + 1, 16)
    lam = np.linspace(dom.lam_min, dom.lam_max, n)
    return lam, np.asarray(path.point(lam), dtype=float)


def _tube_raster(path, distance: float, spacing: float):
    """(origin (2,), cell size [m], mask (nx, ny) of bool) covering the tube of width
    ``distance`` around ``path`` conservatively (see :meth:`TargetSet.maybe_contains`).

    Each polyline vertex p marks every cell that meets the square of half-width
    ``distance + gap / 2`` about p (a superset of the disk that matters).
    """
    _, points = sample_path(path, max(spacing, 0.5 * distance))
    # cells of the tube's width, but at most ~4096 across (a tiny target_distance would
    # ask for terabytes; larger cells only make the superset test coarser)
    cell = max(distance, float(np.max(np.ptp(points, axis=0))) / 4096)
    gap = float(np.max(np.hypot(*np.diff(points, axis=0).T)))
    reach = distance + 0.55 * gap  # arc vs chord: 10 % slack
    origin = points.min(axis=0) - reach - cell
    shape = np.ceil((points.max(axis=0) + reach + cell - origin) / cell).astype(int) + 1
    mask = np.zeros(tuple(shape), dtype=bool)
    lo = np.floor((points - reach - origin) / cell).astype(np.int64)
    hi = np.floor((points + reach - origin) / cell).astype(np.int64)
    span = int(np.max(hi - lo))
    for di in range(span + 1):
        ix = np.minimum(lo[:, 0] + di, hi[:, 0])
        for dj in range(span + 1):
            mask[ix, np.minimum(lo[:, 1] + dj, hi[:, 1])] = True
    return origin, cell, mask
