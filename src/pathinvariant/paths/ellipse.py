"""An ellipse travelled counterclockwise; pi is the projection (implicit differentiation)."""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.paths.base import (
    Domain,
    Path,
    PathError,
    finite_float,
    finite_point,
)
from pathinvariant.paths.projected import ProjectedPath

__all__ = ["Ellipse"]


class Ellipse(ProjectedPath):
    """Ellipse with semi-axes a, b about ``center``, rotated by ``rotation``.

    Parameters
    ----------
    a, b : float
        Semi-axes along the rotated first and second axes [m], > 0.
    center : (float, float)
        [m].
    rotation : float
        Angle of the first axis from y1 [rad].

    Notes
    -----
    sigma(lam) = c + R (a cos lam, b sin lam), lam in [-pi, pi] (periodic; not arc
    length). pi(y) is the projection lam*(y) (docs/mathematics.md, appendix). The implicit
    function is closed form: with u = R^T (y - c),
    s(y) = (b/a) u1^2 + (a/b) u2^2 - a b [m^2], which is the circle's
    |y - c|^2 - r^2 when a = b = r.

    Examples
    --------
    >>> e = Ellipse(2.0, 1.0)
    >>> round(e.max_curvature, 9)   # a / b^2
    2.0
    """

    def __init__(self, a, b, center=(0.0, 0.0), rotation=0.0):
        self.a = finite_float("a", a)
        self.b = finite_float("b", b)
        for name, value in (("a", self.a), ("b", self.b)):
            if value <= 0:
                raise PathError(f"{name} = {value!r}: expected a semi-axis > 0 [m]")
        self.center = finite_point("center", center)
        self.rotation = finite_float("rotation", rotation)
        self.domain = Domain(-math.pi, math.pi, periodic=True)
        cr, sr = math.cos(self.rotation), math.sin(self.rotation)
        self._rot = np.array([[cr, -sr], [sr, cr]])
        hess_u = np.diag([2.0 * self.b / self.a, 2.0 * self.a / self.b])
        self._hessian = self._rot @ hess_u @ self._rot.T
        self._hessian.flags.writeable = False
        # the same numbers as floats, for the one-point formulas
        self._rot_rows = tuple(tuple(row) for row in self._rot.tolist())
        self._hessian_rows = tuple(tuple(row) for row in self._hessian.tolist())

    def __repr__(self) -> str:
        return (f"Ellipse(a={self.a!r}, b={self.b!r}, center={self.center!r}, "
                f"rotation={self.rotation!r})")

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        out = np.empty((order + 1,) + lam.shape + (2,))
        for k, (x, y) in enumerate(self._components(lam, order, False)):
            out[k, ..., 0], out[k, ..., 1] = x, y
        return out

    def _components(self, lam, order: int, scalar: bool) -> list:
        """sigma^(k) = R (a cos^(k) lam, b sin^(k) lam) (+ c for k = 0), floats or arrays."""
        cos, sin = (math.cos, math.sin) if scalar else (np.cos, np.sin)
        c, s = cos(lam), sin(lam)
        cycle = ((c, s), (-s, c), (-c, -s), (s, -c))  # d/dlam (cos, sin) = (-sin, cos)
        (r11, r12), (r21, r22) = self._rot_rows
        out = []
        for k in range(order + 1):
            u1, u2 = self.a * cycle[k % 4][0], self.b * cycle[k % 4][1]
            out.append((r11 * u1 + r12 * u2, r21 * u1 + r22 * u2))
        cx, cy = self.center
        out[0] = (out[0][0] + cx, out[0][1] + cy)
        return out

    def _implicit_components(self, y1, y2) -> tuple:
        """s = (b/a) u1^2 + (a/b) u2^2 - a b with u = R^T (y - c): a quadratic, so the
        Hessian is constant and the third derivatives vanish (floats or arrays)."""
        (r11, r12), (r21, r22) = self._rot_rows
        d1, d2 = y1 - self.center[0], y2 - self.center[1]
        u1, u2 = r11 * d1 + r21 * d2, r12 * d1 + r22 * d2
        ka, kb = self.b / self.a, self.a / self.b
        g1, g2 = 2.0 * ka * u1, 2.0 * kb * u2  # gradient in u; grad s = R (g1, g2)
        (h11, h12), (_, h22) = self._hessian_rows
        return (ka * u1 * u1 + kb * u2 * u2 - self.a * self.b, r11 * g1 + r12 * g2,
                r21 * g1 + r22 * g2, h11, h12, h22, 0.0, 0.0, 0.0, 0.0)

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)
