"""The scenario: every section of a scenario file in one frozen, validated object.

``load_scenario("paper-sinusoid")`` loads a built-in; ``load_scenario("my.yaml")`` a
file. Problems (YAML syntax, unknown keys, wrong types, out-of-range values) raise one
:class:`~pathinvariant.scenarios.base.ScenarioError` whose ``problems`` are one line
each, naming the source, the field path, the value and what was expected.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import Field, StrictStr, ValidationError, model_validator

from pathinvariant.scenarios.base import ScenarioError, StrictModel, field_problem, format_errors
from pathinvariant.scenarios.local_controller import LocalControllerConfig
from pathinvariant.scenarios.planner_config import PlannerConfig, TrackerConfig
from pathinvariant.scenarios.registry import builtin_file, builtin_names
from pathinvariant.scenarios.simulation_config import SimulationConfig
from pathinvariant.scenarios.supervisor_config import NoiseConfig, SupervisorConfig
from pathinvariant.scenarios.world import (
    CarConfig,
    InitialStateConfig,
    ObstaclesField,
    PathConfig,
    WorkspaceConfig,
    obstacles_section,
)

__all__ = ["Scenario", "load_scenario", "builtin_names", "read_yaml"]


class Scenario(StrictModel):
    """A complete scenario: the world (car, path, obstacles, workspace, start) and the
    settings of the controllers, the supervisor, the noise and the simulation.

    Only ``path`` and ``initial_state`` are required; every other section has defaults.
    """

    name: StrictStr = Field("", description="short name (a built-in's file name)")
    description: StrictStr = Field("", description="one line for `pathinvariant scenarios`")
    car: CarConfig = Field(default_factory=CarConfig)
    path: PathConfig
    obstacles: ObstaclesField = ()
    workspace: WorkspaceConfig | None = None
    initial_state: InitialStateConfig
    local_controller: LocalControllerConfig = Field(default_factory=LocalControllerConfig)
    simulation: SimulationConfig = Field(default_factory=SimulationConfig)
    planner: PlannerConfig = Field(default_factory=PlannerConfig)
    tracker: TrackerConfig = Field(default_factory=TrackerConfig)
    supervisor: SupervisorConfig = Field(default_factory=SupervisorConfig)
    noise: NoiseConfig = Field(default_factory=NoiseConfig)

    @model_validator(mode="after")
    def _steer_within_limit(self):
        steer = self.initial_state.steer
        if abs(steer) > self.car.max_steer:
            raise field_problem(
                "initial_state.steer", steer,
                f"expected |steer| <= car.max_steer = {self.car.max_steer:g} [rad]",
            )
        return self

    # -- construction ------------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Any, source: str = "scenario") -> Scenario:
        """Validate a mapping (e.g. parsed YAML); ScenarioError with one line per problem."""
        if not isinstance(data, dict):
            raise ScenarioError([
                f"{source}: expected a mapping of sections (car, path, obstacles, ...), "
                f"got {type(data).__name__}"
            ])
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(format_errors(exc, cls, prefix=f"{source}: ")) from None

    # -- library objects ---------------------------------------------------------------

    def build_car(self):
        """The :class:`pathinvariant.car.Car`."""
        return self.car.build()

    def build_path(self):
        """The :class:`pathinvariant.paths.Path`; ScenarioError if it cannot be built."""
        try:
            return self.path.build()
        except ImportError as exc:
            raise ScenarioError([
                f"{self._source()}path type {self.path.type!r} is not available: {exc}"
            ]) from None
        except (ValueError, TypeError) as exc:
            raise ScenarioError([f"{self._source()}path ({self.path.type}): {exc}"]) from None

    def build_obstacles(self) -> tuple:
        """The obstacle shapes, in file order (the map: ``obstacles.build_map()``)."""
        return obstacles_section(self.obstacles).build()

    def build_workspace(self):
        """The :class:`~pathinvariant.planning.obstacles.Workspace`, or None (unbounded)."""
        return None if self.workspace is None else self.workspace.build()

    def build_unsafe_set(self):
        """The unsafe set X_u: obstacles, the map's occupied cells and the outside of the
        workspace."""
        from pathinvariant.planning.obstacles import UnsafeSet

        return UnsafeSet(self.build_obstacles(), self.build_workspace(),
                         occupancy_map=self.build_map())

    def build_map(self):
        """The occupancy map of ``obstacles.map``
        (:class:`~pathinvariant.planning.occupancy_map.OccupancyMap`), or None."""
        return obstacles_section(self.obstacles).build_map()

    def initial_state_vector(self) -> np.ndarray:
        """(x1, x2, x3, x4) at t = 0, shape (4,)."""
        state = self.initial_state
        return np.array([*state.position, state.heading, state.steer], dtype=float)

    # -- output ------------------------------------------------------------------------

    def resolved_dict(self) -> dict:
        """Every field with its value or default (angles in radians), plain YAML types.

        ``Scenario.from_dict(s.resolved_dict()) == s``.
        """
        return self.model_dump(mode="json")

    def to_yaml(self, header: str | None = None) -> str:
        """The resolved scenario as YAML text, optionally after a ``# header`` comment."""
        text = yaml.safe_dump(self.resolved_dict(), sort_keys=False, default_flow_style=None,
                              width=100)
        if header:
            text = "".join(f"# {line}\n" for line in header.splitlines()) + text
        return text

    def _source(self) -> str:
        return f"{self.name}: " if self.name else ""


