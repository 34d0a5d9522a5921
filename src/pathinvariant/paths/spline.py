"""A quintic interpolating spline through waypoints, parametrized by arc length.

scipy fits the spline once, at construction; it is then kept as its piecewise-polynomial
coefficients, and every evaluation is Horner's rule on them: plain floats for one point
(the controllers' hot path, no scipy or numpy call), arrays for many, one formula.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from functools import cached_property

import numpy as np

from pathinvariant.paths.base import Domain, Path, PathError
from pathinvariant.paths.projected import ProjectedPath, inverse_speed_derivatives
from pathinvariant.paths.projection import SearchCurve
from pathinvariant.paths.simple import require_simple

__all__ = ["Spline"]

_DEGREE = 5  # quintic: C^4, so pi has continuous third derivatives


def _fit(knots, points, closed):
    """The quintic interpolant c(t) (a scipy BSpline) through ``points`` at ``knots``."""
    from scipy.interpolate import make_interp_spline

    if closed:
        return make_interp_spline(knots, np.vstack([points, points[:1]]), k=_DEGREE,
                                  bc_type="periodic")
    zero = np.zeros(2)
    natural = [(3, zero), (4, zero)]  # natural quintic: c^(3) = c^(4) = 0 at the ends
    return make_interp_spline(knots, points, k=_DEGREE, bc_type=(natural, natural))


def _pieces(curve, t0: float, t1: float):
    """(breaks (m + 1,), coefficients (m, 2, 6)) of the B-spline ``curve`` on [t0, t1].

    Coefficients ascend in powers of (t - breaks[i]) on piece i; scipy's
    ``PPoly.from_spline`` converts each component.
    """
    from scipy.interpolate import BSpline, PPoly

    parts = [PPoly.from_spline(BSpline(curve.t, curve.c[:, j], curve.k)) for j in range(2)]
    x = parts[0].x
    scale = 1e-12 * max(1.0, abs(t0), abs(t1))
    keep = (x[:-1] >= t0 - scale) & (x[1:] <= t1 + scale) & (x[1:] > x[:-1])
    breaks = np.append(x[:-1][keep], x[1:][keep][-1])
    coefficients = np.stack([part.c[::-1, keep].T for part in parts], axis=1)
    return breaks, coefficients


#: (power p, derivative order k, p! / (p - k)!): the 21 scaled coefficients of c, c', ...,
#: c^(5) of a quintic, in the order :func:`_quintic` reads them
_SCALING = [(p, k, math.perm(p, k)) for k in range(_DEGREE + 1) for p in range(k, _DEGREE + 1)]


def _scaled(coefficients: np.ndarray) -> np.ndarray:
    """(..., 6) ascending coefficients -> (..., 21): those of c, c', ..., c^(5)."""
    return np.stack([f * coefficients[..., p] for p, _, f in _SCALING], axis=-1)


