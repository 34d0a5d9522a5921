"""The path interface: a curve with a parametric form sigma(lam), an implicit form s(y),
a tangential coordinate pi(y), and derivative jets of s and pi in the position y.

Paper section "Class of Curves" (eq. general_path, Assumption implicit) and
docs/mathematics.md, appendix (the jets of s and pi).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from functools import cached_property
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from pathinvariant import _checks
from pathinvariant.paths.projection import (
    Clearance,
    Foot,
    SampleIndex,
    SearchCurve,
    find_feet,
    find_foot,
)

if TYPE_CHECKING:
    from pathinvariant.car import Car

__all__ = [
    "JET_COMPONENTS",
    "Clearance",
    "ClosedFormPath",
    "Domain",
    "Foot",
    "Jet",
    "Path",
    "PathError",
    "jet_components_of",
    "jet_from_components",
    "symmetric_jet",
]



def _foot_distance(wx, wz, ux, uz, interior, scalar: bool):
    """|y - sigma(lam)| from w = y - sigma(lam) and the unit tangent u at the foot.

    At an interior foot w is normal to the curve, and its normal component |w x u|
    is the distance with an error of second order in the foot's parameter error
    (the projection stops within about 1e-12 (1 + |t|)); |w| itself carries that
    error to first order through w's tangential part, which is what a distance of
    1e-13 m would show as 1e-12-1e-11 m. At an end of an open path the nearest
    point need not be a foot of the normal, so there it is |w|.
    """
    if scalar:
        return abs(wx * uz - wz * ux) if interior else math.hypot(wx, wz)
    return np.where(interior, np.abs(wx * uz - wz * ux), np.hypot(wx, wz))

class PathError(ValueError):
    """A path that cannot be built or does not meet the paper's assumptions."""


class Domain(NamedTuple):
    """The parameter interval [lam_min, lam_max] of sigma; periodic for closed curves."""

    lam_min: float
    lam_max: float
    periodic: bool = False

    @property
    def span(self) -> float:
        return self.lam_max - self.lam_min

    def wrap(self, lam):
        """lam mapped into [lam_min, lam_max) for periodic domains; unchanged otherwise."""
        if not self.periodic:
            return lam
        if isinstance(lam, float):
            return self.lam_min + (lam - self.lam_min) % self.span
        return self.lam_min + np.mod(np.asarray(lam, dtype=float) - self.lam_min, self.span)


class Jet(NamedTuple):
    """Value and derivatives of a scalar function phi(y) of the position y in R^2.

    For an input of shape (..., 2): ``value`` (...), ``gradient`` (..., 2),
    ``hessian`` (..., 2, 2), ``third`` (..., 2, 2, 2), all symmetric in their
    derivative indices. For a single point ``value`` is a float. Treat the arrays as
    read-only: constant parts may be shared, read-only arrays.
    """

    value: np.ndarray
    gradient: np.ndarray
    hessian: np.ndarray
    third: np.ndarray


def _readonly(array) -> np.ndarray:
    out = np.array(array, dtype=float)
    out.flags.writeable = False
    return out


#: zero third derivatives (of a quadratic implicit function); a shared read-only constant
ZERO_222 = _readonly(np.zeros((2, 2, 2)))

