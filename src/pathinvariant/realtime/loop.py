"""The fixed-rate control loop of ``pathinvariant drive``.

:func:`drive` does, in order (all on one monotonic clock):

1. build the closed loop of the scenario and start the planning worker;
2. wait (at most ``first_pose_timeout``) for the first good pose and refuse to start,
   with a stop command, if it lies in an obstacle or outside the workspace;
3. Algorithm 1, lines 1-4, at the first pose: kappa_0 if Lemma 1 holds there, else
   kappa_1 with plan 0, which is made before the car moves;
4. tick k at ``t0 + k / rate``: sleep, rehearse the tick on the controller's own
   prediction (``rehearse``), then spin the last ``spin`` seconds; drain the
   pose source and keep the newest good pose (:class:`~.transport.PoseInbox` counts the
   rest); the watchdog: no pose for ``watchdog`` seconds sends stop commands until
   poses return, then resumes with a replan; otherwise the controller steps on the
   pose (advanced over its age with the car's model when ``predict``) or, on a tick
   without a new pose, on its own prediction, and one command is sent;
5. on the end of ``duration``, of a replayed log, or SIGINT/SIGTERM: a stop command.

A tick whose command leaves after the next tick's start missed its deadline; the
loop then skips to the next tick slot in the future (no burst of late ticks).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields

import numpy as np

from pathinvariant.car import State
from pathinvariant.hybrid import HybridSolution, TerminationCause
from pathinvariant.realtime.clock import StopSignals, check_priority, realtime_priority, wait_until
from pathinvariant.realtime.messages import (
    COMMAND_FORMATS,
    Command,
    CommandMode,
    OsoyooFormat,
    Pose,
    encode_command,
)
from pathinvariant.realtime.rows import GrowingRows
from pathinvariant.realtime.transport import PoseInbox

__all__ = ["DriveSettings", "DriveResult", "RealtimeMetrics", "StartRefused", "drive",
           "TIMING_COLUMNS", "COMMAND_COLUMNS", "percentiles"]

#: the columns of commands.csv: the fields of :class:`~.messages.Command` (mode as
#: its number)
COMMAND_COLUMNS = tuple(f.name for f in fields(Command))

#: the columns of timing.csv (times relative to the loop's start [s])
TIMING_COLUMNS = ("tick", "t_scheduled", "t_start", "jitter", "pose_age", "compute", "send",
                  "latency", "deadline_miss", "watchdog", "mode", "planning")


class StartRefused(ValueError):
    """The loop did not start: no first pose, or a first pose in the unsafe set."""


@dataclass(frozen=True)
class DriveSettings:
    """How :func:`drive` runs (every time in seconds).

    Attributes
    ----------
    rate : float
        Control rate [Hz].
    duration : float or None
        Stop after this long; None: until SIGINT/SIGTERM or the end of a replayed log.
    watchdog : float
        Stop the car when no good pose has arrived for this long.
    max_pose_age : float
        A pose older than this when read is stale and dropped.
    first_pose_timeout, plan_timeout : float
        Waits before the loop starts: for the first pose, and for plan 0.
    spin : float
        The last part of each wait is a busy wait (sleep overshoots by ~0.1 ms).
    predict : bool
        Advance each pose over its age with the car's model and the held command.
    rehearse : bool
        Just before each tick, run its computation once on the controller's own
        prediction and throw it away (:meth:`~.controller.RealtimeController.rehearse`),
        so that the tick itself finds its code and data in the CPU's caches.
    priority : int or None
        Run the loop under SCHED_FIFO at this priority (Linux, root or CAP_SYS_NICE);
        None: the normal scheduler.
    command_format : str
        "binary", "json" or "osoyoo".
    osoyoo : OsoyooFormat
        Speed -> PWM of the two-byte packet.
    """

    rate: float = 100.0
    duration: float | None = None
    watchdog: float = 0.2
    max_pose_age: float = 0.1
    first_pose_timeout: float = 5.0
    plan_timeout: float = 30.0
    spin: float = 0.0005
    predict: bool = True
    rehearse: bool = True
    priority: int | None = None
    command_format: str = "binary"
    osoyoo: OsoyooFormat = field(default_factory=OsoyooFormat)

    def __post_init__(self) -> None:
        for name in ("rate", "watchdog", "max_pose_age", "first_pose_timeout",
                     "plan_timeout"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a number > 0")
        if self.duration is not None and not (math.isfinite(self.duration)
                                              and self.duration > 0):
            raise ValueError(f"duration = {self.duration!r}: expected a time > 0 [s] or None")
        if not (math.isfinite(self.spin) and 0 <= self.spin < 1.0 / self.rate):
            raise ValueError(f"spin = {self.spin!r}: expected 0 <= spin < 1/rate [s]")
        check_priority(self.priority)
        if self.command_format not in COMMAND_FORMATS:
            raise ValueError(f"command_format = {self.command_format!r}: expected one of "
                             f"{COMMAND_FORMATS}")

    @property
    def period(self) -> float:
        return 1.0 / self.rate


def percentiles(values) -> dict:
    """{"p50", "p99", "max"} of ``values`` (None for no values)."""
    values = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if values.size == 0:
        return {"p50": None, "p99": None, "max": None}
    return {"p50": float(np.percentile(values, 50)), "p99": float(np.percentile(values, 99)),
            "max": float(values.max())}


@dataclass(frozen=True)
class RealtimeMetrics:
    """The loop's own figures (metrics.json, key ``realtime``); times in seconds."""

    rate: float
    ticks: int
    deadline_misses: int
    skipped_ticks: int
    jitter: dict  #: tick start - scheduled time
    latency: dict  #: command sent - tick start (the pose read): pose-to-command latency
    pose_age: dict  #: tick start - pose time stamp
    compute: dict  #: tick start - command encoded
    packets: dict  #: InboxCounts, and ``before_start``: the backlog thrown away unread
    dropped_packets: int
    watchdog_stops: int
    commands_sent: int
    send_errors: int
    non_finite_commands: int
    planning_time: dict  #: worker time of each plan
    stop_reason: str

    def to_dict(self) -> dict:
        import dataclasses

        return dataclasses.asdict(self)


