"""Independent symbolic oracles for the control tests.

- :class:`SympyJetPath`: a stand-in path whose ``jets(y)`` and ``jet_components(y1, y2)``
  come from sympy derivatives of closed-form s(y) and pi(y) (no code of
  pathinvariant.paths involved).
- :func:`lie_oracle`: xi, eta, L_f^3 and D by differentiating along the 6-state vector
  field of paper eq. (dynamic_car_robot) directly (not through the jet formulas).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from pathinvariant.paths.base import Jet

Y1, Y2 = sp.symbols("y1 y2", real=True)
X = sp.symbols("x1:7", real=True)


def _jet_functions(expr):
    ys = (Y1, Y2)
    grad = [sp.diff(expr, a) for a in ys]
    hess = [[sp.diff(expr, a, b) for b in ys] for a in ys]
    third = [[[sp.diff(expr, a, b, c) for c in ys] for b in ys] for a in ys]
    return sp.lambdify(ys, [expr, grad, hess, third], "numpy")


class SympyJetPath:
    """Minimal path-like object: ``jets(y)`` from closed-form s and pi in sympy."""

    def __init__(self, s_expr, pi_expr):
        self.s_expr, self.pi_expr = s_expr, pi_expr
        self._s = _jet_functions(s_expr)
        self._pi = _jet_functions(pi_expr)

    @staticmethod
    def _jet(fun, y):
        y = np.asarray(y, dtype=float)
        shape = y.shape[:-1]
        with np.errstate(invalid="ignore", divide="ignore"):
            v, g, h, t = fun(y[..., 0], y[..., 1])
        b = lambda a: np.broadcast_to(np.asarray(a, dtype=float), shape)  # noqa: E731
        g = np.stack([b(a) for a in g], axis=-1)
        h = np.stack([np.stack([b(a) for a in row], axis=-1) for row in h], axis=-2)
        t = np.stack(
            [np.stack([np.stack([b(a) for a in r], axis=-1) for r in m], axis=-2) for m in t],
            axis=-3,
        )
        return Jet(b(v).copy(), g, h, t)

    def jets(self, y):
        return self._jet(self._s, y), self._jet(self._pi, y)

    def jet_components(self, y1, y2):
        """(value, g1, g2, h11, h12, h22, t111, t112, t122, t222) of s and of pi."""
        return self._components(self._s, y1, y2), self._components(self._pi, y1, y2)

    @staticmethod
    def _components(fun, y1, y2):
        with np.errstate(invalid="ignore", divide="ignore"):
            v, g, h, t = fun(np.float64(y1), np.float64(y2)) if isinstance(y1, float) else (
                fun(y1, y2))  # numpy scalars: NaN, not ZeroDivisionError, at singular points
        entries = (v, g[0], g[1], h[0][0], h[0][1], h[1][1], t[0][0][0], t[0][0][1],
                   t[0][1][1], t[1][1][1])
        if isinstance(y1, float):
            return tuple(float(e) for e in entries)
        shape = np.broadcast_shapes(np.shape(y1), np.shape(y2))
        return tuple(np.broadcast_to(np.asarray(e, dtype=float), shape) for e in entries)


def lie_oracle(s_expr, pi_expr, wheelbase, nominal_speed):
    """A function state -> dict of xi, eta, Lf3_alpha, Lf3_pi, D from symbolic Lie derivatives."""
    x1, x2, x3, x4, x5, x6 = X
    v = nominal_speed + x5
    f = [v * sp.cos(x3), v * sp.sin(x3), v * sp.tan(x4) / wheelbase, 0, x6, 0]
    g1 = [0, 0, 0, 0, 0, 1]
    g2 = [0, 0, 0, 1, 0, 0]

    def lie(h, field):
        return sum(sp.diff(h, xi) * fi for xi, fi in zip(X, field, strict=True))

    out = {}
    for name, expr in (("alpha", s_expr), ("pi", pi_expr)):
        h0 = expr.subs({Y1: x1, Y2: x2})
        h1 = lie(h0, f)
        h2 = lie(h1, f)
        h3 = lie(h2, f)
        out[name] = [h0, h1, h2, h3, lie(h2, g1), lie(h2, g2)]
    exprs = out["alpha"] + out["pi"]
    fun = sp.lambdify(X, exprs, "numpy")

    def evaluate(state):
        a0, a1, a2, a3, ag1, ag2, p0, p1, p2, p3, pg1, pg2 = (
            float(e) for e in fun(*np.asarray(state, dtype=float))
        )
        return {
            "xi": (a0, a1, a2),
            "eta": (p0, p1, p2),
            "Lf3_alpha": a3,
            "Lf3_pi": p3,
            "D": ((pg1, pg2), (ag1, ag2)),
        }

    return evaluate
