"""Graph curves y2 = f(y1): sigma(lam) = (lam, f(lam)), s = y2 - f(y1), pi = y1.

Paper section "Class of Curves" (the polynomial example): the tangential coordinate of a
graph curve is the first coordinate, not the projection; ``project`` and ``distance``
are still the true Euclidean nearest point.
"""

from __future__ import annotations

import math
from abc import abstractmethod

import numpy as np

from pathinvariant.paths.base import (
    ClosedFormPath,
    Domain,
    Path,
    PathError,
    finite_float,
)

__all__ = ["GraphPath", "Sinusoid", "Polynomial"]


def _x_range(x_range) -> tuple[float, float]:
    try:
        lo, hi = x_range
    except (TypeError, ValueError):
        raise TypeError(
            f"x_range = {x_range!r}: expected (x_min, x_max), two numbers [m]"
        ) from None
    lo, hi = finite_float("x_range[0]", lo), finite_float("x_range[1]", hi)
    if not lo < hi:
        raise PathError(f"x_range = {x_range!r}: expected x_min < x_max [m]")
    return lo, hi


class GraphPath(ClosedFormPath):
    """A graph y2 = f(y1) over x_range, travelled in the direction of increasing y1.

    Subclasses implement :meth:`graph`, the derivatives of f, with arithmetic that
    works on floats (one point) and arrays alike; the jets of s and pi, the curve's
    components and the projection's search window all come from it.
    """

    def __init__(self, x_range):
        self.x_range = _x_range(x_range)
        self.domain = Domain(*self.x_range, periodic=False)

    @abstractmethod
    def graph(self, x, order: int, scalar: bool) -> list:
        """[f(x), f'(x), ..., f^(order)(x)]; plain-float math when ``scalar``."""

    def derivatives(self, lam, order: int = 4) -> np.ndarray:
        lam = np.asarray(lam, dtype=float)
        f = self.graph(lam, order, False)
        out = np.zeros((order + 1,) + lam.shape + (2,))
        out[0, ..., 0] = lam
        if order >= 1:
            out[1, ..., 0] = 1.0
        for k in range(order + 1):
            out[k, ..., 1] = f[k]
        return out

    def _components(self, lam, order: int, scalar: bool) -> list:
        f = self.graph(lam, order, scalar)
        if scalar:
            one, zero = 1.0, 0.0
        else:
            lam = np.asarray(lam, dtype=float)
            one, zero = np.ones(lam.shape), np.zeros(lam.shape)
        # sigma = (lam, f), sigma' = (1, f'), sigma^(k) = (0, f^(k)) for k >= 2
        out = [(lam, f[0])]
        if order >= 1:
            out.append((one, f[1]))
            out += [(zero, fk) for fk in f[2:]]
        return out

    def inverse_speed(self, lam) -> tuple:
        """:meth:`Path.inverse_speed` with sigma' = (1, f1), sigma^(k) = (0, f_k) for
        k >= 2 (f_k the derivatives of f): S = sqrt(1 + f1^2), S' = f1 f2 / S,
        S'' = (f2^2 + f1 f3 - S'^2) / S."""
        scalar = isinstance(lam, float)
        _, f1, f2, f3 = self.graph(lam if scalar else np.asarray(lam, dtype=float), 3, scalar)
        speed = math.sqrt(1.0 + f1 * f1) if scalar else np.sqrt(1.0 + f1 * f1)
        s1 = f1 * f2 / speed
        s2 = (f2 * f2 + f1 * f3 - s1 * s1) / speed
        q = 1.0 / speed
        return q, -s1 * q * q, (2.0 * s1 * s1 - speed * s2) * q * q * q

    def _search_window(self, y1: float, y2: float, margin: float) -> tuple[float, float]:
        """Parameter window of the projection of one point y [m].

        For a graph |sigma(lam) - y| >= |lam - y1|, and the curve point at
        x = clamp(y1) is at r = |y - (x, f(x))|; so every point with
        |lam - y1| > r + margin is farther than r + margin.
        """
        lo, hi = self.x_range
        x = min(max(y1, lo), hi)
        r = math.hypot(y1 - x, y2 - self.graph(x, 0, True)[0]) + margin
        return y1 - r, y1 + r

    def jet_components(self, y1, y2, foot=None) -> tuple[tuple, tuple]:
        """Jets of s(y) = y2 - f(y1) [m] and pi(y) = y1 [m] (constant gradient (1, 0)).

        ``foot`` is ignored: pi is closed form, no projection to share.

        One formula for floats and arrays: :meth:`graph` gives f, f', f'', f^(3) at y1.
        """
        return (self.s_components(y1, y2),
                (y1, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))

    def s_components(self, y1, y2, near=None) -> tuple:
        """The jet of s alone (the first tuple of :meth:`jet_components`; ``near`` is not
        needed: closed form)."""
        f0, f1, f2, f3 = self.graph(y1, 3, isinstance(y1, float))
        return (y2 - f0, -f1, 1.0, -f2, 0.0, 0.0, -f3, 0.0, 0.0, 0.0)

    def reversed(self) -> Path:
        from pathinvariant.paths.reversed import ReversedPath

        return ReversedPath(self)


