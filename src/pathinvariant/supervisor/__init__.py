"""The uniting supervisor H_K: the only place where car, path, kappa_0, kappa_1 and the
hysteresis meet (paper section "Hybrid Control Framework and Closed-loop System").

Names are loaded lazily (as in ``pathinvariant``), so that the scenario schema can check
its thresholds with :func:`~pathinvariant.supervisor.switching.threshold_problems`
without importing the closed loop and the simulator.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    **dict.fromkeys(["ClosedLoop", "PlanBook", "Memory", "HYBRID_STATE_DIM", "INPUT_DIM"],
                    "pathinvariant.supervisor.closed_loop"),
    "MeasurementNoise": "pathinvariant.supervisor.noise",
    **dict.fromkeys(["SwitchingRule", "Measurement", "LOCAL", "GLOBAL"],
                    "pathinvariant.supervisor.switching"),
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pathinvariant.supervisor' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
