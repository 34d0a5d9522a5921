"""Scenario files: typed, strict YAML schema, built-in scenarios from the paper.

>>> from pathinvariant.scenarios import load_scenario, check_scenario
>>> check_scenario(load_scenario("paper-sinusoid"))
[]
"""

from pathinvariant.scenarios.base import ScenarioError
from pathinvariant.scenarios.checks import assess_scenario, check_scenario
from pathinvariant.scenarios.registry import builtin_names
from pathinvariant.scenarios.scenario import Scenario, load_scenario

__all__ = [
    "Scenario",
    "ScenarioError",
    "assess_scenario",
    "builtin_names",
    "check_scenario",
    "load_scenario",
]
