"""General curves: pi(y) is the projection lam*(y), its jets by implicit differentiation.

DESIGN.md appendix: pi(y) = argmin_lam |y - sigma(lam)| is defined by
G(lam, y) = (sigma(lam) - y) . sigma'(lam) = 0, so grad pi = sigma' / A with
A = |sigma'|^2 + (sigma - y) . sigma'', and so on to third order (which needs sigma up
to its fourth derivative). The default implicit function is the signed distance
s(y) = (y - sigma(pi(y))) . n(pi(y)), n the unit normal to the left of travel.
"""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.base import Jet, Path, as_points

__all__ = ["ProjectedPath", "inverse_speed_derivatives"]


def inverse_speed_derivatives(s1, s2, s3, s4):
    """m = |c'|^-1 and its first three derivatives along the parameter of a curve c.

    Parameters
    ----------
    s1, s2, s3, s4 : ndarray, shape (..., 2)
        c', c'', c''', c''''.

    Notes
    -----
    With u = c' . c': m = u^(-1/2), m' = -u'/(2 u^(3/2)),
    m'' = 3 u'^2 / (4 u^(5/2)) - u'' / (2 u^(3/2)), and
    m''' = -15 u'^3 / (8 u^(7/2)) + 9 u' u'' / (4 u^(5/2)) - u''' / (2 u^(3/2)).
    """
    u = _dot(s1, s1)
    u1 = 2.0 * _dot(s1, s2)
    u2 = 2.0 * (_dot(s2, s2) + _dot(s1, s3))
    u3 = 2.0 * (3.0 * _dot(s2, s3) + _dot(s1, s4))
    m0 = u**-0.5
    m1 = -0.5 * u**-1.5 * u1
    m2 = 0.75 * u**-2.5 * u1**2 - 0.5 * u**-1.5 * u2
    m3 = -1.875 * u**-3.5 * u1**3 + 2.25 * u**-2.5 * u1 * u2 - 0.5 * u**-1.5 * u3
    return m0, m1, m2, m3


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _outer(a, b):
    return a[..., :, None] * b[..., None, :]


def _sym3(a, m):
    """a_i m_jk + a_j m_ik + a_k m_ij for a (..., 2) and symmetric m (..., 2, 2)."""
    return (
        a[..., :, None, None] * m[..., None, :, :]
        + a[..., None, :, None] * m[..., :, None, :]
        + a[..., None, None, :] * m[..., :, :, None]
    )


def _outer3(a, b, c):
    return a[..., :, None, None] * b[..., None, :, None] * c[..., None, None, :]


def _rotate_left(v):
    """J v: v turned by +90 degrees."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _scalar_or_array(jet: Jet, scalar: bool) -> Jet:
    return jet._replace(value=float(jet.value)) if scalar else jet


class ProjectedPath(Path):
    """A path whose tangential coordinate pi is the (global) projection onto it.

    Subclasses implement :meth:`derivatives` (up to order 4) and :meth:`reversed`;
    they may override :meth:`s_jet` and :meth:`_s_jet_at` with a closed-form implicit
    function. The jets assume the foot point is interior: at the free ends of an open
    curve (where the nearest point is an end point) they are those of the interior
    formulas evaluated at the end.
    """

    def jets(self, y) -> tuple[Jet, Jet]:
        pts, lam, d, scalar = self._foot(y)
        p, p2, p3 = self._pi_derivatives(pts, d)
        return (
            _scalar_or_array(self._s_jet_at(pts, lam, d, (p, p2, p3)), scalar),
            _scalar_or_array(Jet(lam, p, p2, p3), scalar),
        )

    def pi_jet(self, y) -> Jet:
        return self.jets(y)[1]

    def s_jet(self, y) -> Jet:
        return self.jets(y)[0]

    def _foot(self, y):
        pts = as_points(y)
        lam = np.asarray(self.project(pts), dtype=float)
        return pts, lam, self.derivatives(lam, 4), pts.shape == (2,)

    @staticmethod
    def _pi_derivatives(pts, d):
        """Gradient, Hessian, third derivatives of pi by implicit differentiation."""
        s1, s2, s3, s4 = d[1], d[2], d[3], d[4]
        w = d[0] - pts
        # derivatives of G(lam, y) = (sigma - y) . sigma' in lam
        a = _dot(s1, s1) + _dot(w, s2)
        b = 3.0 * _dot(s1, s2) + _dot(w, s3)
        c = 3.0 * _dot(s2, s2) + 4.0 * _dot(s1, s3) + _dot(w, s4)
        inv_a = 1.0 / a
        p = s1 * inv_a[..., None]
        pp = _outer(p, p)
        p2 = (_outer(s2, p) + _outer(p, s2) - b[..., None, None] * pp) * inv_a[..., None, None]
        p3 = (
            _sym3(s3, pp)
            + _sym3(s2, p2)
            - c[..., None, None, None] * _outer3(p, p, p)
            - b[..., None, None, None] * _sym3(p, p2)
        ) * inv_a[..., None, None, None]
        return p, p2, p3

    def _s_jet_at(self, pts, lam, d, pi_derivatives) -> Jet:
        """Signed distance s(y) = (y - sigma(lam)) . n(lam) at lam = pi(y) [m].

        With N(lam) = m J sigma', m = |sigma'|^-1, h(lam, y) = (y - sigma) . N and
        F(y) = h(pi(y), y), the chain rule gives F_i = h_l p_i + N_i,
        F_ij = h_ll p_i p_j + h_l p_ij + N'_i p_j + N'_j p_i, and
        F_ijk = h_lll p_i p_j p_k + h_ll sym(p_i p_jk) + h_l p_ijk
        + sym(N''_i p_j p_k) + sym(N'_i p_jk).
        """
        p, p2, p3 = pi_derivatives
        s1, s2, s3, s4 = d[1], d[2], d[3], d[4]
        w = d[0] - pts
        m0, m1, m2, m3 = inverse_speed_derivatives(s1, s2, s3, s4)
        j1, j2, j3, j4 = (_rotate_left(v) for v in (s1, s2, s3, s4))
        n0 = m0[..., None] * j1
        n1 = m1[..., None] * j1 + m0[..., None] * j2
        n2 = m2[..., None] * j1 + 2.0 * m1[..., None] * j2 + m0[..., None] * j3
        n3 = (m3[..., None] * j1 + 3.0 * m2[..., None] * j2 + 3.0 * m1[..., None] * j3
              + m0[..., None] * j4)
        value = -_dot(w, n0)
        h1 = -_dot(s1, n0) - _dot(w, n1)
        h2 = -_dot(s2, n0) - 2.0 * _dot(s1, n1) - _dot(w, n2)
        h3 = -_dot(s3, n0) - 3.0 * _dot(s2, n1) - 3.0 * _dot(s1, n2) - _dot(w, n3)
        grad = h1[..., None] * p + n0
        hess = (h2[..., None, None] * _outer(p, p) + h1[..., None, None] * p2
                + _outer(n1, p) + _outer(p, n1))
        third = (
            h3[..., None, None, None] * _outer3(p, p, p)
            + h2[..., None, None, None] * _sym3(p, p2)
            + h1[..., None, None, None] * p3
            + _sym3(n2, _outer(p, p))
            + _sym3(n1, p2)
        )
        return Jet(value, grad, hess, third)
