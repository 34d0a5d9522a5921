"""Where poses come from and commands go: UDP sockets, a CSV replay, and the inbox that
keeps only the newest good pose.

Addresses are ``udp://HOST:PORT`` (:func:`parse_udp_address`). A :class:`UdpPoseSource`
binds to its address and is drained without blocking once a tick (at most
``max_packets`` datagrams); a :class:`CsvPoseSource` releases the rows of a pose log
as the loop's clock passes their times. :class:`PoseInbox` decodes, checks and counts:
a malformed, non-finite, out-of-order or stale packet is dropped and counted, never
raised, and of several good poses only the newest is kept.
"""

from __future__ import annotations

import csv
import math
import socket
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from pathinvariant.realtime.messages import MessageError, Pose, decode_pose

__all__ = ["parse_udp_address", "UdpPoseSource", "CsvPoseSource", "UdpSender",
           "PoseInbox", "InboxCounts", "read_pose_csv"]

#: the largest datagram read [bytes]; longer ones are truncated and fail their size check
_DATAGRAM = 2048


def parse_udp_address(text: str, option: str = "--pose") -> tuple[str, int]:
    """(host, port) of ``udp://HOST:PORT``; ValueError naming ``option`` otherwise."""
    parts = urlsplit(str(text))
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != "udp" or not parts.hostname or port is None or parts.path not in (
            "", "/"):
        raise ValueError(f"{option} = {text!r}: expected udp://HOST:PORT "
                         "(e.g. udp://127.0.0.1:10001)")
    return parts.hostname, port


class UdpPoseSource:
    """A bound, non-blocking UDP socket of pose datagrams.

    ``port`` 0 binds an ephemeral port (``address`` tells which).
    """

    def __init__(self, host: str, port: int, fmt: str = "binary", max_packets: int = 256):
        self.fmt = fmt
        self.max_packets = int(max_packets)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind((host, port))
        except OSError as exc:
            self.sock.close()
            raise OSError(f"--pose udp://{host}:{port}: cannot bind ({exc.strerror or exc})"
                          ) from None
        self.sock.setblocking(False)

    @property
    def address(self) -> tuple[str, int]:
        return self.sock.getsockname()

    def poll(self, now: float) -> list:
        """The datagrams waiting now, decoded: Pose or MessageError each (at most
        ``max_packets``; the rest wait for the next tick)."""
        out = []
        for _ in range(self.max_packets):
            try:
                data = self.sock.recv(_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:  # e.g. ICMP errors surfacing on Linux: not a pose
                out.append(MessageError(f"socket: {exc}"))
                continue
            try:
                out.append(decode_pose(data, self.fmt))
            except MessageError as exc:
                out.append(exc)
        return out

    def close(self) -> None:
        self.sock.close()


def read_pose_csv(path) -> list[Pose]:
    """The poses of a CSV with the header ``t,x,y,heading[,steer][,speed]`` (``seq`` is
    optional: the row number otherwise); ValueError names the line of a bad row."""
    path = Path(path)
    poses = []
    try:
        fh = open(path, encoding="utf-8", newline="")
    except OSError as exc:
        raise OSError(f"--pose {str(path)!r}: cannot read ({exc.strerror or exc})") from None
    with fh:
        reader = csv.DictReader(fh)
        header = set(reader.fieldnames or ())
        required = {"t", "x", "y", "heading"}
        if not required <= header or header - required - {"seq", "steer", "speed"}:
            raise ValueError(f"{path}: columns {sorted(header)}, expected t, x, y, heading "
                             "and optionally seq, steer, speed")
        for number, row in enumerate(reader, start=2):
            try:
                values = {k: float(v) for k, v in row.items() if v not in (None, "")}
            except ValueError:
                raise ValueError(f"{path}:{number}: expected numbers, got {row}") from None
            if not all(math.isfinite(v) for v in values.values()) or not required <= set(
                    values):
                raise ValueError(f"{path}:{number}: expected finite t, x, y, heading")
            poses.append(Pose(int(values.get("seq", number - 2)), values["t"], values["x"],
                              values["y"], values["heading"], values.get("steer"),
                              values.get("speed")))
    if not poses:
        raise ValueError(f"{path}: no poses")
    return poses


class CsvPoseSource:
    """A pose log replayed on the loop's clock: row k is released at
    ``start + (t_k - t_0)`` and stamped with that time."""

    def __init__(self, poses: list[Pose]):
        self.poses = poses
        self.next = 0
        self.start = None

    def poll(self, now: float) -> list:
        if self.start is None:
            self.start = now
        t0 = self.poses[0].timestamp
        out = []
        while self.next < len(self.poses) and (
                self.poses[self.next].timestamp - t0 <= now - self.start):
            p = self.poses[self.next]
            out.append(Pose(p.sequence, self.start + p.timestamp - t0, p.x, p.y, p.heading,
                            p.steer, p.speed))
            self.next += 1
        return out

    @property
    def finished(self) -> bool:
        return self.next >= len(self.poses)

    def close(self) -> None:
        pass


class UdpSender:
    """An unconnected UDP socket that sends datagrams to one address."""

    def __init__(self, host: str, port: int):
        self.target = (host, port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.errors = 0

    def send(self, data: bytes) -> bool:
        """Send one datagram; False (counted in ``errors``) if the OS refused it."""
        try:
            self.sock.sendto(data, self.target)
            return True
        except OSError:
            self.errors += 1
            return False

    def close(self) -> None:
        self.sock.close()


@dataclass
class InboxCounts:
    """Packets seen by a :class:`PoseInbox`, by fate."""

    received: int = 0  #: every datagram or row
    accepted: int = 0  #: good poses used by a tick
    superseded: int = 0  #: good poses dropped because a newer one arrived by the same tick
    malformed: int = 0  #: wrong size, header, fields or JSON
    non_finite: int = 0  #: a NaN or infinite number
    out_of_order: int = 0  #: sequence not after the last accepted one
    stale: int = 0  #: older than ``max_age`` when read

    @property
    def dropped(self) -> int:
        """Packets thrown away as bad (superseded ones are not bad)."""
        return self.malformed + self.non_finite + self.out_of_order + self.stale


@dataclass
class PoseInbox:
    """Keeps the newest good pose of each tick and counts the rest.

    Order is judged on the sequence number with serial arithmetic (a wrap of the
    32-bit counter is in order); staleness on the pose's time stamp (host clock).
    """

    max_age: float = 0.1  #: [s]
    counts: InboxCounts = field(default_factory=InboxCounts)
    last_sequence: int | None = None

    def newest(self, items, now: float) -> Pose | None:
        """The newest good pose of ``items`` (Pose or MessageError each), or None."""
        best = None
        for item in items:
            self.counts.received += 1
            if isinstance(item, MessageError):
                if "finite" in str(item):
                    self.counts.non_finite += 1
                else:
                    self.counts.malformed += 1
                continue
            reference = best.sequence if best is not None else self.last_sequence
            if reference is not None and not 0 < (item.sequence - reference) % 2**32 < 2**31:
                self.counts.out_of_order += 1
                continue
            if now - item.timestamp > self.max_age:
                self.counts.stale += 1
                continue
            if best is not None:
                self.counts.superseded += 1
            best = item
        if best is not None:
            self.counts.accepted += 1
            self.last_sequence = best.sequence
        return best
