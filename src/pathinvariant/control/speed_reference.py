"""Speed references for kappa_eta: a profile of time r(t) with two derivatives, given
either along the path in m/s or directly in the paper's eta2 units.

The CLF of kappa_eta needs eta2_ref = r2, eta3_ref = r3 = r2' and r3'
(docs/mathematics.md, section 2, item 2). A speed along the path v(t) [m/s] becomes
r2 = v(t) / |sigma'(eta1)| at the current projection eta1 = pi(y) (item 4, "Speed
units"), and its time derivatives follow by the chain rule along eta1' = eta2, eta2' = eta3.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

import numpy as np

from pathinvariant._checks import finite_float

__all__ = ["SpeedProfile", "SpeedReference", "SPEED_UNITS"]

#: functions and constants an expression may use (smooth ones only)
_EXPRESSION_NAMES = (
    "sin", "cos", "tan", "exp", "log", "sqrt", "sinh", "cosh", "tanh", "atan", "pi", "E",
)
_EXPRESSION_CHARACTERS = re.compile(r"^[0-9A-Za-z_+\-*/^(). ]*$")


def _sympy_time():
    """(sympy, the symbol t): sympy is imported by formula references only (0.3-0.5 s)."""
    import sympy

    return sympy, sympy.Symbol("t", real=True)


#: "m/s": speed along the path; "eta2": the paper's d(pi)/dt (path parameter per second)
SPEED_UNITS = ("m/s", "eta2")


class SpeedProfile:
    """A function of time r(t) with its first two derivatives.

    Build one with :meth:`constant`, :meth:`expression` or from three callables.

    Parameters
    ----------
    value, rate, acceleration : callable t -> float
        r(t), r'(t), r''(t). Each must accept a float (and a numpy array, for batched use).
    description : str
        Shown in reprs and output files.

    Examples
    --------
    >>> profile = SpeedProfile.expression("sin(t)")
    >>> [round(v, 6) for v in profile(0.0)]
    [0.0, 1.0, -0.0]
    """

    def __init__(self, value: Callable, rate: Callable, acceleration: Callable,
                 description: str = "custom"):
        for name, fun in (("value", value), ("rate", rate), ("acceleration", acceleration)):
            if not callable(fun):
                raise TypeError(f"{name} = {fun!r}: expected a callable of time t [s]")
        self._functions = (value, rate, acceleration)
        self.description = str(description)
        #: t -> (r, r', r'') as floats for a float t in one call, when the profile has one
        self._joint = None

    @classmethod
    def constant(cls, value: float) -> SpeedProfile:
        """r(t) = value."""
        c = finite_float("speed reference", value)
        profile = cls(_Constant(c), _Constant(0.0), _Constant(0.0), description=repr(c))
        profile._joint = lambda t: (c, 0.0, 0.0)
        return profile

    @classmethod
    def expression(cls, text: str) -> SpeedProfile:
        """r(t) from a formula in t such as ``"sin(t)"`` or ``"0.3 + 0.1*cos(2*t)"``.

        Parsed with sympy from a restricted vocabulary (numbers, ``t``, ``+ - * / ^ **``,
        parentheses and sin, cos, tan, exp, log, sqrt, sinh, cosh, tanh, atan, pi, E);
        differentiated symbolically and compiled with ``sympy.lambdify``.
        """
        sp, _T = _sympy_time()
        expr = _parse_time_expression(text)
        derivatives = [expr, sp.diff(expr, _T), sp.diff(expr, _T, 2)]
        funs = [_Compiled(d) for d in derivatives]
        profile = cls(*funs, description=str(text).strip())
        if all(d.has(_T) for d in derivatives):  # floats in, floats out: no wrapper
            profile._joint = sp.lambdify(_T, tuple(derivatives), "math")
        else:  # a constant derivative would come out as an int
            profile._joint = _JointCompiled(derivatives)
        return profile

    def __repr__(self) -> str:
        return f"SpeedProfile({self.description})"

    def __call__(self, t):
        """(r(t), r'(t), r''(t)): floats for a float t, arrays shaped like an array t.

        Where the formula is undefined (sqrt(1 - t) for t > 1, 1/(t - 1) at 1, overflow)
        the values are NaN, as for arrays: the controller then reports an invalid QP
        instead of the simulation dying with a math error.
        """
        try:
            if self._joint is not None and type(t) is float:
                return self._joint(t)
            value, rate, acceleration = self._functions
            return value(t), rate(t), acceleration(t)
        except (ArithmeticError, ValueError):
            return math.nan, math.nan, math.nan


class _Constant:
    def __init__(self, value: float):
        self.value = value

    def __call__(self, t):
        if not isinstance(t, np.ndarray) or t.ndim == 0:
            return self.value
        return np.full(t.shape, self.value)


class _Compiled:
    """A sympy expression in t compiled for floats (math) and arrays (numpy)."""

    def __init__(self, expr):
        sp, _T = _sympy_time()
        self.expr = expr
        self._scalar = sp.lambdify(_T, expr, "math")
        self._array = sp.lambdify(_T, expr, "numpy")

    def __call__(self, t):
        if not isinstance(t, np.ndarray) or t.ndim == 0:
            return float(self._scalar(float(t)))
        t = t.astype(float, copy=False)
        return np.broadcast_to(np.asarray(self._array(t), dtype=float), t.shape).copy()


class _JointCompiled:
    """(r, r', r'') from sympy expressions in t, one ``math`` call for a float t."""

    def __init__(self, exprs):
        sp, _T = _sympy_time()
        self._scalar = sp.lambdify(_T, list(exprs), "math")

    def __call__(self, t: float):
        r, dr, ddr = self._scalar(t)
        return float(r), float(dr), float(ddr)


def _parse_time_expression(text):
    from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

    sp, _T = _sympy_time()
    if not isinstance(text, str):
        raise TypeError(f"speed reference = {text!r}: expected a number or a formula in t")
    if not _EXPRESSION_CHARACTERS.match(text) or "__" in text or not text.strip():
        raise ValueError(
            f"speed reference = {text!r}: expected a formula in t such as 'sin(t)' "
            "(numbers, t, + - * / ^, parentheses and elementary functions only)"
        )
    namespace = {name: getattr(sp, name) for name in _EXPRESSION_NAMES}
    namespace.update(Integer=sp.Integer, Float=sp.Float, Rational=sp.Rational,
                     Symbol=sp.Symbol)
    try:
        expr = parse_expr(text, local_dict={"t": _T}, global_dict=namespace,
                          transformations=(*standard_transformations, convert_xor))
    except Exception as exc:  # sympy raises many kinds for a malformed formula
        raise ValueError(f"speed reference = {text!r}: not a valid formula in t ({exc})") from None
    if not isinstance(expr, sp.Expr):
        raise ValueError(f"speed reference = {text!r}: expected a formula in t")
    unknown = sorted(str(s) for s in expr.free_symbols - {_T})
    if unknown:
        raise ValueError(
            f"speed reference = {text!r}: unknown name(s) {', '.join(unknown)}; the only "
            f"variable is t, functions: {', '.join(_EXPRESSION_NAMES)}"
        )
    probe = expr.subs(_T, 0.0).evalf()
    if not probe.is_real:
        raise ValueError(f"speed reference = {text!r}: not real at t = 0 (value {probe})")
    return expr


class SpeedReference:
    """The tangential reference (eta2_ref, eta3_ref, eta3_ref') for kappa_eta.

    Parameters
    ----------
    profile : SpeedProfile or float or str
        The reference r(t); a number is a constant, a string a formula in t.
    units : {"m/s", "eta2"}
        ``"m/s"``: r(t) is the desired speed along the path; ``"eta2"``: r(t) is the
        desired eta2 = d(pi)/dt directly (paper Fig. 3 uses eta2_ref = sin(t)).

    Notes
    -----
    For ``"m/s"``, with S(lam) = |sigma'(lam)| and q = 1 / S at lam = eta1::

        r2  = v q
        r3  = v' q + v q_lam eta2
        r3' = v'' q + 2 v' q_lam eta2 + v (q_lamlam eta2^2 + q_lam eta3)

    so that r3 = d r2 / dt and r3' = d r3 / dt along eta1' = eta2, eta2' = eta3.
    On the path eta2 |sigma'| is the speed, so r2 asks for the speed v(t).
    """

    def __init__(self, profile, units: str = "eta2"):
        if isinstance(profile, str):
            profile = SpeedProfile.expression(profile)
        elif not isinstance(profile, SpeedProfile):
            profile = SpeedProfile.constant(profile)
        if units not in SPEED_UNITS:
            raise ValueError(f"units = {units!r}: expected one of {', '.join(SPEED_UNITS)}")
        self.profile = profile
        self.units = units
        self._along_path = units == "m/s"

    def __repr__(self) -> str:
        return f"SpeedReference({self.profile.description!r}, units={self.units!r})"

    def __call__(self, t, path, eta1, eta2, eta3):
        """(r2, r3, r3') at time t [s] and tangential state eta (floats or arrays)."""
        joint = self.profile._joint  # SpeedProfile.__call__ without its call (hot path)
        if joint is not None and type(t) is float:
            try:
                v, dv, ddv = joint(t)
            except (ArithmeticError, ValueError):  # undefined there: NaN, as SpeedProfile
                v = dv = ddv = math.nan
        else:
            v, dv, ddv = self.profile(t)
        if not self._along_path:
            return v, dv, ddv
        # q = 1/|sigma'| and its lam-derivatives, floats for a float eta1
        q, q1, q2 = path.inverse_speed(eta1)
        r2 = v * q
        r3 = dv * q + v * q1 * eta2
        r3_rate = ddv * q + 2.0 * dv * q1 * eta2 + v * (q2 * eta2 * eta2 + q1 * eta3)
        return r2, r3, r3_rate

