"""Wire formats of ``pathinvariant drive`` and ``simcar``: poses in, commands out.

Every packet is parsed as a fixed format with a size limit (``struct`` little-endian
layouts, or one JSON object of at most :data:`MAX_JSON_BYTES`); nothing is ever
unpickled or evaluated. A packet that does not parse, or carries a number that is not
finite, raises :class:`MessageError` (the loop counts and drops it). The byte layouts
are documented in docs/realtime.md.

Pose (60 bytes, ``<2sBBHxxIdddddd``)::

    magic b"PI" | kind 1 | version 1 | flags u16 (bit 0 steer, bit 1 speed) | 2 pad |
    sequence u32 | timestamp f64 [s] | x f64 [m] | y f64 [m] | heading f64 [rad] |
    steer f64 [rad] | speed f64 [m/s]

Command (60 bytes, ``<2sBBBxxxIdddddd``), the fields of an Ackermann drive command::

    magic b"PI" | kind 2 | version 1 | mode u8 | 3 pad | sequence u32 |
    timestamp f64 [s] | steering_angle f64 [rad] | steering_angle_velocity f64 [rad/s] |
    speed f64 [m/s] | acceleration f64 [m/s^2] | jerk f64 [m/s^3]

OSOYOO (2 bytes, the paper's car): ``[round(degrees(steering_angle)) + 40, PWM]``
with ``PWM = round(pwm_gain * speed + pwm_offset)`` clipped to 0..255
(:class:`OsoyooFormat`).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from enum import IntEnum

__all__ = ["Pose", "Command", "CommandMode", "MessageError", "POSE_STRUCT",
           "COMMAND_STRUCT", "MAX_JSON_BYTES", "encode_pose", "decode_pose",
           "encode_command", "decode_command", "OsoyooFormat", "POSE_FORMATS",
           "COMMAND_FORMATS"]

MAGIC = b"PI"
VERSION = 1
POSE_KIND, COMMAND_KIND = 1, 2
POSE_STRUCT = struct.Struct("<2sBBHxxIdddddd")
COMMAND_STRUCT = struct.Struct("<2sBBBxxxIdddddd")
#: the largest JSON datagram accepted [bytes]
MAX_JSON_BYTES = 1024
_STEER_FLAG, _SPEED_FLAG = 1, 2
_U32 = 2**32

POSE_FORMATS = ("binary", "json")
COMMAND_FORMATS = ("binary", "json", "osoyoo")


class MessageError(ValueError):
    """A packet that is malformed (size, magic, kind, version, fields) or not finite."""


class CommandMode(IntEnum):
    """What a command asks of the car."""

    KAPPA_0 = 0  #: driving under the local path-invariant controller
    KAPPA_1 = 1  #: driving under the plan tracker (or braking while a plan is made)
    STOP = 2  #: stop: watchdog, shutdown or refusal to start
    KAPPA_END = 3  #: slowing to rest at the end of an open path (supervisor path_end: stop)


@dataclass(frozen=True)
class Pose:
    """One measured pose of the car.

    Attributes
    ----------
    sequence : int
        Sender's counter, 0 <= sequence < 2**32 (increasing; order is checked on it).
    timestamp : float
        When the pose was measured [s], on the receiving host's monotonic clock
        (``time.monotonic()``; a remote source's bridge restamps on receipt).
    x, y, heading : float
        [m, m, rad].
    steer, speed : float or None
        Measured steering angle [rad] and speed [m/s], when the sender has them.
    """

    sequence: int
    timestamp: float
    x: float
    y: float
    heading: float
    steer: float | None = None
    speed: float | None = None


@dataclass(frozen=True)
class Command:
    """One command to the car (the fields of an Ackermann drive command)."""

    sequence: int
    timestamp: float  #: when it was sent [s], monotonic clock
    mode: CommandMode
    steering_angle: float  #: [rad]
    steering_angle_velocity: float = 0.0  #: [rad/s], the held rate until the next command
    speed: float = 0.0  #: [m/s]
    acceleration: float = 0.0  #: [m/s^2]
    jerk: float = 0.0  #: [m/s^3]

    @classmethod
    def stop(cls, sequence: int, timestamp: float, steering_angle: float = 0.0) -> Command:
        """A stop command that keeps the wheels where they are."""
        return cls(sequence, timestamp, CommandMode.STOP, steering_angle)


def _finite(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise MessageError(f"{name} = {value!r}: expected a number")
    value = float(value)
    if not math.isfinite(value):
        raise MessageError(f"{name} = {value!r}: expected a finite number")
    return value


def _sequence(value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < _U32:
        raise MessageError(f"sequence = {value!r}: expected an integer in [0, 2**32)")
    return value


def _check_header(data: bytes, layout: struct.Struct, kind: int, what: str) -> tuple:
    if len(data) != layout.size:
        raise MessageError(f"{what} of {len(data)} bytes: expected {layout.size}")
    fields = layout.unpack(data)
    if fields[0] != MAGIC or fields[1] != kind or fields[2] != VERSION:
        raise MessageError(f"{what} header {fields[:3]!r}: expected ({MAGIC!r}, {kind}, "
                           f"{VERSION})")
    return fields


def _json_object(data: bytes, what: str) -> dict:
    if len(data) > MAX_JSON_BYTES:
        raise MessageError(f"{what} of {len(data)} bytes: expected at most {MAX_JSON_BYTES}")
    try:
        obj = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MessageError(f"{what}: not one JSON object ({exc})") from None
    if not isinstance(obj, dict):
        raise MessageError(f"{what}: expected a JSON object, got {type(obj).__name__}")
    return obj


# -- poses -------------------------------------------------------------------------------


def encode_pose(pose: Pose, fmt: str = "binary") -> bytes:
    """The packet of ``pose`` in ``fmt`` ("binary" or "json")."""
    if fmt == "json":
        obj = {"seq": pose.sequence, "t": pose.timestamp, "x": pose.x, "y": pose.y,
               "heading": pose.heading}
        for name in ("steer", "speed"):
            if getattr(pose, name) is not None:
                obj[name] = getattr(pose, name)
        return (json.dumps(obj, allow_nan=True) + "\n").encode("utf-8")
    if fmt != "binary":
        raise ValueError(f"pose format = {fmt!r}: expected one of {POSE_FORMATS}")
    flags = (_STEER_FLAG if pose.steer is not None else 0) | (
        _SPEED_FLAG if pose.speed is not None else 0)
    return POSE_STRUCT.pack(MAGIC, POSE_KIND, VERSION, flags, pose.sequence, pose.timestamp,
                            pose.x, pose.y, pose.heading, pose.steer or 0.0,
                            pose.speed or 0.0)


def decode_pose(data: bytes, fmt: str = "binary") -> Pose:
    """The :class:`Pose` of a packet; :class:`MessageError` if it is malformed."""
    if fmt == "json":
        obj = _json_object(data, "pose")
        unknown = set(obj) - {"seq", "t", "x", "y", "heading", "steer", "speed"}
        missing = {"seq", "t", "x", "y", "heading"} - set(obj)
        if unknown or missing:
            raise MessageError(f"pose fields: missing {sorted(missing)}, unknown "
                               f"{sorted(unknown)}")
        optional = {n: _finite(n, obj[n]) for n in ("steer", "speed") if obj.get(n) is not None}
        return Pose(_sequence(obj["seq"]), _finite("t", obj["t"]), _finite("x", obj["x"]),
                    _finite("y", obj["y"]), _finite("heading", obj["heading"]), **optional)
    if fmt != "binary":
        raise ValueError(f"pose format = {fmt!r}: expected one of {POSE_FORMATS}")
    _, _, _, flags, seq, stamp, x, y, heading, steer, speed = _check_header(
        data, POSE_STRUCT, POSE_KIND, "pose")
    if flags & ~(_STEER_FLAG | _SPEED_FLAG):
        raise MessageError(f"pose flags = {flags:#x}: expected bits 0 (steer) and 1 (speed)")
    values = [_finite(n, v) for n, v in (("timestamp", stamp), ("x", x), ("y", y),
                                         ("heading", heading))]
    return Pose(seq, *values,
                steer=_finite("steer", steer) if flags & _STEER_FLAG else None,
                speed=_finite("speed", speed) if flags & _SPEED_FLAG else None)


# -- commands ----------------------------------------------------------------------------


@dataclass(frozen=True)
class OsoyooFormat:
    """The paper's two-byte command: [steering degrees + 40, motor PWM].

    Parameters
    ----------
    pwm_gain : float
        PWM units per m/s [1/(m/s)].
    pwm_offset : float
        PWM at zero speed (the motor's dead band), 0 by default.

    The steering angle is rounded to whole degrees (the packet's resolution) and must
    lie within +-40 degrees; the PWM is clipped to 0..255 (forward only).

    >>> fmt = OsoyooFormat(pwm_gain=1000.0)
    >>> fmt.encode_values(-0.35, 0.1)
    b'\\x14d'
    """

    pwm_gain: float = 1000.0
    pwm_offset: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.pwm_gain) and self.pwm_gain > 0):
            raise ValueError(f"pwm_gain = {self.pwm_gain!r}: expected a number > 0 "
                             "[PWM per m/s]")
        if not (math.isfinite(self.pwm_offset) and 0 <= self.pwm_offset <= 255):
            raise ValueError(f"pwm_offset = {self.pwm_offset!r}: expected a PWM in [0, 255]")

    def encode_values(self, steering_angle: float, speed: float) -> bytes:
        degrees = round(math.degrees(steering_angle))
        steer_byte = min(max(degrees + 40, 0), 80)
        pwm = 0 if speed <= 0 else round(self.pwm_gain * speed + self.pwm_offset)
        return bytes((steer_byte, min(max(pwm, 0), 255)))

    def decode_values(self, data: bytes) -> tuple[float, float]:
        """(steering_angle [rad], speed [m/s]) of a packet."""
        if len(data) != 2:
            raise MessageError(f"osoyoo command of {len(data)} bytes: expected 2")
        if data[0] > 80:
            raise MessageError(f"osoyoo steering byte {data[0]}: expected 0..80 "
                               "(degrees + 40)")
        speed = max(data[1] - self.pwm_offset, 0.0) / self.pwm_gain if data[1] else 0.0
        return math.radians(data[0] - 40), speed


_COMMAND_FIELDS = ("steering_angle", "steering_angle_velocity", "speed", "acceleration",
                   "jerk")


def encode_command(command: Command, fmt: str = "binary",
                   osoyoo: OsoyooFormat | None = None) -> bytes:
    """The packet of ``command`` in ``fmt`` ("binary", "json" or "osoyoo")."""
    if fmt == "osoyoo":
        speed = 0.0 if command.mode == CommandMode.STOP else command.speed
        return (osoyoo or OsoyooFormat()).encode_values(command.steering_angle, speed)
    values = [getattr(command, n) for n in _COMMAND_FIELDS]
    if fmt == "json":
        obj = {"seq": command.sequence, "t": command.timestamp, "mode": int(command.mode),
               **dict(zip(_COMMAND_FIELDS, values, strict=True))}
        return (json.dumps(obj) + "\n").encode("utf-8")
    if fmt != "binary":
        raise ValueError(f"command format = {fmt!r}: expected one of {COMMAND_FORMATS}")
    return COMMAND_STRUCT.pack(MAGIC, COMMAND_KIND, VERSION, int(command.mode),
                               command.sequence, command.timestamp, *values)


def decode_command(data: bytes, fmt: str = "binary",
                   osoyoo: OsoyooFormat | None = None) -> Command:
    """The :class:`Command` of a packet; :class:`MessageError` if it is malformed. An
    OSOYOO packet has no sequence or time (both 0) and no rates; PWM 0 reads as STOP."""
    if fmt == "osoyoo":
        steer, speed = (osoyoo or OsoyooFormat()).decode_values(data)
        mode = CommandMode.KAPPA_0 if speed > 0 else CommandMode.STOP
        return Command(0, 0.0, mode, steer, speed=speed)
    if fmt == "json":
        obj = _json_object(data, "command")
        names = {"seq", "t", "mode", *_COMMAND_FIELDS}
        if set(obj) != names:
            raise MessageError(f"command fields {sorted(obj)}: expected {sorted(names)}")
        seq, stamp, mode = obj["seq"], obj["t"], obj["mode"]
        values = [obj[n] for n in _COMMAND_FIELDS]
    elif fmt == "binary":
        _, _, _, mode, seq, stamp, *values = _check_header(data, COMMAND_STRUCT,
                                                           COMMAND_KIND, "command")
    else:
        raise ValueError(f"command format = {fmt!r}: expected one of {COMMAND_FORMATS}")
    if mode not in {m.value for m in CommandMode} or isinstance(mode, bool):
        raise MessageError(f"command mode = {mode!r}: expected one of "
                           f"{[m.value for m in CommandMode]}")
    return Command(_sequence(seq), _finite("timestamp", stamp), CommandMode(mode),
                   *(_finite(n, v) for n, v in zip(_COMMAND_FIELDS, values, strict=True)))
