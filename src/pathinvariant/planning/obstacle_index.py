"""Exact clearance and membership queries over many obstacles, at a cost that does not
grow with their number.

The obstacles are kept as primitive arrays (boxes, discs, polygons) with a shapely
:class:`~shapely.STRtree` over their bounding boxes and a *candidate grid*: for each
cell of a regular grid over the obstacles, the obstacles that can be nearest to (or
contain) a point of that cell. A query gathers the candidates of each point's cell and
evaluates their closed-form signed distances, so its cost is the number of candidates
(a few), not the number of obstacles; points outside the grid use the tree.

Why the candidate lists are complete (cell centre c, half-diagonal rho, f the minimum of
the obstacles' signed distances, U_c >= f(c) the signed distance at c of some obstacle).
For p in the cell, f(p) <= U_c + rho (f is 1-Lipschitz). An obstacle i with sd_i(p) <=
f(p) either contains p (then its bounding box is within rho of c) or has bbox_dist_i(c)
<= bbox_dist_i(p) + rho <= sd_i(p) + rho <= U_c + 2 rho. So the candidates {i :
bbox_dist_i(c) <= max(U_c + 2 rho, rho)} contain every obstacle that attains the minimum
at any p of the cell and every obstacle that contains one. Any obstacle's signed
distance at c serves as U_c; the one whose bounding-box centre is nearest to c (a k-d
tree query) keeps the lists short. The same argument with U(p) in place of U_c + rho
gives the tree query for single points.

Sign convention as in :mod:`pathinvariant.planning.obstacles`: positive outside.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

__all__ = ["ObstacleIndex"]


def box_signed_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Signed distance of points ``p`` (..., 2) to axis-aligned boxes [lo, hi] (broadcast).

    Negative inside: minus the distance to the nearest edge; outside: the Euclidean
    distance to the box.
    """
    return centred_box_signed_distance(p, 0.5 * (lo + hi), 0.5 * (hi - lo))


def centred_box_signed_distance(p: np.ndarray, center: np.ndarray,
                                half: np.ndarray) -> np.ndarray:
    """:func:`box_signed_distance` of boxes given by centre and half-sides."""
    # one axis at a time: the same values as on (..., 2) arrays, without numpy's
    # inner loops of two elements
    qx = np.abs(p[..., 0] - center[..., 0]) - half[..., 0]
    qy = np.abs(p[..., 1] - center[..., 1]) - half[..., 1]
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return outside + inside