# -- loading ---------------------------------------------------------------------------


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that refuses a key given twice in one mapping."""


class _FastUniqueKeyLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The same on libyaml's parser when PyYAML has it (a world of thousands of
    obstacles loads several times faster); errors are re-read with the pure-Python
    loader, whose messages are the ones reported."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                "while reading a mapping", node.start_mark,
                f"key {key!r} given twice (first on line {seen[key] + 1})", key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


for _loader in (_UniqueKeyLoader, _FastUniqueKeyLoader):
    _loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(text: str, source: str) -> Any:
    """Parse YAML text; a syntax error is one line ``source:line:column: ...``."""
    try:
        return yaml.load(text, Loader=_FastUniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError:
        pass  # read again below for the pure-Python loader's message
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.context_mark and exc.problem:
            problem += f" ({exc.context} started on line {exc.context_mark.line + 1})"
        raise ScenarioError([f"{where}: YAML syntax error: {problem}"]) from None
    except yaml.YAMLError as exc:
        raise ScenarioError([f"{source}: YAML syntax error: {exc}"]) from None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name or a scenario file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A built-in name (see :func:`builtin_names`) or the path of a YAML file.

    Raises
    ------
    ScenarioError
        Unknown name (with a did-you-mean), unreadable file, YAML syntax error or
        invalid content; ``problems`` holds one line per problem.

    Examples
    --------
    >>> scenario = load_scenario("paper-sinusoid")
    >>> scenario.path.type, len(scenario.obstacles)
    ('sinusoid', 3)
    """
    path = Path(name_or_path)
    is_file = path.suffix in (".yaml", ".yml") or path.exists() or len(path.parts) > 1
    if is_file:
        source, default_name = str(path), path.stem
    else:
        path = builtin_file(str(name_or_path))
        source = default_name = str(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError([f"{source}: cannot read the file ({exc.strerror or exc})"]) from None
    data = read_yaml(text, source)
    data = _resolve_map_file(data, path.parent)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": default_name, **data}
    return Scenario.from_dict(data, source=source)


def _resolve_map_file(data: Any, folder: Path) -> Any:
    """``obstacles.map`` relative to the scenario file's folder (made absolute)."""
    obstacles = data.get("obstacles") if isinstance(data, dict) else None
    name = obstacles.get("map") if isinstance(obstacles, dict) else None
    if isinstance(name, str) and not Path(name).is_absolute():
        data = {**data, "obstacles": {**obstacles, "map": str((folder / name).resolve())}}
    return data
