"""A curve given as sympy-parsable strings: sigma(lam), optionally an implicit s(y1, y2).

Everything else (derivatives of sigma up to 4th order, the jets of s) is derived with
sympy once at construction and compiled with ``sympy.lambdify`` for numpy. pi is the
projection with implicit differentiation (:class:`ProjectedPath`); without ``implicit``
s is the signed distance.
"""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.base import (
    Domain,
    Path,
    PathError,
    finite_float,
)
from pathinvariant.paths.projected import ProjectedPath
from pathinvariant.paths.simple import require_simple

__all__ = ["Expression"]

#: orders of the implicit function's derivative entries, in symmetric_jet order
_S_ORDERS = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3))


def _parse(name: str, text, allowed: dict):
    """Parse ``text`` with sympy; PathError naming the parameter and the string."""
    import sympy
    from sympy.parsing.sympy_parser import parse_expr, standard_transformations

    if not isinstance(text, str):
        raise TypeError(f"{name} = {text!r}: expected a string (a sympy expression)")
    try:
        expr = parse_expr(text, local_dict=dict(allowed), transformations=standard_transformations)
    except Exception as exc:  # sympy raises many kinds (SyntaxError, TokenError, ...)
        raise PathError(f"{name} = {text!r}: cannot parse it as an expression ({exc})") from None
    if not isinstance(expr, sympy.Expr):
        raise PathError(f"{name} = {text!r}: expected a scalar expression, got {expr!r}")
    extra = expr.free_symbols - set(allowed.values())
    if extra:
        names = ", ".join(sorted(str(s) for s in extra))
        allowed_names = ", ".join(allowed)
        raise PathError(
            f"{name} = {text!r}: unknown symbol(s) {names}; expected only {allowed_names}"
        )
    return expr


def _compile(exprs, symbols, modules="numpy"):
    """Function of ``symbols`` returning the list of ``exprs`` values (numpy or math)."""
    import sympy

    return sympy.lambdify(symbols, list(exprs), modules=modules)


