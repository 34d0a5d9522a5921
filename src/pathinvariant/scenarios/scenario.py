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
from pydantic import Field, StrictStr, ValidationError, model_validator

from pathinvariant.scenarios.actuators import ActuatorsConfig
from pathinvariant.scenarios.base import ScenarioError, StrictModel, field_problem, format_errors
from pathinvariant.scenarios.limits import LimitsConfig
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
from pathinvariant.scenarios.yaml_loader import check_structure, dump_yaml, read_yaml

__all__ = ["Scenario", "load_scenario", "builtin_names", "read_yaml"]


class Scenario(StrictModel):
    """A complete scenario: the world (car, path, obstacles, workspace, start) and the
    settings of the controllers, the supervisor, the noise and the simulation.

    Only ``path`` and ``initial_state`` are required; every other section has defaults.
    ``limits`` bounds the size of the scenario and the work it asks for
    (:class:`~pathinvariant.scenarios.limits.LimitsConfig`).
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
    limits: LimitsConfig = Field(default_factory=LimitsConfig)
    actuators: ActuatorsConfig = Field(default_factory=ActuatorsConfig)

    @model_validator(mode="after")
    def _latency_needs_sampling(self):
        if self.actuators.latency and self.simulation.integrator != "fixed":
            raise field_problem("actuators.latency", self.actuators.latency,
                                "expected 0 with simulation.integrator: adaptive (a latency "
                                "is in control periods of the fixed integrator)")
        return self

    @model_validator(mode="after")
    def _shaping_needs_the_sampled_design(self):
        if (self.actuators.steer_schedule == "noise_shaping"
                and self.local_controller.sampled != "prediction"):
            raise field_problem("actuators.steer_schedule", "noise_shaping",
                                "only used with local_controller.sampled: prediction")
        return self

    @model_validator(mode="after")
    def _plans_within_the_servo_rate(self):
        # HyRRT plans the steering rate within planner.steer_rate_limit; a servo that
        # turns the wheels slower could not follow such a plan (its lag only delays it,
        # and pure pursuit closes the loop on the geometry)
        servo_rate = self.actuators.steer_rate_limit
        if (self.actuators.interface == "steer_angle" and servo_rate is not None
                and self.planner.steer_rate_limit > servo_rate):
            raise field_problem("planner.steer_rate_limit", self.planner.steer_rate_limit,
                                f"expected <= actuators.steer_rate_limit = {servo_rate:g} "
                                "rad/s (plans the servo can follow)")
        return self

    @model_validator(mode="after")
    def _steer_within_limit(self):
        steer = self.initial_state.steer
        if abs(steer) > self.car.max_steer:
            raise field_problem(
                "initial_state.steer", steer,
                f"expected |steer| <= car.max_steer = {self.car.max_steer:g} [rad]",
            )
        return self

    @model_validator(mode="after")
    def _within_limits(self):
        """Counts, formulas and the run's budget against ``limits`` (the first problem)."""
        from pathinvariant.formula import (
            FormulaError,
            check_formula,
            derivatives,
            parse_formula,
        )
        from pathinvariant.scenarios.budget import budget_problems

        limits = self.limits
        shapes = obstacles_section(self.obstacles).shapes
        where = "obstacles" if isinstance(self.obstacles, tuple) else "obstacles.shapes"
        counts = [(f"len({where})", len(shapes), "obstacles")]
        if self.path.type == "spline":
            counts.append(("len(path.waypoints)", len(self.path.waypoints), "waypoints"))
        counts += [(f"len({where}[{i}].points)", len(o.points), "polygon_vertices")
                   for i, o in enumerate(shapes) if o.type == "polygon"]
        for name, count, bound in counts:
            if count > getattr(limits, bound):
                raise field_problem(name, count, f"expected at most limits.{bound} = "
                                    f"{getattr(limits, bound):,} (raise it to allow more)")
        formula_limits = limits.formula()
        formulas = [(f"local_controller.{name}", getattr(self.local_controller, name), ("t",))
                    for name in ("speed_reference", "eta2_reference")]
        if self.path.type == "expression":
            formulas += [(f"path.sigma[{i}]", t, ("lam",)) for i, t in enumerate(self.path.sigma)]
            formulas.append(("path.implicit", self.path.implicit, ("y1", "y2")))
        for name, text, variables in formulas:  # every refusal before sympy is imported
            if isinstance(text, str):
                try:
                    check_formula(text, variables, field=name, limits=formula_limits)
                except FormulaError as exc:
                    raise field_problem(name, text, exc.problem) from None
        if self.path.type == "expression":
            # the derivatives the path needs (sigma to 4th order, s to 3rd), within budget
            texts = [(f"sigma[{i}]", t, ("lam",), 4) for i, t in enumerate(self.path.sigma)]
            if self.path.implicit is not None:
                texts.append(("implicit", self.path.implicit, ("y1", "y2"), 3))
            for name, text, variables, order in texts:
                try:
                    expr = parse_formula(text, variables, field=name, limits=formula_limits)
                    symbols = sorted(expr.free_symbols, key=str)
                    chain = derivatives(expr, symbols[0], order, field=name,
                                        limits=formula_limits) if symbols else []
                    for i, partial in enumerate(chain):  # mixed partials of s(y1, y2)
                        for other in symbols[1:]:
                            derivatives(partial, other, order - i, field=name,
                                        limits=formula_limits)
                except FormulaError as exc:
                    raise field_problem(f"path.{name}", text, exc.problem) from None
        local = self.local_controller
        for name in ("speed_reference", "eta2_reference"):
            text = getattr(local, name)
            if isinstance(text, str):
                from pathinvariant.control.speed_reference import SpeedProfile

                try:
                    SpeedProfile.expression(text, formula_limits)
                except (ValueError, TypeError) as exc:
                    raise field_problem(f"local_controller.{name}", text,
                                        getattr(exc, "problem", None) or _after_value(exc)
                                        ) from None
        for name, value, expected in budget_problems(self):
            raise field_problem(name, value, expected)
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
        check_structure(data, source, _file_values(data))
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
            path = self.path.build(self.limits.formula())
        except ImportError as exc:
            raise ScenarioError([
                f"{self._source()}path type {self.path.type!r} is not available: {exc}"
            ]) from None
        except (ValueError, TypeError) as exc:
            raise ScenarioError([f"{self._source()}path ({self.path.type}): {exc}"]) from None
        if not path.length <= self.limits.path_length:
            raise ScenarioError([
                f"{self._source()}path: length {path.length:.3g} m exceeds limits.path_length "
                f"= {self.limits.path_length:,g} m (sampled every centimetre by the planner "
                "and the checks; raise limits.path_length)"])
        return path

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

    def planner_options(self):
        """The planner's :class:`~pathinvariant.planning.options.PlannerOptions`: the
        ``planner`` section for v_r (``local_controller.nominal_speed``), braking with
        the actuators' lag (:meth:`ActuatorsConfig.braking_lag`)."""
        return self.planner.options(self.local_controller.nominal_speed,
                                    braking_time_constant=self.actuators.braking_lag())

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
        text = dump_yaml(self.resolved_dict())
        if header:
            text = "".join(f"# {line}\n" for line in header.splitlines()) + text
        return text

    def _source(self) -> str:
        return f"{self.name}: " if self.name else ""


