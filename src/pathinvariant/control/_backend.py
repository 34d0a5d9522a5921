"""Elementary functions for formulas that run on Python floats and on numpy arrays alike.

The controllers' formulas are written once, in plain arithmetic plus the functions of a
backend ``xp``: :data:`SCALAR` (the ``math`` module, for one state per call, where numpy's
per-call overhead would dominate) or :data:`ARRAY` (numpy, for many states at once).
Neither backend holds state.

On the scalar path every value must stay a Python ``float`` / ``bool`` / ``int`` (a numpy
scalar makes each later operation several times slower). Comparisons combined with
``&`` and ``|`` work on both bools and boolean arrays, so formulas use those operators
rather than ``logical_and`` / ``logical_or``; ``select`` picks among several outcomes
(a chain of ``where`` calls costs one call per level on floats).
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
    select: object  # select(conditions, choices, default): the first choice whose
    #                 condition holds (numpy.select semantics)
    choose: object  # choose(index, choices): choices[index] (numpy.choose semantics)
    all: object  # all(condition): True when the condition holds everywhere
    not_finite: object  # not_finite(x): x is NaN or infinite


def _scalar_select(conditions, choices, default):
    for i, condition in enumerate(conditions):  # enumerate: cheaper than zip here
        if condition:
            return choices[i]
    return default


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
    select=_scalar_select,
    choose=lambda index, choices: choices[index],
    all=bool,
    not_finite=lambda x: not math.isfinite(x),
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
    select=np.select,
    choose=np.choose,
    all=np.all,
    not_finite=lambda x: ~np.isfinite(x),
)


def backend_for(*values) -> Backend:
    """:data:`SCALAR` if every value is a Python or numpy scalar, else :data:`ARRAY`."""
    for value in values:
        if type(value) is not float and np.ndim(value) != 0:  # float first: cheap
            return ARRAY
    return SCALAR
