"""Scenario section(s): PlannerConfig, TrackerConfig (stub)."""

from pathinvariant.scenarios.base import StrictModel

__all__ = ["PlannerConfig", "TrackerConfig"]


class PlannerConfig(StrictModel):
    """Stub: no fields yet."""


class TrackerConfig(StrictModel):
    """Stub: no fields yet."""