@dataclass(frozen=True)
class DriveResult:
    """A finished drive: the Run (same layout as a simulated one), the timing table, the
    realtime metrics and every command sent (rows of :data:`COMMAND_COLUMNS`)."""

    run: object
    timing: dict
    realtime: RealtimeMetrics
    commands: np.ndarray

    def save(self, out, *, figures: bool = True, force: bool = False) -> list[str]:
        """metrics.json (with ``realtime``), trajectory.csv, plan_K.csv, scenario.yaml,
        figures, timing.csv and commands.csv, atomically."""
        from pathinvariant.results import write_run

        data = np.column_stack([self.timing[c] for c in TIMING_COLUMNS])
        return write_run(out, self.run, figures=figures, force=force,
                         extra={"realtime": self.realtime.to_dict()},
                         tables={"timing.csv": (TIMING_COLUMNS, data),
                                 "commands.csv": (COMMAND_COLUMNS, self.commands)})


def drive(scenario, source, send, settings: DriveSettings | None = None, *,
          clock=time.monotonic, sleep=time.sleep, planning=None, local_controller=None,
          stop_event=None, say=None) -> DriveResult:
    """Run the control loop (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
    source : pose source
        ``poll(now) -> list of Pose or MessageError`` (:class:`~.transport.UdpPoseSource`,
        :class:`~.transport.CsvPoseSource`); a source with ``finished`` ends the run.
    send : callable
        ``send(bytes) -> bool``, e.g. :meth:`~.transport.UdpSender.send`.
    settings : DriveSettings
    clock, sleep : callables
        The monotonic clock [s] and the sleep (tests give simulated ones).
    planning : PlanningWorker, optional
        Default: a new worker for the scenario (closed at the end).
    local_controller : optional
        kappa_0 for :class:`~.controller.RealtimeController` (default: the scenario's).
    stop_event : threading.Event, optional
        Ends the loop when set (besides SIGINT/SIGTERM).
    say : callable, optional
        ``say(line)`` for progress messages.

    Raises
    ------
    ScenarioError
        The scenario cannot be built.
    StartRefused
        No first pose in time, or a first pose in an obstacle or outside the workspace.
    PlanningError
        Plan 0 failed.
    """
    from pathinvariant.pipeline import PlanningError
    from pathinvariant.realtime.controller import PlanningWorker, RealtimeController
    from pathinvariant.scenarios.assembly import build_closed_loop
    from pathinvariant.scenarios.overrides import resolve

    settings = settings or DriveSettings()
    say = say or (lambda line: None)
    scenario = resolve(scenario)
    setup = build_closed_loop(scenario)
    own_worker = planning is None
    planning = planning or PlanningWorker(scenario)
    controller = None
    sequence = [0]

    def send_command(cmd: Command) -> tuple[bool, float]:
        data = encode_command(cmd, settings.command_format, settings.osoyoo)
        before = clock()
        ok = send(data)
        sequence[0] += 1
        commands.append([getattr(cmd, name) for name in COMMAND_COLUMNS])
        return ok, clock() - before

    commands = GrowingRows(len(COMMAND_COLUMNS))
    try:
        if own_worker:
            planning.wait_ready(timeout=settings.plan_timeout)
        inbox = PoseInbox(max_age=settings.max_pose_age)
        flushed = _flush(source, clock)
        pose = _first_pose(source, inbox, settings, clock, sleep, stop_event)
        if pose is None:
            send_command(Command.stop(0, clock()))
            raise StartRefused(f"no pose within first_pose_timeout = "
                               f"{settings.first_pose_timeout:g} s")
        refusal = _unsafe_start(setup, pose)
        if refusal:
            send_command(Command.stop(0, clock(), pose.steer or 0.0))
            raise StartRefused(refusal)
        controller = RealtimeController(setup, planning, local_controller=local_controller)
        controller.start(0.0, pose, initial_steer=float(setup.x0[State.STEER]))
        if controller.needs_plan:
            say("planning the first motion (kappa_1) ...")
            first = controller.wait_for_plan(settings.plan_timeout)
            if not first:
                send_command(Command.stop(0, clock()))
                raise PlanningError(first, setup)
        t_origin = clock()  # tick 0: the car has not moved yet
        result = _loop(controller, source, inbox, settings, send_command, clock, sleep,
                       stop_event, t_origin, pose, sequence, say)
    finally:
        if own_worker:
            planning.close()
    timing, stop_reason, stats = result
    if not len(controller.samples):
        raise StartRefused("the loop ended before its first command")
    run = _as_run(controller, scenario, stop_reason)
    counts = inbox.counts
    realtime = RealtimeMetrics(
        rate=settings.rate, ticks=len(timing["tick"]),
        deadline_misses=int(np.sum(timing["deadline_miss"])),
        skipped_ticks=stats["skipped"],
        jitter=percentiles(timing["jitter"]), latency=percentiles(timing["latency"]),
        pose_age=percentiles(timing["pose_age"]), compute=percentiles(timing["compute"]),
        packets={**vars(counts), "before_start": flushed}, dropped_packets=counts.dropped,
        watchdog_stops=stats["watchdog_stops"], commands_sent=len(commands),
        send_errors=stats["send_errors"], non_finite_commands=stats["non_finite"],
        planning_time=percentiles(controller.planning_times), stop_reason=stop_reason)
    return DriveResult(run, timing, realtime, commands.array.copy())


