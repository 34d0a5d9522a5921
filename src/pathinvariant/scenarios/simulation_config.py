"""Scenario section ``simulation``: horizon and integrator of a run."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem

__all__ = ["SimulationConfig"]


class SimulationConfig(StrictModel):
    """``simulation``: how long and how a run is integrated.

    ``integrator: adaptive`` evaluates the controller continuously (scipy RK45 with
    error control); ``fixed`` uses classical RK4 with step ``dt`` and holds the
    controller's output over each step (sampled-data control at 1/dt Hz).
    """

    duration: Real = Field(60.0, gt=0, description="simulated time [s]")
    integrator: Literal["adaptive", "fixed"] = "adaptive"
    dt: Real | None = Field(None, gt=0, description="fixed step [s] (fixed integrator only; "
                                                    "default 0.01)")
    rtol: Real = Field(1e-8, gt=0, description="relative tolerance (adaptive)")
    atol: Real = Field(1e-10, gt=0, description="absolute tolerance (adaptive)")
    max_step: Real | None = Field(None, gt=0, description="largest adaptive step [s]")
    output_dt: Real | None = Field(0.01, gt=0, description="spacing of the stored samples "
                                                           "[s]; null: every step")

    @model_validator(mode="after")
    def _dt_for_fixed(self):
        if self.dt is not None and self.integrator != "fixed":
            raise field_problem("dt", self.dt, "only used with integrator: fixed")
        return self

    @property
    def step(self) -> float | None:
        """The fixed step [s] (0.01 by default), None for the adaptive integrator."""
        if self.integrator != "fixed":
            return None
        return 0.01 if self.dt is None else float(self.dt)

    def simulate_options(self) -> dict:
        """Keyword arguments for :func:`pathinvariant.analysis.local_run.run_local`."""
        options = {"integrator": self.integrator, "dt": self.step, "rtol": self.rtol,
                   "atol": self.atol, "output_dt": self.output_dt}
        if self.max_step is not None:
            options["max_step"] = self.max_step
        return options