class Expression(ProjectedPath):
    """A parametric curve from strings, e.g. ``("cos(lam)", "2*sin(lam)")``.

    Parameters
    ----------
    sigma : (str, str)
        sigma_1(lam), sigma_2(lam) [m] in the symbol ``lam``.
    domain : (float, float)
        (lam_min, lam_max), lam_min < lam_max.
    periodic : bool
        Closed curve: sigma and sigma' must agree at both ends.
    implicit : str or None
        s(y1, y2) in the symbols ``y1``, ``y2``, zero on the curve with a nonzero
        gradient there. Default: the signed distance (positive left of travel).

    Raises
    ------
    PathError
        Unparsable strings (named), unknown symbols, a degenerate domain, a singular
        point (sigma' = 0), a periodic curve that does not close, an implicit function
        that is not zero on the curve, or a self-intersecting curve.

    Examples
    --------
    >>> p = Expression(("lam", "lam**2/2"), domain=(-1.0, 1.0))
    >>> round(float(p.curvature(0.0)), 12)
    1.0
    """

    def __init__(self, sigma=("cos(lam)", "sin(lam)"), domain=(0.0, 1.0), periodic=False,
                 implicit=None):
        import sympy

        try:
            text1, text2 = sigma
        except (TypeError, ValueError):
            raise TypeError(
                f"sigma = {sigma!r}: expected two strings (sigma_1(lam), sigma_2(lam))"
            ) from None
        try:
            lo, hi = domain
        except (TypeError, ValueError):
            raise TypeError(f"domain = {domain!r}: expected (lam_min, lam_max)") from None
        lo, hi = finite_float("domain[0]", lo), finite_float("domain[1]", hi)
        if not lo < hi:
            raise PathError(f"domain = {domain!r}: expected lam_min < lam_max")
        if not isinstance(periodic, bool):
            raise TypeError(f"periodic = {periodic!r}: expected True or False")
        self.sigma = (text1, text2)
        self.implicit = implicit
        self.domain = Domain(lo, hi, periodic)

        lam = sympy.Symbol("lam", real=True)
        parts = [_parse(f"sigma[{i}]", t, {"lam": lam}) for i, t in enumerate(self.sigma)]
        orders = [[sympy.diff(e, lam, k) for e in parts] for k in range(5)]
        flat = [e for row in orders for e in row]
        self._sigma_fn = _compile(flat, [lam])
        # sigma^(0..k) for one float lam with the math module (the projection's Newton
        # steps), one compiled function per highest order k
        self._sigma_float_fns = [_compile(flat[: 2 * (k + 1)], [lam], modules="math")
                                 for k in range(5)]

        self._implicit_fn = None
        if implicit is not None:
            y1, y2 = sympy.Symbol("y1", real=True), sympy.Symbol("y2", real=True)
            s_expr = _parse("implicit", implicit, {"y1": y1, "y2": y2})
            entries = [sympy.diff(s_expr, *([y1] * i + [y2] * j)) if i + j else s_expr
                       for i, j in _S_ORDERS]
            self._implicit_fn = _compile(entries, [y1, y2])
        self._validate()

    def __repr__(self) -> str:
        return (f"Expression(sigma={self.sigma!r}, domain={tuple(self.domain[:2])!r}, "
                f"periodic={self.domain.periodic!r}, implicit={self.implicit!r})")

    def _validate(self) -> None:
        from scipy.optimize import minimize_scalar

        lam, pts = self._samples
        if not np.all(np.isfinite(pts)):
            raise PathError(f"sigma = {self.sigma!r}: not finite everywhere on the domain "
                            f"{tuple(self.domain[:2])}")
        d = self.derivatives(lam, 1)
        speed = np.hypot(d[1][..., 0], d[1][..., 1])
        scale = max(float(np.max(np.abs(pts))), 1.0)
        i = int(np.argmin(speed))
        h = lam[1] - lam[0]
        slowest = minimize_scalar(lambda x: float(self.speed(x)), method="bounded",
                                  bounds=(max(lam[i] - h, lam[0]), min(lam[i] + h, lam[-1])),
                                  options={"xatol": 1e-12 * (1.0 + abs(lam[i]))})
        if min(float(speed[i]), float(slowest.fun)) <= 1e-6 * scale:
            where = lam[i] if speed[i] <= slowest.fun else slowest.x
            raise PathError(f"sigma = {self.sigma!r}: sigma'(lam) = 0 at lam = {where:.6g}; "
                            f"expected a regular curve")
        if self.domain.periodic:
            ends = self.derivatives(np.array([self.domain.lam_min, self.domain.lam_max]), 1)
            gap = np.max(np.abs(ends[:, 0] - ends[:, 1]))
            if gap > 1e-9 * scale:
                raise PathError(f"sigma = {self.sigma!r} with periodic=True: sigma or sigma' "
                                f"differ by {gap:.3g} between the ends of the domain; "
                                f"expected a closed curve")
        if self._implicit_fn is not None:
            jet = self.s_jet(pts)
            grad = np.hypot(jet.gradient[..., 0], jet.gradient[..., 1])
            worst = float(np.max(np.abs(jet.value) / np.maximum(grad * scale, 1e-300)))
            if worst > 1e-8 or not np.all(np.isfinite(jet.value)):
                raise PathError(f"implicit = {self.implicit!r}: not zero on the curve sigma = "
                                f"{self.sigma!r} (|s| / |grad s| up to {worst * scale:.3g} m)")
            if np.min(grad) <= 1e-12 * scale:
                raise PathError(f"implicit = {self.implicit!r}: grad s = 0 on the curve; "
                                f"expected a nonzero gradient (paper Assumption implicit)")
        require_simple(pts, self.domain.periodic, f"sigma = {self.sigma!r}")

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        values = self._sigma_fn(lam)
        out = np.empty((order + 1,) + lam.shape + (2,))
        for k in range(order + 1):
            out[k, ..., 0] = values[2 * k]
            out[k, ..., 1] = values[2 * k + 1]
        return out

    def _components(self, lam, order: int, scalar: bool) -> list:
        if scalar:
            v = [float(e) for e in self._sigma_float_fns[order](lam)]
            return [(v[2 * k], v[2 * k + 1]) for k in range(order + 1)]
        d = self.derivatives(lam, order)
        return [(d[k, ..., 0], d[k, ..., 1]) for k in range(order + 1)]

    def _implicit_components(self, y1, y2):
        if self._implicit_fn is None:
            return None
        values = self._implicit_fn(y1, y2)
        if isinstance(y1, float):
            return tuple(float(v) for v in values)
        shape = np.shape(y1)
        return tuple(np.broadcast_to(np.asarray(v, dtype=float), shape) for v in values)

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)
