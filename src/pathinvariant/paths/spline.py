"""A quintic interpolating spline through waypoints, parametrized by arc length."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from pathinvariant.paths.base import Domain, Path, PathError
from pathinvariant.paths.projected import ProjectedPath, inverse_speed_derivatives
from pathinvariant.paths.projection import SearchCurve
from pathinvariant.paths.simple import require_simple

__all__ = ["Spline"]

_DEGREE = 5  # quintic: C^4, so pi has continuous third derivatives


def _fit(knots, points, closed):
    """The quintic interpolant c(t) through ``points`` at the parameters ``knots``."""
    from scipy.interpolate import make_interp_spline

    if closed:
        return make_interp_spline(knots, np.vstack([points, points[:1]]), k=_DEGREE,
                                  bc_type="periodic")
    zero = np.zeros(2)
    natural = [(3, zero), (4, zero)]  # natural quintic: c''' = c'''' = 0 at the ends
    return make_interp_spline(knots, points, k=_DEGREE, bc_type=(natural, natural))


_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(8)


def _arc(curve, a, b):
    """Arc length of ``curve`` from a to b (8-point Gauss-Legendre), broadcast over a, b."""
    half, mid = 0.5 * (b - a), 0.5 * (b + a)
    d1 = curve(mid[..., None] + half[..., None] * _NODES, 1)
    return half * np.sum(_WEIGHTS * np.hypot(d1[..., 0], d1[..., 1]), axis=-1)


class Spline(ProjectedPath):
    """Quintic spline through ``waypoints`` (C^4), parametrized by arc length lam.

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Points to pass through, in the order of travel [m]; n >= 3, no two consecutive
        points equal. With ``closed=True`` do not repeat the first point at the end
        (a repeated closing point is dropped).
    closed : bool
        Closed curve (periodic spline, periodic domain).

    Notes
    -----
    A quintic interpolant c(t) (C^4) is fitted at chord-length parameters t_i, with
    the natural end conditions c''' = c'''' = 0 for open curves and periodic ones for
    closed curves. It is then reparametrized by arc length exactly:
    sigma(lam) = c(t(lam)) with L(t(lam)) = lam, L the arc length of c (tabulated on
    ``sample_count`` panels, refined by Newton steps with 8-point Gauss-Legendre), so
    |sigma'| = 1 to rounding. The derivatives follow from Faa di Bruno's formula with
    t' = g(t) = |c'(t)|^-1, t'' = g_t g, t''' = (g_tt g + g_t^2) g,
    t'''' = (g_ttt g^2 + 4 g g_t g_tt + g_t^3) g; sigma stays C^4. pi is the
    projection (:class:`ProjectedPath`), s the signed distance, positive to the left.
    Outside [0, length] an open spline continues along its end polynomials.

    Raises
    ------
    PathError
        Fewer than 3 waypoints, non-finite values, repeated consecutive points, or a
        spline that crosses itself.

    Examples
    --------
    >>> p = Spline([(0, 0), (1, 1), (2, 0), (3, 1)])
    >>> bool(abs(p.length - p.domain.lam_max) < 1e-9)
    True
    """

    def __init__(self, waypoints, closed=False):
        if not isinstance(closed, bool):
            raise TypeError(f"closed = {closed!r}: expected True or False")
        try:
            pts = np.array(waypoints, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"waypoints = {waypoints!r}: expected an (n, 2) array of "
                            f"numbers [m]") from None
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise PathError(f"waypoints has shape {pts.shape}: expected (n, 2) [m]")
        if not np.all(np.isfinite(pts)):
            raise PathError("waypoints: expected finite coordinates, got "
                            f"{pts[~np.all(np.isfinite(pts), axis=1)][0].tolist()}")
        scale = max(float(np.max(np.abs(pts))) if pts.size else 1.0, 1.0)
        if closed and len(pts) > 1 and np.all(np.abs(pts[-1] - pts[0]) <= 1e-12 * scale):
            pts = pts[:-1]
        if len(pts) < 3:
            raise PathError(f"waypoints: {len(pts)} distinct points given; a spline needs "
                            f"at least 3")
        chords = np.hypot(*np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0).T)
        if np.min(chords) <= 1e-9 * scale:
            i = int(np.argmin(chords))
            j = (i + 1) % len(pts)
            raise PathError(f"waypoints[{i}] and waypoints[{j}] are the same point "
                            f"{pts[i].tolist()}; expected distinct consecutive waypoints")
        self.waypoints = pts
        self.waypoints.flags.writeable = False
        self.closed = closed
        self.sample_count = max(Path.sample_count, 64 * len(pts))

        knots = np.concatenate([[0.0], np.cumsum(chords)])
        self._curve = _fit(knots, pts, closed)
        # arc-length table L(t_j) on a uniform t grid (immutable data)
        t_grid = np.linspace(knots[0], knots[-1], self.sample_count + 1)
        arc = np.concatenate([[0.0], np.cumsum(_arc(self._curve, t_grid[:-1], t_grid[1:]))])
        self._t_grid, self._arc_grid = t_grid, arc
        self.domain = Domain(0.0, float(arc[-1]), periodic=closed)
        #: arc length lam at each waypoint
        self.waypoint_lam = self._arc_at(knots)
        self.waypoint_lam.flags.writeable = False
        require_simple(self._samples[1], closed, "waypoints")

    def __repr__(self) -> str:
        return f"Spline(waypoints={self.waypoints.tolist()!r}, closed={self.closed!r})"

    def _arc_at(self, t):
        """L(t): arc length of c from t = 0 (table + one Gauss-Legendre panel)."""
        j = np.clip(np.searchsorted(self._t_grid, t, side="right") - 1, 0,
                    len(self._t_grid) - 2)
        return self._arc_grid[j] + _arc(self._curve, self._t_grid[j], t)

    def _parameter(self, lam):
        """t(lam), the inverse of L, by Newton steps from the tabulated guess."""
        lam = self.domain.wrap(lam)
        t = np.interp(lam, self._arc_grid, self._t_grid)
        if not self.closed:  # beyond the ends: continue at the end speed
            t = t + np.minimum(lam, 0.0) / self._speed_t(self._t_grid[0])
            t = t + np.maximum(lam - self.domain.lam_max, 0.0) / self._speed_t(self._t_grid[-1])
        for _ in range(8):
            step = (self._arc_at(t) - lam) / self._speed_t(t)
            t = t - step
            if np.max(np.abs(step), initial=0.0) <= 1e-15 * (1.0 + self._t_grid[-1]):
                break
        return t

    @cached_property
    def _search_curve(self) -> SearchCurve:
        # search over the spline's own parameter t (cheaper than sigma = c(t(lam)))
        def components(t, order, scalar):
            rows = [self._curve(t, k) for k in range(order + 1)]
            if scalar:
                return [tuple(row.tolist()) for row in rows]
            return [(row[..., 0], row[..., 1]) for row in rows]

        domain = Domain(float(self._t_grid[0]), float(self._t_grid[-1]), self.closed)
        grid = self._t_grid[:-1] if self.closed else self._t_grid
        return SearchCurve(components, domain, grid, self._curve(grid), to_lam=self._arc_at)

    def _speed_t(self, t):
        d1 = self._curve(t, 1)
        return np.hypot(d1[..., 0], d1[..., 1])

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        t = self._parameter(lam)
        c = [self._curve(t, k) for k in range(max(order, 1) + 1)]
        c += [np.zeros_like(c[0])] * (5 - len(c))  # orders not asked for do not matter
        # t^(k)(lam) from g = |c'|^-1 and its t-derivatives (Faa di Bruno)
        g, g1, g2, g3 = (v[..., None] for v in inverse_speed_derivatives(*c[1:]))
        t1 = g
        t2 = g1 * g
        t3 = (g2 * g + g1**2) * g
        t4 = (g3 * g**2 + 4.0 * g * g1 * g2 + g1**3) * g
        out = np.empty((order + 1,) + lam.shape + (2,))
        sigma = (
            c[0],
            c[1] * t1,
            c[2] * t1**2 + c[1] * t2,
            c[3] * t1**3 + 3.0 * c[2] * t1 * t2 + c[1] * t3,
            c[4] * t1**4 + 6.0 * c[3] * t1**2 * t2 + c[2] * (3.0 * t2**2 + 4.0 * t1 * t3)
            + c[1] * t4,
        )
        for k in range(order + 1):
            out[k] = sigma[k]
        return out

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)
