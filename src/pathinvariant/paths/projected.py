"""General curves: pi(y) is the projection lam*(y), its jets by implicit differentiation.

docs/mathematics.md, appendix: pi(y) = argmin_lam |y - sigma(lam)| is defined by
G(lam, y) = (sigma(lam) - y) . sigma'(lam) = 0, so grad pi = sigma' / A with
A = |sigma'|^2 + (sigma - y) . sigma'', and so on to third order (which needs sigma up
to its fourth derivative). The default implicit function is the signed distance
s(y) = (y - sigma(pi(y))) . n(pi(y)), n the unit normal to the left of travel.

The formulas are written once on the components of vectors and tensors, in plain
arithmetic that runs on floats (one point: the controllers' hot path, no numpy array
built) and on arrays (many points) alike.
"""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.base import Foot, Jet, Path, jet_from_components, split_points

__all__ = ["ProjectedPath", "inverse_speed_derivatives"]


def inverse_speed_derivatives(s1, s2, s3, s4):
    """m = |c'|^-1 and its first three derivatives along the parameter of a curve c.

    Parameters
    ----------
    s1, s2, s3, s4 : (x, y) pairs of floats or arrays
        The components of c', c'', c''', c''''.

    Notes
    -----
    With u = c' . c': m = u^(-1/2), m' = -u'/(2 u^(3/2)),
    m'' = 3 u'^2 / (4 u^(5/2)) - u'' / (2 u^(3/2)), and
    m''' = -15 u'^3 / (8 u^(7/2)) + 9 u' u'' / (4 u^(5/2)) - u''' / (2 u^(3/2)).
    """
    (a1, b1), (a2, b2), (a3, b3), (a4, b4) = s1, s2, s3, s4
    u = a1 * a1 + b1 * b1
    u1 = 2.0 * (a1 * a2 + b1 * b2)
    u2 = 2.0 * (a2 * a2 + b2 * b2 + a1 * a3 + b1 * b3)
    u3 = 2.0 * (3.0 * (a2 * a3 + b2 * b3) + a1 * a4 + b1 * b4)
    m0 = u**-0.5
    m15 = m0 / u  # u^(-3/2)
    m25 = m15 / u  # u^(-5/2)
    m1 = -0.5 * m15 * u1
    m2 = 0.75 * m25 * u1 * u1 - 0.5 * m15 * u2
    m3 = -1.875 * m25 / u * u1 * u1 * u1 + 2.25 * m25 * u1 * u2 - 0.5 * m15 * u3
    return m0, m1, m2, m3


def _sym3(v1, v2, m11, m12, m22):
    """Unique entries (111, 112, 122, 222) of v_i M_jk + v_j M_ik + v_k M_ij, M symmetric."""
    return (3.0 * v1 * m11, 2.0 * v1 * m12 + v2 * m11, v1 * m22 + 2.0 * v2 * m12,
            3.0 * v2 * m22)


def pi_components(y1, y2, lam, d) -> tuple:
    """Jet components of pi at y, by implicit differentiation of G(pi(y), y) = 0.

    Parameters
    ----------
    y1, y2 : float or ndarray
        The point [m].
    lam : float or ndarray
        pi(y), the parameter of its foot.
    d : sequence of 5 (x, y) pairs
        sigma^(k)(lam) for k = 0..4.

    Returns
    -------
    tuple
        ``(pi, g1, g2, h11, h12, h22, t111, t112, t122, t222)``.

    Notes
    -----
    With w = sigma - y and the lam-derivatives of G: A = |sigma'|^2 + w . sigma'',
    B = 3 sigma' . sigma'' + w . sigma''', C = 3 |sigma''|^2 + 4 sigma' . sigma''' +
    w . sigma'''': p = grad pi = sigma' / A,
    p_ij = (sigma''_i p_j + p_i sigma''_j - B p_i p_j) / A,
    p_ijk = (sym(sigma'''_i p_j p_k) + sym(sigma''_i p_jk) - C p_i p_j p_k
    - B sym(p_i p_jk)) / A, sym the sum over the three index placements.
    """
    (x0, z0), (x1, z1), (x2, z2), (x3, z3), (x4, z4) = d
    wx, wz = x0 - y1, z0 - y2
    a = x1 * x1 + z1 * z1 + wx * x2 + wz * z2
    b = 3.0 * (x1 * x2 + z1 * z2) + wx * x3 + wz * z3
    c = 3.0 * (x2 * x2 + z2 * z2) + 4.0 * (x1 * x3 + z1 * z3) + wx * x4 + wz * z4
    inv_a = 1.0 / a
    p1, p2 = x1 * inv_a, z1 * inv_a
    q11, q12, q22 = p1 * p1, p1 * p2, p2 * p2
    h11 = (2.0 * x2 * p1 - b * q11) * inv_a
    h12 = (x2 * p2 + p1 * z2 - b * q12) * inv_a
    h22 = (2.0 * z2 * p2 - b * q22) * inv_a
    e0, e1, e2, e3 = _sym3(x3, z3, q11, q12, q22)
    f0, f1, f2, f3 = _sym3(x2, z2, h11, h12, h22)
    g0, g1, g2, g3 = _sym3(p1, p2, h11, h12, h22)
    # the entries 111, 112, 122, 222 written out (a loop over them costs more than them)
    return (lam, p1, p2, h11, h12, h22,
            (e0 + f0 - c * (q11 * p1) - b * g0) * inv_a,
            (e1 + f1 - c * (q11 * p2) - b * g1) * inv_a,
            (e2 + f2 - c * (q22 * p1) - b * g2) * inv_a,
            (e3 + f3 - c * (q22 * p2) - b * g3) * inv_a)


