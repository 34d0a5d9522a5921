"""Motion planning for kappa_1 (paper Problem 2): the unsafe set X_u, the target set X_f,
HyRRT (generic over a hybrid planning problem), the car's planning problem, the OMPL
backend, the independent validation of plans, and the PlannerResult they return.

Names are loaded lazily so that importing ``pathinvariant.planning.obstacles`` stays
light.
"""

from __future__ import annotations

import importlib

#: public name -> module that defines it
_EXPORTS = {
    "TargetSet": "pathinvariant.planning.target_set",
    "PlanningProblem": "pathinvariant.planning.hyrrt",
    "HyRRTOptions": "pathinvariant.planning.hyrrt",
    "hyrrt": "pathinvariant.planning.hyrrt",
    "CarPlanningProblem": "pathinvariant.planning.car_problem",
    "plan_motion": "pathinvariant.planning.planner",
    "plan_scenario": "pathinvariant.planning.planner",
    "build_car_problem": "pathinvariant.planning.planner",
    "PlannerResult": "pathinvariant.planning.result",
    "PlannerStatus": "pathinvariant.planning.result",
    "PlannerReason": "pathinvariant.planning.result",
    "MotionPlan": "pathinvariant.planning.result",
    "TreeStatistics": "pathinvariant.planning.result",
    "PlanValidation": "pathinvariant.planning.validation",
    "validate_car_plan": "pathinvariant.planning.validation",
    "plan_with_ompl": "pathinvariant.planning.ompl_backend",
    "ompl_available": "pathinvariant.planning.ompl_backend",
    "ActuatedBouncingBall": "pathinvariant.planning.bouncing_ball",
    "BouncingBallProblem": "pathinvariant.planning.bouncing_ball",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pathinvariant.planning' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
