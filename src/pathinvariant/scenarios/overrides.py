"""Changing a scenario from the command line or the API, validated like the file.

``--set section.key=value``, ``--start x,y,heading[,steer]``, ``--seed N`` and
``--duration S`` all become :func:`apply_overrides`; the result is validated by the same
schema as a file, so a bad value gets the same one-line error (prefixed ``command line``).
:func:`resolve` makes the defaults that depend on other sections explicit (the tube),
so the scenario.yaml written with a run repeats it exactly.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pathinvariant.scenarios.base import ScenarioError
from pathinvariant.scenarios.scenario import Scenario, load_scenario, read_yaml

__all__ = ["as_scenario", "apply_overrides", "parse_setting", "parse_start", "resolve"]


def as_scenario(source) -> Scenario:
    """A Scenario from a Scenario, a built-in name, a YAML file or an output folder."""
    if isinstance(source, Scenario):
        return source
    path = Path(source)
    if path.is_dir():
        file = path / "scenario.yaml"
        if not file.is_file():
            raise ScenarioError([f"{path}: a folder without scenario.yaml (expected the "
                                 "output folder of a run)"])
        return load_scenario(file)
    return load_scenario(source)


def parse_setting(text: str) -> tuple[str, Any]:
    """``section.key=value`` -> ("section.key", value); the value is read as YAML
    (``0.5``, ``1e-3``, ``true``, ``[1, 2]``, ``null``)."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ScenarioError([f"--set {text!r}: expected section.key=value (e.g. "
                             "simulation.duration=20)"])
    return key, read_yaml(value, f"--set {key}") if value.strip() else None


def parse_start(text: str) -> tuple[float, ...]:
    """``x,y,heading[,steer]`` [m, m, rad, rad] -> a tuple of 3 or 4 finite floats."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) not in (3, 4) or not all(math.isfinite(v) for v in values):
        raise ScenarioError([f"--start = {text!r}: expected x,y,heading[,steer] as 3 or 4 "
                             "finite numbers [m, m, rad, rad]"])
    return values


def apply_overrides(scenario: Scenario, *, settings: dict | None = None, start=None,
                    seed: int | None = None, duration: float | None = None) -> Scenario:
    """The scenario with the overrides applied and validated (ScenarioError if not).

    ``seed`` sets the root seed of the planner and of the measurement noise.
    """
    if not (settings or start is not None or seed is not None or duration is not None):
        return scenario
    data = scenario.resolved_dict()
    problems = []
    for key, value in (settings or {}).items():
        target = data
        parts = key.split(".")
        for part in parts[:-1]:
            if not isinstance(target.get(part), dict):
                if part in target and target[part] is not None:
                    problems.append(f"--set {key}: {part} is not a section")
                    break
                target[part] = {}
            target = target[part]
        else:
            target[parts[-1]] = value
    if start is not None:
        values = tuple(start)
        if len(values) not in (3, 4):
            problems.append(f"start = {list(values)}: expected (x, y, heading[, steer])")
        else:
            data["initial_state"] = {"position": [values[0], values[1]],
                                     "heading": values[2],
                                     "steer": values[3] if len(values) == 4 else 0.0}
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            problems.append(f"seed = {seed!r}: expected an integer >= 0")
        else:
            data["planner"]["seed"] = seed
            data["noise"]["seed"] = seed
    if duration is not None:
        data["simulation"]["duration"] = duration
    if problems:
        raise ScenarioError(problems)
    return Scenario.from_dict(data, source="command line")


def resolve(scenario: Scenario) -> Scenario:
    """The scenario with the tube's default (0.8 x the largest admissible) made
    explicit, so that its YAML repeats a run exactly."""
    if scenario.local_controller.tube is not None:
        return scenario
    try:
        tube = scenario.local_controller.resolved_tube(scenario.build_car(),
                                                       scenario.build_path())
    except ValueError:  # reported with the other problems when the run is built
        return scenario
    return scenario.model_copy(update={
        "local_controller": scenario.local_controller.model_copy(update={"tube": tube})})
