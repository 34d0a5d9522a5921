"""A simulated car on the network: ``pathinvariant simcar``.

The library's kinematic :class:`~pathinvariant.car.Car` integrated on a fixed plant
grid (1 kHz by default) against the monotonic clock, driven by the commands it
receives and sending poses at a motion-capture rate (120 Hz by default). The
actuators and the sensor can be made worse, each by one knob of
:class:`SimCarSettings`:

- steering: the target is the command's steering angle, advanced by its held
  ``steering_angle_velocity`` since the command's time (the ideal actuator of the
  extended car's model); optionally quantized (``steer_step``), followed through a
  first-order servo lag (``steer_lag``) and a rate limit (``steer_rate_limit``), and
  always clipped at +-max_steer;
- speed: the command's speed advanced by its acceleration and jerk (ideal), or, with
  ``speed_lag``, the command's speed taken as the set point of a drive's speed loop, the
  model's own critically damped loop (:class:`~pathinvariant.car.SpeedLoop`, the
  ``speed_interface: speed`` of a scenario); a STOP command's speed is 0;
- poses: measured at ``pose_rate`` with Gaussian noise, delivered after ``latency``
  plus a uniform random ``jitter`` (so they can arrive out of order), lost with
  probability ``loss``.

The car is at rest until the first command arrives. Its true trajectory, one row per
plant step, is returned (and written by the command as CSV).
"""

from __future__ import annotations

import heapq
import math
import socket
import time
from dataclasses import dataclass, field

import numpy as np

from pathinvariant.car import SpeedLoop
from pathinvariant.hybrid import rk4_step
from pathinvariant.realtime.clock import StopSignals, check_priority, realtime_priority
from pathinvariant.realtime.messages import (
    COMMAND_FORMATS,
    POSE_FORMATS,
    CommandMode,
    MessageError,
    OsoyooFormat,
    Pose,
    decode_command,
    encode_pose,
)
from pathinvariant.realtime.rows import GrowingRows

__all__ = ["SimCarSettings", "SimCar", "run_simcar", "TRUTH_COLUMNS"]

#: columns of the true trajectory (truth.csv)
TRUTH_COLUMNS = ("t", "x", "y", "heading", "steer", "speed", "command_steer",
                 "command_speed", "mode")

#: a command's rates are extrapolated at most this long after its time [s]
_HOLD_LIMIT = 0.5


@dataclass(frozen=True)
class SimCarSettings:
    """The simulated car's knobs (times [s], angles [rad]; 0 = ideal)."""

    plant_rate: float = 1000.0  #: [Hz]
    pose_rate: float = 120.0  #: [Hz]
    latency: float = 0.0  #: pose delivery delay [s]
    jitter: float = 0.0  #: extra uniform random delay in [0, jitter] [s]
    loss: float = 0.0  #: probability that a pose is lost
    position_noise: float = 0.0  #: standard deviation [m]
    heading_noise: float = 0.0  #: standard deviation [rad]
    steer_lag: float = 0.0  #: servo time constant [s]
    steer_rate_limit: float = math.inf  #: [rad/s]
    steer_step: float = 0.0  #: quantization of the steering command [rad]
    speed_lag: float = 0.0  #: time constant of the speed loop (SpeedLoop) [s]
    duration: float | None = None  #: stop after this long [s]; None: until stopped
    command_format: str = "binary"
    pose_format: str = "binary"
    osoyoo: OsoyooFormat = field(default_factory=OsoyooFormat)
    seed: int = 0
    priority: int | None = None  #: SCHED_FIFO priority of the plant loop (None: normal)

    def __post_init__(self) -> None:
        for name in ("plant_rate", "pose_rate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a rate > 0 [Hz]")
        for name in ("latency", "jitter", "position_noise", "heading_noise", "steer_lag",
                     "steer_step", "speed_lag"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r}: expected a number >= 0")
        if not 0 <= self.loss < 1:
            raise ValueError(f"loss = {self.loss!r}: expected a probability in [0, 1)")
        if not self.steer_rate_limit > 0:
            raise ValueError(f"steer_rate_limit = {self.steer_rate_limit!r}: expected > 0 "
                             "[rad/s] (inf: no limit)")
        if self.duration is not None and not (math.isfinite(self.duration)
                                              and self.duration > 0):
            raise ValueError(f"duration = {self.duration!r}: expected a time > 0 [s]")
        if self.command_format not in COMMAND_FORMATS:
            raise ValueError(f"command_format = {self.command_format!r}: expected one of "
                             f"{COMMAND_FORMATS}")
        check_priority(self.priority)
        if self.pose_format not in POSE_FORMATS:
            raise ValueError(f"pose_format = {self.pose_format!r}: expected one of "
                             f"{POSE_FORMATS}")