def _quintic(cx, cz, x, order: int) -> list:
    """[c(x), c'(x), ..., c^(order)(x)] as (x, y) component pairs, of one quintic piece
    from the 21 scaled coefficients cx, cz of its components (floats, or arrays
    broadcast against x), by Horner's rule."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, \
        a19, a20 = cx
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16, b17, b18, \
        b19, b20 = cz
    out = [(a0 + x * (a1 + x * (a2 + x * (a3 + x * (a4 + x * a5)))),
            b0 + x * (b1 + x * (b2 + x * (b3 + x * (b4 + x * b5)))))]
    if order >= 1:
        out.append((a6 + x * (a7 + x * (a8 + x * (a9 + x * a10))),
                    b6 + x * (b7 + x * (b8 + x * (b9 + x * b10)))))
    if order >= 2:
        out.append((a11 + x * (a12 + x * (a13 + x * a14)),
                    b11 + x * (b12 + x * (b13 + x * b14))))
    if order >= 3:
        out.append((a15 + x * (a16 + x * a17), b15 + x * (b16 + x * b17)))
    if order >= 4:
        out.append((a18 + x * a19, b18 + x * b19))
    if order >= 5:
        out.append((a20 + 0.0 * x, b20 + 0.0 * x))
    return out


def _reparametrized(c: list, order: int) -> list:
    """sigma^(k) = d^k/dlam^k c(t(lam)), k = 0..order, from c^(0..4)(t) (component pairs).

    Faa di Bruno with t' = g = |c'|^-1 and its t-derivatives g1, g2, g3:
    t'' = g1 g, t''' = (g2 g + g1^2) g, t'''' = (g3 g^2 + 4 g g1 g2 + g1^3) g.
    """
    g, g1, g2, g3 = inverse_speed_derivatives(c[1], c[2], c[3], c[4])
    t1 = g
    t2 = g1 * g
    t3 = (g2 * g + g1 * g1) * g
    t4 = (g3 * g * g + 4.0 * g * g1 * g2 + g1 * g1 * g1) * g
    t11 = t1 * t1
    (x1, z1), (x2, z2), (x3, z3), (x4, z4) = c[1:5]
    out = [c[0], (x1 * t1, z1 * t1)]
    if order >= 2:
        out.append((x2 * t11 + x1 * t2, z2 * t11 + z1 * t2))
    if order >= 3:
        a, b = t11 * t1, 3.0 * t1 * t2
        out.append((x3 * a + x2 * b + x1 * t3, z3 * a + z2 * b + z1 * t3))
    if order >= 4:
        a, b, e = t11 * t11, 6.0 * t11 * t2, 3.0 * t2 * t2 + 4.0 * t1 * t3
        out.append((x4 * a + x3 * b + x2 * e + x1 * t4, z4 * a + z3 * b + z2 * e + z1 * t4))
    return out


def _arc_from(c: list, delta):
    """int_{t - delta}^{t} |c'(u)| du from c^(1..5) at t.

    The Taylor series of the speed S = |c'| about t: S delta - S' delta^2/2 +
    S'' delta^3/6 - S''' delta^4/24 + S'''' delta^5/120, exact to rounding for |delta| up
    to half a table step (the next term is below 1e-15 of the step's arc there).
    S^2 = u = c'.c' gives S' = u'/(2S), S'' = (u''/2 - S'^2)/S,
    S''' = (u'''/2 - 3 S' S'')/S, S'''' = (u''''/2 - 4 S' S''' - 3 S''^2)/S.
    """
    (a1, b1), (a2, b2), (a3, b3), (a4, b4), (a5, b5) = c[1:6]
    u = a1 * a1 + b1 * b1
    u1 = 2.0 * (a1 * a2 + b1 * b2)
    u2 = 2.0 * (a2 * a2 + b2 * b2 + a1 * a3 + b1 * b3)
    u3 = 2.0 * (3.0 * (a2 * a3 + b2 * b3) + a1 * a4 + b1 * b4)
    u4 = 2.0 * (3.0 * (a3 * a3 + b3 * b3) + 4.0 * (a2 * a4 + b2 * b4) + a1 * a5 + b1 * b5)
    s0 = u**0.5
    s1 = 0.5 * u1 / s0
    s2 = (0.5 * u2 - s1 * s1) / s0
    s3 = (0.5 * u3 - 3.0 * s1 * s2) / s0
    s4 = (0.5 * u4 - 4.0 * s1 * s3 - 3.0 * s2 * s2) / s0
    return delta * (s0 - delta * (s1 / 2.0 - delta * (s2 / 6.0 - delta * (
        s3 / 24.0 - delta * s4 / 120.0))))


_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(8)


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
    the natural end conditions c^(3) = c^(4) = 0 for open curves and periodic ones for
    closed curves, and kept as its polynomial pieces. It is then reparametrized by arc
    length exactly: sigma(lam) = c(t(lam)) with L(t(lam)) = lam, L the arc length of c
    (tabulated with 8-point Gauss-Legendre on ``sample_count`` panels; between table
    nodes, the Taylor series of |c'| about t, :func:`_arc_from`), so |sigma'| = 1.
    The derivatives follow from Faa di Bruno's formula with t' = g(t) = |c'(t)|^-1,
    t'' = g_t g, t''' = (g_tt g + g_t^2) g, t'''' = (g_ttt g^2 + 4 g g_t g_tt + g_t^3) g;
    sigma stays C^4. pi is the projection (:class:`ProjectedPath`), searched over t,
    so its jets come from c^(k) at the foot's t without inverting L; s is the signed
    distance, positive to the left. Outside [0, length] an open spline continues along
    its end polynomials.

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
        t0, t1 = float(knots[0]), float(knots[-1])
        breaks, coefficients = _pieces(_fit(knots, pts, closed), t0, t1)
        self._breaks = breaks
        self._breaks_list = breaks.tolist()
        #: the 21 scaled coefficients of c, c', ..., c^(5) per piece and component
        self._table = _scaled(coefficients)  # (pieces, 2, 21)
        self._rows = [(tuple(x), tuple(z)) for x, z in self._table.tolist()]
        self._columns = np.ascontiguousarray(np.transpose(self._table, (2, 1, 0)))
        self._t_domain = Domain(t0, t1, closed)
        # arc-length table L(t_j) on a uniform t grid (8-point Gauss-Legendre per panel)
        t_grid = np.linspace(t0, t1, self.sample_count + 1)
        half, mid = 0.5 * np.diff(t_grid), 0.5 * (t_grid[1:] + t_grid[:-1])
        _, (d1x, d1y) = self._curve_components(mid[:, None] + half[:, None] * _NODES, 1,
                                               False)
        arc = np.concatenate([[0.0], np.cumsum(half * np.sum(_WEIGHTS * np.hypot(d1x, d1y),
                                                              axis=-1))])
        self._t_grid, self._arc_grid = t_grid, arc
        self._t_step = float(t_grid[1] - t_grid[0])
        self._arc_list = arc.tolist()
        for array in (self._breaks, self._table, self._columns, self._t_grid, self._arc_grid):
            array.flags.writeable = False
        self.domain = Domain(0.0, float(arc[-1]), periodic=closed)
        #: arc length lam at each waypoint
        self.waypoint_lam = np.asarray(self._arc_at(knots), dtype=float)
        self.waypoint_lam.flags.writeable = False
        require_simple(self._samples[1], closed, "waypoints")

    def __repr__(self) -> str:
        return f"Spline(waypoints={self.waypoints.tolist()!r}, closed={self.closed!r})"

    # -- c(t): the fitted spline in its own parameter --------------------------------

    def _curve_components(self, t, order: int, scalar: bool) -> list:
        """[(x_0, y_0), ..., (x_order, y_order)] = c^(k)(t) for k <= 5 [m / t^k].

        Floats for a float t (``scalar``), arrays shaped like t otherwise. A closed
        spline wraps t into its period; an open one continues its end pieces.
        """
        t0, t1, closed = self._t_domain
        last = len(self._rows) - 1
        if scalar:
            if closed:
                t = t0 + (t - t0) % (t1 - t0)
            i = bisect_right(self._breaks_list, t) - 1
            if i < 0:
                i = 0
            elif i > last:
                i = last
            x = t - self._breaks_list[i]
            cx, cz = self._rows[i]
            return _quintic(cx, cz, x, order)
        t = np.asarray(t, dtype=float)
        if closed:
            t = t0 + np.mod(t - t0, t1 - t0)
        i = np.clip(np.searchsorted(self._breaks, t, side="right") - 1, 0, last)
        x = t - self._breaks[i]
        rows = self._columns.take(i, axis=-1)  # (21, 2, ...): one gather of contiguous rows
        return _quintic(rows[:, 0], rows[:, 1], x, order)

    def _arc_at(self, t, derivatives=None):
        """L(t): the arc length of c from t0 to t [m] (floats or arrays).

        The table value at the nearest node plus :func:`_arc_from`; beyond the ends of
        an open spline (no node within half a step), 8-point Gauss-Legendre from the
        end node. ``derivatives``: c^(0..5)(t), if the caller has them.
        """
        t0, t1, closed = self._t_domain
        scalar = isinstance(t, float)
        if scalar:
            if closed:
                t = t0 + (t - t0) % (t1 - t0)
            j = min(max(round((t - t0) / self._t_step), 0), self.sample_count)
            tj = t0 + j * self._t_step if j < self.sample_count else t1
            if abs(t - tj) > self._t_step:  # beyond an end of an open spline
                return float(self._arc_at(np.array(t)))
            if derivatives is None:
                derivatives = self._curve_components(t, 5, True)
            return self._arc_list[j] + _arc_from(derivatives, t - tj)
        t = np.asarray(t, dtype=float)
        if closed:
            t = t0 + np.mod(t - t0, t1 - t0)
        j = np.clip(np.rint((t - t0) / self._t_step).astype(int), 0, self.sample_count)
        tj = self._t_grid[j]
        if derivatives is None:
            derivatives = self._curve_components(t, 5, False)
        out = self._arc_grid[j] + _arc_from(derivatives, t - tj)
        beyond = np.abs(t - tj) > self._t_step
        if np.any(beyond):  # open spline beyond its ends: quadrature from the end node
            a, b = tj[beyond], t[beyond]
            half, mid = 0.5 * (b - a), 0.5 * (b + a)
            _, (d1x, d1y) = self._curve_components(mid[..., None] + half[..., None] * _NODES,
                                                   1, False)
            out[beyond] = self._arc_grid[j[beyond]] + half * np.sum(
                _WEIGHTS * np.hypot(d1x, d1y), axis=-1)
        return out

    def _parameter(self, lam):
        """t(lam), the inverse of L, by Newton steps from the tabulated guess (arrays)."""
        lam = self.domain.wrap(np.asarray(lam, dtype=float))
        t = np.interp(lam, self._arc_grid, self._t_grid)
        if not self.closed:  # beyond the ends: continue at the end speed
            t = t + np.minimum(lam, 0.0) / self._speed_t(self._t_grid[0])
            t = t + np.maximum(lam - self.domain.lam_max, 0.0) / self._speed_t(self._t_grid[-1])
        for _ in range(8):
            c = self._curve_components(t, 5, False)  # for L(t) and its derivative |c'|
            step = (self._arc_at(t, c) - lam) / np.hypot(*c[1])
            t = t - step
            if np.max(np.abs(step), initial=0.0) <= 1e-15 * (1.0 + self._t_grid[-1]):
                break
        return t

    def _speed_t(self, t):
        _, (d1x, d1y) = self._curve_components(np.asarray(t, dtype=float), 1, False)
        return np.hypot(d1x, d1y)

    @cached_property
    def _search_curve(self) -> SearchCurve:
        # search over the spline's own parameter t (cheaper than sigma = c(t(lam)))
        grid = self._t_grid[:-1] if self.closed else self._t_grid
        [(x, z)] = self._curve_components(grid, 0, False)
        return SearchCurve(self._curve_components, self._t_domain, grid,
                           np.stack([x, z], axis=-1), to_lam=self._arc_at, foot_order=5)

    # -- sigma(lam): arc length ----------------------------------------------------

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        c = self._curve_components(self._parameter(lam), 4, False)
        out = np.empty((order + 1,) + lam.shape + (2,))
        for k, (x, z) in enumerate(_reparametrized(c, max(order, 1))[: order + 1]):
            out[k, ..., 0], out[k, ..., 1] = x, z
        return out

    def _sigma_at(self, parameter, derivatives, scalar: bool) -> list:
        """sigma^(0..4) at the point c(t), t = ``parameter`` (the searched one), from
        c^(0..4) there (``derivatives`` as the one-point projection evaluated them, or
        evaluated here): no inversion of L."""
        if derivatives is None:
            derivatives = self._curve_components(parameter, 4, scalar)
        return _reparametrized(derivatives, 4)

    def inverse_speed(self, lam) -> tuple:
        """(1, 0, 0): sigma is parametrized by arc length, |sigma'| = |c'| t' = 1 exactly
        (t' = 1 / |c'| by construction, whatever t)."""
        if isinstance(lam, float):
            return 1.0, 0.0, 0.0
        shape = np.shape(lam)
        return np.ones(shape), np.zeros(shape), np.zeros(shape)

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)