class Sinusoid(GraphPath):
    """y2 = offset + amplitude sin(wavenumber y1 + phase) for y1 in x_range.

    Parameters
    ----------
    amplitude : float
        A [m].
    wavenumber : float
        k [rad/m].
    phase : float
        [rad].
    offset : float
        [m].
    x_range : (float, float)
        (x_min, x_max) [m], x_min < x_max: the domain of lam = y1.

    Notes
    -----
    f^(n)(x) = A k^n sin(k x + phase + n pi/2). The paper's example path is
    ``Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))``.

    Examples
    --------
    >>> p = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    >>> round(p.max_curvature, 9)
    1.0
    """

    def __init__(self, amplitude, wavenumber, phase=0.0, offset=0.0,
                 x_range=(0.0, 2.0 * math.pi)):
        self.amplitude = finite_float("amplitude", amplitude)
        self.wavenumber = finite_float("wavenumber", wavenumber)
        self.phase = finite_float("phase", phase)
        self.offset = finite_float("offset", offset)
        k = self.wavenumber
        self._scales = (self.amplitude * k, self.amplitude * k * k, self.amplitude * k * k * k)
        super().__init__(x_range)

    def __repr__(self) -> str:
        return (
            f"Sinusoid(amplitude={self.amplitude!r}, wavenumber={self.wavenumber!r}, "
            f"phase={self.phase!r}, offset={self.offset!r}, x_range={self.x_range!r})"
        )

    def graph(self, x, order: int, scalar: bool) -> list:
        theta = self.wavenumber * x + self.phase
        sin, cos = (math.sin, math.cos) if scalar else (np.sin, np.cos)
        sn, cs = sin(theta), cos(theta)
        if order == 3:  # the jets' order, written out (A k^n by the loop's products)
            a1, a2, a3 = self._scales
            return [self.offset + self.amplitude * sn, a1 * cs, a2 * -sn, a3 * -cs]
        cycle = (sn, cs, -sn, -cs)  # sin(theta + n pi/2)
        out = [self.offset + self.amplitude * sn]
        scale = self.amplitude
        for n in range(1, order + 1):
            scale *= self.wavenumber
            out.append(scale * cycle[n % 4])
        return out


class Polynomial(GraphPath):
    """y2 = sum_i a_i y1^i for y1 in x_range (paper section "Class of Curves").

    Parameters
    ----------
    coefficients : sequence of float
        a_0, ..., a_n in ascending order [m^(1-i)].
    x_range : (float, float)
        (x_min, x_max) [m], x_min < x_max.

    Examples
    --------
    >>> p = Polynomial([0.0, 0.0, 0.5], x_range=(-1.0, 1.0))   # y2 = y1^2 / 2
    >>> round(float(p.curvature(0.0)), 12)
    1.0
    """

    def __init__(self, coefficients, x_range):
        try:
            coeffs = [c for c in coefficients]
        except TypeError:
            raise TypeError(
                f"coefficients = {coefficients!r}: expected a sequence of numbers a0..an"
            ) from None
        if not coeffs:
            raise PathError(f"coefficients = {coefficients!r}: expected at least one number")
        self.coefficients = tuple(
            finite_float(f"coefficients[{i}]", c) for i, c in enumerate(coeffs)
        )
        super().__init__(x_range)
        # ascending coefficients of f, f', f'', ... (immutable)
        derived = [self.coefficients]
        for _ in range(max(4, len(coeffs))):
            prev = derived[-1]
            derived.append(tuple(i * prev[i] for i in range(1, len(prev))) or (0.0,))
        self._derived = tuple(derived)

    def __repr__(self) -> str:
        return f"Polynomial(coefficients={self.coefficients!r}, x_range={self.x_range!r})"

    def graph(self, x, order: int, scalar: bool) -> list:
        out = []
        for k in range(order + 1):
            coeffs = self._derived[k] if k < len(self._derived) else (0.0,)
            acc = 0.0 * x + coeffs[-1]  # Horner; 0 * x gives the shape of x
            for c in reversed(coeffs[:-1]):
                acc = acc * x + c
            out.append(acc)
        return out
