"""Scenario section ``actuators``: how the car's commands reach its wheels.

Today's section holds the command latency; the default (0) is the ideal actuator of
the paper's model (the extended car driven by a steering rate and a jerk).
"""

from __future__ import annotations

from pydantic import Field

from pathinvariant.scenarios.base import Real, StrictModel

__all__ = ["ActuatorsConfig"]


class ActuatorsConfig(StrictModel):
    """``actuators``: latency of the commands (fixed integrator only).

    ``latency`` is in control periods, whole or fractional (1.5: a command computed at
    t_k acts from t_k + 1.5 T). The simulator delays the commands by it; the sampled-data
    kappa_0 (``local_controller.sampled: prediction``) predicts the car over it through
    the commands still pending and so compensates it; the emulated kappa_0 does not.
    """

    latency: Real = Field(0.0, ge=0, description="delay of the commands [control periods]")

    def delay(self, control_period: float | None) -> float:
        """The latency in seconds for ``control_period`` [s] (0 without one)."""
        return 0.0 if control_period is None else float(self.latency) * control_period
