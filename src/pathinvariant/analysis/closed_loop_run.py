"""A closed-loop run from a scenario: build the hybrid closed loop, plan, simulate,
measure. No figures here (see :mod:`pathinvariant.viz.closed_loop_plots`).

The pieces come from their own modules: the car, path and unsafe set from the scenario,
kappa_0 from ``local_controller``, the planner and pure pursuit (kappa_1) from
``planner`` / ``tracker``, the hysteresis from ``supervisor``, measurement noise from
``noise`` and the integrator from ``simulation``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from pathinvariant.analysis.local_run import check_lemma1, extended_start
from pathinvariant.analysis.metrics import settle_time
from pathinvariant.car import State
from pathinvariant.hybrid import HybridSolution, TerminationCause, simulate
from pathinvariant.supervisor.closed_loop import HYBRID_STATE_DIM, ClosedLoop, Memory, PlanBook
from pathinvariant.supervisor.noise import MeasurementNoise
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, SwitchingRule

__all__ = ["PlanningError", "ClosedLoopRun", "build_closed_loop", "run_closed_loop",
           "closed_loop_metrics", "CAPTURE_TOLERANCE"]

#: distance [m] below which the car counts as on the path (the issue's 1e-6 m)
CAPTURE_TOLERANCE = 1e-6


def plan_seed(root_seed: int, index: int) -> int:
    """Seed of replan number ``index`` (0 = the first plan), split from the root seed."""
    return int(np.random.SeedSequence([int(root_seed), int(index)]).generate_state(1)[0])


def plan_then_path(plan, path, extension: float, spacing: float = 0.02):
    """Positions and speeds for kappa_1: the plan, then the path ahead of its end.

    The paper's Assumption 3 takes the plan x' on [0, inf); a planner returns it on
    [0, T] and ends in X_f, near the path and along it. Continuing along the path for
    ``extension`` metres [m] (at the plan's last speed) gives pure pursuit something
    sensible to track while the car settles into T10, instead of a straight line off
    the path. Open paths stop at their end.
    """
    positions = plan.states[:, : State.HEADING]
    speeds = plan.inputs[:, 0]
    if extension <= 0:
        return positions, speeds
    end = positions[-1]
    lam0 = float(path.project(end))
    lam_speed = max(float(path.speed(lam0)), 1e-9)  # [m per unit of lam]
    n = max(int(math.ceil(extension / spacing)), 2)
    lam = lam0 + np.linspace(0.0, extension / lam_speed, n)[1:]
    domain = path.domain
    if not domain.periodic:
        lam = lam[lam <= domain.lam_max]
    if lam.size == 0:
        return positions, speeds
    ahead = np.asarray(path.point(lam))
    return (np.vstack([positions, ahead]),
            np.concatenate([speeds, np.full(len(ahead), speeds[-1])]))


@dataclass(frozen=True)
class ClosedLoopSetup:
    """Everything a closed-loop run is made of, built and checked from a scenario."""

    scenario: object
    car: object
    path: object
    unsafe_set: object
    local_controller: object
    rule: SwitchingRule
    system: ClosedLoop
    x0: np.ndarray  # the 6-state start
    z0: np.ndarray  # the hybrid start (x, q, plan memory)
    tube: float
    dt: float | None  # fixed step [s], None for adaptive


def build_closed_loop(scenario, *, rule: SwitchingRule | None = None) -> ClosedLoopSetup:
    """Build and check the closed loop of ``scenario``.

    ``rule`` replaces the switching rule built from the ``supervisor`` section (for
    experiments, e.g. the plain threshold ``SwitchingRule(..., hysteresis=False)``).

    Raises
    ------
    ScenarioError
        With one line per problem: the tube against the turning radius and 1/K_max,
        obstacles inside the tube, a start outside the workspace or inside an obstacle,
        noise with the adaptive integrator.
    """
    from pathinvariant.control.pure_pursuit import PurePursuit
    from pathinvariant.planning.planner import plan_motion
    from pathinvariant.scenarios import ScenarioError, check_scenario

    car = scenario.build_car()
    path = scenario.build_path()
    unsafe = scenario.build_unsafe_set()
    local = scenario.local_controller
    tube = local.resolved_tube(car, path)
    problems = check_scenario(scenario, tube=tube)
    sim = scenario.simulation
    noise_cfg = scenario.noise
    if noise_cfg.active and sim.integrator != "fixed":
        problems.append(
            "noise: measurement noise needs simulation.integrator: fixed (sampled-data "
            "control); got integrator: adaptive"
        )
    sup = scenario.supervisor
    planner_cfg = scenario.planner
    # the plan must end where kappa_0 may take over: X_f inside D_1 (T10 and the
    # heading band), or kappa_1 delivers the car where the supervisor cannot switch
    if planner_cfg.target_distance >= sup.c10 * tube:
        problems.append(
            f"planner.target_distance = {planner_cfg.target_distance:g} m: expected below "
            f"supervisor.c10 * tube = {sup.c10 * tube:.4g} m (the plan must end in T10)"
        )
    if planner_cfg.target_heading >= sup.heading_enter:
        problems.append(
            f"planner.target_heading = {planner_cfg.target_heading:g} rad: expected below "
            f"supervisor.heading_enter = {sup.heading_enter:g} rad"
        )
    if problems:
        raise ScenarioError(problems)
    rule = rule or SwitchingRule(tube=tube, c0=sup.c0, c10=sup.c10, heading_enter=sup.heading_enter,
                         heading_exit=sup.heading_exit, speed_enter=sup.speed_enter,
                         speed_exit=sup.speed_exit)
    kappa_0 = local.build(car, path, scenario.limits.formula())
    tracker_cfg = scenario.tracker

    workspace = unsafe.workspace

    def planner(start, index):
        # plans start from the measured state; noise can put a start that lies on the
        # workspace edge outside it, where the true car cannot be: clip it back
        if workspace is not None:
            start = start.copy()
            start[:2] = np.clip(start[:2], workspace.lower, workspace.upper)
        return plan_motion(car, unsafe, path, start, planner_cfg,
                           seed=plan_seed(planner_cfg.seed, index))

    def make_tracker(plan):
        positions, speeds = plan_then_path(plan, path, tracker_cfg.path_extension)
        return PurePursuit(car, positions, speeds,
                           lookahead_gain=tracker_cfg.lookahead_gain,
                           min_lookahead=tracker_cfg.min_lookahead,
                           steer_gain=tracker_cfg.steer_gain,
                           steer_rate_limit=tracker_cfg.steer_rate_limit,
                           search_window=tracker_cfg.search_window)

    dt = sim.step
    noise = None
    if noise_cfg.active:
        noise = MeasurementNoise(noise_cfg.position, noise_cfg.heading, noise_cfg.steer,
                                 sample_period=dt, duration=sim.duration, seed=noise_cfg.seed)
    system = ClosedLoop(car, path, kappa_0, PlanBook(planner, make_tracker), rule,
                        local.nominal_speed, noise=noise, replan_after=sup.replan_after)
    x0 = extended_start(scenario.initial_state_vector(), local.nominal_speed)
    # Algorithm 1 starts in kappa_0 only where Lemma 1 holds at the (measured) start
    seen = system.measured(0.0, np.concatenate([x0, np.zeros(HYBRID_STATE_DIM - len(x0))]))
    lemma1 = all(h.holds for h in check_lemma1(kappa_0, seen[: len(x0)], tube))
    z0 = system.initial_state(x0, local_allowed=lemma1)
    return ClosedLoopSetup(scenario, car, path, unsafe, kappa_0, rule, system, x0, z0, tube,
                           dt)


class PlanningError(RuntimeError):
    """The motion planner found no plan from the start; ``result`` says why."""

    def __init__(self, result):
        self.result = result
        super().__init__(
            f"motion planning failed ({result.status.value}, {result.reason.value}): "
            f"{result.message}"
        )


@dataclass(frozen=True)
class ClosedLoopRun:
    """A finished closed-loop run: its setup, hybrid solution, plans and metrics."""

    setup: ClosedLoopSetup
    solution: HybridSolution
    plans: list  # PlannerResult of every plan, in order
    diagnostics: dict  # per-sample arrays: distance, xi, eta, speed, ...
    metrics: dict

    @property
    def success(self) -> bool:
        return bool(self.metrics["success"])


def run_closed_loop(setup: ClosedLoopSetup, *, duration: float | None = None,
                    progress=None) -> ClosedLoopRun:
    """Plan (if the start needs kappa_1), simulate the closed loop and measure it.

    Raises
    ------
    PlanningError
        When the first plan fails (Algorithm 1 cannot start); it carries the
        PlannerResult. A failed *re*plan does not raise: kappa_1 brakes to a stop and
        the metrics report the failure.
    """
    scenario = setup.scenario
    sim = scenario.simulation
    horizon = float(sim.duration if duration is None else duration)
    clock = time.perf_counter()
    system = setup.system
    z0 = setup.z0
    first = None
    if int(z0[Memory.MODE]) == GLOBAL:
        first = system.plans.result(z0[Memory.PLAN_X1:Memory.PLAN_X1 + 4],
                                    int(z0[Memory.PLAN_COUNT]))
    if first is not None and not first:
        raise PlanningError(first)
    options = {"max_jumps": sim.max_jumps}
    if sim.integrator == "fixed":
        options.update(integrator="fixed", dt=setup.dt)
    else:
        options.update(integrator="adaptive", rtol=sim.rtol, atol=sim.atol)
        if sim.max_step is not None:
            options["max_step"] = sim.max_step
    if sim.output_dt is not None:
        options["output_dt"] = sim.output_dt
    solution = simulate(system, z0, (0.0, horizon), progress=progress, **options)
    plans = system.plans.results()
    diagnostics = closed_loop_diagnostics(setup, solution)
    metrics = closed_loop_metrics(setup, solution, plans, diagnostics,
                                  wall_time_s=time.perf_counter() - clock)
    return ClosedLoopRun(setup, solution, plans, diagnostics, metrics)


def closed_loop_diagnostics(setup: ClosedLoopSetup, solution: HybridSolution) -> dict:
    """Per-sample quantities, computed once in batch after the run."""
    x = solution.x[:, : Memory.MODE]
    q = solution.x[:, Memory.MODE].astype(int)
    path = setup.path
    positions = x[:, : State.HEADING]
    distance = np.asarray(path.distance(positions), dtype=float)
    with np.errstate(all="ignore"):
        ts = setup.local_controller.linearization(x)
    xi = np.asarray(ts.xi, dtype=float).T
    eta = np.asarray(ts.eta, dtype=float).T
    speed = setup.local_controller.nominal_speed + x[:, State.SPEED_OFFSET]
    u = solution.u if solution.u is not None else np.full((len(x), 2), np.nan)
    clearance = np.asarray(setup.unsafe_set.obstacle_clearance(positions), dtype=float)
    workspace = setup.unsafe_set.workspace
    inside = (np.asarray(workspace.contains(positions), dtype=bool) if workspace is not None
              else np.ones(len(x), dtype=bool))
    return {"q": q, "distance": distance, "xi": xi, "eta": eta, "speed": speed,
            "u": np.asarray(u, dtype=float), "obstacle_clearance": clearance,
            "in_workspace": inside}


def _switch_times(solution: HybridSolution, q: np.ndarray, into: int) -> list[float]:
    """Times of the jumps into mode ``into`` (jump_indices are pre-jump samples)."""
    return [float(solution.t[i]) for i in solution.jump_indices if q[i + 1] == into]


def closed_loop_metrics(setup: ClosedLoopSetup, solution: HybridSolution, plans: list,
                        diagnostics: dict, *, wall_time_s: float) -> dict:
    """The figures of a run (Theorem 1's claims in numbers)."""
    t = solution.t
    q = diagnostics["q"]
    distance = diagnostics["distance"]
    speed = diagnostics["speed"]
    x = solution.x
    into_local = _switch_times(solution, q, LOCAL)
    started_local = bool(q[0] == LOCAL)
    capture_time = 0.0 if started_local else (into_local[0] if into_local else None)
    last_local = None
    if q[-1] == LOCAL:
        last_local = into_local[-1] if into_local else 0.0
    after = t >= last_local if last_local is not None else np.zeros(len(t), dtype=bool)
    # settle: the first time after the last switch into kappa_0 from which the distance
    # stays <= CAPTURE_TOLERANCE to the end (finite-time convergence, Lemma 1)
    settled_at = (settle_time(t, distance, CAPTURE_TOLERANCE, int(np.argmax(after)))
                  if after.any() else None)
    settled = t >= settled_at if settled_at is not None else np.zeros(len(t), dtype=bool)
    local = q == LOCAL
    clearance = diagnostics["obstacle_clearance"]
    planner_failed = any(not p for p in plans)
    final_distance = float(distance[-1])
    converged = bool(q[-1] == LOCAL and final_distance <= CAPTURE_TOLERANCE)
    collision = bool(np.any(clearance <= 0) or not np.all(diagnostics["in_workspace"]))
    # the end of an open path reached under kappa_0 (the paper's curves have no end)
    domain = setup.path.domain
    path_end_reached = False
    if not domain.periodic and local.any():
        lam = np.asarray(setup.path.project(x[local, : State.HEADING]))
        path_end_reached = bool(np.any(np.minimum(np.abs(lam - domain.lam_min),
                                                  np.abs(lam - domain.lam_max)) < 1e-6))
    eta2 = diagnostics["eta"][:, 1]
    u = diagnostics["u"]
    return {
        "success": bool(solution.termination_cause is TerminationCause.T_END
                        and not collision and not planner_failed),
        "converged": converged,
        "termination_cause": solution.termination_cause.value,
        "message": solution.message,
        "duration": float(t[-1]),
        "samples": int(len(t)),
        "tube": setup.tube,
        "jumps": int(solution.jump_count),
        "jump_times": [float(v) for v in solution.jump_times],
        "mode_switches": int(np.sum(np.diff(q) != 0)),
        "switches_into_local": into_local,
        # replans while q stayed 1: the car missed T10 by the plan's end (Assumption 3)
        "overdue_replans": int(sum(1 for i in solution.jump_indices if q[i] == q[i + 1])),
        "initial_mode": "kappa_0" if started_local else "kappa_1",
        "final_mode": "kappa_0" if q[-1] == LOCAL else "kappa_1",
        "capture_time": capture_time,
        "settle_time": settled_at,
        "final_distance": final_distance,
        "max_distance_after_capture": (float(distance[after].max()) if after.any() else None),
        "max_distance_after_settle": (float(distance[settled].max()) if settled.any()
                                      else None),
        "min_obstacle_clearance": float(clearance.min()) if len(clearance) else math.inf,
        "collision": collision,
        "path_end_reached": bool(path_end_reached),
        "left_workspace": bool(not np.all(diagnostics["in_workspace"])),
        "max_abs_steer": float(np.max(np.abs(x[:, State.STEER]))),
        "steer_limit": setup.car.max_steer,
        "min_speed_local": float(speed[local].min()) if local.any() else None,
        "min_eta2_local": float(np.nanmin(eta2[local])) if local.any() else None,
        "min_speed": float(speed.min()),
        "non_finite_inputs": int(np.sum(~np.isfinite(u).all(axis=1))),
        "planner": {
            "status": plans[0].status.value if plans else None,
            "reason": plans[0].reason.value if plans else None,
            "message": plans[0].message if plans else None,
            "time_s": float(sum(p.statistics.time_s for p in plans)),
            "plans": len(plans),
            "replans": max(len(plans) - 1, 0),  # every plan after the first
            "failed": int(sum(1 for p in plans if not p)),
            "algorithm": plans[0].algorithm if plans else None,
        },
        "noise": bool(setup.system.noise is not None),
        "wall_time_s": float(wall_time_s),
    }
