"""Measurement noise: what the controllers and the supervisor see, never the true state.

The noise is a fixed table drawn once from the seed (one row per control sample), so a
run is a deterministic function of its scenario and seed, and the noise seen at time t
does not depend on how often or in which order the controller is evaluated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pathinvariant.car import EXTENDED_STATE_DIM, State

__all__ = ["MeasurementNoise"]


@dataclass(frozen=True)
class MeasurementNoise:
    """Gaussian measurement noise held over each control period.

    Parameters
    ----------
    position, heading, steer : float
        Standard deviations [m], [rad], [rad]; position noise is applied to x1 and x2
        independently.
    sample_period : float
        Control period [s]; sample k covers [k dt, (k + 1) dt).
    duration : float
        Length of the run [s]; the table covers it.
    seed : int
        Root seed (numpy SeedSequence).
    """

    position: float
    heading: float
    steer: float
    sample_period: float
    duration: float
    seed: int = 0
    table: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("position", "heading", "steer"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"noise.{name} = {value!r}: expected a standard deviation >= 0")
        if not (math.isfinite(self.sample_period) and self.sample_period > 0):
            raise ValueError(
                f"sample_period = {self.sample_period!r}: expected a period > 0 [s]"
            )
        n = int(math.ceil(self.duration / self.sample_period)) + 2
        rng = np.random.default_rng(np.random.SeedSequence(self.seed))
        table = np.zeros((n, EXTENDED_STATE_DIM))
        sigma = {State.PX: self.position, State.PY: self.position,
                 State.HEADING: self.heading, State.STEER: self.steer}
        for index, std in sigma.items():
            table[:, index] = std * rng.standard_normal(n)
        table.setflags(write=False)
        object.__setattr__(self, "table", table)

    @property
    def active(self) -> bool:
        return self.position > 0 or self.heading > 0 or self.steer > 0

    def sample_index(self, t: float) -> int:
        k = int(math.floor(t / self.sample_period + 1e-9))
        return min(max(k, 0), len(self.table) - 1)

    def measure(self, t: float, x: np.ndarray) -> np.ndarray:
        """The state as measured at time t (true state + the noise of t's sample)."""
        n = len(x)
        return x + self.table[self.sample_index(t), :n] if self.active else x