class SimCar:
    """The plant and its actuators, advanced in fixed steps by :meth:`advance`.

    Parameters
    ----------
    car : Car
    start : array_like (4,)
        (x, y, heading, steer) [m, m, rad, rad]; the car is at rest.
    settings : SimCarSettings
    """

    def __init__(self, car, start, settings: SimCarSettings):
        self.car = car
        self.settings = settings
        self.x = np.asarray(start, dtype=float).copy()  # x1..x4
        self.speed = 0.0
        self.accel = 0.0  # the speed loop's state (0 with the ideal actuator)
        self.speed_loop = SpeedLoop(settings.speed_lag) if settings.speed_lag > 0 else None
        self.command = None
        self.received_at = 0.0

    def apply(self, command, now: float) -> None:
        self.command = command
        self.received_at = now

    def _targets(self, t: float) -> tuple[float, float]:
        """(steering, speed) the actuators are told at t: the held rates extrapolated; a
        speed loop takes the command's speed as its set point as it is."""
        cmd = self.command
        if cmd is None:
            return float(self.x[3]), 0.0
        since = t - cmd.timestamp
        if not 0.0 <= since <= _HOLD_LIMIT:  # no common clock: from the receipt
            since = t - self.received_at
        since = min(max(since, 0.0), _HOLD_LIMIT)
        steer = cmd.steering_angle + cmd.steering_angle_velocity * since
        if cmd.mode == CommandMode.STOP:
            return steer, 0.0
        if self.speed_loop is not None:
            return steer, cmd.speed
        return steer, cmd.speed + cmd.acceleration * since + 0.5 * cmd.jerk * since**2

    def advance(self, t: float, dt: float) -> None:
        """One plant step from t to t + dt."""
        s = self.settings
        steer_target, speed_target = self._targets(t + dt)
        if s.steer_step > 0:
            steer_target = s.steer_step * round(steer_target / s.steer_step)
        steer = float(self.x[3])
        new_steer = steer_target if s.steer_lag == 0 else (
            steer + (steer_target - steer) * (1.0 - math.exp(-dt / s.steer_lag)))
        step = s.steer_rate_limit * dt
        new_steer = min(max(new_steer, steer - step), steer + step)
        limit = self.car.max_steer
        new_steer = min(max(new_steer, -limit), limit)
        rate = (new_steer - steer) / dt
        if self.speed_loop is None:  # the ideal actuator's speed over the step
            x, _ = rk4_step(lambda _, x: self.car.kinematic_rhs(x, speed_target, rate), t,
                            self.x, dt)
            new_speed = speed_target
        else:  # the car and the loop's (speed, acceleration) by the model's own RK4
            *x, new_speed, self.accel = self.car.actuated_motion(
                [*self.x, self.speed, self.accel], speed_target, rate, 0.0, None,
                self.speed_loop, dt, 1)
            x = np.array(x)
        x[3] = new_steer
        self.x, self.speed = x, new_speed


