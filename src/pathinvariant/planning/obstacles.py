"""Obstacles, the workspace and the unsafe set X_u (paper Problem 2).

All sets are closed: a point on the edge of a box is inside it (unsafe), a point on
the workspace boundary is inside the workspace (safe). Every query is vectorized over
points of shape ``(..., 2)`` and returns an array of shape ``(...)`` (a numpy scalar
for a single point). Boxes, circles and the workspace use closed-form numpy; polygons
use shapely 2's vectorized functions.

Sign convention: a *clearance* or *signed distance* is positive in the safe part,
zero on the boundary and negative in the unsafe part [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import shapely

from pathinvariant._checks import finite_float, finite_pair, positive_float
from pathinvariant.planning.obstacle_index import ObstacleIndex, box_signed_distance
from pathinvariant.planning.occupancy_map import OccupancyMap

__all__ = [
    "Box",
    "CircleObstacle",
    "PolygonObstacle",
    "Workspace",
    "UnsafeSet",
    "OccupancyMap",
    "PathClearance",
    "min_along_path",
]


# -- helpers ---------------------------------------------------------------------


def _points(points) -> np.ndarray:
    """``points`` as a float array of shape (..., 2); TypeError / ValueError otherwise."""
    try:
        out = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"points = {points!r}: expected an array of shape (..., 2)") from None
    if out.ndim == 0 or out.shape[-1] != 2:
        raise ValueError(f"points of shape {out.shape}: expected shape (..., 2)")
    return out


def _scalar_or_array(values: np.ndarray):
    """A numpy scalar for a 0-d result, the array otherwise."""
    return values[()] if values.ndim == 0 else values


_box_signed_distance = box_signed_distance


# -- obstacles -------------------------------------------------------------------


@dataclass(frozen=True)
class Box:
    """Closed axis-aligned rectangle [x, x + width] x [y, y + height].

    Parameters
    ----------
    x, y : float
        Lower-left corner [m] (like MATLAB's ``rectangle('Position', [x y w h])``, the
        convention of the paper's simulation code).
    width, height : float
        Side lengths [m], > 0.

    Examples
    --------
    >>> box = Box(1.0, 2.0, 0.5, 0.5)
    >>> bool(box.contains([1.5, 2.5])), float(box.signed_distance([0.0, 2.0]))
    (True, 1.0)
    """

    x: float
    y: float
    width: float
    height: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", finite_float("x", self.x))
        object.__setattr__(self, "y", finite_float("y", self.y))
        object.__setattr__(self, "width", positive_float("width", self.width, "[m]"))
        object.__setattr__(self, "height", positive_float("height", self.height, "[m]"))

    @property
    def lower(self) -> np.ndarray:
        """Lower-left corner (x, y) [m]."""
        return np.array([self.x, self.y])

    @property
    def upper(self) -> np.ndarray:
        """Upper-right corner (x + width, y + height) [m]."""
        return np.array([self.x + self.width, self.y + self.height])

    def contains(self, points):
        """True where a point lies in the closed box; shape (...)."""
        p = _points(points)
        lo, hi = self.lower, self.upper
        inside = (p >= lo) & (p <= hi)
        return _scalar_or_array(inside[..., 0] & inside[..., 1])

    def signed_distance(self, points):
        """Signed distance to the box [m]: > 0 outside, 0 on the edge, < 0 inside."""
        return _scalar_or_array(_box_signed_distance(_points(points), self.lower, self.upper))

    def geometry(self) -> shapely.Polygon:
        """The box as a shapely polygon (for drawing and set operations)."""
        return shapely.box(self.x, self.y, self.x + self.width, self.y + self.height)

    def describe(self) -> str:
        return f"box x={self.x:g} y={self.y:g} width={self.width:g} height={self.height:g}"


@dataclass(frozen=True)
class CircleObstacle:
    """Closed disc {y : |y - center| <= radius}.

    Parameters
    ----------
    center : (float, float)
        Centre [m].
    radius : float
        Radius [m], > 0.
    """

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", finite_pair("center", self.center))
        object.__setattr__(self, "radius", positive_float("radius", self.radius, "[m]"))

    def contains(self, points):
        """True where a point lies in the closed disc; shape (...)."""
        return _scalar_or_array(self._signed_distance(_points(points)) <= 0.0)

    def signed_distance(self, points):
        """|y - center| - radius [m]: > 0 outside, < 0 inside."""
        return _scalar_or_array(self._signed_distance(_points(points)))

    def _signed_distance(self, p: np.ndarray) -> np.ndarray:
        return np.hypot(p[..., 0] - self.center[0], p[..., 1] - self.center[1]) - self.radius

    def geometry(self, resolution: int = 64) -> shapely.Polygon:
        """A polygon inscribed in the disc (for drawing)."""
        return shapely.Point(self.center).buffer(self.radius, quad_segs=resolution)

    def describe(self) -> str:
        return f"circle center=({self.center[0]:g}, {self.center[1]:g}) radius={self.radius:g}"


@dataclass(frozen=True)
class PolygonObstacle:
    """Closed simple polygon given by its vertices (in either orientation).

    Parameters
    ----------
    points : sequence of (float, float)
        At least 3 vertices [m]; the polygon must be simple (no self-intersection)
        and have a positive area. The last vertex connects back to the first.
    """

    points: tuple[tuple[float, float], ...]
    polygon: shapely.Polygon = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            vertices = np.asarray(self.points, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"points = {self.points!r}: expected a list of [x, y] vertices"
            ) from None
        if vertices.ndim != 2 or vertices.shape[1] != 2:
            raise ValueError(
                f"points = {self.points!r}: expected a list of [x, y] vertices"
            )
        if len(vertices) >= 2 and np.array_equal(vertices[0], vertices[-1]):
            vertices = vertices[:-1]  # an explicitly closed ring
        if len(vertices) < 3:
            raise ValueError(
                f"points has {len(vertices)} distinct vertices: expected at least 3"
            )
        if not np.isfinite(vertices).all():
            raise ValueError(f"points = {self.points!r}: expected finite coordinates")
        polygon = shapely.Polygon(vertices)
        if not polygon.is_valid:
            reason = shapely.is_valid_reason(polygon)
            raise ValueError(
                f"points = {vertices.tolist()}: expected a simple polygon ({reason})"
            )
        if polygon.area <= 0.0:
            raise ValueError(f"points = {vertices.tolist()}: expected a polygon with area > 0")
        shapely.prepare(polygon)
        object.__setattr__(self, "points", tuple(map(tuple, vertices.tolist())))
        object.__setattr__(self, "polygon", polygon)

    def contains(self, points):
        """True where a point lies in the closed polygon (boundary included)."""
        p = _points(points)
        inside = shapely.intersects_xy(self.polygon, p[..., 0], p[..., 1])
        return _scalar_or_array(np.asarray(inside, dtype=bool))

    def signed_distance(self, points):
        """Signed distance to the polygon [m]: > 0 outside, < 0 inside."""
        p = _points(points)
        pts = shapely.points(p)
        to_boundary = shapely.distance(self.polygon.exterior, pts)
        inside = shapely.intersects(self.polygon, pts)
        return _scalar_or_array(np.where(inside, -to_boundary, to_boundary))

    def geometry(self) -> shapely.Polygon:
        return self.polygon

    def describe(self) -> str:
        return f"polygon with {len(self.points)} vertices"


Obstacle = Box | CircleObstacle | PolygonObstacle


@dataclass(frozen=True)
class Workspace:
    """Closed rectangular workspace [x_min, x_max] x [y_min, y_max].

    Parameters
    ----------
    x : (float, float)
        (x_min, x_max) [m], x_min < x_max.
    y : (float, float)
        (y_min, y_max) [m], y_min < y_max.
    """

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("x", "y"):
            lo, hi = finite_pair(name, getattr(self, name))
            if not lo < hi:
                raise ValueError(f"{name} = [{lo:g}, {hi:g}]: expected min < max")
            object.__setattr__(self, name, (lo, hi))

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.x[0], self.y[0]])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.x[1], self.y[1]])

    def contains(self, points):
        """True where a point lies in the closed workspace (NaN points do not)."""
        p = _points(points)
        inside = (p >= self.lower) & (p <= self.upper)
        return _scalar_or_array(inside[..., 0] & inside[..., 1])

    def clearance(self, points):
        """Signed distance to the outside [m]: distance to the boundary from inside,
        minus the distance to the workspace from outside."""
        return _scalar_or_array(-_box_signed_distance(_points(points), self.lower, self.upper))

    def geometry(self) -> shapely.Polygon:
        return shapely.box(self.x[0], self.y[0], self.x[1], self.y[1])

    def describe(self) -> str:
        return f"workspace x in [{self.x[0]:g}, {self.x[1]:g}], y in [{self.y[0]:g}, {self.y[1]:g}]"


@dataclass(frozen=True)
class UnsafeSet:
    """The unsafe set X_u: the union of closed obstacles, the occupied cells of an
    occupancy map and the outside of the workspace.

    Parameters
    ----------
    obstacles : sequence of Box, CircleObstacle, PolygonObstacle
        The obstacles (closed sets).
    workspace : Workspace or None
        Positions outside this closed rectangle are unsafe; None: unbounded.
    margin : float, default 0
        Safety margin [m] around the obstacles: each obstacle is grown by a disc of this
        radius (every point within ``margin`` of an obstacle is unsafe; the workspace
        edge is not moved). A planner given ``inflated(m)`` keeps its plans at least m
        away from the obstacles, room for the tracker's error.
    workspace_margin : float, default 0
        The same for the workspace edge: positions within this distance of it are unsafe
        (the workspace shrunk by it).
    occupancy_map : OccupancyMap or None
        Its occupied cells (closed squares; unknown cells too unless the map says
        ``unknown="free"``) are obstacles; so is the outside of the map when unknown
        counts as occupied. The map's cells count as obstacles for ``margin``.

    Notes
    -----
    :meth:`clearance` is the minimum of the obstacles' signed distances and the
    workspace clearance. Outside every obstacle it is the exact distance to X_u;
    inside X_u its sign is exact and its magnitude is that of the single deepest set
    (for a map: the deepest of the rectangles its occupied cells are merged into).
    Every query goes through an :class:`~pathinvariant.planning.obstacle_index.ObstacleIndex`
    (a grid of candidate obstacles with an STRtree behind it), so its cost grows with
    the number of query points, not with the number of obstacles.
    """

    obstacles: tuple[Obstacle, ...] = ()
    workspace: Workspace | None = None
    margin: float = 0.0
    workspace_margin: float = 0.0
    occupancy_map: OccupancyMap | None = None
    _index: ObstacleIndex | None = field(default=None, repr=False, compare=False, kw_only=True)
    _ws_lo: np.ndarray | None = field(init=False, repr=False, compare=False)
    _ws_hi: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        obstacles = tuple(self.obstacles)
        for i, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Box | CircleObstacle | PolygonObstacle):
                raise TypeError(
                    f"obstacles[{i}] = {obstacle!r}: expected a Box, CircleObstacle "
                    "or PolygonObstacle"
                )
        if self.workspace is not None and not isinstance(self.workspace, Workspace):
            raise TypeError(f"workspace = {self.workspace!r}: expected a Workspace or None")
        if self.occupancy_map is not None and not isinstance(self.occupancy_map, OccupancyMap):
            raise TypeError(
                f"occupancy_map = {self.occupancy_map!r}: expected an OccupancyMap or None")
        margin = finite_float("margin", self.margin)
        if margin < 0:
            raise ValueError(f"margin = {self.margin!r}: expected a distance >= 0 [m]")
        object.__setattr__(self, "margin", margin)
        ws_margin = finite_float("workspace_margin", self.workspace_margin)
        if ws_margin < 0:
            raise ValueError(
                f"workspace_margin = {self.workspace_margin!r}: expected a distance >= 0 [m]"
            )
        object.__setattr__(self, "workspace_margin", ws_margin)
        ws_lo = None if self.workspace is None else self.workspace.lower + ws_margin
        ws_hi = None if self.workspace is None else self.workspace.upper - ws_margin
        if self.workspace is not None and not np.all(ws_lo < ws_hi):
            raise ValueError(f"workspace_margin = {ws_margin!r}: leaves no room in the "
                             f"{self.workspace.describe()}")
        for value in (ws_lo, ws_hi):
            if value is not None:
                value.setflags(write=False)
        object.__setattr__(self, "_ws_lo", ws_lo)
        object.__setattr__(self, "_ws_hi", ws_hi)
        object.__setattr__(self, "obstacles", obstacles)
        if self._index is None:  # (inflated() hands its own on: same obstacles, same map)
            object.__setattr__(self, "_index", _build_index(obstacles, self.workspace,
                                                            self.occupancy_map))

    def inflated(self, margin: float, workspace_margin: float = 0.0) -> UnsafeSet:
        """The same unsafe set with obstacles grown by ``margin`` [m] more and the
        workspace shrunk by ``workspace_margin`` [m] more."""
        return UnsafeSet(self.obstacles, self.workspace, self.margin + float(margin),
                         self.workspace_margin + float(workspace_margin), self.occupancy_map,
                         _index=self._index)

    @property
    def workspace_bounds(self):
        """(lower, upper) corners of the safe workspace box, margin applied; or None."""
        return None if self.workspace is None else (self._ws_lo, self._ws_hi)

    @property
    def index(self) -> ObstacleIndex:
        """The spatial index behind the obstacle queries (shapes and map cells)."""
        return self._index

    @property
    def obstacle_count(self) -> int:
        """Number of primitive obstacles in the index (shapes and map rectangles)."""
        return self._index.size

    def extent(self):
        """(lower, upper) corners of the region positions can be safe in, or None:
        the workspace, cut to the map when unknown (the outside of the map) counts as
        occupied."""
        lo = hi = None
        if self.workspace is not None:
            lo, hi = self.workspace.lower, self.workspace.upper
        grid = self.occupancy_map
        if grid is not None and grid.unknown_occupied:
            lo = grid.lower if lo is None else np.maximum(lo, grid.lower)
            hi = grid.upper if hi is None else np.minimum(hi, grid.upper)
        return None if lo is None else (lo, hi)

    def obstacle_clearance(self, points):
        """Minimum signed distance to the obstacles [m] (+inf without obstacles),
        less the margin."""
        return _scalar_or_array(self._obstacle_clearance(_points(points)) - self.margin)

    def clearance(self, points):
        """Signed distance to the unsafe set [m]: > 0 safe, <= 0 in X_u (closed)."""
        p = _points(points)
        return self._clearance(p, self._obstacle_clearance(p))

    def _clearance(self, p, obstacle):
        """:meth:`clearance` of the points p (..., 2) with obstacle clearance
        ``obstacle`` (``_obstacle_clearance``)."""
        out = obstacle - self.margin
        if self.workspace is not None:
            out = np.minimum(out, -_box_signed_distance(p, self._ws_lo, self._ws_hi))
        return _scalar_or_array(out)

    def contains(self, points):
        """True where a point lies in X_u: inside a closed obstacle or outside the
        closed workspace (or within ``margin`` of them). NaN points count as outside
        the workspace (unsafe)."""
        return self._contains(_points(points))

    def contains_and_clearance(self, points):
        """(:meth:`contains`, :meth:`clearance`) of ``points``, the obstacles' distances
        computed once where both use them (grown obstacles)."""
        p = _points(points)
        obstacle = self._obstacle_clearance(p)
        return self._contains(p, obstacle), self._clearance(p, obstacle)

    def _contains(self, p, obstacle=None):
        """:meth:`contains` of the points p (..., 2); with grown obstacles it uses their
        clearance ``obstacle`` (``_obstacle_clearance``) when given."""
        if self.workspace is not None:
            unsafe = ~((p >= self._ws_lo) & (p <= self._ws_hi)).all(axis=-1)
        else:
            unsafe = ~np.isfinite(p).all(axis=-1)
        if self.margin > 0:  # grown obstacles: within the margin of one
            if obstacle is None:
                obstacle = self._obstacle_clearance(p)
            return _scalar_or_array(unsafe | ~(obstacle > self.margin))
        unsafe |= self._index.contains(p)
        outside = self._map_outside_clearance(p)
        if outside is not None:
            unsafe |= outside <= 0.0
        return _scalar_or_array(unsafe)

    def _obstacle_clearance(self, p: np.ndarray) -> np.ndarray:
        out = self._index.signed_distance(p)
        outside = self._map_outside_clearance(p)
        return out if outside is None else np.minimum(out, outside)

    def _map_outside_clearance(self, p: np.ndarray):
        """Signed distance to the outside of the map when it counts as occupied."""
        grid = self.occupancy_map
        if grid is None or not grid.unknown_occupied:
            return None
        return -_box_signed_distance(p, grid.lower, grid.upper)


def _build_index(obstacles, workspace, occupancy_map) -> ObstacleIndex:
    boxes = [o for o in obstacles if isinstance(o, Box)]
    discs = [o for o in obstacles if isinstance(o, CircleObstacle)]
    lo = np.array([b.lower for b in boxes]).reshape(-1, 2)
    hi = np.array([b.upper for b in boxes]).reshape(-1, 2)
    region = None
    if workspace is not None:
        region = np.concatenate([workspace.lower, workspace.upper])
    if occupancy_map is not None:
        map_lo, map_hi = occupancy_map.rectangles()
        lo, hi = np.vstack([lo, map_lo]), np.vstack([hi, map_hi])
        extent = np.concatenate([occupancy_map.lower, occupancy_map.upper])
        region = extent if region is None else np.concatenate(
            [np.minimum(region[:2], extent[:2]), np.maximum(region[2:], extent[2:])])
    return ObstacleIndex(
        lo, hi,
        np.array([d.center for d in discs], dtype=float).reshape(-1, 2),
        np.array([d.radius for d in discs], dtype=float),
        [o.polygon for o in obstacles if isinstance(o, PolygonObstacle)],
        region=region,
    )


# -- distances along a path --------------------------------------------------------


class PathClearance(NamedTuple):
    """The smallest value of a signed-distance field along a path.

    ``distance`` [m] (negative: the path enters the set), ``lam`` where it is attained
    and the corresponding ``point`` (x1, x2) [m].
    """

    distance: float
    lam: float
    point: tuple[float, float]


def min_along_path(path, signed_distance, *, spacing: float = 1e-3) -> PathClearance:
    """Minimum of ``signed_distance(points)`` over the points of ``path``.

    Parameters
    ----------
    path : pathinvariant.paths.Path
        The curve (its ``domain``, ``point`` and ``speed`` are used).
    signed_distance : callable
        Vectorized field ``(..., 2) -> (...)``, e.g. ``Box.signed_distance`` or
        ``Workspace.clearance``; 1-Lipschitz in the position.
    spacing : float
        Largest arc length between samples [m] of the dense search.

    Notes
    -----
    The path is sampled at arc-length spacing <= ``spacing`` (so the sampled minimum
    exceeds the true one by at most ``spacing / 2``), then the best sample is refined by
    zooming: its two neighbouring intervals are sampled again at 65 points, and so on
    until the bracket is 1e-12 of the domain (each round shrinks it 32-fold; every value
    kept is a value of the field on the path, so the result never gets worse).
    """
    spacing = positive_float("spacing", spacing, "[m]")
    lo, hi, periodic = path.domain
    coarse = np.linspace(lo, hi, 1025)
    max_speed = float(np.max(path.speed(coarse)))
    n = max(int(math.ceil((hi - lo) * max_speed * 1.01 / spacing)), 64) + 1
    lam = np.linspace(lo, hi, n)
    values = np.asarray(signed_distance(path.point(lam)), dtype=float)
    i = int(np.argmin(values))
    best_lam, best = float(lam[i]), float(values[i])
    step = float(lam[1] - lam[0])
    xatol = 1e-12 * max(1.0, abs(hi - lo))
    while step > xatol:
        a, b = best_lam - step, best_lam + step
        if not periodic:
            a, b = max(a, lo), min(b, hi)
        lam = np.linspace(a, b, 65)
        if periodic:
            lam = lo + (lam - lo) % (hi - lo)
        values = np.asarray(signed_distance(path.point(lam)), dtype=float)
        i = int(np.argmin(values))
        if values[i] < best:
            best_lam, best = float(lam[i]), float(values[i])
        step = (b - a) / 64.0
    point = path.point(best_lam)
    return PathClearance(best, best_lam, (float(point[0]), float(point[1])))


def _wrap(t: float, lo: float, hi: float, periodic: bool) -> float:
    return lo + (t - lo) % (hi - lo) if periodic else t
