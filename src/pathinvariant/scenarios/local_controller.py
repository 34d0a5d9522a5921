"""Scenario section(s): LocalControllerConfig (stub; the owner fills the fields and defaults)."""

from pathinvariant.scenarios.base import StrictModel

__all__ = ["LocalControllerConfig"]


class LocalControllerConfig(StrictModel):
    """Stub: no fields yet."""
