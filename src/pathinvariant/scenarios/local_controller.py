"""Scenario section ``local_controller``: the local path-invariant controller kappa_0.

Paper eq. (kappa_0): kappa_xi (finite-time transverse law, eq. (v_trans) with the
Bhat-Bernstein exponents) and kappa_eta (CLF-CBF speed QP, eq. (QP-based-control));
docs/mathematics.md section 2 for the corrections.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, StrictStr, field_validator, model_validator

from pathinvariant.scenarios.base import Real, StrictModel, field_problem

__all__ = ["LocalControllerConfig", "LocalGainsConfig"]

#: a reference: a number or a formula in t such as "sin(t)"
Reference = Real | StrictStr | None


class LocalGainsConfig(StrictModel):
    """``local_controller.gains``: gains of kappa_xi and kappa_eta."""

    transverse: tuple[Real, Real, Real] = Field(
        (27.0, 27.0, 9.0),
        description="(k1, k2, k3) of kappa_xi; s^3 + k3 s^2 + k2 s + k1 Hurwitz "
                    "(default (s + 3)^3)",
    )
    clf_rate: Real = Field(2.0, gt=0, description="c_V of alpha_V(V) = c_V V [1/s]")
    clf_coupling: Real = Field(2.0, ge=0, description="k of z = e3 + k e2 in V [1/s]; "
                                                      "0 = the paper's V")
    barrier: tuple[Real, Real] = Field(
        (5.0, 5.0), description="(c1, c2) of psi1 = b' + c1 b, psi1' <= -c2 psi1 [1/s]"
    )

    @field_validator("transverse")
    @classmethod
    def _hurwitz(cls, k):
        k1, k2, k3 = k
        if min(k) <= 0 or k3 * k2 <= k1:
            raise field_problem("transverse", list(k),
                                "expected k1, k2, k3 > 0 and k3 * k2 > k1 "
                                "(s^3 + k3 s^2 + k2 s + k1 Hurwitz)")
        return k

    @field_validator("barrier")
    @classmethod
    def _positive(cls, c):
        if min(c) <= 0:
            raise field_problem("barrier", list(c), "expected two rates > 0 [1/s]")
        return c


class LocalControllerConfig(StrictModel):
    """``local_controller``: kappa_0 = (kappa_xi, kappa_eta).

    The start of a local run is (x1..x4) of ``initial_state`` with x5 = 0 and x6 = 0,
    i.e. the car starts at the speed ``nominal_speed``.
    """

    nominal_speed: Real = Field(1.0, gt=0, description="v_r [m/s]; speed = v_r + x5")
    speed_reference: Reference = Field(
        None, description="desired speed along the path [m/s]: a number or a formula in t; "
                          "default: nominal_speed")
    eta2_reference: Reference = Field(
        None, description="desired eta2 = d(pi)/dt directly (paper units), number or "
                          "formula in t, e.g. 'sin(t)' (paper Fig. 3)")
    barrier_delta: Real = Field(0.02, gt=0, description="delta of b = delta - eta2")
    tube: Real | None = Field(
        None, gt=0, description="Lemma 1's neighbourhood width delta_y [m]; default 0.8 x "
                                "the largest admissible width")
    gains: LocalGainsConfig = Field(default_factory=LocalGainsConfig)
    alpha: Real = Field(0.9, gt=0, le=1, description="finite-time exponent a3 in (0, 1]; "
                                                      "1 = linear law")
    slack_penalty: Real = Field(1000.0, gt=0, description="p of the CLF slack")
    sampled: Literal["emulation", "prediction"] = Field(
        "prediction", description="kappa_0 under a zero-order hold (integrator: fixed): "
        "'prediction' chooses the held inputs on the car's own model "
        "(docs/sampled_data.md); 'emulation' evaluates the continuous law at the samples")
    min_speed: Real = Field(0.02, ge=0, description="'prediction' keeps v_r + x5 >= "
                                                    "min_speed [m/s] between samples too")

    @model_validator(mode="after")
    def _one_reference(self):
        if self.speed_reference is not None and self.eta2_reference is not None:
            raise field_problem("eta2_reference", self.eta2_reference,
                                "give speed_reference [m/s] or eta2_reference, not both")
        return self

    def reference(self, formula_limits=None):
        """The :class:`~pathinvariant.control.speed_reference.SpeedReference`; a formula
        is parsed within ``formula_limits`` (the scenario's ``limits.formula()``)."""
        from pathinvariant.control.speed_reference import SpeedProfile, SpeedReference

        units = "eta2" if self.eta2_reference is not None else "m/s"
        value = self.eta2_reference if units == "eta2" else self.speed_reference
        value = self.nominal_speed if value is None else value
        if isinstance(value, str):
            value = SpeedProfile.expression(value, formula_limits)
        return SpeedReference(value, units=units)

    def resolved_tube(self, car, path) -> float:
        """``tube``, or 0.8 x ``path.max_tube(car)`` when not given [m]."""
        return float(self.tube) if self.tube is not None else 0.8 * path.max_tube(car)

    def build(self, car, path, control_period: float | None = None, latency: float = 0.0,
              servo=None, formula_limits=None, speed_loop=None, steer_schedule="nearest"):
        """kappa_0 for car and path: the continuous
        :class:`~pathinvariant.control.local.LocalController` (``sampled: emulation``, or
        no ``control_period``), or the
        :class:`~pathinvariant.control.sampled.SampledLocalController` designed for a hold
        of ``control_period`` [s] and commands acting ``latency`` [s] after the sample
        (``sampled: prediction``). With a ``servo`` (a
        :class:`~pathinvariant.car.SteeringServo`, the ``steer_angle`` interface) both
        return angle commands (emulation: :class:`~pathinvariant.control.sampled.
        ServoEmulation`). With a ``speed_loop`` the sampled design commands the speed
        (the emulated one gives a jerk, which the closed loop turns into the speed
        command). ``steer_schedule`` is the sampled design's (nearest or noise_shaping).
        A formula reference is parsed within ``formula_limits``."""
        continuous = self._continuous(car, path, formula_limits)
        from pathinvariant.control.sampled import SampledLocalController, ServoEmulation

        if self.sampled == "emulation" or control_period is None:
            return continuous if servo is None else ServoEmulation(continuous, servo)
        return SampledLocalController(continuous, control_period, latency=latency,
                                      min_speed=self.min_speed, servo=servo,
                                      speed_loop=speed_loop, steer_schedule=steer_schedule)

    def _continuous(self, car, path, formula_limits=None):
        from pathinvariant.control import FiniteTimeTransverseLaw, LocalController, SpeedFilter

        gains = self.gains
        return LocalController(
            car, path, self.nominal_speed, self.reference(formula_limits),
            transverse_law=FiniteTimeTransverseLaw(gains.transverse, self.alpha),
            speed_filter=SpeedFilter(
                barrier_delta=self.barrier_delta, clf_rate=gains.clf_rate,
                clf_coupling=gains.clf_coupling, barrier_rates=gains.barrier,
                slack_penalty=self.slack_penalty,
            ),
        )
