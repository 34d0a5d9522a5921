"""What both integrators share: how an interval of flow ends, progress, output grid."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FlowEnd", "Progress", "OutputGrid", "check_vector", "all_finite"]


@dataclass(frozen=True)
class FlowEnd:
    """The end of one interval of flow (simulator internal).

    kind : "t_end", "jump", "exit", "not_finite" or "solver_failure".
    t, x : where the interval ended (for failures: the last good point).
    u : fixed step only, the input held on the last step (None otherwise).
    resolution : bound on the error of t for located events [s].
    recorded : the end point is already stored (then the caller must not store it).
    """

    kind: str
    t: float
    x: np.ndarray
    u: object = None
    resolution: float = 0.0
    message: str = ""
    recorded: bool = False


class Progress:
    """Calls ``callback(t)`` about every 1/1000 of t_span, and at the end."""

    def __init__(self, callback, t0: float, t_end: float) -> None:
        self.callback = callback
        self.every = (t_end - t0) / 1000.0
        self.next_t = t0

    def tick(self, t: float) -> None:
        if self.callback is not None and t >= self.next_t:
            self.callback(t)
            self.next_t = t + self.every

    def finish(self, t: float) -> None:
        if self.callback is not None:
            self.callback(t)


class OutputGrid:
    """Output times t0 + k * output_dt; None output_dt means "every integrator step"."""

    def __init__(self, t0: float, output_dt: float | None) -> None:
        self.t0 = t0
        self.dt = output_dt

    def first_after(self, t: float) -> float:
        """The first grid time > t."""
        k = math.floor((t - self.t0) / self.dt) + 1
        time = self.t0 + self.dt * k
        return time if time > t else time + self.dt

    def inside(self, t_lo: float, t_hi: float, include_hi: bool) -> np.ndarray:
        """Grid times in (t_lo, t_hi] (or (t_lo, t_hi) when not include_hi)."""
        times = []
        k = math.floor((t_lo - self.t0) / self.dt) + 1
        time = self.t0 + self.dt * k
        while time < t_hi or (include_hi and time == t_hi):
            if time > t_lo:
                times.append(time)
            k += 1
            time = self.t0 + self.dt * k
        return np.array(times)


def check_vector(name: str, value, n: int, t: float) -> np.ndarray:
    """``value`` as a float array of shape (n,), or ValueError naming ``name``."""
    array = np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise ValueError(
            f"{name} returned an array of shape {array.shape} at t = {t:.12g}; "
            f"expected shape ({n},) like x0"
        )
    return array


def all_finite(x: np.ndarray) -> bool:
    """True when every entry of the 1-D float array x is finite.

    Fast path: the plain-float sum of the entries (NaN or Inf anywhere makes it
    non-finite; a finite x whose sum overflows is settled by the entrywise test).
    """
    return math.isfinite(sum(x.tolist())) or bool(np.isfinite(x).all())
