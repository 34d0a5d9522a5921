"""The uniting supervisor H_K: the only place where car, path, kappa_0, kappa_1 and the
hysteresis meet (paper section "Hybrid Control Framework and Closed-loop System")."""

from pathinvariant.supervisor.closed_loop import HYBRID_STATE_DIM, ClosedLoop, Memory, PlanBook
from pathinvariant.supervisor.noise import MeasurementNoise
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, Measurement, SwitchingRule

__all__ = ["ClosedLoop", "PlanBook", "Memory", "HYBRID_STATE_DIM", "MeasurementNoise",
           "SwitchingRule", "Measurement", "LOCAL", "GLOBAL"]
