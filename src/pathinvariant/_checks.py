"""Front-door checks of numbers, shared by every part: one message that names the
parameter, the value and what was expected. Depends on nothing else in the package."""

from __future__ import annotations

import math

__all__ = ["finite_float", "positive_float", "nonzero_float", "finite_pair"]


def finite_float(name: str, value, error: type[ValueError] = ValueError) -> float:
    """``value`` as a finite float; TypeError for a non-number, ``error`` if not finite."""
    if isinstance(value, bool | str | bytes):  # float("0.5") would let a typo through
        raise TypeError(f"{name} = {value!r}: expected a real number")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a real number") from None
    if not math.isfinite(out):
        raise error(f"{name} = {value!r}: expected a finite number")
    return out


def positive_float(name: str, value, unit: str = "", error: type[ValueError] = ValueError
                   ) -> float:
    """``value`` as a finite float > 0 (``unit`` such as "[m]" ends the message)."""
    out = finite_float(name, value, error)
    if out <= 0:
        raise error(f"{name} = {value!r}: expected a number > 0{' ' + unit if unit else ''}")
    return out


def nonzero_float(name: str, value, error: type[ValueError] = ValueError) -> float:
    """``value`` as a finite nonzero float."""
    out = finite_float(name, value, error)
    if out == 0:
        raise error(f"{name} = {value!r}: expected a nonzero number")
    return out


def finite_pair(name: str, value, error: type[ValueError] = ValueError) -> tuple[float, float]:
    """``value`` as a pair of finite floats, e.g. a point [m] or an interval."""
    try:
        first, second = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a pair of numbers") from None
    return finite_float(f"{name}[0]", first, error), finite_float(f"{name}[1]", second, error)