def _flush(source, clock, rounds: int = 64) -> int:
    """Throw away what arrived before the loop was ready (a start-up backlog is not a
    stream of bad packets); returns how many."""
    if getattr(source, "finished", None) is not None:  # a replayed log starts with it
        return 0
    count = 0
    for _ in range(rounds):
        items = source.poll(clock())
        if not items:
            break
        count += len(items)
    return count


def _first_pose(source, inbox, settings, clock, sleep, stop_event):
    deadline = clock() + settings.first_pose_timeout
    while clock() < deadline and not (stop_event is not None and stop_event.is_set()):
        now = clock()
        pose = inbox.newest(source.poll(now), now)
        if pose is not None:
            return pose
        sleep(0.001)
    return None


def _unsafe_start(setup, pose: Pose) -> str | None:
    """Why the first pose is no start (in an obstacle, outside the workspace), or None."""
    position = np.array([[pose.x, pose.y]])
    unsafe = setup.unsafe_set
    workspace = unsafe.workspace
    if workspace is not None and not bool(np.asarray(workspace.contains(position))[0]):
        return (f"first pose ({pose.x:.4g}, {pose.y:.4g}) is outside the workspace "
                f"({workspace.describe()}): not starting")
    if bool(np.asarray(unsafe.contains(position)).ravel()[0]):  # closed obstacles
        clearance = float(np.asarray(unsafe.obstacle_clearance(position)).ravel()[0])
        return (f"first pose ({pose.x:.4g}, {pose.y:.4g}) is inside an obstacle "
                f"(signed distance {clearance:.3g} m): not starting")
    return None


