"""Scenario section ``simulation``: horizon and integrator of a run."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem

__all__ = ["SimulationConfig"]

StrictCount = Annotated[int, Field(strict=True)]


class SimulationConfig(StrictModel):
    """``simulation``: how long and how a run is integrated.

    ``integrator: fixed`` (the default) uses classical RK4 with step ``dt`` and holds
    the controller's output over each step: sampled-data control at ``control_rate`` =
    1/dt Hz (give either; default 100 Hz). ``adaptive`` evaluates the controller
    continuously (scipy RK45 with error control, exact event location); it is about
    ten times slower on kappa_0, whose fractional powers make error control take small
    steps near the path.
    """

    duration: Real = Field(60.0, gt=0, description="simulated time [s]")
    integrator: Literal["adaptive", "fixed"] = "fixed"
    dt: Real | None = Field(None, gt=0, description="fixed step [s] (fixed integrator only; "
                                                    "default 0.01)")
    control_rate: Real | None = Field(None, gt=0, description="sampling rate of the "
                                      "controllers [Hz] = 1/dt (fixed integrator only)")
    max_jumps: StrictCount = Field(20, ge=0, description="at most this many hybrid jumps (mode "
                           "switches and replans); the run stops at the next one")
    rtol: Real = Field(1e-8, gt=0, description="relative tolerance (adaptive)")
    atol: Real = Field(1e-10, gt=0, description="absolute tolerance (adaptive)")
    max_step: Real | None = Field(None, gt=0, description="largest adaptive step [s]")
    output_dt: Real | None = Field(0.01, gt=0, description="spacing of the stored samples "
                                                           "[s]; null: every step")

    @model_validator(mode="after")
    def _dt_for_fixed(self):
        for name in ("dt", "control_rate"):
            value = getattr(self, name)
            if value is not None and self.integrator != "fixed":
                raise field_problem(name, value, "only used with integrator: fixed")
        if self.dt is not None and self.control_rate is not None and not math.isclose(
            self.dt * self.control_rate, 1.0, rel_tol=1e-9
        ):
            raise field_problem("control_rate", self.control_rate,
                                f"1/dt = {1 / self.dt:g} Hz (give dt or control_rate)")
        return self

    @property
    def step(self) -> float | None:
        """The fixed step [s] (0.01 by default), None for the adaptive integrator."""
        if self.integrator != "fixed":
            return None
        if self.dt is not None:
            return float(self.dt)
        return 0.01 if self.control_rate is None else 1.0 / float(self.control_rate)

    def simulate_options(self) -> dict:
        """Keyword arguments for :func:`pathinvariant.analysis.local_run.run_local`."""
        options = {"integrator": self.integrator, "dt": self.step, "rtol": self.rtol,
                   "atol": self.atol, "output_dt": self.output_dt}
        if self.max_step is not None:
            options["max_step"] = self.max_step
        return options
