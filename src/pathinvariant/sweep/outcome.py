"""Each run judged against the paper: the claims of Theorem 1 and Lemma 1, one by one,
a robustness margin for each, and one class for the outcome with a reason.

Claims (:data:`CLAIMS`), each True (met), False (failed) or None (does not apply):

============================  ====================================================  =====
claim                         met when                                              margin
============================  ====================================================  =====
``complete``                  the solution reached t_end (Theorem 1: complete)      t_reached - t_end [s]
``at_most_two_jumps``         jumps <= 2 (Theorem 1, without noise; the switch      2 - jumps
                              into the terminal phase not counted)
``converged``                 on the path over the final window, in kappa_0         log10(tol / max distance in it)
``invariant``                 once on the path (xi1, xi2, xi3 within tol of 0) in   log10(tol / max distance after)
                              the last stretch of kappa_0, the distance stays <= tol
``no_collision``              the obstacle clearance stayed > 0                     min clearance [m]
``inside_workspace``          every sample inside the workspace                     min workspace clearance [m]
``steer_within_limit``        \\|x4\\| <= max_steer                                   max_steer - max \\|x4\\| [rad]
``speed_positive_local``      v_r + x5 > 0 under kappa_0 (Lemma 1)                  min v_r + x5 [m/s]
``barrier_local``             eta2 >= delta under kappa_0 (Lemma 1's barrier)       min eta2 - delta
============================  ====================================================  =====

A margin is >= 0 where the claim is met and <= 0 where it fails (0 at the edge; the
verdict is the claim's boolean, the margin ranks how close a run came); the falsifier
minimizes it.

The outcome's class (:data:`OUTCOMES`, checked in that order) names the first cause,
and its reason names the hypothesis of the paper that failed, where there is one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CLAIMS", "OUTCOMES", "Outcome", "judge_run", "judge_failure"]

#: claim -> what it says (Theorem 1 and Lemma 1 of the paper)
CLAIMS = {
    "complete": "the hybrid solution is complete (reaches the end of the horizon)",
    "at_most_two_jumps": "at most two jumps (Theorem 1, without noise)",
    "converged": "on the path (within capture_tolerance) over the final window, in kappa_0",
    "invariant": "once on the path under kappa_0, it stays on it (path invariance)",
    "no_collision": "obstacles never touched",
    "inside_workspace": "never outside the workspace",
    "steer_within_limit": "|x4| <= max_steer",
    "speed_positive_local": "v_r + x5 > 0 under kappa_0 (Lemma 1)",
    "barrier_local": "eta2 >= delta under kappa_0 (Lemma 1's barrier b <= 0)",
}

#: class -> (what it means, the hypothesis or part that failed); order = priority
OUTCOMES = {
    "ok": ("every claim of Theorem 1 and Lemma 1 held", None),
    "invalid_start": ("the start is not one Theorem 1 covers (in X_u, outside the "
                      "workspace, or refused by the scenario checks)", "x0 in the free space"),
    "error": ("the run raised an exception (a bug: please report it)", None),
    "no_plan_exists": ("no first plan: the planner's search ended without a way into "
                       "X_f (every branch retired: a car boxed in closer than its turning "
                       "radius, or a forward-only one facing an obstacle or edge, has none)",
                       "Problem 2 solvable from x0 (Theorem 1's kappa_1 exists)"),
    "cannot_stop": ("no first plan: the car starts moving towards the unsafe set closer "
                    "than it can stop (its braking roll touches X_u with the steering held "
                    "or at full lock either way)", "Problem 2 solvable from x0 at its speed"),
    "roll_not_planned": ("no first plan: the only plan reverses first, and the car's "
                         "braking roll with the steering held touches X_u (a steered roll "
                         "would keep clear; the planner does not plan the roll)",
                         "Problem 2 solved by kappa_1"),
    "planner_budget": ("no first plan within the planner's budget (raise "
                       "planner.max_iterations)", "Problem 2 solved by kappa_1"),
    "planner_failed": ("the first plan failed its validation or the backend failed",
                       "Problem 2 solved by kappa_1"),
    "numerical": ("numerical trouble: non-finite values, a failed solver, an infeasible "
                  "QP or a singular decoupling matrix", "the linearization regular, the QP "
                  "feasible"),
    "collision": ("touched an obstacle", "plans collision-free and tracked (kappa_1)"),
    "left_workspace": ("left the workspace", "plans inside the workspace and tracked"),
    "path_end": ("kappa_0 reached the end of an open path", "the path is closed or "
                 "unbounded (Assumption 1)"),
    "replan_loop": ("the supervisor stopped replanning after max_replans overdue replans "
                    "and braked the car to rest", "Assumption 3 (the tracker reaches X_f) "
                    "and Problem 2 solvable from every state kappa_1 reaches"),
    "replan_failed": ("a replan failed", "Problem 2 solvable from every state kappa_1 "
                      "reaches"),
    "assumption3": ("kappa_1 did not bring the car into T10 by its plan's end, or the "
                    "car strayed tracking_bound from its plan: it replanned",
                    "Assumption 3 (the tracker reaches X_f)"),
    "steer_limit": ("|x4| exceeded max_steer", "the physical steering limit"),
    "speed": ("speed or barrier condition broken under kappa_0", "Lemma 1's velocity "
              "condition (v_r + x5 > delta)"),
    "too_many_jumps": ("more than two jumps", "Theorem 1's bound on the jumps"),
    "incomplete": ("the simulation stopped before t_end", "completeness of solutions"),
    "not_captured": ("ended in kappa_1: did not reach the path within the horizon "
                     "(raise simulation.duration)", None),
    "residual": ("on the path but the distance rose above the tolerance again (the "
                 "sampled-data residual of held kappa_0)", "continuous kappa_0 (Lemma 1 "
                 "is for continuous time)"),
    "not_stopped": ("the terminal phase did not bring the car to rest on the path at "
                    "the end of the open path (a start near the end: kappa_end took over "
                    "before kappa_0 had settled the car on the path)", None),
    "not_settled": ("ended in kappa_0 but came onto the path late (raise "
                    "simulation.duration)", None),
}

_NO_PLAN = {"invalid start state": "no_plan_exists",
            "start in unsafe set X_u": "no_plan_exists",
            "the car cannot stop before X_u": "cannot_stop",
            "the roll before reversing touches X_u": "roll_not_planned",
            "target set has no point in the free workspace": "no_plan_exists",
            "iteration budget exhausted": "planner_budget",
            "time budget exhausted": "planner_budget",
            # every reachable vertex retired: the search found no way out (e.g. a
            # forward-only car facing the unsafe set), not a budget that ran out
            "every vertex of the search tree is retired": "no_plan_exists"}


@dataclass(frozen=True)
class Outcome:
    """The verdict on one sample: its class, a reason, and every claim with its margin."""

    outcome: str
    reason: str
    claims: dict  #: claim -> True, False or None (does not apply)
    margins: dict  #: claim -> float or None

    @property
    def failed(self) -> list[str]:
        return [name for name, held in self.claims.items() if held is False]

    @property
    def met(self) -> list[str]:
        return [name for name, held in self.claims.items() if held is True]


def _log_ratio(tolerance: float, value: float) -> float:
    """log10(tolerance / value): >= 0 where value <= tolerance (+inf at value 0)."""
    if value <= 0:
        return math.inf
    return math.log10(tolerance / value)


def _after_on_path(table: dict, tolerance: float) -> float | None:
    """Largest distance to the path after the car was *on* it in the run's last stretch of
    kappa_0: from the first sample whose transverse state (xi1, xi2, xi3) is within
    ``tolerance`` of 0 (a crossing of the path with xi2 != 0 is not being on it). None if
    the run did not end in kappa_0 or never got on the path."""
    from pathinvariant.supervisor.switching import LOCAL, TERMINAL

    q = table["q"].astype(int)
    on_path_modes = (q == LOCAL) | (q == TERMINAL)
    if not on_path_modes[-1]:
        return None
    not_local = np.flatnonzero(~on_path_modes)
    first = int(not_local[-1]) + 1 if not_local.size else 0
    xi = np.abs(np.column_stack([table["xi1"], table["xi2"], table["xi3"]])[first:])
    on = np.flatnonzero(np.all(xi <= tolerance, axis=1))
    return float(table["distance"][first + on[0]:].max()) if on.size else None


def _claims(metrics, table: dict, workspace, horizon: float) -> tuple[dict, dict]:
    m = metrics
    local_ran = m.min_speed_local is not None
    after = _after_on_path(table, m.capture_tolerance)
    jumps = m.jumps - (1 if m.terminal_time is not None else 0)  # Theorem 1's jumps
    claims = {
        "complete": m.termination_cause == "t_end",
        "at_most_two_jumps": None if m.noise else jumps <= 2,
        "converged": None if m.noise else bool(m.converged),
        "invariant": None if (m.noise or after is None) else after <= m.capture_tolerance,
        "no_collision": bool(m.min_obstacle_clearance > 0),
        "inside_workspace": None if workspace is None else not m.left_workspace,
        "steer_within_limit": bool(m.max_abs_steer <= m.steer_limit),
        "speed_positive_local": bool(m.min_speed_local > 0) if local_ran else None,
        "barrier_local": (bool(m.min_eta2_local >= m.barrier_delta)
                          if local_ran and m.min_eta2_local is not None else None),
    }
    workspace_margin = None
    if workspace is not None:
        points = np.column_stack([table["x1"], table["x2"]])
        workspace_margin = float(np.min(workspace.clearance(points)))
    margins = {
        "complete": float(m.duration - horizon) if not claims["complete"] else 0.0,
        "at_most_two_jumps": None if m.noise else float(2 - jumps),
        "converged": (None if m.noise else
                      _log_ratio(m.capture_tolerance, m.max_distance_final_window)),
        "invariant": (None if claims["invariant"] is None
                      else _log_ratio(m.capture_tolerance, after)),
        "no_collision": float(m.min_obstacle_clearance),
        "inside_workspace": workspace_margin,
        "steer_within_limit": float(m.steer_limit - m.max_abs_steer),
        "speed_positive_local": float(m.min_speed_local) if local_ran else None,
        "barrier_local": (float(m.min_eta2_local - m.barrier_delta)
                          if claims["barrier_local"] is not None else None),
    }
    # a verdict and its margin agree: a failed claim's margin is at most 0 (e.g. a small
    # distance over a final window that was not all in kappa_0)
    for name, held in claims.items():
        if held is False and margins[name] is not None:
            margins[name] = min(margins[name], 0.0)
    return claims, margins


def _reason(name: str, detail: str) -> str:
    text, hypothesis = OUTCOMES[name]
    reason = f"{text}: {detail}" if detail else text
    return reason + (f" [violated: {hypothesis}]" if hypothesis and name != "ok" else "")


def _classify(m, claims: dict, margins: dict) -> tuple[str, str]:
    """The first cause of a run's failure, in the order of :data:`OUTCOMES`."""
    if (m.termination_cause in ("not_finite", "solver_failure", "left_flow_and_jump_sets",
                                "initial_state_outside") or m.non_finite_inputs
            or m.qp_infeasible_samples or m.singular_samples):
        return "numerical", (f"termination {m.termination_cause}, {m.non_finite_inputs} "
                             f"non-finite inputs, {m.qp_infeasible_samples} infeasible QPs, "
                             f"{m.singular_samples} singular samples")
    if claims["no_collision"] is False:
        return "collision", f"min obstacle clearance {m.min_obstacle_clearance:.3g} m"
    if claims["inside_workspace"] is False:
        return "left_workspace", ""
    if m.path_end_reached:
        return "path_end", ""
    if m.replan_loop:
        return "replan_loop", f"{m.overdue_replans} overdue replans: {m.replan_loop_cause}"
    if m.failed_plans:
        return "replan_failed", f"{m.failed_plans} failed: {m.planner_message}"
    if m.overdue_replans > m.off_plan_replans:  # a replan of an overdue plan
        strayed = m.off_plan_replans
        return "assumption3", (f"{m.overdue_replans} replan(s), {strayed} of them because the "
                               "car strayed supervisor.tracking_bound from its plan, "
                               f"{m.jumps} jumps")
    if claims["steer_within_limit"] is False:
        return "steer_limit", f"max |x4| = {m.max_abs_steer:.6g} > {m.steer_limit:g} rad"
    if claims["speed_positive_local"] is False or claims["barrier_local"] is False:
        return "speed", (f"min v_r + x5 = {m.min_speed_local:.3g} m/s, min eta2 = "
                         f"{m.min_eta2_local:.3g} (delta {m.barrier_delta:g})")
    if claims["at_most_two_jumps"] is False:
        return "too_many_jumps", f"{m.jumps} jumps, {m.mode_switches} mode switches"
    if claims["complete"] is False:
        return "incomplete", f"{m.termination_cause} at t = {m.duration:.3g} s: {m.message}"
    if m.final_mode == "kappa_1":
        return "not_captured", f"final distance {m.final_distance:.3g} m"
    if claims["invariant"] is False:
        largest = m.capture_tolerance * 10 ** -margins["invariant"]
        return "residual", f"the distance reached {largest:.3g} m after the car was on the path"
    if claims["converged"] is False and m.final_mode == "kappa_end" and not m.stopped_at_end:
        return "not_stopped", (
            f"at t_end {m.distance_at_rest:.3g} m from the end point at "
            f"{abs(m.speed_at_end):.3g} m/s, {m.final_distance:.3g} m from the path (tolerance "
            f"{m.capture_tolerance:g} m); the stop began at {m.terminal_time:.3g} s, "
            f"{m.terminal_time - (m.capture_time or 0.0):.3g} s after the capture")
    if claims["converged"] is False:
        settled = ("never within the tolerance" if m.settle_time is None
                   else f"within the tolerance from {m.settle_time:.3g} s")
        return "not_settled", (f"{settled}, the final window starts at "
                               f"{m.final_window_start:.3g} s; final distance "
                               f"{m.final_distance:.3g} m")
    if m.off_plan_replans:  # Assumption 3 enforced, and every claim held
        return "ok", (f"{m.off_plan_replans} replan(s) because the car strayed "
                      "supervisor.tracking_bound from its plan")
    return "ok", ""


