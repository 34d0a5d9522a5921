"""Elementary functions for formulas that run on Python floats and on numpy arrays alike.

The controllers' formulas are written once, in plain arithmetic plus the functions of a
backend ``xp``: :data:`SCALAR` (the ``math`` module, for one state per call, where numpy's
per-call overhead would dominate) or :data:`ARRAY` (numpy, for many states at once).
Neither backend holds state.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["Backend", "SCALAR", "ARRAY", "backend_for"]


class Backend(NamedTuple):
    """The functions a formula may call besides ``+ - * / **``."""

    cos: object
    sin: object
    tan: object
    sqrt: object
    abs: object
    hypot: object
    isfinite: object
    where: object  # where(condition, if_true, if_false)
    signed_power: object  # sign(x) |x|**a
    logical_and: object
    logical_or: object
    logical_not: object


def _scalar_where(condition, if_true, if_false):
    return if_true if condition else if_false


def _scalar_signed_power(x, a):
    return math.copysign(abs(x) ** a, x) if x == x else x


def _array_signed_power(x, a):
    return np.sign(x) * np.abs(x) ** a


SCALAR = Backend(
    cos=math.cos,
    sin=math.sin,
    tan=math.tan,
    sqrt=math.sqrt,
    abs=abs,
    hypot=math.hypot,
    isfinite=math.isfinite,
    where=_scalar_where,
    signed_power=_scalar_signed_power,
    logical_and=lambda a, b: a and b,
    logical_or=lambda a, b: a or b,
    logical_not=lambda a: not a,
)

ARRAY = Backend(
    cos=np.cos,
    sin=np.sin,
    tan=np.tan,
    sqrt=np.sqrt,
    abs=np.abs,
    hypot=np.hypot,
    isfinite=np.isfinite,
    where=np.where,
    signed_power=_array_signed_power,
    logical_and=np.logical_and,
    logical_or=np.logical_or,
    logical_not=np.logical_not,
)


def backend_for(*values) -> Backend:
    """:data:`SCALAR` if every value is a Python or numpy scalar, else :data:`ARRAY`."""
    for value in values:
        if type(value) is not float and np.ndim(value) != 0:  # float first: cheap
            return ARRAY
    return SCALAR