class ObstacleIndex:
    """Spatial index of closed boxes, discs and simple polygons.

    Parameters
    ----------
    box_lo, box_hi : ndarray (nb, 2)
        Lower-left and upper-right corners of the boxes [m].
    disc_center : ndarray (nd, 2), disc_radius : ndarray (nd,)
        Discs [m].
    polygons : sequence of shapely.Polygon
        Simple polygons (closed sets).
    cell : float
        Side of the candidate grid's cells [m], > 0; enlarged if the grid would have
        more than ``max_cells`` cells (memory stays bounded).
    max_cells : int
        Largest number of cells of the candidate grid.
    region : (x_min, y_min, x_max, y_max), optional
        Where queries are expected (e.g. the workspace) [m]: the grid covers it too, so
        that those points need no tree query.
    brute_force_below : int
        With fewer obstacles than this, every query evaluates all of them (no grid,
        no tree): the same closed forms, cheaper for a handful of obstacles.

    Obstacles are numbered boxes first, then discs, then polygons.
    """

    def __init__(self, box_lo, box_hi, disc_center, disc_radius, polygons=(), *,
                 cell: float = 0.25, max_cells: int = 1 << 16, region=None,
                 brute_force_below: int = 8):
        if not (cell > 0 and math.isfinite(cell)):
            raise ValueError(f"cell = {cell!r}: expected a size > 0 [m]")
        self._lo = np.asarray(box_lo, dtype=float).reshape(-1, 2)
        self._hi = np.asarray(box_hi, dtype=float).reshape(-1, 2)
        self._box_center = 0.5 * (self._lo + self._hi)  # for the brute-force query
        self._box_half = 0.5 * (self._hi - self._lo)
        self._center = np.asarray(disc_center, dtype=float).reshape(-1, 2)
        self._radius = np.asarray(disc_radius, dtype=float).reshape(-1)
        self._polygons = np.array(list(polygons), dtype=object).reshape(-1)
        self._rings = shapely.get_exterior_ring(self._polygons) if len(self._polygons) else \
            np.array([], dtype=object)
        self._nb, self._nd = len(self._lo), len(self._radius)
        self.size = self._nb + self._nd + len(self._polygons)
        bounds = np.concatenate([
            np.hstack([self._lo, self._hi]),
            np.hstack([self._center - self._radius[:, None], self._center + self._radius[:, None]]),
            shapely.bounds(self._polygons).reshape(-1, 4),
        ])
        self.bounds = bounds  # (n, 4): x_min, y_min, x_max, y_max per obstacle
        self.brute_force = self.size < brute_force_below
        self.cell = math.nan
        self.candidate_count = self.size
        if self.size == 0 or self.brute_force:
            self._tree = None
            self._shape = (0, 0)
            return
        from scipy.spatial import cKDTree

        self._tree = shapely.STRtree(shapely.box(*bounds.T))
        self._centres = cKDTree(0.5 * (bounds[:, :2] + bounds[:, 2:]))
        lo, hi = bounds[:, :2].min(axis=0), bounds[:, 2:].max(axis=0)
        if region is not None:
            region = np.asarray(region, dtype=float)
            lo, hi = np.minimum(lo, region[:2]), np.maximum(hi, region[2:])
        extent = np.maximum(hi - lo, 1e-9)
        cell = max(float(cell), math.sqrt(extent[0] * extent[1] / max_cells))
        shape = np.maximum(np.ceil(extent / cell).astype(int), 1) + 2  # one cell of border
        while shape[0] * shape[1] > max_cells:  # thin extents: the area bound is not enough
            cell *= 1.25
            shape = np.maximum(np.ceil(extent / cell).astype(int), 1) + 2
        self.cell = cell
        self._origin = lo - cell
        self._shape = (int(shape[0]), int(shape[1]))
        self._build_candidates()

    # -- construction ---------------------------------------------------------------------

    def _build_candidates(self) -> None:
        nx, ny = self._shape
        cx = self._origin[0] + (np.arange(nx) + 0.5) * self.cell
        cy = self._origin[1] + (np.arange(ny) + 0.5) * self.cell
        centres = np.stack(np.meshgrid(cx, cy, indexing="ij"), axis=-1).reshape(-1, 2)
        rho = self.cell * math.sqrt(0.5)
        upper = self._nearest_upper_bound(centres)
        pairs = self._tree.query(shapely.points(centres), predicate="dwithin",
                                 distance=_slack(np.maximum(upper + 2 * rho, rho)))
        order = np.lexsort((pairs[1], pairs[0]))
        cells, obstacles = pairs[0][order], pairs[1][order]
        counts = np.bincount(cells, minlength=nx * ny)
        self._start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self._candidates = obstacles.astype(np.int64)
        self.candidate_count = int(len(obstacles))

    def _nearest_upper_bound(self, points: np.ndarray) -> np.ndarray:
        """Signed distance at each point (N, 2) of the obstacle whose bounding-box centre
        is nearest (scipy's cKDTree): an upper bound of the minimum over all obstacles,
        usually close to it."""
        _, j = self._centres.query(points)
        return self._pair_signed_distance(points, np.arange(len(points)), j)

    # -- pair evaluation ------------------------------------------------------------------

    def _pair_signed_distance(self, p: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Signed distance of point p[i[k]] to obstacle j[k], for every pair k."""
        nb, nd = self._nb, self._nd
        if self.size == nb:  # boxes only: no masks
            return box_signed_distance(p[i], self._lo[j], self._hi[j])
        out = np.empty(len(i))
        b = j < nb
        out[b] = box_signed_distance(p[i[b]], self._lo[j[b]], self._hi[j[b]])
        d = (j >= nb) & (j < nb + nd)
        if d.any():
            k = j[d] - nb
            q = p[i[d]] - self._center[k]
            out[d] = np.hypot(q[:, 0], q[:, 1]) - self._radius[k]
        g = j >= nb + nd
        if g.any():
            k = j[g] - nb - nd
            q = p[i[g]]
            to_ring = shapely.distance(self._rings[k], shapely.points(q))
            inside = shapely.intersects_xy(self._polygons[k], q[:, 0], q[:, 1])
            out[g] = np.where(inside, -to_ring, to_ring)
        return out

    def _pair_contains(self, p: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Whether obstacle j[k] (closed) contains point p[i[k]], for every pair k."""
        nb, nd = self._nb, self._nd
        out = np.zeros(len(i), dtype=bool)
        b = j < nb
        q = p[i[b]]
        out[b] = ((q >= self._lo[j[b]]) & (q <= self._hi[j[b]])).all(axis=-1)
        d = (j >= nb) & (j < nb + nd)
        if d.any():
            k = j[d] - nb
            q = p[i[d]] - self._center[k]
            out[d] = np.hypot(q[:, 0], q[:, 1]) <= self._radius[k]
        g = j >= nb + nd
        if g.any():
            q = p[i[g]]
            out[g] = shapely.intersects_xy(self._polygons[j[g] - nb - nd], q[:, 0], q[:, 1])
        return out

    def _minimum(self, p: np.ndarray) -> np.ndarray:
        """Minimum signed distance at finite points p (N, 2), N >= 1, over the candidates."""
        if self.brute_force:
            return self._all_signed_distance(p)
        i, j = self._pairs(p)
        values = self._pair_signed_distance(p, i, j)
        first = np.flatnonzero(np.r_[True, i[1:] != i[:-1]])
        return np.minimum.reduceat(values, first)

    def _all_signed_distance(self, p: np.ndarray) -> np.ndarray:
        """Minimum over every obstacle at points p (N, 2), by broadcasting (few obstacles)."""
        q = p[:, None, :]
        if self._nb:  # (min(inf, b) = b: the boxes' minimum starts the reduction)
            out = centred_box_signed_distance(q, self._box_center, self._box_half).min(axis=1)
        else:
            out = np.full(len(p), np.inf)
        if self._nd:
            d = q - self._center
            out = np.minimum(out, (np.hypot(d[..., 0], d[..., 1]) - self._radius).min(axis=1))
        n_poly = len(self._polygons)
        if n_poly:
            k = self._nb + self._nd + np.arange(n_poly)
            i = np.repeat(np.arange(len(p)), n_poly)
            values = self._pair_signed_distance(p, i, np.tile(k, len(p)))
            out = np.minimum(out, values.reshape(len(p), n_poly).min(axis=1))
        return out

    # -- candidate pairs ------------------------------------------------------------------

    def _pairs(self, p: np.ndarray):
        """Candidate pairs (point index, obstacle index) grouped by point, for the finite
        points ``p`` (N, 2); every point gets at least one pair."""
        if self.brute_force:
            n = self.size
            return np.repeat(np.arange(len(p)), n), np.tile(np.arange(n), len(p))
        nx, ny = self._shape
        ix = np.floor((p[:, 0] - self._origin[0]) / self.cell)
        iy = np.floor((p[:, 1] - self._origin[1]) / self.cell)
        in_grid = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        idx = np.flatnonzero(in_grid)
        cell = ix[idx].astype(np.int64) * ny + iy[idx].astype(np.int64)
        start = self._start[cell]
        count = self._start[cell + 1] - start
        total = int(count.sum())
        first = np.cumsum(count) - count
        offset = np.arange(total) - np.repeat(first, count)
        i = np.repeat(idx, count)
        j = self._candidates[np.repeat(start, count) + offset]
        if idx.size == len(p):
            return i, j
        out = np.flatnonzero(~in_grid)  # far from every obstacle: ask the tree
        geoms = shapely.points(p[out])
        upper = self._nearest_upper_bound(p[out])
        oi, oj = self._tree.query(geoms, predicate="dwithin", distance=_slack(np.maximum(upper, 0)))
        i, j = np.concatenate([i, out[oi]]), np.concatenate([j, oj])
        order = np.argsort(i, kind="stable")
        return i[order], j[order]

    # -- queries --------------------------------------------------------------------------

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Minimum signed distance to the obstacles at ``points`` (..., 2) [m]; +inf
        without obstacles, NaN at NaN points."""
        p = np.asarray(points, dtype=float)
        flat = p.reshape(-1, 2)
        out = np.full(len(flat), np.inf)
        if self.size:
            finite = np.isfinite(flat).all(axis=1)
            out[~finite] = np.nan
            q = flat[finite] if not finite.all() else flat
            if len(q):
                reduced = self._minimum(q)
                if finite.all():
                    out = reduced
                else:
                    out[np.flatnonzero(finite)] = reduced
        return out.reshape(p.shape[:-1])

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (..., 2) lies in some (closed) obstacle; False at NaN."""
        p = np.asarray(points, dtype=float)
        flat = p.reshape(-1, 2)
        out = np.zeros(len(flat), dtype=bool)
        if self.size:
            finite = np.flatnonzero(np.isfinite(flat).all(axis=1))
            q = flat[finite]
            if len(q):
                i, j = self._pairs(q)
                hit = self._pair_contains(q, i, j)
                out[finite[np.unique(i[hit])]] = True
        return out.reshape(p.shape[:-1])


def _slack(distance: np.ndarray) -> np.ndarray:
    """A query distance widened by rounding, so that a bounding box exactly at the
    distance is never left out."""
    return distance * (1.0 + 1e-12) + 1e-12
