"""Local runs: the extended car under kappa_0 alone, from a start that meets Lemma 1.

:class:`LocalClosedLoop` is the flow-only hybrid system (C = the tube, no jumps) of the
car of paper eq. (dynamic_car_robot) under kappa_0, with the plant's steering saturation
(``Car.extended_rhs``). :func:`check_lemma1` tests the hypotheses of the paper's Lemma 1
at a start; :func:`run_local` simulates and returns a :class:`LocalRun` whose samples carry
every diagnostic of kappa_0 (recomputed at the stored samples, batched).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from pathinvariant.analysis.metrics import settle_time
from pathinvariant.car import EXTENDED_STATE_DIM, KINEMATIC_STATE_DIM, State
from pathinvariant.control.local import LocalControlResult
from pathinvariant.hybrid import HybridSolution, HybridSystem, simulate

__all__ = [
    "LocalClosedLoop",
    "Hypothesis",
    "check_lemma1",
    "extended_start",
    "LocalRun",
    "run_local",
]


class LocalClosedLoop(HybridSystem):
    """Flow-only closed loop x' = F_P(x, kappa_0(t, x)) on the tube C = {dist <= tube}.

    Parameters
    ----------
    controller : LocalController
    tube : float
        Width of Lemma 1's neighbourhood [m]; leaving it ends the solution
        (LEFT_FLOW_AND_JUMP_SETS): kappa_0's guarantees stop there.
    """

    def __init__(self, controller, tube: float, servo=None):
        self.controller = controller
        self.servo = servo  # steer_angle interface: u2 is the servo's angle command
        self.tube = float(tube)
        self._path = controller.path
        self._car = controller.car
        self._v_r = controller.nominal_speed
        if getattr(controller, "latency", 0.0) > 0:  # a sampled design predicts over it
            self.delayed_feedback = lambda t, x, pending: np.array(controller(t, x, pending))

    def feedback(self, t, x):
        """kappa_0(t, x) as the input vector (u1, u2)."""
        return np.array(self.controller(t, x))

    def flow_map_with_input(self, t, x, u):
        """F_P(x, u) with u held (the fixed-step integrator samples kappa_0 once a step)."""
        u1, u2 = u.tolist()
        return self._plant(x, u1, u2)

    def flow_map(self, t, x):
        """F_P(x, kappa_0(t, x)): continuous feedback (the adaptive integrator)."""
        u1, u2 = self.controller(t, x)
        return self._plant(x, u1, u2)

    def _plant(self, x, u1, u2):
        """F_P(x, u): ``Car.extended_rhs`` (paper eq. (dynamic_car_robot) with the
        steering saturation), on its plain-float path for one state."""
        if self.servo is not None:
            return self._car.servo_rhs(x, u1, u2, self._v_r, self.servo)
        return self._car.extended_rhs(x, u1, u2, self._v_r)

    def flow_guards(self, t, x):
        return np.array((self._path.distance(x[_POSITION]) - self.tube,))


_POSITION = slice(0, int(State.HEADING))  # (x1, x2); an int slice is cheaper than IntEnum


@dataclass(frozen=True)
class Hypothesis:
    """One hypothesis of Lemma 1 at the start: its name, whether it holds, and why."""

    name: str
    holds: bool
    message: str


def extended_start(initial_state, nominal_speed: float):
    """The 6-state start: (x1..x4) with x5 = 0 (speed v_r) and x6 = 0."""
    x4 = np.asarray(initial_state, dtype=float)
    if x4.shape != (KINEMATIC_STATE_DIM,):
        raise ValueError(f"initial_state: expected (x1, x2, x3, x4), got shape {x4.shape}")
    return np.concatenate([x4, [0.0, 0.0]])


def check_lemma1(controller, x0, tube: float) -> list[Hypothesis]:
    """The hypotheses of the paper's Lemma 1 at the extended start x0.

    i) x0 in the tube N_Gamma (distance < tube), ii) the heading condition
    <grad pi, (cos x3, sin x3)> > 0, iii) the velocity condition, which in the paper's
    eta2 units reads eta2 > delta (b(eta) < 0), together with v_r + x5 > 0, iv) the
    start in the barrier's second set S2 = {psi1 = b' + c1 b <= 0} (paper eq. (set-S2)):
    the high-order barrier keeps eta2 >= delta only from S1 n S2, and v) the
    linearization regular at x0.
    """
    x0 = np.asarray(x0, dtype=float)
    distance = float(controller.path.distance(x0[: State.HEADING]))
    ts = controller.linearization(x0)
    speed = controller.nominal_speed + x0[State.SPEED_OFFSET]
    delta = controller.speed_filter.barrier_delta
    gp_e = ts.decoupling_matrix[0][0]
    c1 = controller.speed_filter.barrier_rates[0]
    psi1 = -ts.eta[2] + c1 * (delta - ts.eta[1])  # b = delta - eta2, b' = -eta3
    return [
        Hypothesis("tube", distance < tube,
                   f"distance to the path {distance:.6g} m must be below the tube {tube:g} m"),
        Hypothesis("regular", ts.status == 0,
                   f"linearization at the start: {ts.status.message}"),
        Hypothesis("heading", bool(gp_e > 0),
                   f"heading condition <grad pi, (cos x3, sin x3)> = {gp_e:.6g} must be > 0"),
        Hypothesis("speed", bool(speed > 0 and ts.eta[1] > delta),
                   f"velocity condition: v_r + x5 = {speed:.6g} m/s must be > 0 and "
                   f"eta2 = {ts.eta[1]:.6g} must exceed barrier_delta = {delta:g}"),
        Hypothesis("barrier", bool(psi1 <= 0),
                   f"barrier set S2: psi1 = -eta3 + c1 (delta - eta2) = {psi1:.6g} must be "
                   f"<= 0 (eta3 = {ts.eta[2]:.6g}: eta2 is falling too fast towards delta)"),
    ]


@dataclass(frozen=True)
class LocalRun:
    """A local run: the hybrid solution, kappa_0's diagnostics at its samples, metrics.

    Attributes
    ----------
    solution : HybridSolution
    diagnostics : LocalControlResult
        Batched over the samples (arrays of shape (N,)).
    distance : ndarray (N,)
        Euclidean distance to the path [m].
    metrics : dict
        See :func:`local_metrics`.
    """

    solution: HybridSolution
    diagnostics: LocalControlResult
    distance: np.ndarray
    metrics: dict

    @property
    def success(self) -> bool:
        return bool(self.metrics["success"])


def run_local(controller, x0, duration: float, *, tube: float, integrator: str = "adaptive",
              dt: float | None = None, rtol: float = 1e-8, atol: float = 1e-10,
              max_step: float = math.inf, output_dt: float | None = None,
              control_period: float | None = None, control_delay: float = 0.0,
              servo=None, capture_tolerance: float = 1e-6, progress=None) -> LocalRun:
    """Simulate the car under kappa_0 from the extended state x0 for ``duration`` [s].

    ``integrator``, ``dt``, ``rtol``, ``atol``, ``max_step``, ``output_dt``,
    ``control_period``, ``control_delay`` and ``progress`` go to
    :func:`pathinvariant.hybrid.simulate` ("fixed" holds kappa_0 over each control
    period, the plant integrated at <= dt between samples).
    """
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (EXTENDED_STATE_DIM,):
        raise ValueError(f"x0: expected an extended state of shape (6,), got {x0.shape}")
    system = LocalClosedLoop(controller, tube, servo)
    started = time.perf_counter()
    solution = simulate(system, x0, (0.0, float(duration)), max_jumps=0,
                        integrator=integrator, dt=dt, rtol=rtol, atol=atol, max_step=max_step,
                        output_dt=output_dt, control_period=control_period,
                        control_delay=control_delay, progress=progress)
    wall = time.perf_counter() - started
    diagnostics = controller.evaluate(solution.t, solution.x)
    distance = np.asarray(controller.path.distance(solution.x[:, : State.HEADING]))
    metrics = local_metrics(controller, solution, diagnostics, distance, tube=tube,
                            capture_tolerance=capture_tolerance, wall_time_s=wall)
    return LocalRun(solution, diagnostics, distance, metrics)


def local_metrics(controller, solution, diagnostics, distance, *, tube, capture_tolerance,
                  wall_time_s) -> dict:
    """Metrics of a local run (every length in m, time in s, angle in rad).

    ``success``: the run reached its end (T_END), kappa_0 stayed defined and its QP
    feasible at every sample, eta2 stayed >= barrier_delta (to 1e-9), and the distance
    came down to ``capture_tolerance`` and stayed there (``settle_time``: from then on).
    ``capture_time`` is the first sample within ``capture_tolerance`` (an overshoot may
    cross the path before settling: see ``max_distance_after_capture``).
    """
    t, x = solution.t, solution.x
    captured = np.flatnonzero(distance <= capture_tolerance)
    capture_time = float(t[captured[0]]) if captured.size else None
    after = distance[captured[0]:] if captured.size else np.array([])
    speed = controller.nominal_speed + x[:, State.SPEED_OFFSET]
    eta2 = np.asarray(diagnostics.eta[1])
    qp_status = np.asarray(diagnostics.speed.status)
    status = np.asarray(diagnostics.status)
    limited = np.asarray(diagnostics.steer_limited, dtype=bool)
    steer = x[:, State.STEER]
    delta = controller.speed_filter.barrier_delta
    dt = np.diff(t)
    limited_time = float(np.sum(dt[limited[:-1]])) if t.size > 1 else 0.0
    max_after = float(after.max()) if after.size else None
    settled_at = settle_time(t, distance, capture_tolerance)
    success = bool(
        solution.termination_cause.success
        and not np.any(status != 0)
        and np.nanmin(eta2) >= delta - 1e-9
        and settled_at is not None
    )
    return {
        "success": success,
        "termination_cause": solution.termination_cause.value,
        "message": solution.message,
        "duration": float(t[-1] - t[0]),
        "samples": int(t.size),
        "tube": float(tube),
        "capture_tolerance": float(capture_tolerance),
        "initial_distance": float(distance[0]),
        "final_distance": float(distance[-1]),
        "capture_time": capture_time,
        "max_distance_after_capture": max_after,
        "settle_time": settled_at,
        "max_abs_xi1_after_capture": (float(np.abs(diagnostics.xi[0][captured[0]:]).max())
                                      if captured.size else None),
        "min_eta2": float(np.nanmin(eta2)),
        "barrier_delta": delta,
        "min_speed": float(speed.min()),
        "max_speed": float(speed.max()),
        "max_abs_steer": float(np.abs(steer).max()),
        "steer_limit": controller.car.max_steer,
        "steer_limit_binding_samples": int(limited.sum()),
        "steer_limit_binding_time_s": limited_time,
        "singular_steps": int(np.sum(status == 1)),
        "qp_infeasible_steps": int(np.sum(qp_status != 0)),
        "max_slack": float(np.nanmax(np.asarray(diagnostics.speed.slack))),
        "wall_time_s": float(wall_time_s),
    }
