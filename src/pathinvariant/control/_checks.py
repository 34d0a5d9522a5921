"""Argument checks shared by the controllers: one message naming the field, value, need."""

from __future__ import annotations

import math

__all__ = ["finite_float", "positive_float", "nonzero_float"]


def finite_float(name: str, value) -> float:
    """``value`` as a finite float; TypeError / ValueError naming ``name`` otherwise."""
    if isinstance(value, bool):
        raise TypeError(f"{name} = {value!r}: expected a real number")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} = {value!r}: expected a real number") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} = {value!r}: expected a finite number")
    return out


def positive_float(name: str, value) -> float:
    """``value`` as a finite float > 0."""
    out = finite_float(name, value)
    if out <= 0:
        raise ValueError(f"{name} = {value!r}: expected a number > 0")
    return out


def nonzero_float(name: str, value) -> float:
    """``value`` as a finite nonzero float."""
    out = finite_float(name, value)
    if out == 0:
        raise ValueError(f"{name} = {value!r}: expected a nonzero number")
    return out