def signed_distance_components(y1, y2, d, pi) -> tuple:
    """Jet components of the signed distance s(y) = (y - sigma(lam)) . n(lam), lam = pi(y).

    Parameters
    ----------
    y1, y2 : float or ndarray
        The point [m].
    d : sequence of 5 (x, y) pairs
        sigma^(k)(lam) for k = 0..4.
    pi : tuple
        The jet components of pi at y (:func:`pi_components`).

    Notes
    -----
    With N(lam) = m J sigma', m = |sigma'|^-1, J the +90 degree turn,
    h(lam, y) = (y - sigma) . N and F(y) = h(pi(y), y), the chain rule gives
    F_i = h_l p_i + N_i, F_ij = h_ll p_i p_j + h_l p_ij + N'_i p_j + N'_j p_i, and
    F_ijk = h_lll p_i p_j p_k + h_ll sym(p_i p_jk) + h_l p_ijk + sym(N''_i p_j p_k)
    + sym(N'_i p_jk).
    """
    (x0, z0), s1, s2, s3, s4 = d
    _, p1, p2, h11, h12, h22, t111, t112, t122, t222 = pi
    m0, m1, m2, m3 = inverse_speed_derivatives(s1, s2, s3, s4)
    # J v = (-v_y, v_x) of sigma', sigma'', sigma''', sigma''''
    (a1, b1), (a2, b2), (a3, b3), (a4, b4) = s1, s2, s3, s4
    j1x, j1z, j2x, j2z, j3x, j3z, j4x, j4z = -b1, a1, -b2, a2, -b3, a3, -b4, a4
    n0x, n0z = m0 * j1x, m0 * j1z
    n1x, n1z = m1 * j1x + m0 * j2x, m1 * j1z + m0 * j2z
    n2x = m2 * j1x + 2.0 * m1 * j2x + m0 * j3x
    n2z = m2 * j1z + 2.0 * m1 * j2z + m0 * j3z
    n3x = m3 * j1x + 3.0 * m2 * j2x + 3.0 * m1 * j3x + m0 * j4x
    n3z = m3 * j1z + 3.0 * m2 * j2z + 3.0 * m1 * j3z + m0 * j4z
    wx, wz = x0 - y1, z0 - y2
    value = -(wx * n0x + wz * n0z)
    l1 = -(a1 * n0x + b1 * n0z) - (wx * n1x + wz * n1z)
    l2 = -(a2 * n0x + b2 * n0z) - 2.0 * (a1 * n1x + b1 * n1z) - (wx * n2x + wz * n2z)
    l3 = (-(a3 * n0x + b3 * n0z) - 3.0 * (a2 * n1x + b2 * n1z)
          - 3.0 * (a1 * n2x + b1 * n2z) - (wx * n3x + wz * n3z))
    q11, q12, q22 = p1 * p1, p1 * p2, p2 * p2
    e0, e1, e2, e3 = _sym3(p1, p2, h11, h12, h22)
    f0, f1, f2, f3 = _sym3(n2x, n2z, q11, q12, q22)
    g0, g1, g2, g3 = _sym3(n1x, n1z, h11, h12, h22)
    return (
        value,
        l1 * p1 + n0x, l1 * p2 + n0z,
        l2 * q11 + l1 * h11 + 2.0 * n1x * p1,
        l2 * q12 + l1 * h12 + n1x * p2 + n1z * p1,
        l2 * q22 + l1 * h22 + 2.0 * n1z * p2,
        # the entries 111, 112, 122, 222 written out, as in pi_components
        l3 * (q11 * p1) + l2 * e0 + l1 * t111 + f0 + g0,
        l3 * (q11 * p2) + l2 * e1 + l1 * t112 + f1 + g1,
        l3 * (q22 * p1) + l2 * e2 + l1 * t122 + f2 + g2,
        l3 * (q22 * p2) + l2 * e3 + l1 * t222 + f3 + g3,
    )


