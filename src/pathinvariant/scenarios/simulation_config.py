"""Scenario section ``simulation``: horizon and integrator of a run."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, StrictBool, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem

__all__ = ["SimulationConfig"]

StrictCount = Annotated[int, Field(strict=True)]


class SimulationConfig(StrictModel):
    """``simulation``: how long and how a run is integrated.

    ``integrator: fixed`` (the default) is sampled-data control with two clocks: the
    controllers are evaluated at ``control_rate`` (default 100 Hz) and their output is
    held until the next sample, while the car is integrated by classical RK4 with steps
    of at most ``dt`` (default 1 ms) between samples, so the trajectory, the figures and
    the metrics see the car between samples too. Any rate works with any ``dt`` and
    ``output_dt`` (a period is cut into equal steps; output times between steps are
    interpolated). ``adaptive`` evaluates the controller continuously (scipy RK45 with
    error control, exact event location).
    """

    duration: Real = Field(60.0, gt=0, description="simulated time [s]")
    integrator: Literal["adaptive", "fixed"] = "fixed"
    dt: Real | None = Field(None, gt=0, description="largest plant step [s] between control "
                                                    "samples (fixed integrator only; default "
                                                    "0.001, at most 1/control_rate)")
    control_rate: Real | None = Field(None, gt=0, description="sampling rate of the "
                                      "controllers [Hz] (fixed integrator only; default 100)")
    max_jumps: StrictCount = Field(20, ge=0, description="at most this many hybrid jumps (mode "
                           "switches and replans); the run stops at the next one")
    rtol: Real = Field(1e-8, gt=0, description="relative tolerance (adaptive)")
    atol: Real = Field(1e-10, gt=0, description="absolute tolerance (adaptive)")
    max_step: Real | None = Field(None, gt=0, description="largest adaptive step [s]")
    output_dt: Real | None = Field(0.01, gt=0, description="spacing of the stored samples "
                                                           "[s]; null: every plant step")
    stream: Literal["auto"] | StrictBool = Field(
        "auto", description="auto: stream the trajectory to the output folder while the "
        "run goes when it writes one; true: always (a folder is needed); false: hold it in "
        "memory")

    @model_validator(mode="after")
    def _dt_for_fixed(self):
        for name in ("dt", "control_rate"):
            value = getattr(self, name)
            if value is not None and self.integrator != "fixed":
                raise field_problem(name, value, "only used with integrator: fixed")
        if self.dt is not None and self.integrator == "fixed" and (
                self.dt > self.step * (1 + 1e-9)):
            raise field_problem("dt", self.dt,
                                f"at most the control period 1/control_rate = {self.step:g} s "
                                "(dt is the plant's step between samples; control_rate sets "
                                "the sampling)")
        return self

    @property
    def step(self) -> float | None:
        """The control period 1/control_rate [s] (0.01 by default), None for adaptive."""
        if self.integrator != "fixed":
            return None
        return 0.01 if self.control_rate is None else 1.0 / float(self.control_rate)

    @property
    def plant_step(self) -> float | None:
        """The largest RK4 step of the plant [s]: ``dt``, or min(0.001, step)."""
        if self.integrator != "fixed":
            return None
        return float(self.dt) if self.dt is not None else min(0.001, self.step)

    def simulate_options(self, control_delay: float = 0.0) -> dict:
        """Keyword arguments of :func:`pathinvariant.hybrid.simulate` for this section.

        The one mapping from the section to the simulator. ``control_delay`` [s] is the
        actuators' latency (section ``actuators``), fixed integrator only.
        """
        if self.integrator == "fixed":
            options = {"integrator": "fixed", "dt": self.plant_step,
                       "control_period": self.step, "output_dt": self.output_dt}
            if control_delay:
                options["control_delay"] = float(control_delay)
            return options
        options = {"integrator": "adaptive", "rtol": self.rtol, "atol": self.atol,
                   "output_dt": self.output_dt}
        if self.max_step is not None:
            options["max_step"] = self.max_step
        return options