def symmetric_jet(value, g, h, t) -> Jet:
    """A :class:`Jet` from the unique entries of its symmetric derivative tensors.

    Parameters
    ----------
    value : float or ndarray, shape (...)
    g : tuple (g1, g2) of float or ndarray (...)
        Gradient entries d phi / d y_i.
    h : tuple (h11, h12, h22)
        Hessian entries.
    t : tuple (t111, t112, t122, t222)
        Third-derivative entries.

    Notes
    -----
    One code path serves a single point (floats) and many points (arrays broadcast
    against each other): the entries fill one buffer of shape (..., 4, 2, 2) whose
    views are the gradient ([..., 0, 0, :]), the Hessian ([..., 1, :, :]) and the
    third derivatives ([..., 2:4, :, :]); for one point that is a single small
    ``numpy.array`` call, the cheapest form found (benchmarks/paths.py). For many
    points the buffer is filled entry by entry; where every Hessian and third-derivative
    entry is a constant (e.g. s = |y - c|^2 - r^2, or pi = y1 of a graph) those two are
    read-only broadcast views of a small array and only the gradient is filled.
    """
    g1, g2 = g
    h11, h12, h22 = h
    t1, t2, t3, t4 = t
    entries = (g1, g2, 0.0, 0.0, h11, h12, h12, h22, t1, t2, t2, t3, t2, t3, t3, t4)
    if isinstance(value, float):
        buf = np.array(entries)
        buf.shape = (4, 2, 2)
        return Jet(value, buf[0, 0], buf[1], buf[2:4])
    value = np.asarray(value, dtype=float)
    # np.shape / np.ndim of a float would cost microseconds each: test for arrays instead
    shapes = [e.shape for e in entries if isinstance(e, np.ndarray)]
    shape = np.broadcast_shapes(value.shape, *shapes)
    if any(isinstance(e, np.ndarray) and e.ndim for e in entries[4:]):
        buf = np.empty(shape + (16,))
        for k, entry in enumerate(entries):
            buf[..., k] = entry
        buf = buf.reshape(shape + (4, 2, 2))  # a view
        return Jet(np.broadcast_to(value, shape), buf[..., 0, 0, :], buf[..., 1, :, :],
                   buf[..., 2:4, :, :])
    constant = np.array(entries[4:], dtype=float)  # Hessian and third derivatives
    if any(isinstance(e, np.ndarray) and e.ndim for e in (g1, g2)):
        gradient = np.empty(shape + (2,))
        gradient[..., 0], gradient[..., 1] = g1, g2
    else:
        gradient = np.broadcast_to(np.array((g1, g2), dtype=float), shape + (2,))
    return Jet(np.broadcast_to(value, shape), gradient,
               np.broadcast_to(constant[:4].reshape(2, 2), shape + (2, 2)),
               np.broadcast_to(constant[4:].reshape(2, 2, 2), shape + (2, 2, 2)))


#: names of the entries of a jet-components tuple (see :meth:`Path.jet_components`),
#: 1-based like the paper: the value, the gradient, the Hessian and the third derivatives
JET_COMPONENTS = ("value", "g1", "g2", "h11", "h12", "h22", "t111", "t112", "t122", "t222")


def jet_from_components(c) -> Jet:
    """The :class:`Jet` of a jet-components tuple (floats or arrays; see JET_COMPONENTS)."""
    value, g1, g2, h11, h12, h22, t111, t112, t122, t222 = c
    return symmetric_jet(value, (g1, g2), (h11, h12, h22), (t111, t112, t122, t222))


def jet_components_of(jet: Jet) -> tuple:
    """The jet-components tuple of a :class:`Jet`: floats for one point, arrays (...) else.

    The inverse of :func:`jet_from_components` (the unique entries of the symmetric
    tensors, in the order of :data:`JET_COMPONENTS`).
    """
    if np.ndim(jet.value) == 0:
        g1, g2 = jet.gradient.tolist()
        h11, h12, _, h22 = jet.hessian.ravel().tolist()  # flat lists are cheaper
        t111, t112, _, t122, _, _, _, t222 = jet.third.ravel().tolist()
        return (float(jet.value), g1, g2, h11, h12, h22, t111, t112, t122, t222)
    g, h, t = jet.gradient, jet.hessian, jet.third
    return (
        np.asarray(jet.value),
        g[..., 0], g[..., 1],
        h[..., 0, 0], h[..., 0, 1], h[..., 1, 1],
        t[..., 0, 0, 0], t[..., 0, 0, 1], t[..., 0, 1, 1], t[..., 1, 1, 1],
    )


def split_points(y):
    """(y1, y2, scalar): components of y, floats for one point of shape (2,).

    Raises
    ------
    ValueError
        If the last axis of y does not have length 2.
    """
    if type(y) is np.ndarray and y.shape == (2,):
        y1, y2 = y.tolist()
        return y1, y2, True
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(
            f"y has shape {arr.shape}: expected positions of shape (2,) or (..., 2) [m]"
        )
    if arr.shape == (2,):
        y1, y2 = arr.tolist()
        return y1, y2, True
    return arr[..., 0], arr[..., 1], False


