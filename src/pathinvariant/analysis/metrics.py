"""Small measurements shared by the run metrics."""

from __future__ import annotations

import numpy as np

__all__ = ["settle_time"]


def settle_time(t: np.ndarray, distance: np.ndarray, tolerance: float, start: int = 0):
    """The first time at or after sample ``start`` from which ``distance`` stays
    <= ``tolerance`` to the end of the run [s]; None if it never does.

    Finite-time convergence (Lemma 1) says this exists; invariance says nothing after it
    exceeds the tolerance (the definition itself guarantees that, so tests check the
    time, not the tail).
    """
    above = np.flatnonzero(distance[start:] > tolerance)
    first = start if above.size == 0 else start + int(above[-1]) + 1
    return float(t[first]) if first < len(t) else None