def _after_value(error: Exception) -> str:
    """'problem' of a library message 'name = value: problem'."""
    text = str(error)
    return text.split(": ", 1)[1] if ": " in text else text


def _file_values(data: dict) -> int:
    """``limits.file_values`` when the file sets it to an integer, else the default."""
    limits = data.get("limits")
    value = limits.get("file_values") if isinstance(limits, dict) else None
    if type(value) is int and value >= 1:
        return value
    return LimitsConfig.model_fields["file_values"].default


# -- loading ---------------------------------------------------------------------------

def load_scenario(name_or_path: str | Path, *, max_bytes: int = 16 * 2**20,
                  limits: dict | None = None) -> Scenario:
    """Load a built-in scenario by name or a scenario file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A built-in name (see :func:`builtin_names`) or the path of a YAML file.
    max_bytes : int
        Largest file read [bytes] (16 MiB by default); a larger one is refused unread.
    limits : dict, optional
        Fields of the ``limits`` section that replace the file's before the file is
        checked against them (``--set limits.steps=...``).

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
        with path.open("rb") as file:
            raw = file.read(max_bytes + 1)
    except OSError as exc:
        raise ScenarioError([f"{source}: cannot read the file ({exc.strerror or exc})"]) from None
    if len(raw) > max_bytes:
        raise ScenarioError([f"{source}: larger than {max_bytes:,} bytes; expected a scenario "
                             "file (load_scenario(..., max_bytes=...) reads larger ones)"])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError([f"{source}: not UTF-8 text (byte {exc.start}: "
                             f"{raw[exc.start:exc.start + 1]!r})"]) from None
    data = read_yaml(text, source)
    data = _resolve_map_file(data, path.parent)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": default_name, **data}
    if limits and isinstance(data, dict) and isinstance(data.get("limits", {}), dict):
        data = {**data, "limits": {**data.get("limits", {}), **limits}}
    return Scenario.from_dict(data, source=source)


def _resolve_map_file(data: Any, folder: Path) -> Any:
    """``obstacles.map`` relative to the scenario file's folder (made absolute)."""
    obstacles = data.get("obstacles") if isinstance(data, dict) else None
    name = obstacles.get("map") if isinstance(obstacles, dict) else None
    if isinstance(name, str) and not Path(name).is_absolute():
        data = {**data, "obstacles": {**obstacles, "map": str((folder / name).resolve())}}
    return data
