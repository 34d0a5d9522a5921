"""A circle travelled counterclockwise: lam is the angle about the centre."""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.paths.base import (
    ClosedFormPath,
    Domain,
    Foot,
    Path,
    PathError,
    finite_float,
    finite_point,
    split_points,
)

__all__ = ["Circle"]


class Circle(ClosedFormPath):
    """Circle of radius r about centre c, travelled counterclockwise.

    Parameters
    ----------
    radius : float
        r [m], > 0.
    center : (float, float)
        c [m].

    Notes
    -----
    sigma(lam) = c + r (cos lam, sin lam) on the periodic domain [-pi, pi]
    (pi and project return atan2 values in (-pi, pi]);
    s(y) = |y - c|^2 - r^2 [m^2] (paper section "Class of Curves");
    pi(y) = atan2(y2 - c2, y1 - c1) [rad], undefined at the centre.
    The jets of pi are those of Im log(z), z = (y1 - c1) + i (y2 - c2):
    d^a/dy1^a d^b/dy2^b pi = Im(i^b f^(a+b)(z)) with f' = 1/z, f'' = -1/z^2,
    f''' = 2/z^3.

    Examples
    --------
    >>> c = Circle(1.5)
    >>> round(c.max_curvature, 6), round(c.length, 6)
    (0.666667, 9.424778)
    """

    def __init__(self, radius, center=(0.0, 0.0)):
        self.radius = finite_float("radius", radius)
        if self.radius <= 0:
            raise PathError(f"radius = {radius!r}: expected a length > 0 [m]")
        self.center = finite_point("center", center)
        self.domain = Domain(-math.pi, math.pi, periodic=True)

    def __repr__(self) -> str:
        return f"Circle(radius={self.radius!r}, center={self.center!r})"

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        c, s = self.radius * np.cos(lam), self.radius * np.sin(lam)
        # d/dlam (c, s) = (-s, c): the k-th derivative cycles with period 4
        cycle = [(c, s), (-s, c), (-c, -s), (s, -c)]
        out = np.empty((order + 1,) + lam.shape + (2,))
        for k in range(order + 1):
            out[k, ..., 0], out[k, ..., 1] = cycle[k % 4]
        out[0, ..., 0] += self.center[0]
        out[0, ..., 1] += self.center[1]
        return out

    def _components(self, lam, order: int, scalar: bool) -> list:
        """sigma^(k) = r (cos, sin)^(k)(lam) (+ c for k = 0), floats or arrays."""
        cos, sin = (math.cos, math.sin) if scalar else (np.cos, np.sin)
        c, s = self.radius * cos(lam), self.radius * sin(lam)
        cycle = ((c, s), (-s, c), (-c, -s), (s, -c))  # d/dlam (cos, sin) = (-sin, cos)
        out = [cycle[k % 4] for k in range(order + 1)]
        out[0] = (c + self.center[0], s + self.center[1])
        return out

    def _offsets(self, y):
        y1, y2, scalar = split_points(y)
        return y1 - self.center[0], y2 - self.center[1], scalar

    def jet_components(self, y1, y2, foot=None) -> tuple[tuple, tuple]:
        """Jets of s = |d|^2 - r^2 and pi = atan2(d2, d1) at the offset d = y - c.

        ``foot`` is ignored: pi is closed form, no projection to share.

        Notes
        -----
        With 1/z = a - i b, z = d1 + i d2 (a = d1 / |d|^2, b = d2 / |d|^2), the
        derivatives Im(i^q f^(p+q)(z)) of pi = Im log z (class Notes) are:
        gradient (-b, a); Hessian (2 a b, b^2 - a^2, -2 a b);
        third (2 (b^3 - 3 a^2 b), 2 (a^3 - 3 a b^2), -t111, -t112).
        At the centre pi has no derivatives: NaN, not an error.
        """
        cx, cy = self.center
        d1, d2 = y1 - cx, y2 - cy
        r2 = d1 * d1 + d2 * d2
        if isinstance(r2, float):
            value = math.atan2(d2, d1)
            inv = 1.0 / r2 if r2 > 0.0 else math.nan
        else:
            value = np.arctan2(d2, d1)
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = np.where(r2 > 0.0, 1.0 / r2, np.nan)
        a, b = d1 * inv, d2 * inv
        aa, bb, ab2 = a * a, b * b, 2.0 * a * b
        t111 = 2.0 * b * (bb - 3.0 * aa)
        t112 = 2.0 * a * (aa - 3.0 * bb)
        return (self.s_components(y1, y2),
                (value, -b, a, ab2, bb - aa, -ab2, t111, t112, -t111, -t112))

    def s_components(self, y1, y2, near=None) -> tuple:
        """The jet of s alone (the first tuple of :meth:`jet_components`), without pi's
        (``near`` is not needed: closed form)."""
        cx, cy = self.center
        d1, d2 = y1 - cx, y2 - cy
        return (d1 * d1 + d2 * d2 - self.radius * self.radius, 2.0 * d1, 2.0 * d2, 2.0, 0.0,
                2.0, 0.0, 0.0, 0.0, 0.0)

    def foot(self, y, near: Foot | None = None) -> Foot:
        """Closed form: lam = atan2(d2, d1), d = y - c; the tangent is (-sin lam, cos lam).

        ``near`` (a warm start) is accepted and not needed.
        """
        d1, d2, scalar = self._offsets(y)
        lam = math.atan2(d2, d1) if scalar else np.arctan2(d2, d1)
        if scalar:
            c, s = math.cos(lam), math.sin(lam)
            return Foot(lam, np.array((self.center[0] + self.radius * c,
                                       self.center[1] + self.radius * s)),
                        abs(math.hypot(d1, d2) - self.radius), np.array((-s, c)), lam)
        c, s = np.cos(lam), np.sin(lam)
        point = np.stack([self.center[0] + self.radius * c, self.center[1] + self.radius * s],
                         axis=-1)
        return Foot(lam, point, np.abs(np.hypot(d1, d2) - self.radius),
                    np.stack([-s, c], axis=-1), lam)

    def project(self, y):
        d1, d2, scalar = self._offsets(y)
        return math.atan2(d2, d1) if scalar else np.arctan2(d2, d1)

    def distance(self, y):
        d1, d2, scalar = self._offsets(y)
        return abs(math.hypot(d1, d2) - self.radius) if scalar else np.abs(
            np.hypot(d1, d2) - self.radius
        )

    def curvature(self, lam):
        lam = np.asarray(lam, dtype=float)
        out = np.full(lam.shape, 1.0 / self.radius)
        return float(out) if out.ndim == 0 else out

    @property
    def max_curvature(self) -> float:
        return 1.0 / self.radius

    def inverse_speed(self, lam) -> tuple:
        """(1 / r, 0, 0): |sigma'| = r everywhere."""
        if isinstance(lam, float):
            return 1.0 / self.radius, 0.0, 0.0
        shape = np.shape(lam)
        return np.full(shape, 1.0 / self.radius), np.zeros(shape), np.zeros(shape)

    @property
    def length(self) -> float:
        return 2.0 * math.pi * self.radius

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)

