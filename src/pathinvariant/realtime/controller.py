"""The hybrid controller of Algorithm 1 stepped by a clock: one command per pose.

:class:`RealtimeController` runs the *same* closed loop H as a simulated run (the pieces
of :func:`~pathinvariant.scenarios.assembly.build_closed_loop`: the supervisor's guards
and jump map, kappa_0, pure pursuit kappa_1 and its speed servo), but on measured poses:

- at each tick the measured position and heading replace (x1, x2, x3) of the hybrid
  state z; everything else in z is the controller's own and is integrated here between
  ticks with the input held since the last tick (the command the car is executing):
  the commanded steering angle x4, the dynamic extension (x5, x6) (speed v_r + x5 and
  acceleration x6), the tracker's progress s_p and the plan memory;
- the supervisor's jump sets are evaluated on that state and its jump map applied
  (several jumps in one tick at most :data:`MAX_JUMPS_PER_TICK`);
- a jump into kappa_1 asks the :class:`PlanningWorker` (another process) for the plan
  of the new plan memory and returns at once: until the plan arrives kappa_1 has no
  tracker and brakes (the closed loop's own rule for a missing plan), so a replan never
  stalls the tick. A plan that does not arrive within ``supervisor.replan_after``
  triggers the supervisor's overdue replan, as in a simulated run.

kappa_0 is the scenario's (``setup.local_controller``): with the fixed integrator and
``local_controller.sampled: prediction`` (the default) the sampled-data design of
``control/sampled.py`` for the period 1/``simulation.control_rate``, which should be the
tick rate; ``local_controller=`` replaces it (anything with kappa_0's call signature
``(t, x) -> (u1, u2)`` and its ``linearization``, ``path``, ``speed_filter``,
``nominal_speed``).
"""

from __future__ import annotations

import math
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from pathinvariant.car import State
from pathinvariant.realtime.messages import Command, CommandMode, Pose
from pathinvariant.realtime.rows import GrowingRows
from pathinvariant.supervisor.closed_loop import (
    HYBRID_STATE_DIM,
    INPUT_DIM,
    Memory,
    PlanBook,
    PlanRecord,
)
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, TERMINAL

__all__ = ["RealtimeController", "PlanningWorker", "MAX_JUMPS_PER_TICK"]

#: jumps of the supervisor evaluated in one tick (Theorem 1: two in a whole run)
MAX_JUMPS_PER_TICK = 3

#: the command's mode for each mode q of the supervisor
_COMMAND_MODES = {LOCAL: CommandMode.KAPPA_0, GLOBAL: CommandMode.KAPPA_1,
                  TERMINAL: CommandMode.KAPPA_END}


# -- planning off the tick ---------------------------------------------------------------

#: per worker process: the planner of the scenario it was started with (set once by
#: the pool's initializer; the ProcessPoolExecutor pattern for per-process resources)
_WORKER_PLANNER = []


def _start_worker(scenario_data: dict) -> None:
    from pathinvariant.scenarios.assembly import build_closed_loop
    from pathinvariant.scenarios.scenario import Scenario

    setup = build_closed_loop(Scenario.from_dict(scenario_data))
    _WORKER_PLANNER.append(setup.system.plans.planner)


def _plan_in_worker(start, index: int, speed: float):
    clock = time.perf_counter()
    result = _WORKER_PLANNER[0](np.asarray(start, dtype=float), int(index), float(speed))
    return result, time.perf_counter() - clock


def _ready() -> bool:
    return bool(_WORKER_PLANNER)


class PlanningWorker:
    """The scenario's motion planner in one worker process.

    The worker builds the closed loop of the (resolved) scenario once and answers
    ``submit(start, index, speed)`` with the PlannerResult of ``planner(start, index,
    speed)``: the same deterministic (start, replan index, start speed) -> plan function
    as a simulated run.
    """

    def __init__(self, scenario):
        methods = multiprocessing.get_all_start_methods()
        # fork: the worker starts with the package already imported (no threads yet)
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.pool = ProcessPoolExecutor(max_workers=1, mp_context=context,
                                        initializer=_start_worker,
                                        initargs=(scenario.resolved_dict(),))

    def wait_ready(self, timeout: float) -> None:
        """Block until the worker has built its planner (before the loop starts)."""
        if not self.pool.submit(_ready).result(timeout=timeout):
            raise RuntimeError("the planning worker did not start")

    def submit(self, start, index: int, speed: float):
        """A Future of (PlannerResult, planning time [s])."""
        return self.pool.submit(_plan_in_worker, np.asarray(start, dtype=float), int(index),
                                float(speed))

    def close(self) -> None:
        self.pool.shutdown(wait=False, cancel_futures=True)


