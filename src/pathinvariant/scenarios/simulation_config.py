"""Scenario section(s): SimulationConfig (stub)."""

from pathinvariant.scenarios.base import StrictModel

__all__ = ["SimulationConfig"]


class SimulationConfig(StrictModel):
    """Stub: no fields yet."""
