"""A path travelled the other way: sigma_rev(lam) = sigma(-lam), pi_rev = -pi, s_rev = s."""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.base import Domain, Foot, Jet, Path

__all__ = ["ReversedPath"]


def _negated(jet: Jet) -> Jet:
    return Jet(-jet.value, -jet.gradient, -jet.hessian, -jet.third)


def _flipped(foot: Foot | None) -> Foot | None:
    """A foot of the forward path as one of the reversed path, and back (an involution):
    lam and the tangent change sign; the searched parameter and the clearance (of the
    forward path's search) stay."""
    if foot is None:
        return None
    return foot._replace(lam=-foot.lam, tangent=-foot.tangent)


class ReversedPath(Path):
    """The point set of ``path`` travelled in the direction of decreasing lam.

    Parameters
    ----------
    path : Path
        The forward path; ``ReversedPath(path).reversed()`` is ``path`` itself.

    Notes
    -----
    With lam_rev = -lam: sigma_rev^(k)(lam) = (-1)^k sigma^(k)(-lam), the domain is
    [-lam_max, -lam_min], pi_rev(y) = -pi(y) (so pi_rev(sigma_rev(lam)) = lam), the
    implicit function is unchanged (same zero set, same sign), and the signed
    curvature changes sign.
    """

    def __init__(self, path: Path):
        if not isinstance(path, Path):
            raise TypeError(f"path = {path!r}: expected a Path")
        self.path = path
        lo, hi, periodic = path.domain
        self.domain = Domain(-hi, -lo, periodic)

    def __repr__(self) -> str:
        return f"{self.path!r}.reversed()"

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        out = self.path.derivatives(-np.asarray(lam, dtype=float), order)
        out[1::2] *= -1.0
        return out

    def s_jet(self, y) -> Jet:
        return self.path.s_jet(y)

    def pi_jet(self, y) -> Jet:
        return _negated(self.path.pi_jet(y))

    def jets(self, y) -> tuple[Jet, Jet]:
        s_jet, pi_jet = self.path.jets(y)
        return s_jet, _negated(pi_jet)

    def jet_components(self, y1, y2, foot: Foot | None = None) -> tuple[tuple, tuple]:
        s_components, (p, g1, g2, h11, h12, h22, t111, t112, t122, t222) = (
            self.path.jet_components(y1, y2, _flipped(foot)))
        return s_components, (-p, -g1, -g2, -h11, -h12, -h22, -t111, -t112, -t122, -t222)

    def s_components(self, y1: float, y2: float, near: Foot | None = None) -> tuple:
        """s_rev = s: the forward path's, warm from ``near`` flipped back."""
        return self.path.s_components(y1, y2, _flipped(near))

    def _components(self, lam, order: int, scalar: bool) -> list:
        """sigma_rev^(k)(lam) = (-1)^k sigma^(k)(-lam), floats or arrays."""
        out = self.path._components(-lam, order, scalar)
        return [(x, y) if k % 2 == 0 else (-x, -y) for k, (x, y) in enumerate(out)]

    def foot(self, y, near: Foot | None = None) -> Foot:
        return _flipped(self.path.foot(y, _flipped(near)))

    def inverse_speed(self, lam) -> tuple:
        """q_rev(lam) = q(-lam): q' changes sign, q'' does not."""
        q, q1, q2 = self.path.inverse_speed(-lam if isinstance(lam, float)
                                            else -np.asarray(lam, dtype=float))
        return q, -q1, q2

    def project(self, y):
        return -self.path.project(y)

    def distance(self, y):
        return self.path.distance(y)

    def curvature(self, lam):
        return -self.path.curvature(-np.asarray(lam, dtype=float))

    @property
    def max_curvature(self) -> float:
        return self.path.max_curvature

    @property
    def length(self) -> float:
        return self.path.length

    def reversed(self) -> Path:
        return self.path
