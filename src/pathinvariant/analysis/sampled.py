"""The transverse error of a sampled-data run at its samples and between them."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["SampledError", "max_distance_between_samples"]


class SampledError(NamedTuple):
    """Largest distance to the path [m] after ``since`` [s].

    at_samples : over the stored samples at the control instants t0 + k T (None when
        none is stored after ``since``).
    between_samples : over every stored sample (the plant's resolution), control
        instants included (None when no sample is after ``since``).
    samples : how many stored samples were taken into account.
    """

    at_samples: float | None
    between_samples: float | None
    samples: int


def max_distance_between_samples(t, distance, control_period: float, since: float = 0.0,
                                 t0: float = 0.0) -> SampledError:
    """The invariance error at and between the control instants, after ``since``.

    Parameters
    ----------
    t : array_like (N,)
        Sample times [s] of a run, at the plant's resolution.
    distance : array_like (N,)
        Distance to the path at those times [m].
    control_period : float
        T [s]; the control instants are t0 + k T.
    since : float
        Only samples with t >= since count (e.g. the settle time) [s].
    t0 : float
        Start of the control grid [s].

    Returns
    -------
    SampledError

    Examples
    --------
    >>> t = np.arange(0.0, 1.0001, 0.01)
    >>> d = np.abs(np.sin(np.pi * t / 0.1)) * 1e-6  # zero at the 10 Hz samples
    >>> e = max_distance_between_samples(t, d, 0.1)
    >>> e.at_samples < 1e-18, round(e.between_samples * 1e6, 6)
    (True, 1.0)
    """
    t = np.asarray(t, dtype=float)
    distance = np.asarray(distance, dtype=float)
    if t.shape != distance.shape or t.ndim != 1:
        raise ValueError(f"t and distance have shapes {t.shape} and {distance.shape}: "
                         "expected two 1-D arrays of one length")
    if not (np.isfinite(control_period) and control_period > 0):
        raise ValueError(f"control_period = {control_period!r}: expected a period > 0 [s]")
    after = t >= since
    if not after.any():
        return SampledError(None, None, 0)
    phase = (t - t0) / control_period
    on_grid = np.abs(phase - np.round(phase)) <= 1e-9 * np.maximum(1.0, np.abs(phase))
    at = after & on_grid
    return SampledError(float(distance[at].max()) if at.any() else None,
                        float(distance[after].max()), int(after.sum()))