class ProjectedPath(Path):
    """A path whose tangential coordinate pi is the (global) projection onto it.

    Subclasses implement :meth:`derivatives` (up to order 4) and :meth:`reversed`; they
    may override :meth:`_implicit_components` with a closed-form implicit function and
    :meth:`_foot_derivatives` where sigma's derivatives are cheaper from the foot's
    searched parameter than from lam. The jets assume the foot point is interior: at the
    free ends of an open curve (where the nearest point is an end point) they are those
    of the interior formulas evaluated at the end.
    """

    def jet_components(self, y1, y2, foot: Foot | None = None) -> tuple[tuple, tuple]:
        """See :meth:`Path.jet_components`: from ``foot`` (or one projection of y), the
        derivatives of sigma there, then implicit differentiation (module notes)."""
        scalar = isinstance(y1, float) and isinstance(y2, float)
        if not scalar:
            y1, y2 = np.broadcast_arrays(np.asarray(y1, dtype=float),
                                         np.asarray(y2, dtype=float))
        if foot is None:
            foot = self.foot(np.array((y1, y2)) if scalar else np.stack([y1, y2], axis=-1))
        d = self._foot_derivatives(foot, scalar)
        pi = pi_components(y1, y2, foot.lam, d)
        s = self._implicit_components(y1, y2)
        if s is None:
            s = signed_distance_components(y1, y2, d, pi)
        return s, pi

    def jets(self, y) -> tuple[Jet, Jet]:
        y1, y2, _ = split_points(y)
        s, pi = self.jet_components(y1, y2)
        return jet_from_components(s), jet_from_components(pi)

    def pi_jet(self, y) -> Jet:
        return self.jets(y)[1]

    def s_jet(self, y) -> Jet:
        return self.jets(y)[0]

    #: the jets need sigma^(0..4) at the foot: the one-point projection keeps them
    _foot_order = 4

    def _foot_derivatives(self, foot: Foot, scalar: bool) -> list:
        """sigma^(k)(lam) for k = 0..4 at a foot, as (x, y) pairs (floats when scalar)."""
        parameter = foot.lam if foot.parameter is None else foot.parameter
        return self._sigma_at(parameter, foot.derivatives, scalar)

    def _sigma_at(self, parameter, derivatives, scalar: bool) -> list:
        """sigma^(k) for k = 0..4 at the point of the searched curve with parameter
        ``parameter`` (here sigma itself, so lam), as (x, y) pairs: ``derivatives``,
        the searched curve's as the one-point projection evaluated them, if it has them
        to order 4 (None: evaluated here)."""
        if derivatives is not None and len(derivatives) > 4:
            return derivatives
        return self._components(parameter, 4, scalar)

    def _implicit_components(self, y1, y2):
        """Jet components of a closed-form implicit function s at y, or None for the
        signed distance (the default)."""
        return None

    def s_components(self, y1: float, y2: float, near: Foot | None = None) -> tuple:
        """See :meth:`Path.s_components`: a closed-form implicit s needs no projection;
        the signed distance needs the foot's searched parameter and sigma^(0..4) there
        (the same projection as :meth:`foot`'s), not its lam or the Foot. Arrays (the
        batched controllers' many points): :meth:`jet_components`' batched projection."""
        s = self._implicit_components(y1, y2)
        if s is not None:
            return s
        if not (isinstance(y1, float) and isinstance(y2, float)):
            return self.jet_components(y1, y2)[0]
        t, derivatives, _ = self._find_foot(y1, y2, near, 4)
        d = self._sigma_at(t, derivatives, True)
        # s needs pi's derivatives only, not its value lam
        return signed_distance_components(y1, y2, d, pi_components(y1, y2, None, d))
