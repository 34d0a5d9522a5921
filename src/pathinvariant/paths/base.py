"""The path interface: a curve with a parametric form sigma(lam), an implicit form s(y),
a tangential coordinate pi(y), and derivative jets of s and pi in the position y.

Paper section "Class of Curves" (eq. general_path, Assumption implicit) and DESIGN.md
section 2 ("Virtual outputs").
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    pass

__all__ = ["Domain", "Jet", "Path", "PathError"]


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


class Jet(NamedTuple):
    """Value and derivatives of a scalar function phi(y) of the position y in R^2.

    For an input of shape (..., 2): ``value`` (...), ``gradient`` (..., 2),
    ``hessian`` (..., 2, 2), ``third`` (..., 2, 2, 2), all symmetric in their
    derivative indices.
    """

    value: np.ndarray
    gradient: np.ndarray
    hessian: np.ndarray
    third: np.ndarray


class Path(ABC):
    """A smooth planar curve without self-intersections (paper Assumption "implicit").

    Subclasses implement :meth:`derivatives`, :meth:`s_jet`, :meth:`pi_jet`,
    :meth:`project` and :meth:`reversed`, and set ``domain``. Everything else
    (point, curvature, length, distance, feasibility checks) is derived here.

    Conventions
    -----------
    - ``lam`` is the curve parameter lambda; direction of travel is increasing lam.
    - ``pi(sigma(lam)) == lam`` on the path (the tangential output of the paper).
    - ``s(sigma(lam)) == 0`` and grad s != 0 on the path.
    - Every method takes a scalar or an array: ``lam`` of shape (...), ``y`` of
      shape (..., 2); outputs carry the same leading shape.
    """

    domain: Domain

    # -- to implement ------------------------------------------------------------

    @abstractmethod
    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        """sigma and its derivatives: array of shape (order + 1, ..., 2)."""

    @abstractmethod
    def s_jet(self, y) -> Jet:
        """Jet of the implicit function s(y) (zero on the path)."""

    @abstractmethod
    def pi_jet(self, y) -> Jet:
        """Jet of the tangential coordinate pi(y) (equal to lam on the path)."""

    @abstractmethod
    def project(self, y) -> np.ndarray:
        """lam of the globally nearest point of the curve to y, shape (...)."""

    @abstractmethod
    def reversed(self) -> Path:
        """The same curve travelled the other way."""

    # -- derived -----------------------------------------------------------------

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