def run_simcar(car, start, commands: socket.socket, send, settings: SimCarSettings, *,
               clock=time.monotonic, sleep=time.sleep, stop_event=None) -> dict:
    """Run the simulated car until ``settings.duration``, ``stop_event`` or SIGTERM/
    SIGINT (in the main thread).

    Parameters
    ----------
    car : Car
    start : (x, y, heading, steer)
    commands : socket
        Bound UDP socket the commands arrive on (made non-blocking here).
    send : callable
        ``send(bytes)`` for a pose datagram.

    Returns
    -------
    dict with ``truth`` (columns :data:`TRUTH_COLUMNS`, one row per plant step, times
    relative to the start) and the counts (``poses_sent``, ``poses_lost``,
    ``commands``, ``bad_commands``, ``out_of_order_commands``).
    """
    s = settings
    rng = np.random.default_rng(s.seed)
    plant = SimCar(car, start, s)
    commands.setblocking(False)
    dt, pose_dt = 1.0 / s.plant_rate, 1.0 / s.pose_rate
    t0 = clock()
    steps = 0
    next_pose = 0.0
    sequence = 0
    outbox = []  # (delivery time, sequence, bytes)
    counts = {"poses_sent": 0, "poses_lost": 0, "commands": 0, "bad_commands": 0,
              "out_of_order_commands": 0}
    last_sequence = None
    rows = GrowingRows(len(TRUTH_COLUMNS))  # 1 kHz for hours: no object per row
    with StopSignals() as signals, realtime_priority(s.priority):
        while not (signals.received or (stop_event is not None and stop_event.is_set())):
            now = clock()
            if s.duration is not None and now - t0 >= s.duration:
                break
            for _ in range(256):  # the commands waiting now, newest wins
                try:
                    data = commands.recv(2048)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:
                    continue
                try:
                    cmd = decode_command(data, s.command_format, s.osoyoo)
                except MessageError:
                    counts["bad_commands"] += 1
                    continue
                if s.command_format != "osoyoo" and last_sequence is not None and not (
                        0 < (cmd.sequence - last_sequence) % 2**32 < 2**31):
                    counts["out_of_order_commands"] += 1
                    continue
                last_sequence = cmd.sequence
                counts["commands"] += 1
                plant.apply(cmd, now)
            while t0 + (steps + 1) * dt <= now:  # the plant's fixed grid up to now
                t = t0 + steps * dt
                plant.advance(t, dt)
                steps += 1
                cmd = plant.command
                rows.append((t + dt - t0, *plant.x[:3], plant.x[3], plant.speed,
                             cmd.steering_angle if cmd else math.nan,
                             cmd.speed if cmd else math.nan,
                             int(cmd.mode) if cmd else -1))
                if (t + dt - t0) >= next_pose - 1e-12:
                    next_pose += pose_dt
                    measured = Pose(sequence, t + dt,
                                    float(plant.x[0] + rng.normal(0, s.position_noise)),
                                    float(plant.x[1] + rng.normal(0, s.position_noise)),
                                    float(plant.x[2] + rng.normal(0, s.heading_noise)),
                                    steer=float(plant.x[3]), speed=float(plant.speed))
                    sequence = (sequence + 1) % 2**32
                    if rng.random() < s.loss:
                        counts["poses_lost"] += 1
                    else:
                        due = t + dt + s.latency + s.jitter * rng.random()
                        heapq.heappush(outbox, (due, measured.sequence,
                                                encode_pose(measured, s.pose_format)))
            while outbox and outbox[0][0] <= now:
                send(heapq.heappop(outbox)[2])
                counts["poses_sent"] += 1
            wake = min(t0 + (steps + 1) * dt, outbox[0][0] if outbox else math.inf)
            remaining = wake - clock()
            if remaining > 0:
                sleep(remaining)
    truth = rows.array
    return {"truth": {c: truth[:, i] for i, c in enumerate(TRUTH_COLUMNS)}, **counts}
