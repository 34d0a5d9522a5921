"""Global projection onto a curve: the exact nearest sample, then safeguarded Newton steps.

One code path serves one point and many: the nearest-sample search is vectorized over
points (a point is a batch of one), and the Newton refinement is plain arithmetic that
runs on floats for one point and on arrays for many (docs/mathematics.md, appendix:
the jets of pi assume this global nearest point).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from pathinvariant.paths.base import Domain

__all__ = ["Clearance", "Foot", "SampleIndex", "SearchCurve", "find_feet", "find_foot"]


class SearchCurve(NamedTuple):
    """The curve c(t) the projection searches, and how its parameter maps to lam.

    Attributes
    ----------
    components : callable
        ``components(t, order, scalar)`` -> ``[(x_0, y_0), ..., (x_order, y_order)]``,
        the components of c^(k)(t) [m / t^k]; floats when ``scalar`` (t a float),
        arrays shaped like t otherwise.
    domain : Domain
        Parameter interval of t (periodic for closed curves).
    grid : ndarray, shape (N,)
        Uniform samples of t over the domain (without the end point when periodic).
    samples : ndarray, shape (N, 2)
        c(grid) [m].
    to_lam : callable or None
        ``to_lam(t, derivatives=None)`` -> lam for arrays and floats (None: t is lam);
        ``derivatives`` the components of c^(0..foot_order) at a float t if the caller
        has them.
    window : callable or None
        ``window(y1, y2, margin)`` -> (t_lo, t_hi) for one point (floats): every point
        of the curve with t outside [t_lo, t_hi] is farther from y than some point of
        the curve plus ``margin`` [m] (so neither the nearest point nor the nearest
        sample lies outside). None: search the whole domain.
    """

    components: Callable
    domain: Domain
    grid: np.ndarray
    samples: np.ndarray
    to_lam: Callable | None = None
    window: Callable | None = None
    foot_order: int = 1


class Foot(NamedTuple):
    """The nearest point of a curve to y (see :meth:`pathinvariant.paths.Path.foot`).

    Floats and arrays of shape (2,) for one point; leading shape (...) for many.

    Attributes
    ----------
    lam : float or ndarray (...)
        Parameter of the nearest point (the projection) [lam].
    point : ndarray (..., 2)
        sigma(lam) [m].
    distance : float or ndarray (...)
        |y - sigma(lam)| [m].
    tangent : ndarray (..., 2)
        Unit tangent at the nearest point, in the direction of travel.
    parameter : float or ndarray (...)
        The same point in the parameter t of the curve the projection searches (its
        :class:`SearchCurve`; equal to ``lam`` for most paths, the spline's own
        parameter for :class:`~pathinvariant.paths.Spline`). Lets the jets start from
        the foot without inverting lam -> t.
    clearance : Clearance or None
        For one point found with a warm start (``path.foot(y, near=...)``): the bound
        the next warm start checks. None otherwise.
    derivatives : list or None
        For one point: the components of c^(0..k)(parameter), k the search curve's
        ``foot_order``, as the projection evaluated them (the path reuses them). None
        for many points.
    """

    lam: np.ndarray
    point: np.ndarray
    distance: np.ndarray
    tangent: np.ndarray
    parameter: np.ndarray = None
    clearance: Clearance | None = None
    derivatives: list | None = None


class Clearance(NamedTuple):
    """What a full one-point scan proved: no sample outside a window is near y0.

    Every sample with index outside ``first .. stop - 1`` (indices taken modulo the
    sample count on periodic curves) is at least ``distance`` [m] from y0 = (y1, y2).
    Since the distance to a fixed sample is 1-Lipschitz in y, for a later point y every
    such sample is at least ``distance - |y - y0|`` from y: if some sample of the window
    is nearer than that, the nearest sample of all lies in the window. ``samples`` is
    the :class:`SampleIndex` the indices refer to: a clearance of another curve's search
    is ignored.
    """

    y1: float
    y2: float
    first: int
    stop: int
    distance: float
    samples: SampleIndex | None = None


class SampleIndex:
    """Samples of c grouped into blocks of consecutive samples with bounding circles.

    Parameters
    ----------
    samples : ndarray, shape (N, 2)
        c(t_i) [m].

    Notes
    -----
    One point: a brute-force scan of the samples (in the curve's search window, if it
    has one), a handful of numpy calls. Many points: about sqrt(N) blocks of sqrt(N)
    samples each; a block's centre is one of its
    samples and its radius R the largest distance from the centre to its samples. For a
    point y, the distance to any sample of a block is at least |y - centre| - R, and the
    nearest centre is an upper bound U on the distance to the nearest sample; only
    blocks with |y - centre| - R <= U can hold the nearest sample, and only their
    samples are scanned. The answer is exact, not approximate.
    """

    def __init__(self, samples: np.ndarray):
        n = len(samples)
        size = max(1, round(math.sqrt(n)))
        count = -(-n // size)
        # pad the last block by repeating the last sample (a repeat cannot change a minimum)
        index = np.minimum(np.arange(count * size), n - 1).reshape(count, size)
        points = samples[:, 0] + 1j * samples[:, 1]  # complex: |z - w| is one ufunc call
        self.points = points
        #: the samples twice over: a window first..stop-1 with 0 <= first < n, stop - first
        #: <= n is the slice first:stop even where it wraps past the end (periodic curves)
        self.wrapped = np.concatenate([points, points])
        #: longest chord between consecutive samples [m]
        self.max_chord = float(np.max(np.abs(np.diff(points)), initial=0.0))
        self.index = index
        self.blocks = points[index]
        self.centres = self.blocks[:, size // 2].copy()
        self.radii = np.max(np.abs(self.blocks - self.centres[:, None]), axis=1)
        # rounding slack of the pruning test [m]
        self.slack = 1e-12 * (1.0 + float(np.max(np.abs(samples))))
        for array in (self.points, self.wrapped, self.index, self.blocks, self.centres,
                      self.radii):
            array.flags.writeable = False

    def nearest_one(self, y1: float, y2: float, start: int = 0,
                    stop: int | None = None) -> tuple[int, float]:
        """(index, distance [m]) of the nearest sample to (y1, y2) among start..stop-1."""
        d = np.abs(self.points[start:stop] - complex(y1, y2))
        k = int(d.argmin())
        return start + k, float(d[k])

    def nearest_in_window(self, y1: float, y2: float, first: int,
                          stop: int) -> tuple[int, float]:
        """(index, distance [m]) of the nearest sample among first..stop-1 (mod n)."""
        n = len(self.points)
        shift = first - first % n
        d = np.abs(self.wrapped[first - shift:stop - shift] - complex(y1, y2))
        k = int(d.argmin())
        return (first + k) % n, float(d[k])

    def clearance(self, y1: float, y2: float, reach: int,
                  periodic: bool) -> tuple[int, float, Clearance]:
        """Full scan: (index, distance [m]) of the nearest sample and the
        :class:`Clearance` of the window of ``reach`` samples on each side of it."""
        n = len(self.points)
        d = np.abs(self.points - complex(y1, y2))
        i = int(d.argmin())
        if periodic:
            width = min(2 * reach + 1, n)
            first, stop = i - reach, i - reach + width
            outside = np.roll(d, -stop)[: n - width]  # the samples stop .. first + n - 1
        else:
            first, stop = max(0, i - reach), min(n, i + reach + 1)
            outside = np.concatenate([d[:first], d[stop:]])
        gap = float(outside.min()) if len(outside) else math.inf
        return i, float(d[i]), Clearance(y1, y2, first, stop, gap, self)

    def nearest(self, y: np.ndarray) -> np.ndarray:
        """Index of the nearest sample to each point y (n, 2) -> (n,) (ties: any)."""
        z = y[:, 0] + 1j * y[:, 1]
        dc = np.abs(self.centres - z[:, None])  # (n, blocks)
        reach = dc.min(axis=1)[:, None] + self.slack - dc  # block i is a candidate where
        p, j = np.nonzero(reach >= -self.radii)  # |y - c_i| - R_i <= U; sorted by point p
        d = np.abs(self.blocks[j] - z[p, None])  # (pairs, size)
        k = d.argmin(axis=1)
        order = np.lexsort((d[np.arange(len(p)), k], p))  # by point, then by distance
        first = order[np.searchsorted(p, np.arange(len(z)))]
        return self.index[j[first], k[first]]


def _safeguarded_step(t, g, gp, lo, hi, scalar):
    """Newton step on g(t) = 0 kept in [lo, hi]; where g' <= 0 go to the downhill end."""
    if scalar:
        new = t - g / gp if gp > 0 else (lo if g > 0 else hi)
        return min(max(new, lo), hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        new = np.where(gp > 0, t - g / gp, np.where(g > 0, lo, hi))
    return np.clip(new, lo, hi)


def refine(curve: SearchCurve, t, lo, hi, y1, y2, scalar: bool, max_steps: int = 20,
           rtol: float = 1e-12):
    """Minimize |c(t) - y|^2 / 2 over [lo, hi] by safeguarded Newton steps from t.

    Parameters
    ----------
    curve : SearchCurve
    t, lo, hi, y1, y2 : float or ndarray (n,)
        Start, bounds of t, and the point y; floats when ``scalar``.
    scalar : bool
        Plain-float arithmetic (one point) instead of arrays.
    max_steps : int
        Most Newton steps.
    rtol : float
        Stop when every step is below rtol (1 + |t|).

    Returns
    -------
    float or ndarray (n,)
        t of a local minimum of the distance on [lo, hi] (possibly an end).

    Notes
    -----
    Newton's method on g(t) = (c - y) . c' with g'(t) = |c'|^2 + (c - y) . c''. Where
    g' <= 0 (y beyond the centre of curvature) the step goes to the downhill end of
    [lo, hi], so it cannot converge to a local maximum. Near a simple root the error
    after a step of size s_k is about (s_k / s_(k-1))^2 s_k (quadratic convergence),
    which ends the iteration one evaluation early.
    """
    start, _, wrap = curve.domain
    span = curve.domain.span
    components = curve.components
    previous = 0.0  # no prediction before the second step
    for _ in range(max_steps):
        tw = start + (t - start) % span if wrap else t
        (x0, z0), (x1, z1), (x2, z2) = components(tw, 2, scalar)
        wx, wz = x0 - y1, z0 - y2
        g = wx * x1 + wz * z1
        gp = x1 * x1 + z1 * z1 + wx * x2 + wz * z2
        new = _safeguarded_step(t, g, gp, lo, hi, scalar)
        step = abs(new - t)
        # converged: this step, or the next one predicted by quadratic convergence
        # (step / previous)^2 step, is below the tolerance
        tol = rtol * (1.0 + abs(t))
        done = (step <= tol) | (step * step * step <= tol * previous * previous)
        t, previous = new, step
        if done if scalar else bool(np.all(done)):
            break
    return t


def _bracket(t0: float, h: float, domain) -> tuple[float, float]:
    """[t0 - h, t0 + h], clamped to an open domain."""
    lo, hi = t0 - h, t0 + h
    if not domain.periodic:
        lo, hi = max(lo, domain.lam_min), min(hi, domain.lam_max)
    return lo, hi


def find_foot(curve: SearchCurve, index: SampleIndex, y1: float, y2: float,
              near: Clearance | None = None, reach: int | None = None,
              order: int | None = None):
    """Global projection of one point y = (y1, y2) (floats), optionally warm-started.

    Parameters
    ----------
    curve, index :
        The searched curve and its :class:`SampleIndex`.
    y1, y2 : float
        The point [m].
    near : Clearance or None
        The clearance of a previous warm-started foot (see :class:`Clearance`).
    reach : int or None
        Warm start: samples on each side of the nearest one in the window of the
        :class:`Clearance` a full scan records. None: no warm start (``near`` ignored).
    order : int or None
        Highest derivative of c returned (at least 1); None: the curve's ``foot_order``.

    Returns
    -------
    (t, derivatives, clearance) : float, list, Clearance (None without warm start)
        t of the nearest point and c^(0..order)(t) as (x, z) pairs.

    Notes
    -----
    Without a warm start the nearest sample comes from a scan of the samples (in the
    curve's search window, if it has one). With one, from the window of ``near`` if its
    bound proves it holds the nearest sample of all, else from a full scan that records
    a new :class:`Clearance`. Either way the nearest sample seeds :func:`refine` exactly
    as in :func:`find_feet`, so a warm start gives the same foot as a cold one (exact
    ties between samples aside).
    """
    grid, domain = curve.grid, curve.domain
    n = len(grid)
    h = float(grid[1] - grid[0]) if n > 1 else domain.span
    clearance = None
    idx = -1
    if reach is not None:
        if near is not None and near.samples is index:
            i, d_i = index.nearest_in_window(y1, y2, near.first, near.stop)
            # every sample outside the window is at least this far from y
            if d_i < near.distance - math.hypot(y1 - near.y1, y2 - near.y2) - index.slack:
                idx, seed_distance, clearance = i, d_i, near
        if idx < 0:
            idx, seed_distance, clearance = index.clearance(y1, y2, reach, domain.periodic)
    else:
        start, stop = 0, n
        if curve.window is not None:
            first = float(grid[0])
            t_lo, t_hi = curve.window(y1, y2, index.max_chord)
            start = min(n - 1, max(0, math.ceil((t_lo - first) / h)))
            stop = max(start + 1, min(n, math.floor((t_hi - first) / h) + 1))
        idx, seed_distance = index.nearest_one(y1, y2, start, stop)
    t0 = float(grid[idx])
    lo, hi = _bracket(t0, h, domain)
    t = refine(curve, t0, lo, hi, y1, y2, True)
    if domain.periodic:
        t = domain.lam_min + (t - domain.lam_min) % domain.span
    if order is None:
        order = curve.foot_order
    derivatives = curve.components(t, order, True)
    point = derivatives[0]
    # never worse than the nearest sample (beyond rounding): else keep the sample
    if math.hypot(point[0] - y1, point[1] - y2) > seed_distance * (1.0 + 1e-12) + index.slack:
        t = t0
        derivatives = curve.components(t, order, True)
    return t, derivatives, clearance


def find_feet(curve: SearchCurve, index: SampleIndex, y: np.ndarray, chunk: int = 4096):
    """Global projection of points y (n, 2): t, (c_1(t), c_2(t)), (c_1'(t), c_2'(t)).

    Arrays of shape (n,); for one point :func:`find_foot` (floats).

    Notes
    -----
    The nearest sample t_i (exact, :class:`SampleIndex`) seeds :func:`refine` on
    [t_i - h, t_i + h] (clamped to an open domain; h the sample spacing). If t* is the
    global minimizer, its nearest sample t_j satisfies
    |c(t_j) - y|^2 <= d*^2 + max g' h^2 / 4, so the result is the global minimum up to
    near-ties within about (h |c'|)^2 / (8 d*) [m], where the nearest point is
    ambiguous anyway.
    """
    grid, domain = curve.grid, curve.domain
    n = len(grid)
    h = float(grid[1] - grid[0]) if n > 1 else domain.span
    idx = np.concatenate([index.nearest(y[i:i + chunk]) for i in range(0, len(y), chunk)]
                         or [np.zeros(0, dtype=int)])
    t0 = grid[idx]
    y1, y2 = y[:, 0], y[:, 1]
    seed_distance = np.abs(index.points[idx] - (y1 + 1j * y2))
    lo, hi = t0 - h, t0 + h
    if not domain.periodic:
        lo, hi = np.maximum(lo, domain.lam_min), np.minimum(hi, domain.lam_max)
    t = refine(curve, t0, lo, hi, y1, y2, False)
    if domain.periodic:
        t = domain.lam_min + (t - domain.lam_min) % domain.span
    point, velocity = curve.components(t, 1, False)
    # never worse than the nearest sample (beyond rounding): else keep the sample
    distance = np.hypot(point[0] - y1, point[1] - y2)
    worse = distance > seed_distance * (1.0 + 1e-12) + index.slack
    if np.any(worse):
        t = np.where(worse, t0, t)
        point, velocity = curve.components(t, 1, False)
    return t, point, velocity
