"""Scenario section(s): SupervisorConfig, NoiseConfig (stub)."""

from pathinvariant.scenarios.base import StrictModel

__all__ = ["SupervisorConfig", "NoiseConfig"]


class SupervisorConfig(StrictModel):
    """Stub: no fields yet."""


class NoiseConfig(StrictModel):
    """Stub: no fields yet."""
