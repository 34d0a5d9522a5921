"""Scenario sections of the robot's world: ``car``, ``path``, ``obstacles``,
``workspace`` and ``initial_state``.

Lengths in metres, angles in radians; angle fields also accept a ``<name>_deg``
variant in degrees (not both). Each section builds the library object it describes
(``build()``); the checks that need more than one section live in
:mod:`pathinvariant.scenarios.checks`.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Discriminator, Field, PrivateAttr, StrictStr, Tag, model_validator

from pathinvariant.scenarios.base import (
    Flag,
    Pair,
    Real,
    StrictModel,
    field_problem,
    resolve_degrees,
)

__all__ = [
    "CarConfig",
    "CirclePath",
    "SinusoidPath",
    "PolynomialPath",
    "EllipsePath",
    "ExpressionPath",
    "SplinePath",
    "PathConfig",
    "BoxConfig",
    "CircleObstacleConfig",
    "PolygonConfig",
    "ObstacleConfig",
    "ObstaclesConfig",
    "ObstaclesField",
    "WorkspaceConfig",
    "InitialStateConfig",
]


def _check_interval(name: str, interval: tuple[float, float]) -> None:
    if not interval[0] < interval[1]:
        raise field_problem(name, list(interval), "expected [min, max] with min < max")


def _expected_part(error: ValueError) -> str:
    """'expected ...' of a library message 'name = value: expected ...'."""
    text = str(error)
    return text.split(": ", 1)[1] if ": " in text else text


# -- car -------------------------------------------------------------------------------


class CarConfig(StrictModel):
    """``car``: the kinematic car-like robot (paper eqs. (car_robot), (constraint))."""

    degree_fields = ("max_steer",)

    wheelbase: Real = Field(0.3, gt=0, description="distance between the axles ell [m]")
    max_steer: Real = Field(0.6, gt=0, lt=math.pi / 2, description="steering limit [rad]")

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data):
        return resolve_degrees(data, cls.degree_fields, {"max_steer": (0.0, math.pi / 2)})

    def build(self):
        """The :class:`pathinvariant.car.Car`."""
        from pathinvariant.car import Car

        return Car(wheelbase=self.wheelbase, max_steer=self.max_steer)


# -- path ------------------------------------------------------------------------------


class _PathSection(StrictModel):
    """Fields common to every path type."""

    type: str  # each path type narrows it to its Literal tag
    reverse: Flag = Field(False, description="travel the curve towards decreasing lam")

    def build(self, formula_limits=None):
        """The :class:`pathinvariant.paths.Path` (reversed if ``reverse``); formulas are
        parsed within ``formula_limits`` (a :class:`~pathinvariant.formula.FormulaLimits`)."""
        path = self._construct(formula_limits) if self.type == "expression" else (
            self._construct())
        return path.reversed() if self.reverse else path

    def _construct(self):
        raise NotImplementedError


class CirclePath(_PathSection):
    """Circle of ``radius`` about ``center``, counterclockwise; lam = angle [rad]."""

    type: Literal["circle"]
    radius: Real = Field(gt=0, description="[m]")
    center: Pair = Field((0.0, 0.0), description="[m]")

    def _construct(self):
        from pathinvariant.paths import Circle

        return Circle(radius=self.radius, center=self.center)


class SinusoidPath(_PathSection):
    """Graph y2 = offset + amplitude sin(wavenumber y1 + phase), y1 in ``x_range``."""

    type: Literal["sinusoid"]
    amplitude: Real = Field(1.0, description="[m]")
    wavenumber: Real = Field(1.0, gt=0, description="[rad/m]")
    phase: Real = Field(0.0, description="[rad]")
    offset: Real = Field(0.0, description="[m]")
    x_range: Pair = Field((0.0, 2 * math.pi), description="[y1_min, y1_max] [m]")

    @model_validator(mode="after")
    def _range(self):
        _check_interval("x_range", self.x_range)
        return self

    def _construct(self):
        from pathinvariant.paths import Sinusoid

        return Sinusoid(amplitude=self.amplitude, wavenumber=self.wavenumber,
                        phase=self.phase, offset=self.offset, x_range=self.x_range)


class PolynomialPath(_PathSection):
    """Graph y2 = sum_i a_i y1^i (coefficients ascending a0..an), y1 in ``x_range``."""

    type: Literal["polynomial"]
    coefficients: tuple[Real, ...] = Field(min_length=1, description="a0, a1, ..., an")
    x_range: Pair = Field(description="[y1_min, y1_max] [m]")

    @model_validator(mode="after")
    def _range(self):
        _check_interval("x_range", self.x_range)
        return self

    def _construct(self):
        from pathinvariant.paths import Polynomial

        return Polynomial(coefficients=self.coefficients, x_range=self.x_range)


class EllipsePath(_PathSection):
    """Ellipse with semi-axes ``a`` (along the rotated x axis) and ``b``."""

    type: Literal["ellipse"]
    degree_fields = ("rotation",)
    a: Real = Field(gt=0, description="semi-axis [m]")
    b: Real = Field(gt=0, description="semi-axis [m]")
    center: Pair = Field((0.0, 0.0), description="[m]")
    rotation: Real = Field(0.0, description="[rad]")

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data):
        return resolve_degrees(data, cls.degree_fields)

    def _construct(self):
        from pathinvariant.paths import Ellipse

        return Ellipse(a=self.a, b=self.b, center=self.center, rotation=self.rotation)


class ExpressionPath(_PathSection):
    """A curve from formulas (:mod:`pathinvariant.formula`): sigma(lam) = (sigma1,
    sigma2), lam in ``domain``; optionally its implicit form s(y1, y2) = 0."""

    type: Literal["expression"]
    sigma: tuple[StrictStr, StrictStr] = Field(description="x1(lam), x2(lam)")
    domain: Pair = Field(description="[lam_min, lam_max]")
    periodic: Flag = False
    implicit: StrictStr | None = Field(None, description="s(y1, y2), zero on the path")

    @model_validator(mode="after")
    def _range(self):
        _check_interval("domain", self.domain)
        return self

    def _construct(self, formula_limits=None):
        from pathinvariant.paths import Expression

        return Expression(sigma=self.sigma, domain=self.domain, periodic=self.periodic,
                          implicit=self.implicit, limits=formula_limits)


class SplinePath(_PathSection):
    """A smooth spline through ``waypoints``, parametrized by arc length."""

    type: Literal["spline"]
    waypoints: tuple[Pair, ...] = Field(min_length=2, description="[[x1, x2], ...] [m]")
    closed: Flag = False

    def _construct(self):
        from pathinvariant.paths import Spline

        return Spline(waypoints=self.waypoints, closed=self.closed)


PathConfig = Annotated[
    CirclePath | SinusoidPath | PolynomialPath | EllipsePath | ExpressionPath | SplinePath,
    Field(discriminator="type"),
]


# -- obstacles and workspace -------------------------------------------------------------


class BoxConfig(StrictModel):
    """Box [x, x + width] x [y, y + height]; (x, y) is the lower-left corner."""

    type: Literal["box"]
    x: Real = Field(description="lower-left corner [m]")
    y: Real = Field(description="lower-left corner [m]")
    width: Real = Field(gt=0, description="[m]")
    height: Real = Field(gt=0, description="[m]")

    def build(self):
        from pathinvariant.planning.obstacles import Box

        return Box(self.x, self.y, self.width, self.height)


class CircleObstacleConfig(StrictModel):
    """Disc of ``radius`` about ``center``."""

    type: Literal["circle"]
    center: Pair = Field(description="[m]")
    radius: Real = Field(gt=0, description="[m]")

    def build(self):
        from pathinvariant.planning.obstacles import CircleObstacle

        return CircleObstacle(self.center, self.radius)


class PolygonConfig(StrictModel):
    """Simple polygon with vertices ``points`` (at least 3)."""

    type: Literal["polygon"]
    points: tuple[Pair, ...] = Field(min_length=3, description="[[x1, x2], ...] [m]")

    @model_validator(mode="after")
    def _simple(self):
        from pathinvariant.planning.obstacles import PolygonObstacle

        try:
            PolygonObstacle(self.points)
        except ValueError as exc:
            raise field_problem("points", list(self.points), _expected_part(exc)) from None
        return self

    def build(self):
        from pathinvariant.planning.obstacles import PolygonObstacle

        return PolygonObstacle(self.points)


ObstacleConfig = Annotated[
    BoxConfig | CircleObstacleConfig | PolygonConfig, Field(discriminator="type")
]


class ObstaclesConfig(StrictModel):
    """``obstacles``: shapes, an occupancy-grid map, or both.

    The list form ``obstacles: [{type: box, ...}, ...]`` (kept as a tuple of shapes) is
    the same as ``obstacles: {shapes: [...]}``. A map is a ROS map_server YAML file (image,
    resolution, origin, negate, occupied_thresh, free_thresh), relative to the scenario
    file; its occupied cells are obstacles, and so are its unknown cells and the
    outside of the map unless ``unknown: free``. The map is read when the scenario is
    loaded (so a bad map is reported then) and kept with the section.
    """

    map: StrictStr | None = Field(None, description="map_server YAML file of an occupancy "
                                  "grid (relative to the scenario file)")
    unknown: Literal["occupied", "free"] = Field(
        "occupied", description="how the map's unknown cells (and its outside) count")
    shapes: tuple[ObstacleConfig, ...] = Field((), description="boxes, circles, polygons")
    _grid = PrivateAttr(None)

    @model_validator(mode="after")
    def _read_map(self):
        if self.map is not None:
            from pathinvariant.planning.occupancy_map import MapError, load_map

            try:
                self._grid = load_map(self.map, self.unknown)
            except MapError as exc:
                raise field_problem("map", self.map, str(exc)) from None
        return self

    def build(self) -> tuple:
        """The shapes as library obstacles, in file order."""
        return tuple(shape.build() for shape in self.shapes)

    def build_map(self):
        """The :class:`~pathinvariant.planning.occupancy_map.OccupancyMap`, or None."""
        return self._grid


def _obstacles_form(value) -> str:
    return "section" if isinstance(value, dict | ObstaclesConfig) else "list"


#: ``obstacles``: a list of shapes (the original form) or an :class:`ObstaclesConfig`
ObstaclesField = Annotated[
    Annotated[tuple[ObstacleConfig, ...], Tag("list")] | Annotated[ObstaclesConfig, Tag("section")],
    Discriminator(_obstacles_form),
]


def obstacles_section(value) -> ObstaclesConfig:
    """Either form of ``obstacles`` as an :class:`ObstaclesConfig`."""
    return value if isinstance(value, ObstaclesConfig) else ObstaclesConfig(shapes=value)


class WorkspaceConfig(StrictModel):
    """``workspace``: the closed rectangle x in [min, max], y in [min, max] [m]."""

    x: Pair = Field(description="[x1_min, x1_max] [m]")
    y: Pair = Field(description="[x2_min, x2_max] [m]")

    @model_validator(mode="after")
    def _ranges(self):
        _check_interval("x", self.x)
        _check_interval("y", self.y)
        return self

    def build(self):
        from pathinvariant.planning.obstacles import Workspace

        return Workspace(self.x, self.y)


# -- initial state -----------------------------------------------------------------------


class InitialStateConfig(StrictModel):
    """``initial_state``: the car's pose (x1, x2, x3) and steering angle x4 at t = 0."""

    degree_fields = ("heading", "steer")

    position: Pair = Field(description="(x1, x2) [m]")
    heading: Real = Field(0.0, description="x3 [rad]")
    steer: Real = Field(0.0, description="x4 [rad], |steer| <= car.max_steer")

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data):
        return resolve_degrees(data, cls.degree_fields)