def judge_run(run) -> Outcome:
    """The :class:`Outcome` of a finished :class:`~pathinvariant.pipeline.Run`."""
    workspace = run.setup.unsafe_set.workspace
    horizon = float(run.scenario.simulation.duration)
    claims, margins = _claims(run.metrics, run.table, workspace, horizon)
    name, detail = _classify(run.metrics, claims, margins)
    return Outcome(name, _reason(name, detail), claims, margins)


def judge_failure(exc, horizon: float) -> Outcome:
    """The :class:`Outcome` of a sample whose run raised ``exc``: a PlanningError (no
    first plan: Algorithm 1 cannot start, so ``complete`` fails), a ScenarioError
    (the start is not admissible) or anything else (``error``)."""
    from pathinvariant.pipeline import PlanningError
    from pathinvariant.scenarios.base import ScenarioError

    claims = dict.fromkeys(CLAIMS)
    margins = dict.fromkeys(CLAIMS)
    if isinstance(exc, PlanningError):
        reason = exc.result.reason
        name = _NO_PLAN.get(getattr(reason, "value", None), "planner_failed")
        claims["complete"] = False
        margins["complete"] = -float(horizon)
        return Outcome(name, _reason(name, exc.result.message), claims, margins)
    if isinstance(exc, ScenarioError):
        return Outcome("invalid_start", _reason("invalid_start", "; ".join(exc.problems)),
                       claims, margins)
    return Outcome("error", _reason("error", f"{type(exc).__name__}: {exc}"), claims,
                   margins)
