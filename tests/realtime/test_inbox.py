"""The pose inbox: newest good pose kept; malformed, non-finite, out-of-order and stale
packets dropped and counted, over a real loopback socket."""

import math
import socket
import time

import pytest

from pathinvariant.realtime.messages import Pose, encode_pose
from pathinvariant.realtime.transport import (
    PoseInbox,
    UdpPoseSource,
    parse_udp_address,
    read_pose_csv,
)


def _wait_for(source, count, now):
    items = []
    for _ in range(200):  # bounded: at most ~2 s
        items += source.poll(now)
        if len(items) >= count:
            return items
        time.sleep(0.01)
    return items


def test_counts_over_loopback():
    source = UdpPoseSource("127.0.0.1", 0)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        now = 50.0
        packets = [
            encode_pose(Pose(10, now, 1.0, 2.0, 0.0)),
            b"garbage",  # malformed: size
            encode_pose(Pose(11, now, math.nan, 2.0, 0.0)),  # non-finite
            encode_pose(Pose(12, now - 1.0, 1.0, 2.0, 0.0)),  # stale (1 s old)
            encode_pose(Pose(9, now, 1.0, 2.0, 0.0)),  # out of order
            encode_pose(Pose(13, now, 1.5, 2.5, 0.5)),  # the newest good one
            encode_pose(Pose(13, now, 9.0, 9.0, 0.0)),  # repeated sequence: out of order
        ]
        for data in packets:
            tx.sendto(data, source.address)
        items = _wait_for(source, len(packets), now)
        assert len(items) == len(packets)
        inbox = PoseInbox(max_age=0.1)
        newest = inbox.newest(items, now)
        assert newest == Pose(13, now, 1.5, 2.5, 0.5)
        c = inbox.counts
        assert (c.received, c.malformed, c.non_finite, c.stale, c.out_of_order,
                c.superseded, c.accepted) == (7, 1, 1, 1, 2, 1, 1)
        assert c.dropped == 5
        # the next tick: anything not after sequence 13 is out of order
        assert inbox.newest([Pose(13, now, 0, 0, 0), Pose(5, now, 0, 0, 0)], now) is None
        assert inbox.counts.out_of_order == 4
    finally:
        source.close()
        tx.close()


def test_sequence_wraps_in_order():
    inbox = PoseInbox()
    assert inbox.newest([Pose(2**32 - 1, 0.0, 0, 0, 0)], 0.0) is not None
    assert inbox.newest([Pose(0, 0.0, 1, 0, 0)], 0.0).x == 1
    assert inbox.counts.out_of_order == 0


@pytest.mark.parametrize("text", ["udp://127.0.0.1", "tcp://127.0.0.1:5", "127.0.0.1:5",
                                  "udp://:5", "udp://127.0.0.1:99999"])
def test_bad_address(text):
    with pytest.raises(ValueError, match=r"--pose = .*expected udp://HOST:PORT"):
        parse_udp_address(text)


def test_pose_csv(tmp_path):
    good = tmp_path / "poses.csv"
    good.write_text("t,x,y,heading,speed\n0.0,1,2,0.5,0.1\n0.01,1.1,2,0.5,\n")
    poses = read_pose_csv(good)
    assert poses == [Pose(0, 0.0, 1.0, 2.0, 0.5, speed=0.1), Pose(1, 0.01, 1.1, 2.0, 0.5)]
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y,heading\n0,1,2,nan\n")
    with pytest.raises(ValueError, match="bad.csv:2: expected finite"):
        read_pose_csv(bad)
    columns = tmp_path / "columns.csv"
    columns.write_text("t,x,y\n0,1,2\n")
    with pytest.raises(ValueError, match="expected t, x, y, heading"):
        read_pose_csv(columns)