def _never_plan_on_the_tick(start, index, speed):
    raise RuntimeError(f"plan {index} requested on the tick: the realtime controller "
                       "asks the planning worker and fills the plan book itself")


# -- the controller ----------------------------------------------------------------------


class RealtimeController:
    """Algorithm 1 on measured poses (see the module docstring).

    Parameters
    ----------
    setup : ClosedLoopSetup
        From :func:`~pathinvariant.scenarios.assembly.build_closed_loop`.
    planning : PlanningWorker or callable
        Where plans are made: a worker (``submit(start, index, speed) -> Future``).
    local_controller : callable, optional
        kappa_0; default ``setup.local_controller`` (the continuous law, emulated).

    Attributes
    ----------
    z : ndarray
        The hybrid state after the last tick: measured pose, controller states, q and
        the plan memory.
    u : ndarray (3,)
        The input held since the last tick (u1 -> x6, u2 -> x4, progress rate).
    samples : GrowingRows
        The hybrid arc so far, one row (t, j, z, u) per tick plus the pre-jump row of
        each jump; :meth:`arc` splits it.
    plan_records : list of PlanRecord
        Every plan that arrived, with the jump that asked for it.
    """

    def __init__(self, setup, planning, *, local_controller=None):
        kappa_0 = local_controller or setup.local_controller
        base = setup.system
        self.plans = PlanBook(_never_plan_on_the_tick, base.plans.make_tracker)
        # the simulated run's closed loop (replan cap, terminal stop, steering servo),
        # with poses measured by the robot instead of simulated noise
        self.system = base.rebuilt(local_controller=kappa_0, plans=self.plans, noise=None)
        self.setup = replace(setup, system=self.system, local_controller=kappa_0)
        self.planning = planning
        self.car = setup.car
        self.nominal_speed = float(base.nominal_speed)
        self.z = None
        self.u = np.zeros(INPUT_DIM)
        self.t = 0.0
        self.j = 0
        self.samples = GrowingRows(2 + HYBRID_STATE_DIM + len(self.u))
        self.plan_records: list[PlanRecord] = []
        self.planning_times: list[float] = []
        self._pending = {}  # plan key -> (Future, jump j or None)

    # -- start -------------------------------------------------------------------------

    def start(self, t: float, pose: Pose, initial_steer: float = 0.0) -> np.ndarray:
        """z(0): the first pose with the steering (measured, else ``initial_steer``) and
        the speed (measured, else v_r: x5 = 0, the convention of a simulated run);
        Algorithm 1, lines 1-4 decide q (kappa_0 only where Lemma 1 holds). A start in
        kappa_1 asks for plan 0 (see :meth:`wait_for_plan`)."""
        from pathinvariant.control.lemma1 import check_lemma1

        steer = pose.steer if pose.steer is not None else initial_steer
        steer = min(max(steer, -self.car.max_steer), self.car.max_steer)
        speed_offset = (pose.speed - self.nominal_speed) if pose.speed is not None else 0.0
        x0 = np.array([pose.x, pose.y, pose.heading, steer, speed_offset, 0.0])
        lemma1 = check_lemma1(self.system.local_controller, x0, self.setup.tube)
        self.z = self.system.initial_state(x0, t, local_allowed=all(h.holds for h in lemma1))
        self.setup = replace(self.setup, x0=x0, z0=self.z.copy(), lemma1=tuple(lemma1))
        self.t = t
        if int(self.z[Memory.MODE]) == GLOBAL:
            self._request_plan(self.z, None)
        return self.z

    def wait_for_plan(self, timeout: float):
        """Block until the current plan has arrived (plan 0, before the car moves);
        returns its PlannerResult. TimeoutError after ``timeout`` seconds."""
        key = self._key(self.z)
        if key in self._pending:
            self._pending[key][0].result(timeout=timeout)
            self._collect(self.t)
        return self.plans.result_of(self.z)

    @property
    def needs_plan(self) -> bool:
        """True while the current plan is still being made."""
        return self.z is not None and self._key(self.z) in self._pending

    # -- one tick ----------------------------------------------------------------------

    def advance(self, t: float) -> None:
        """Integrate the controller's states from the last tick to ``t`` with the input
        held (RK4 steps of at most 20 ms)."""
        self.z, self.t = self._advanced(self.z, t), max(t, self.t)

    def _advanced(self, z: np.ndarray, t: float) -> np.ndarray:
        """z moved from the last tick to ``t`` with the held input, by the simulated
        plant's own fused RK4 (soft steering end stop included); z itself if t is not
        later."""
        h_total = t - self.t
        if h_total <= 0:
            return z
        n = max(1, math.ceil(h_total / 0.02))
        z = self.system.flow_held(self.t, z, self.u, h_total / n, n)
        limit = self.car.max_steer
        z[State.STEER] = min(max(z[State.STEER], -limit), limit)
        return z

    def predicted_pose(self, pose: Pose, age: float) -> Pose:
        """The measured ``pose``, ``age`` [s] old, advanced to now with the command the
        car is executing: the controller's states and held input, its own model."""
        z = self.z.copy()
        z[State.PX], z[State.PY], z[State.HEADING] = pose.x, pose.y, pose.heading
        n = max(1, math.ceil(age / 0.02))
        z = self.system.flow_held(self.t, z, self.u, age / n, n)
        return Pose(pose.sequence, pose.timestamp + age, float(z[State.PX]),
                    float(z[State.PY]), float(z[State.HEADING]), pose.steer, pose.speed)

    def rehearse(self, t: float) -> None:
        """The computation of the tick at ``t`` on the controller's own prediction of
        the pose, thrown away (nothing of the controller changes).

        The loop calls it just before the tick's deadline: between ticks other work on
        the machine evicts the controller's code and data from the CPU's caches, which
        made a tick's computation 3x slower than in a tight loop (0.6 against 0.15 ms on
        the 2-core test machine); rehearsed, the tick itself runs warm. The closed loop
        holds no state of its own (its foot memo changes costs, not results), so the
        rehearsal cannot change a command.
        """
        z = self._advanced(self.z.copy(), t)
        if max(self.system.jump_guards(t, z)) < 0.0:
            self.system.feedback(t, z)

    def step(self, t: float, pose: Pose, sequence: int, stamp: float) -> Command:
        """The command for the newest ``pose`` at loop time ``t`` [s]."""
        self.advance(t)
        self._collect(t)
        z = self.z.copy()
        z[State.PX], z[State.PY], z[State.HEADING] = pose.x, pose.y, pose.heading
        for _ in range(MAX_JUMPS_PER_TICK):
            if max(self.system.jump_guards(t, z)) < 0.0:
                break
            z = self._jump(t, z)
        u = np.asarray(self.system.feedback(t, z), dtype=float)
        finite = bool(np.all(np.isfinite(u)))
        if not finite:  # numerical trouble: hold nothing, stop the car, keep the record
            u = np.zeros(INPUT_DIM)
        self.z, self.u = z, u
        self._record(t, z, u)
        if not finite:
            return Command.stop(sequence, stamp, float(z[State.STEER]))
        return self.command(sequence, stamp)

    def command(self, sequence: int, stamp: float) -> Command:
        """The Ackermann command of the current state and held input: the steering
        angle of the controller's model (x4), or with a steering servo in the scenario
        (``actuators.interface: steer_angle``) the angle command u2 itself, which the
        car's servo follows as the model's does. The speed: the model's speed state, or
        with a speed loop (``actuators.speed_interface: speed``) the speed command u1
        itself, which the car's speed loop follows as the model's does."""
        z, u = self.z, self.u
        steer = float(z[State.STEER])
        angle = steer if self.system.servo is None else float(u[1])
        speed = self.nominal_speed + float(z[State.SPEED_OFFSET])
        accel, jerk = float(z[State.ACCEL]), float(u[0])
        loop = self.system.speed_loop
        if loop is not None:
            speed, jerk = float(u[0]), float(loop.jerk(speed, accel, float(u[0])))
        mode = _COMMAND_MODES[int(z[Memory.MODE])]
        return Command(sequence, stamp, mode, angle,
                       steering_angle_velocity=float(self.system.applied_steer_rate(
                           steer, float(u[1]))),
                       speed=speed, acceleration=accel, jerk=jerk)

    def _record(self, t: float, z: np.ndarray, u: np.ndarray) -> None:
        self.samples.append(np.concatenate(((t, self.j), z, u)))

    def arc(self) -> tuple:
        """The hybrid arc so far as arrays: t (n,), j (n,) int, z (n, state_dim), u (n, 3)."""
        rows = self.samples.array
        n_z = HYBRID_STATE_DIM
        return (rows[:, 0].copy(), rows[:, 1].astype(np.int64), rows[:, 2:2 + n_z].copy(),
                rows[:, 2 + n_z:].copy())

    # -- watchdog ----------------------------------------------------------------------

    def stop(self, t: float) -> None:
        """The car was told to stop: the controller's speed states become the stopped
        car's (v = 0, x6 = 0) and nothing is held."""
        self.advance(t)
        self.z[State.SPEED_OFFSET] = -self.nominal_speed
        self.z[State.ACCEL] = 0.0
        self.u = np.zeros(INPUT_DIM)

    def resume(self, t: float, pose: Pose) -> None:
        """Poses are back after a stop: one jump of H from the stopped car with the new
        pose, which (speed 0 < speed_enter) is a switch into, or a replan in, kappa_1
        from where the car is."""
        self.t = t
        z = self.z.copy()
        z[State.PX], z[State.PY], z[State.HEADING] = pose.x, pose.y, pose.heading
        self.z = self._jump(t, z)

    # -- plans -------------------------------------------------------------------------

    _key = staticmethod(PlanBook.key)

    def _jump(self, t: float, z: np.ndarray) -> np.ndarray:
        self._record(t, z, self.u)
        z_next = self.system.jump_map(t, z)
        self.j += 1
        if z_next[Memory.PLAN_COUNT] != z[Memory.PLAN_COUNT]:
            self._request_plan(z_next, self.j)
        return z_next

    def _request_plan(self, z, jump) -> None:
        key = self._key(z)
        # until the plan arrives kappa_1 has no tracker: it brakes (ClosedLoop.feedback)
        self.plans.entries[key] = (_Pending(), None)
        self._pending[key] = (self.planning.submit(np.array(key[0]), key[1], key[2]), jump)

    def _collect(self, t: float) -> None:
        """Plans that have arrived go into the plan book; the current one starts now."""
        for key, (future, jump) in list(self._pending.items()):
            if not future.done():
                continue
            del self._pending[key]
            try:
                result, seconds = future.result()
            except Exception as exc:  # the worker died: a failed plan, reported
                result, seconds = _Failed(f"planning worker failed: {exc!r}"), 0.0
            tracker = None
            if result:
                try:
                    tracker = self.plans.make_tracker(result.plan)
                except ValueError as exc:  # reported as a failed plan, never raised
                    result = _Failed(f"plan {key[1]} cannot be tracked: {exc}",
                                     result.statistics)
            self.plans.entries[key] = (result, tracker)
            self.planning_times.append(seconds)
            self.plan_records.append(PlanRecord(index=key[1], jump=jump, time=t,
                                                start=np.array(key[0]), result=result))
            if key == self._key(self.z):
                self.z[Memory.PLAN_TIME] = t  # the plan's clock starts when it arrives
                self.z[Memory.PROGRESS] = 0.0

    def close(self) -> None:
        self.planning.close()


class _Pending:
    """Stands for a plan being made: falsy, no plan, no duration."""

    plan = None
    message = "plan being made"

    def __bool__(self) -> bool:
        return False


@dataclass(frozen=True)
class _Statistics:
    time_s: float = 0.0


class _Failed(_Pending):
    """A plan whose worker raised: falsy, with the reason."""

    def __init__(self, message: str, statistics=None):
        self.message = message
        self.statistics = statistics if statistics is not None else _Statistics()
