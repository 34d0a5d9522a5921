"""Assembly: a scenario becomes the closed loop of Algorithm 1.

:func:`build_closed_loop` builds the car, the path, the unsafe set, kappa_0, the
planner and pure pursuit (kappa_1), the hysteresis rule and the measurement noise from
one scenario, once, and returns them with the hybrid start z0. One system serves every
start: Algorithm 1 starts in kappa_0 where Lemma 1 holds at the (measured) start, and
in kappa_1 with plan 0 otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pathinvariant.scenarios.base import ScenarioError

__all__ = ["ClosedLoopSetup", "ScenarioParts", "build_closed_loop", "build_parts", "plan_seed"]


def plan_seed(root_seed: int, index: int) -> int:
    """Seed of replan number ``index`` (0 = the first plan), split from the root seed."""
    return int(np.random.SeedSequence([int(root_seed), int(index)]).generate_state(1)[0])


@dataclass(frozen=True)
class ClosedLoopSetup:
    """Everything a closed-loop run is made of, built and checked from a scenario.

    Attributes
    ----------
    scenario : Scenario
    car, path, unsafe_set : the world
    local_controller : LocalController
        kappa_0.
    rule : SwitchingRule
        The hysteresis thresholds (U0, T10 and the heading and speed bands).
    system : ClosedLoop
        The hybrid system H.
    x0 : ndarray (6,)
        The extended start.
    z0 : ndarray
        The hybrid start (x0, q, plan memory).
    tube : float
        n_c [m].
    lemma1 : list of Hypothesis
        Lemma 1's hypotheses at the measured start.
    """

    scenario: object
    car: object
    path: object
    unsafe_set: object
    local_controller: object
    rule: object
    system: object
    x0: np.ndarray
    z0: np.ndarray
    tube: float
    lemma1: tuple


@dataclass(frozen=True)
class ScenarioParts:
    """The parts of a scenario's closed loop that do not depend on its start or seeds:
    the car, the path, the unsafe set, the tube n_c and kappa_0 (none of them changes
    once built). A sweep builds them once for the runs of one scenario
    (:func:`pathinvariant.pipeline.run_many`) instead of once per start."""

    car: object
    path: object
    unsafe_set: object
    tube: float
    local_controller: object


def _world(scenario) -> tuple:
    """(car, path, unsafe set, tube) of a scenario (ScenarioError for a tube that
    cannot be)."""
    car = scenario.build_car()
    path = scenario.build_path()
    unsafe = scenario.build_unsafe_set()
    try:
        tube = scenario.local_controller.resolved_tube(car, path)
    except ValueError as exc:
        raise ScenarioError([str(exc)]) from None
    return car, path, unsafe, tube


def _kappa_0(scenario, car, path):
    """kappa_0 for the hold of the control period (sampled: prediction) or the continuous
    law (emulated; adaptive runs); a latency is predicted over by the closed loop."""
    actuators = scenario.actuators
    return scenario.local_controller.build(
        car, path, scenario.simulation.step, 0.0, actuators.servo(),
        formula_limits=scenario.limits.formula(), speed_loop=actuators.speed_loop(),
        steer_schedule=actuators.resolved_steer_schedule())


def build_parts(scenario) -> ScenarioParts:
    """The :class:`ScenarioParts` of ``scenario`` (ScenarioError as
    :func:`build_closed_loop` raises it for them)."""
    car, path, unsafe, tube = _world(scenario)
    return ScenarioParts(car, path, unsafe, tube, _kappa_0(scenario, car, path))


def build_closed_loop(scenario, *, rule=None, parts: ScenarioParts | None = None
                      ) -> ClosedLoopSetup:
    """Build and check the closed loop of ``scenario``.

    ``rule`` replaces the switching rule built from the ``supervisor`` section (for
    experiments, e.g. the plain threshold ``SwitchingRule(..., hysteresis=False)``).
    ``parts``: the scenario's :func:`build_parts` (of this scenario but its start and
    seeds), used instead of building them again.

    Raises
    ------
    ScenarioError
        With one line per problem (:func:`~pathinvariant.scenarios.check_scenario`):
        the tube against the turning radius and 1/K_max, obstacles inside the tube, a
        start outside the workspace or inside an obstacle, thresholds of the planner
        and the supervisor that disagree, noise with the adaptive integrator.
    """
    from pathinvariant.control.lemma1 import check_lemma1, extended_start
    from pathinvariant.control.pure_pursuit import PurePursuit
    from pathinvariant.control.sampled import SampledLocalController
    from pathinvariant.control.terminal import TerminalStop
    from pathinvariant.planning.planner import plan_motion
    from pathinvariant.planning.target_set import end_room_used
    from pathinvariant.scenarios.checks import check_scenario
    from pathinvariant.supervisor import ClosedLoop, MeasurementNoise, SwitchingRule
    from pathinvariant.supervisor.closed_loop import HYBRID_STATE_DIM, PlanBook

    local = scenario.local_controller
    if parts is None:
        car, path, unsafe, tube = _world(scenario)
    else:
        car, path, unsafe, tube = parts.car, parts.path, parts.unsafe_set, parts.tube
    problems = check_scenario(scenario, tube=tube)
    if problems:
        raise ScenarioError(problems)
    sup = scenario.supervisor
    rule = rule or SwitchingRule(tube=tube, c0=sup.c0, c10=sup.c10,
                                 heading_enter=sup.heading_enter,
                                 heading_exit=sup.heading_exit, speed_enter=sup.speed_enter,
                                 speed_exit=sup.speed_exit,
                                 speed_enter_max=sup.resolved_speed_enter_max(
                                     local.nominal_speed),
                                 steer_enter_max=sup.resolved_steer_enter_max(car.max_steer))
    sim = scenario.simulation
    servo = scenario.actuators.servo()
    speed_loop = scenario.actuators.speed_loop()
    kappa_0 = _kappa_0(scenario, car, path) if parts is None else parts.local_controller
    planner_options = scenario.planner_options()
    tracker_config = scenario.tracker
    workspace = unsafe.workspace

    def planner(start, index, speed):
        # plans start from the measured state; noise can put a start that lies on the
        # workspace edge outside it, where the true car cannot be: clip it back
        if workspace is not None:
            start = start.copy()
            start[:2] = np.clip(start[:2], workspace.lower, workspace.upper)
        # from the car's speed: a moving car rolls on before a plan that reverses
        return plan_motion(car, unsafe, path, start, planner_options,
                           seed=plan_seed(planner_options.seed, index), tracker=tracker_config,
                           start_speed=max(float(speed), 0.0))

    def make_tracker(plan):
        return PurePursuit.from_plan(car, plan, tracker_config, path=path,
                                     idle_speed=local.nominal_speed)

    noise_config = scenario.noise
    noise = None
    if noise_config.active:
        noise = MeasurementNoise(noise_config.position, noise_config.heading,
                                 noise_config.steer, sample_period=sim.step,
                                 duration=sim.duration, seed=noise_config.seed)
    terminal = None
    if sup.path_end == "stop" and not path.domain.periodic:
        # kappa_end for the hold when kappa_0 is (it plans the steering on kappa_0's model)
        steering = kappa_0 if isinstance(kappa_0, SampledLocalController) else None
        terminal = TerminalStop(car, path, local.nominal_speed, rate=sup.stop_rate,
                                steering=steering, servo=servo, speed_loop=speed_loop)
    system = ClosedLoop(car, path, kappa_0, PlanBook(planner, make_tracker), rule,
                        local.nominal_speed, noise=noise, replan_after=sup.replan_after,
                        servo=servo, max_replans=sup.max_replans, terminal=terminal,
                        tracking_bound=sup.resolved_tracking_bound(
                            float(scenario.planner.clearance_margin)),
                        speed_loop=speed_loop,
                        end_room=end_room_used(path, planner_options.end_room),
                        braking_time_constant=(None if speed_loop is not None else
                                               planner_options.braking_time_constant))
    x0 = extended_start(scenario.initial_state_vector())
    # Algorithm 1 starts in kappa_0 only where Lemma 1 holds at the (measured) start
    seen = system.measured(0.0, np.concatenate([x0, np.zeros(HYBRID_STATE_DIM - len(x0))]))
    lemma1 = tuple(check_lemma1(kappa_0, seen[: len(x0)], tube))
    z0 = system.initial_state(x0, local_allowed=all(h.holds for h in lemma1))
    return ClosedLoopSetup(scenario, car, path, unsafe, kappa_0, rule, system, x0, z0, tube,
                           lemma1)
