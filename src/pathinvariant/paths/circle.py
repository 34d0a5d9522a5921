"""A circle travelled counterclockwise: lam is the angle about the centre."""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.paths.base import (
    Domain,
    Foot,
    Jet,
    Path,
    PathError,
    finite_float,
    finite_point,
    split_points,
    symmetric_jet,
)

__all__ = ["Circle"]

_HESSIAN_S = np.array([[2.0, 0.0], [0.0, 2.0]])
_HESSIAN_S.flags.writeable = False
_ZERO_222 = np.zeros((2, 2, 2))
_ZERO_222.flags.writeable = False


class Circle(Path):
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

    def _offsets(self, y):
        y1, y2, scalar = split_points(y)
        return y1 - self.center[0], y2 - self.center[1], scalar

    def s_jet(self, y) -> Jet:
        return self._s_jet(*self._offsets(y))

    def pi_jet(self, y) -> Jet:
        return self._pi_jet(*self._offsets(y))

    def jets(self, y) -> tuple[Jet, Jet]:
        d1, d2, scalar = self._offsets(y)
        return self._s_jet(d1, d2, scalar), self._pi_jet(d1, d2, scalar)

    def _s_jet(self, d1, d2, scalar) -> Jet:
        """Jet of s = |y - c|^2 - r^2 at the offset d = y - c."""
        value = d1 * d1 + d2 * d2 - self.radius**2
        if scalar:
            return Jet(value, np.array((2.0 * d1, 2.0 * d2)), _HESSIAN_S, _ZERO_222)
        shape = np.shape(value)
        return Jet(
            value,
            np.stack([2.0 * d1, 2.0 * d2], axis=-1),
            np.broadcast_to(_HESSIAN_S, shape + (2, 2)),
            np.broadcast_to(_ZERO_222, shape + (2, 2, 2)),
        )

    def _pi_jet(self, d1, d2, scalar) -> Jet:
        """Jet of pi = atan2(d2, d1) = Im log(d1 + i d2) at the offset d = y - c."""
        value = math.atan2(d2, d1) if scalar else np.arctan2(d2, d1)
        z = d1 + 1j * d2
        if scalar and z == 0:  # the centre: pi has no derivatives there (NaN, not an error)
            z = complex(math.nan, math.nan)
        w1 = 1.0 / z  # f'(z) = 1/z
        w2 = -w1 * w1  # f''
        w3 = -2.0 * w2 * w1  # f''' = 2/z^3
        return symmetric_jet(
            value,
            (w1.imag, w1.real),
            (w2.imag, w2.real, -w2.imag),
            (w3.imag, w3.real, -w3.imag, -w3.real),
        )

    def foot(self, y) -> Foot:
        """Closed form: lam = atan2(d2, d1), d = y - c; the tangent is (-sin lam, cos lam)."""
        d1, d2, scalar = self._offsets(y)
        lam = self.project(y)
        if scalar:
            c, s = math.cos(lam), math.sin(lam)
            return Foot(lam, np.array((self.center[0] + self.radius * c,
                                       self.center[1] + self.radius * s)),
                        abs(math.hypot(d1, d2) - self.radius), np.array((-s, c)))
        c, s = np.cos(lam), np.sin(lam)
        point = np.stack([self.center[0] + self.radius * c, self.center[1] + self.radius * s],
                         axis=-1)
        return Foot(lam, point, np.abs(np.hypot(d1, d2) - self.radius),
                    np.stack([-s, c], axis=-1))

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

    @property
    def length(self) -> float:
        return 2.0 * math.pi * self.radius

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)

