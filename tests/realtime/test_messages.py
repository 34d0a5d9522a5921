"""Wire formats against their documented byte layouts (docs/realtime.md)."""

import math
import socket
import struct

import pytest

from pathinvariant.realtime.messages import (
    COMMAND_STRUCT,
    POSE_STRUCT,
    Command,
    CommandMode,
    MessageError,
    OsoyooFormat,
    Pose,
    decode_command,
    decode_pose,
    encode_command,
    encode_pose,
)


def test_pose_layout_is_the_documented_one():
    assert POSE_STRUCT.size == 60 and COMMAND_STRUCT.size == 60
    # built by hand from the documented offsets, not with the module's struct
    data = bytearray(60)
    data[0:2] = b"PI"
    data[2], data[3] = 1, 1
    struct.pack_into("<H", data, 4, 0b11)
    struct.pack_into("<I", data, 8, 7)
    struct.pack_into("<6d", data, 12, 12.5, 1.0, -2.0, 0.25, 0.1, 0.5)
    assert decode_pose(bytes(data)) == Pose(7, 12.5, 1.0, -2.0, 0.25, steer=0.1, speed=0.5)
    struct.pack_into("<H", data, 4, 0)
    assert decode_pose(bytes(data)) == Pose(7, 12.5, 1.0, -2.0, 0.25)


def test_command_layout_is_the_documented_one():
    cmd = Command(9, 3.0, CommandMode.KAPPA_1, 0.2, 0.5, 0.4, 0.1, -1.0)
    data = encode_command(cmd)
    assert data[:2] == b"PI" and data[2] == 2 and data[3] == 1 and data[4] == 1
    assert struct.unpack_from("<I", data, 8) == (9,)
    assert struct.unpack_from("<6d", data, 12) == (3.0, 0.2, 0.5, 0.4, 0.1, -1.0)
    assert decode_command(data) == cmd


@pytest.mark.parametrize("fmt", ["binary", "json"])
@pytest.mark.parametrize("pose", [Pose(1, 2.0, 3.0, 4.0, -1.0),
                                  Pose(2**32 - 1, 0.5, -3.0, 0.0, 3.0, steer=-0.3, speed=0.0)])
def test_pose_round_trip(fmt, pose):
    assert decode_pose(encode_pose(pose, fmt), fmt) == pose


def test_command_json_round_trip():
    cmd = Command(3, 1.5, CommandMode.STOP, -0.1)
    assert decode_command(encode_command(cmd, "json"), "json") == cmd


@pytest.mark.parametrize("data, match", [
    (b"", "0 bytes: expected 60"),
    (b"x" * 61, "61 bytes: expected 60"),
    (b"XX" + encode_pose(Pose(1, 0.0, 0.0, 0.0, 0.0))[2:], "header"),
    (encode_command(Command.stop(1, 0.0)), "header"),  # a command is not a pose
])
def test_malformed_binary_pose(data, match):
    with pytest.raises(MessageError, match=match):
        decode_pose(data)


def test_unknown_flags_and_non_finite_pose():
    good = bytearray(encode_pose(Pose(1, 0.0, 0.0, 0.0, 0.0)))
    struct.pack_into("<H", good, 4, 4)
    with pytest.raises(MessageError, match="flags"):
        decode_pose(bytes(good))
    with pytest.raises(MessageError, match="x = nan: expected a finite number"):
        decode_pose(encode_pose(Pose(1, 0.0, math.nan, 0.0, 0.0)))
    with pytest.raises(MessageError, match="heading = inf"):
        decode_pose(b'{"seq": 1, "t": 0, "x": 0, "y": 0, "heading": Infinity}', "json")


@pytest.mark.parametrize("text, match", [
    (b"[1, 2]", "expected a JSON object"),
    (b"{not json", "not one JSON object"),
    (b'{"seq": 1, "t": 0, "x": 0, "y": 0}', "missing \\['heading'\\]"),
    (b'{"seq": 1, "t": 0, "x": 0, "y": 0, "heading": 0, "z": 1}', "unknown \\['z'\\]"),
    (b'{"seq": -1, "t": 0, "x": 0, "y": 0, "heading": 0}', "sequence = -1"),
    (b'{"seq": 1, "t": 0, "x": "0", "y": 0, "heading": 0}', "x = '0': expected a number"),
    (b'{"seq": 1, "t": 0, "x": true, "y": 0, "heading": 0}', "x = True"),
    (b" " * 1025, "at most 1024"),
])
def test_malformed_json_pose(text, match):
    with pytest.raises(MessageError, match=match):
        decode_pose(text, "json")


def test_bad_command_mode():
    data = bytearray(encode_command(Command.stop(1, 0.0)))
    data[4] = 9
    with pytest.raises(MessageError, match="mode = 9"):
        decode_command(bytes(data))


def test_osoyoo_bytes_are_the_papers():
    fmt = OsoyooFormat(pwm_gain=1000.0)
    # the paper's car: +-0.35 rad (20 deg), 0.1 m/s
    assert fmt.encode_values(-0.35, 0.1) == bytes([40 - 20, 100])
    assert fmt.encode_values(0.35, 0.1) == bytes([40 + 20, 100])
    assert fmt.encode_values(0.0, 0.0) == bytes([40, 0])
    assert fmt.encode_values(0.0, 1.0) == bytes([40, 255])  # PWM clipped
    stop = encode_command(Command.stop(1, 0.0, 0.1), "osoyoo", fmt)
    assert stop == bytes([40 + 6, 0])


def test_osoyoo_round_trip_over_loopback():
    fmt = OsoyooFormat(pwm_gain=500.0, pwm_offset=20.0)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(2.0)
    try:
        for steer in (-0.35, -0.1234, 0.0, 0.2, 0.35):
            cmd = Command(1, 0.0, CommandMode.KAPPA_0, steer, speed=0.3)
            tx.sendto(encode_command(cmd, "osoyoo", fmt), rx.getsockname())
            back = decode_command(rx.recv(64), "osoyoo", fmt)
            # one-degree steps, and PWM steps of 1/gain m/s
            assert abs(back.steering_angle - steer) <= math.radians(0.5) + 1e-12
            assert back.steering_angle == pytest.approx(math.radians(round(math.degrees(steer))))
            assert abs(back.speed - 0.3) <= 0.5 / 500.0 + 1e-12
    finally:
        rx.close()
        tx.close()


def test_osoyoo_malformed_and_bad_parameters():
    fmt = OsoyooFormat()
    with pytest.raises(MessageError, match="3 bytes: expected 2"):
        fmt.decode_values(b"abc")
    with pytest.raises(MessageError, match="steering byte 81"):
        fmt.decode_values(bytes([81, 0]))
    with pytest.raises(ValueError, match="pwm_gain = 0"):
        OsoyooFormat(pwm_gain=0)
    with pytest.raises(ValueError, match="pwm_offset = 300"):
        OsoyooFormat(pwm_offset=300)