def _loop(controller, source, inbox, settings, send_command, clock, sleep, stop_event,
          t_origin, pose, sequence, say):
    period = settings.period
    rows = GrowingRows(len(TIMING_COLUMNS))
    stats = {"skipped": 0, "watchdog_stops": 0, "send_errors": 0, "non_finite": 0}
    last_pose = pose  # the first pose; tick 0 reads newer ones if there are
    stopped = False
    fresh = None
    lead = 0.0  # how long before a tick its rehearsal starts [s]
    k = 0
    stop_reason = "duration"
    with StopSignals() as signals, realtime_priority(settings.priority):
        while True:
            scheduled = t_origin + k * period
            t = scheduled - t_origin
            if settings.duration is not None and t > settings.duration + 1e-9:
                break
            if signals.received or (stop_event is not None and stop_event.is_set()):
                stop_reason = signals.received or "stopped"
                break
            if getattr(source, "finished", False) and fresh is None:
                stop_reason = "end of the pose log"
                break
            if settings.rehearse and not stopped:
                wait_until(scheduled - lead, 0.0, clock, sleep)
                began = clock()
                controller.rehearse(t)
                # the next one ends just before its deadline, within the spin (the
                # caches cool within a millisecond)
                lead = min(1.25 * (clock() - began) + 1e-4, 0.5 * period)
            wait_until(scheduled, settings.spin, clock, sleep)
            start = clock()
            if fresh is None:
                fresh = inbox.newest(source.poll(start), start)
            if fresh is not None:
                last_pose = fresh
            age = start - last_pose.timestamp
            planning = controller.needs_plan
            if stopped and fresh is not None:
                controller.resume(t, fresh)
                stopped = False
                say(f"t = {t:.2f} s: poses are back, replanning")
            if not stopped and age > settings.watchdog:
                stopped = True
                stats["watchdog_stops"] += 1
                controller.stop(t)
                say(f"t = {t:.2f} s: no pose for {age * 1e3:.0f} ms, stop")
            if stopped:
                cmd = Command.stop(sequence[0], start, float(controller.z[State.STEER]))
            else:
                seen = fresh
                if seen is not None and settings.predict and age > 0:
                    seen = controller.predicted_pose(seen, min(age, settings.max_pose_age))
                cmd = controller.step(t, seen if seen is not None else _own(controller),
                                      sequence[0], start)
                if cmd.mode == CommandMode.STOP:
                    stats["non_finite"] += 1
            computed = clock()
            ok, send_time = send_command(cmd)
            sent = computed + send_time
            if not ok:
                stats["send_errors"] += 1
            deadline = scheduled + period
            rows.append((k, t, start - t_origin, start - scheduled, age, computed - start,
                         send_time, sent - start, sent > deadline, stopped, int(cmd.mode),
                         planning))  # in the order of TIMING_COLUMNS
            fresh = None
            k += 1
            now = clock()
            if now > t_origin + k * period:  # late: skip to the next slot in the future
                behind = math.floor((now - t_origin) / period) + 1
                stats["skipped"] += behind - k
                k = behind
        stop_at = clock()
        send_command(Command.stop(sequence[0], stop_at, float(controller.z[State.STEER])))
    table = rows.array
    return ({c: table[:, i].copy() for i, c in enumerate(TIMING_COLUMNS)}, stop_reason,
            stats)


def _own(controller) -> Pose:
    """The controller's predicted pose (a tick without a new pose)."""
    z = controller.z
    return Pose(0, 0.0, float(z[State.PX]), float(z[State.PY]), float(z[State.HEADING]))


def _as_run(controller, scenario, stop_reason: str):
    """The controller's hybrid arc as a :class:`~pathinvariant.pipeline.Run`: the
    trajectory table and the Metrics of a simulated run, from the same functions."""
    from pathinvariant.analysis.metrics import measure, trajectory_table
    from pathinvariant.pipeline import Run, Timings
    from pathinvariant.scenarios.overrides import apply_overrides

    t, j, z, u = controller.arc()
    jumps = np.flatnonzero(np.diff(j) > 0)
    boundaries = np.concatenate([[t[0]], t[jumps], [t[-1]]])
    solution = HybridSolution(
        t=t, j=j, x=z, u=u, jump_times=t[jumps], jump_indices=jumps,
        flow_lengths=np.diff(boundaries), termination_cause=TerminationCause.T_END,
        message=f"real-time loop ended: {stop_reason}")
    setup = controller.setup
    plans = sorted(controller.plan_records, key=lambda p: p.index)
    table = trajectory_table(setup, solution)
    metrics = measure(setup, solution, table, plans)
    x0 = setup.x0
    resolved = apply_overrides(scenario, start=(float(x0[0]), float(x0[1]), float(x0[2]),
                                                float(x0[3])),
                               duration=max(float(t[-1]), 1e-3))
    plan_states = tuple(p.result.plan.states_with_speed() for p in plans
                        if p.result and p.result.plan is not None)
    return Run(resolved, setup, table, tuple(plans), plan_states, metrics,
               Timings(simulate=float(t[-1]), total=float(t[-1])), solution)