def as_points(y) -> np.ndarray:
    """y as a float array of shape (..., 2); ValueError naming the shape otherwise."""
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(
            f"y has shape {arr.shape}: expected positions of shape (2,) or (..., 2) [m]"
        )
    return arr


def finite_float(name: str, value) -> float:
    """value as a finite float; TypeError, or PathError naming the parameter otherwise."""
    return _checks.finite_float(name, value, PathError)


def finite_point(name: str, value) -> tuple[float, float]:
    """value as a pair of finite floats (a 2-D point [m])."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a point (x, y) of two numbers") from None
    if arr.shape != (2,):
        raise PathError(f"{name} = {value!r}: expected a point (x, y) of two numbers")
    if not np.all(np.isfinite(arr)):
        raise PathError(f"{name} = {value!r}: expected finite coordinates")
    return float(arr[0]), float(arr[1])


class Path(ABC):
    """A smooth planar curve without self-intersections (paper Assumption "implicit").

    Subclasses implement :meth:`derivatives`, :meth:`s_jet`, :meth:`pi_jet` and
    :meth:`reversed`, and set ``domain``. Everything else (point, curvature, length,
    projection, distance, feasibility checks) is derived here; subclasses override
    what they know in closed form.

    Conventions
    -----------
    - ``lam`` is the curve parameter lambda; direction of travel is increasing lam.
    - ``pi(sigma(lam)) == lam`` on the path (the tangential output of the paper).
    - ``s(sigma(lam)) == 0`` and grad s != 0 on the path.
    - Every method takes a scalar or an array: ``lam`` of shape (...), ``y`` of
      shape (..., 2); outputs carry the same leading shape.
    - ``reversed()`` is the same point set travelled the other way, with
      ``sigma_rev(lam) = sigma(-lam)``, ``pi_rev = -pi`` and ``s_rev = s``.
    """

    domain: Domain

    #: number of samples of sigma searched by the global projection and used to estimate
    #: max_curvature and length (subclasses may raise it)
    sample_count: int = 4096

    # -- to implement ------------------------------------------------------------

    @abstractmethod
    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        """sigma and its derivatives: array of shape (order + 1, ..., 2) [m / lam^k]."""

    @abstractmethod
    def s_jet(self, y) -> Jet:
        """Jet of the implicit function s(y) (zero on the path)."""

    @abstractmethod
    def pi_jet(self, y) -> Jet:
        """Jet of the tangential coordinate pi(y) (equal to lam on the path)."""

    @abstractmethod
    def reversed(self) -> Path:
        """The same curve travelled the other way (see the class conventions)."""

    # -- jets --------------------------------------------------------------------

    def jets(self, y) -> tuple[Jet, Jet]:
        """(s_jet(y), pi_jet(y)); paths whose pi needs a projection share it."""
        return self.s_jet(y), self.pi_jet(y)

    def jet_components(self, y1, y2, foot: Foot | None = None) -> tuple[tuple, tuple]:
        """The jets of s and pi at y = (y1, y2) as two tuples of components.

        Parameters
        ----------
        y1, y2 : float or ndarray
            Position coordinates [m]: two floats (one point) or arrays that broadcast
            to one shape (...).
        foot : Foot, optional
            ``self.foot(y)`` if the caller has it already (e.g. the supervisor's guards
            computed it this step): paths whose pi is the projection then skip theirs.
            Paths with a closed-form pi ignore it.

        Returns
        -------
        (s_components, pi_components) : tuple of two 10-tuples
            Each ``(value, g1, g2, h11, h12, h22, t111, t112, t122, t222)``
            (:data:`JET_COMPONENTS`): the value, the gradient d/dy_i, the Hessian
            d^2/dy_i dy_j and the third derivatives d^3/dy_i dy_j dy_k, the entries of
            :meth:`jets` without the symmetric repeats. Python floats for one point;
            arrays of shape (...) otherwise, except that entries constant in y may be
            floats (they broadcast).

        Notes
        -----
        The one-point form is the controllers' hot path: no numpy array is built.
        Paths with closed-form jets (:class:`ClosedFormPath`) implement it as their
        one formula; this default unpacks :meth:`jets` (paths whose pi is a projection
        cost far more than the unpacking anyway).
        """
        del foot  # this default projects inside jets(); ProjectedPath uses the foot
        if isinstance(y1, float) and isinstance(y2, float):
            s_jet, pi_jet = self.jets(np.array((y1, y2)))
        else:
            y1, y2 = np.broadcast_arrays(np.asarray(y1, dtype=float),
                                         np.asarray(y2, dtype=float))
            s_jet, pi_jet = self.jets(np.stack([y1, y2], axis=-1))
        return jet_components_of(s_jet), jet_components_of(pi_jet)

    def s_components(self, y1: float, y2: float, near: Foot | None = None) -> tuple:
        """The jet components of s alone at one point (floats): the first tuple of
        :meth:`jet_components`. Paths whose pi needs a projection override it with a
        closed form, for callers that need the transverse output only.

        ``near``: the foot of a nearby point (a :class:`FootTracker`'s), where s needs
        the projection: :meth:`foot` starts from it (the same foot as a cold one)."""
        foot = None if near is None else self.foot(np.array((y1, y2)), near)
        return self.jet_components(y1, y2, foot)[0]

    def s(self, y):
        """s(y), shape (...)."""
        return self.s_jet(y).value

    def pi(self, y):
        """pi(y), shape (...)."""
        return self.pi_jet(y).value

    # -- parametric form -----------------------------------------------------------

    def point(self, lam, order: int = 0) -> np.ndarray:
        """sigma^(order)(lam), shape (..., 2)."""
        return self.derivatives(lam, order)[order]

    def curvature(self, lam) -> np.ndarray:
        """Signed curvature (sigma' x sigma'') / |sigma'|^3 [1/m]; > 0 turning left."""
        d = self.derivatives(lam, 2)
        d1, d2 = d[1], d[2]
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return cross / np.hypot(d1[..., 0], d1[..., 1]) ** 3

    def speed(self, lam) -> np.ndarray:
        """|sigma'(lam)| [m per unit of lam]: converts eta2 to m/s."""
        d1 = self.point(lam, 1)
        return np.hypot(d1[..., 0], d1[..., 1])

    def inverse_speed(self, lam) -> tuple:
        """(q, dq/dlam, d^2q/dlam^2) with q = 1 / |sigma'(lam)| [lam per m].

        Floats for a float lam (no numpy array built: the speed reference's hot path),
        arrays shaped like lam otherwise. Converts a speed along the path [m/s] into
        eta2 units (docs/mathematics.md, section 2, item 4 "Speed units").

        Notes
        -----
        With S = |sigma^(1)|: S' = sigma^(1).sigma^(2) / S,
        S'' = (|sigma^(2)|^2 + sigma^(1).sigma^(3) - S'^2) / S, q' = -S' / S^2 and
        q'' = (2 S'^2 - S S'') / S^3.
        """
        scalar = isinstance(lam, float)
        if not scalar:
            lam = np.asarray(lam, dtype=float)
        _, (d1x, d1y), (d2x, d2y), (d3x, d3y) = self._components(lam, 3, scalar)
        speed = math.hypot(d1x, d1y) if scalar else np.hypot(d1x, d1y)
        s1 = (d1x * d2x + d1y * d2y) / speed
        s2 = (d2x * d2x + d2y * d2y + d1x * d3x + d1y * d3y - s1 * s1) / speed
        q = 1.0 / speed
        return q, -s1 * q * q, (2.0 * s1 * s1 - speed * s2) * q * q * q

    def tangent(self, lam) -> np.ndarray:
        """Unit tangent sigma' / |sigma'| in the direction of travel, shape (..., 2)."""
        d1 = self.point(lam, 1)
        return d1 / np.hypot(d1[..., 0], d1[..., 1])[..., None]

    def normal(self, lam) -> np.ndarray:
        """Unit normal: the tangent turned +90 degrees (to the left of travel)."""
        t = self.tangent(lam)
        return np.stack([-t[..., 1], t[..., 0]], axis=-1)

    @cached_property
    def _samples(self) -> tuple[np.ndarray, np.ndarray]:
        """(lam, sigma(lam)) on a uniform grid of the domain (immutable data)."""
        lam_min, lam_max, periodic = self.domain
        n = self.sample_count
        lam = np.linspace(lam_min, lam_max, n, endpoint=not periodic)
        return lam, self.point(lam)

    @cached_property
    def max_curvature(self) -> float:
        """K_max = max |curvature| over the domain [1/m] (dense sampling + refinement).

        The largest |curvature| of the ``sample_count`` samples is refined on the two
        sample spacings around it: a degree-10 Chebyshev interpolant of |curvature| on
        that bracket (numpy), whose critical points are evaluated exactly; never below
        the best sample.
        """
        lam, _ = self._samples
        kappa = np.abs(self.curvature(lam))
        i = int(np.argmax(kappa))
        h = lam[1] - lam[0]
        lo, hi = lam[i] - h, lam[i] + h
        if not self.domain.periodic:
            lo, hi = max(lo, self.domain.lam_min), min(hi, self.domain.lam_max)
        fit = np.polynomial.Chebyshev.interpolate(
            lambda x: np.abs(self.curvature(x)), 10, domain=(lo, hi))
        roots = fit.deriv().roots()
        roots = roots.real[(np.abs(roots.imag) <= 1e-9 * (hi - lo)) & (roots.real >= lo)
                           & (roots.real <= hi)]
        candidates = np.concatenate([roots, [lo, hi]])
        return float(max(kappa[i], np.max(np.abs(self.curvature(candidates)))))

    @cached_property
    def length(self) -> float:
        """Length of the curve over its domain [m] (Gauss-Legendre on the sample grid)."""
        lam_min, lam_max, _ = self.domain
        edges = np.linspace(lam_min, lam_max, self.sample_count + 1)
        nodes, weights = np.polynomial.legendre.leggauss(6)
        half = 0.5 * (edges[1:] - edges[:-1])
        mid = 0.5 * (edges[1:] + edges[:-1])
        lam = mid[:, None] + half[:, None] * nodes[None, :]
        return float(np.sum(half[:, None] * weights[None, :] * self.speed(lam)))

    # -- projection and distance ---------------------------------------------------

    def components(self, lam, order: int = 4) -> list:
        """[(x_0, y_0), ..., (x_order, y_order)]: the components of sigma^(k)(lam).

        Parameters
        ----------
        lam : float or ndarray
            Curve parameter(s).
        order : int
            Highest derivative k (0..4).

        Returns
        -------
        list of (x_k, y_k)
            sigma^(k)(lam) [m / lam^k] for k = 0..order: Python floats for a float lam
            (no numpy array built: the per-call cost of controllers and projections),
            arrays shaped like lam otherwise.
        """
        return self._components(lam, order, isinstance(lam, float))

    def _components(self, lam, order: int, scalar: bool) -> list:
        """:meth:`components` with the float / array choice made by the caller.

        The projection's Newton steps call it directly. Subclasses override it with
        plain-float math (this default goes through :meth:`derivatives`).
        """
        d = self.derivatives(lam, order)
        if scalar:
            return [tuple(row) for row in d.tolist()]
        return [(d[k, ..., 0], d[k, ..., 1]) for k in range(order + 1)]

    @cached_property
    def _search_curve(self) -> SearchCurve:
        """The curve the projection searches: sigma itself on the sample grid.

        A path defined through another parametrization c(t) of the same curve (e.g.
        :class:`Spline`) may search over t and convert with ``to_lam``.
        """
        grid, samples = self._samples
        return SearchCurve(self._components, self.domain, grid, samples,
                           window=self._search_window, foot_order=self._foot_order)

    #: ``(y1, y2, margin) -> (lam_lo, lam_hi)``: a parameter window of one point's
    #: projection (see :class:`~pathinvariant.paths.projection.SearchCurve`), or None
    _search_window = None

    #: highest derivative of sigma a one-point foot keeps (``Foot.derivatives``)
    _foot_order = 1

    @cached_property
    def _sample_index(self) -> SampleIndex:
        return SampleIndex(self._search_curve.samples)

    #: samples on each side of the nearest one in the window a warm-started one-point
    #: projection scans (see :meth:`foot`)
    warm_start_reach: int = 64

    def foot(self, y, near: Foot | None = None) -> Foot:
        """The globally nearest point of the curve to y: (lam, point, distance, tangent).

        Parameters
        ----------
        y : array_like, shape (2,) or (..., 2)
            Positions [m].
        near : Foot, optional
            One point only: the foot of a nearby earlier point (the previous step's),
            to warm-start from. The result carries the :class:`Clearance` that the next
            call may start from; pass it back each step. The first call of a chain
            (``near`` without a clearance) scans every sample.

        Returns
        -------
        Foot
            ``lam`` (...) the projection, ``point`` (..., 2) sigma(lam) [m],
            ``distance`` (...) |y - sigma(lam)| [m], ``tangent`` (..., 2) the unit
            tangent there, ``parameter`` the same point in the searched curve's
            parameter; floats and (2,) arrays for one point.

        Notes
        -----
        :func:`~pathinvariant.paths.projection.find_feet`: the exact nearest of
        ``sample_count`` samples of sigma (pruned by bounding circles of sample
        blocks) seeds safeguarded Newton steps on d/dlam |sigma(lam) - y|^2 / 2 = 0
        within one sample spacing; the result is never worse than the best sample.
        Global up to near-ties within (h |sigma'|)^2 / (8 d) (h the sample spacing,
        d the distance), where the nearest point is ambiguous anyway. Periodic domains
        wrap into [lam_min, lam_max); open domains clamp (an end point can be nearest).

        A warm start (:func:`~pathinvariant.paths.projection.find_foot`) scans only
        the ``2 warm_start_reach + 1`` samples around the nearest sample of the last
        full scan, where that scan's bound proves the nearest sample lies among them,
        and scans all samples where it cannot (then recording a new bound): the same
        nearest sample, hence the same foot, as without a warm start, also on curves
        that come back near themselves. Cost: benchmarks/paths.py.
        """
        if type(y) is np.ndarray and y.shape == (2,):
            y1, y2 = y.tolist()
        else:
            pts = as_points(y)
            if pts.shape != (2,):
                if near is not None:
                    raise ValueError(f"near = {near!r}: a warm start is for one point; "
                                     f"got y of shape {pts.shape}")
                return self._feet(pts)
            y1, y2 = pts.tolist()
        curve = self._search_curve
        t, derivatives, clearance = self._find_foot(y1, y2, near)
        (px, pz), (tx, tz) = derivatives[0], derivatives[1]
        lam = t if curve.to_lam is None else self.domain.wrap(curve.to_lam(t, derivatives))
        norm = math.hypot(tx, tz)
        return Foot(lam, np.array((px, pz)),
                    _foot_distance(y1 - px, y2 - pz, tx / norm, tz / norm,
                                   self._interior(curve, t), True),
                    np.array((tx / norm, tz / norm)), t, clearance, derivatives)

    def _find_foot(self, y1: float, y2: float, near: Foot | None,
                   order: int | None = None) -> tuple:
        """:func:`~pathinvariant.paths.projection.find_foot` of one point (floats), warm
        from ``near`` as in :meth:`foot`: (t, c^(0..order)(t), clearance)."""
        return find_foot(self._search_curve, self._sample_index, y1, y2,
                         None if near is None else near.clearance,
                         None if near is None else self.warm_start_reach, order)

    def _feet(self, pts: np.ndarray) -> Foot:
        """:meth:`foot` of many points pts (..., 2)."""
        curve = self._search_curve
        t, (px, pz), (tx, tz) = find_feet(curve, self._sample_index, pts.reshape(-1, 2))
        shape = pts.shape[:-1]
        t = np.reshape(t, shape)
        lam = t if curve.to_lam is None else self.domain.wrap(curve.to_lam(t))
        px, pz, tx, tz = (np.reshape(v, shape) for v in (px, pz, tx, tz))
        norm = np.hypot(tx, tz)
        return Foot(lam, np.stack([px, pz], axis=-1),
                    _foot_distance(pts[..., 0] - px, pts[..., 1] - pz, tx / norm, tz / norm,
                                   self._interior(curve, t), False),
                    np.stack([tx / norm, tz / norm], axis=-1), t)

    @staticmethod
    def _interior(curve, t):
        """True where the foot t is not an end of an open search domain (floats or arrays)."""
        domain = curve.domain
        if domain.periodic:
            return True
        return (t > domain.lam_min) & (t < domain.lam_max)

    def project(self, y):
        """lam of the globally nearest point of the curve to y, shape (...) (see :meth:`foot`)."""
        return self.foot(y).lam

    def nearest_point(self, y) -> np.ndarray:
        """sigma(project(y)): the nearest point of the curve, shape (..., 2) [m]."""
        return self.foot(y).point

    def distance(self, y):
        """Euclidean distance from y to the curve [m], shape (...), >= 0."""
        return self.foot(y).distance

    # -- the paper's assumptions ----------------------------------------------------

    def check_feasible(self, car: Car) -> None:
        """Paper Assumption 2: K_max < tan(x4_max) / ell.

        Raises
        ------
        PathError
            Naming K_max and the car's limit tan(max_steer)/wheelbase.
        """
        k_max = self.max_curvature
        limit = car.max_path_curvature
        if not k_max < limit:
            raise PathError(
                f"path max curvature K_max = {k_max:.6g} 1/m is not below the car's limit "
                f"tan(max_steer)/wheelbase = {limit:.6g} 1/m (paper Assumption 2)"
            )

    def max_tube(self, car: Car) -> float:
        """Supremum of admissible tube widths [m]: min(min turning radius, 1 / K_max).

        A tube width n_c is admissible when it is strictly below this number.
        """
        k_max = self.max_curvature
        return min(car.min_turning_radius, math.inf if k_max == 0 else 1.0 / k_max)

    def check_tube(self, tube, car: Car) -> None:
        """Check a tube width n_c (the paper's delta_y) [m].

        Raises
        ------
        PathError
            If tube is not a positive number below both the car's minimum turning
            radius and 1 / K_max; the message names the numbers.
        """
        tube = finite_float("tube", tube)
        if tube <= 0:
            raise PathError(f"tube = {tube!r}: expected a width > 0 [m]")
        radius = car.min_turning_radius
        if not tube < radius:
            raise PathError(
                f"tube = {tube:.6g} m is not below the car's minimum turning radius "
                f"wheelbase/tan(max_steer) = {radius:.6g} m"
            )
        k_max = self.max_curvature
        if k_max > 0 and not tube < 1.0 / k_max:
            raise PathError(
                f"tube = {tube:.6g} m is not below 1/K_max = {1.0 / k_max:.6g} m "
                f"(K_max = {k_max:.6g} 1/m)"
            )


class ClosedFormPath(Path):
    """A path whose jets of s and pi are closed-form formulas in y.

    Subclasses implement :meth:`jet_components` once, with arithmetic that runs on
    floats (one point) and on arrays (many points); :meth:`jets`, :meth:`s_jet` and
    :meth:`pi_jet` build their arrays from it, so the one-point float path and the
    array path are the same formula.
    """

    @abstractmethod
    def jet_components(self, y1, y2, foot=None) -> tuple[tuple, tuple]:
        """See :meth:`Path.jet_components`; floats when y1 and y2 are floats (``foot``
        is not needed: pi is closed form)."""

    def jets(self, y) -> tuple[Jet, Jet]:
        y1, y2, _ = split_points(y)
        s_components, pi_components = self.jet_components(y1, y2)
        return jet_from_components(s_components), jet_from_components(pi_components)

    def s_jet(self, y) -> Jet:
        return self.jets(y)[0]

    def pi_jet(self, y) -> Jet:
        return self.jets(y)[1]
