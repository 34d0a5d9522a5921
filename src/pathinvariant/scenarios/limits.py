"""Scenario section ``limits``: the bounds that keep a scenario file from hanging the
program or exhausting its memory, each raisable by the user who means it.

A scenario beyond a bound is refused when it is loaded, with one line that names the
numbers and the field of ``limits`` that lifts it, e.g.
``simulation.duration = 1e+09: 1e+11 steps (...) exceed limits.steps = 2,000,000``.
The defaults leave room for every built-in scenario many times over; the estimates of
``pathinvariant check`` (:mod:`pathinvariant.scenarios.budget`) show how far a scenario is
from them.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from pathinvariant.scenarios.base import Real, StrictModel

__all__ = ["LimitsConfig"]

Count = Annotated[int, Field(strict=True, ge=1)]


class LimitsConfig(StrictModel):
    """``limits``: upper bounds on the size of a scenario and of the work it asks for."""

    formula_length: Count = Field(1000, description="characters of one formula")
    formula_depth: Count = Field(32, description="nesting of operations and calls in one "
                                 "formula")
    formula_exponent: Real = Field(100.0, gt=0, description="largest |constant exponent| "
                                   "in a formula (9**9**9 is refused)")
    formula_derivative_size: Count = Field(
        20_000, description="nodes of one symbolic derivative of a formula, estimated "
        "before sympy computes it (expression paths need four)")
    waypoints: Count = Field(10_000, description="waypoints of a spline path")
    obstacles: Count = Field(10_000, description="obstacles in the scenario")
    polygon_vertices: Count = Field(10_000, description="vertices of one polygon obstacle")
    path_length: Real = Field(10_000.0, gt=0, description="length of the path [m] (the "
                              "planner and the checks sample it every centimetre)")
    steps: Count = Field(2_000_000, description="integrator steps of a run (duration / dt "
                         "for the fixed-step integrator), ~2 minutes at 50 us a step")
    samples: Count = Field(500_000, description="trajectory samples a run holds in memory "
                           "(duration / output_dt), ~0.6 GB; a streamed run holds a few "
                           "thousand (simulation.stream)")
    disk_bytes: Count = Field(5_000_000_000, description="bytes of trajectory.csv a "
                              "streamed run may write (samples x ~400 B), 5 GB")
    planner_iterations: Count = Field(200_000, description="planner.max_iterations "
                                      "(each iteration may add a node to the tree)")
    planner_samples: Count = Field(
        100_000_000, description="planner.max_iterations x candidates x samples_per_edge: "
        "the states one plan may propagate")
    file_values: Count = Field(1_000_000, description="values in the scenario file, YAML "
                               "aliases expanded")

    def formula(self):
        """The :class:`~pathinvariant.formula.FormulaLimits` of these limits."""
        from pathinvariant.formula import FormulaLimits

        return FormulaLimits(length=self.formula_length, depth=self.formula_depth,
                             exponent=float(self.formula_exponent),
                             derivative_size=self.formula_derivative_size)
