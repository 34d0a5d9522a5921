"""The control loop on a simulated clock (exact and instant) and on a replayed pose log:
the watchdog stops the car within its time and resumes with a replan; kappa_0 on a car
exactly on the circle commands the circle's steering angle and the nominal speed."""

import json
import math
import socket
import time
from dataclasses import replace

import numpy as np
import pytest
from realtime_fakes import FakeClock, SyncPlanning, circle_pose

from pathinvariant.cli import main
from pathinvariant.realtime import CommandMode, DriveSettings, StartRefused, drive
from pathinvariant.realtime.loop import COMMAND_COLUMNS
from pathinvariant.realtime.messages import decode_command
from pathinvariant.realtime.transport import CsvPoseSource
from pathinvariant.scenarios.assembly import build_closed_loop
from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve

RADIUS, SPEED, WHEELBASE = 1.5, 0.5, 0.3  # paper-circle-outside
STEADY_STEER = math.atan(WHEELBASE / RADIUS)
START = (RADIUS, 0.0, math.pi / 2, STEADY_STEER)


def _scenario():
    return apply_overrides(as_scenario("paper-circle-outside"), start=START)


def _circle_log(times):
    return [circle_pose(k, t, RADIUS, SPEED, t) for k, t in enumerate(times)]


def test_watchdog_stops_within_its_time_and_resumes_with_a_replan():
    before = np.arange(0.0, 1.0, 0.01)  # poses at 100 Hz, then a 0.5 s cut
    after = np.arange(1.5, 2.5, 0.01)
    source = CsvPoseSource(_circle_log(np.concatenate([before, after])))
    clock = FakeClock()
    sent = []
    settings = DriveSettings(rate=50.0, duration=2.2, watchdog=0.2, spin=0.0)
    scenario = _scenario()
    planning = SyncPlanning(build_closed_loop(resolve(scenario)))
    result = drive(scenario, source, lambda data: sent.append(data) or True, settings,
                   clock=clock, sleep=clock.sleep, planning=planning)
    commands = [decode_command(data) for data in sent]
    timing = result.timing
    t = timing["t_scheduled"]
    modes = timing["mode"]
    last_pose = before[-1]
    stops = t[modes == CommandMode.STOP]
    # the first stop: the first tick more than `watchdog` after the last pose
    assert last_pose + 0.2 < stops[0] <= last_pose + 0.2 + settings.period + 1e-9
    # stop commands until the poses are back, none before the cut
    assert np.all(modes[(t > last_pose + 0.2 + 1e-9) & (t < 1.5 - 1e-9)] == CommandMode.STOP)
    assert np.all(modes[t < last_pose + 0.2] == CommandMode.KAPPA_0)
    assert result.realtime.watchdog_stops == 1
    # back: a jump into kappa_1 with a new plan from where the car is (stopped on the
    # path: the plan is the path ahead), which brings the car up to speed and back
    # into kappa_0
    back = t >= 1.5 - 1e-9
    assert modes[back][0] == CommandMode.KAPPA_1 and modes[back][-1] == CommandMode.KAPPA_0
    assert len(planning.requests) == 1
    resumed = circle_pose(0, 1.5, RADIUS, SPEED, 0.0)
    np.testing.assert_allclose(planning.requests[0][0][:3],
                               [resumed.x, resumed.y, resumed.heading], atol=1e-12)
    k1 = [i for i, c in enumerate(commands) if c.mode == CommandMode.KAPPA_1]
    assert commands[k1[0]].speed == 0.0  # from standstill
    # kappa_0 again once the speed has reached the supervisor's speed_enter
    assert commands[k1[-1] + 1].mode == CommandMode.KAPPA_0
    assert commands[k1[-1]].speed < 0.05 <= commands[k1[-1] + 1].speed
    m = result.run.metrics
    assert m.mode_switches == 2 and m.plans == 1 and m.failed_plans == 0
    assert m.final_mode == "kappa_0"
    # every command finite, and the last one a stop
    assert all(np.isfinite([c.steering_angle, c.speed]).all() for c in commands)
    assert commands[-1].mode == CommandMode.STOP
    # before the cut: the car on the circle gets the circle's steering and speed
    ok = [c for c in commands[:40]]
    assert max(abs(c.steering_angle - STEADY_STEER) for c in ok) < 1e-3
    assert max(abs(c.speed - SPEED) for c in ok) < 1e-3


def test_refuses_a_start_in_an_obstacle_and_outside_the_workspace():
    clock = FakeClock()
    for position, match in (((1.1, 0.1), "inside an obstacle"), ((1.0, 0.0), "inside an obstacle"),
                            ((5.0, 0.0), "outside the workspace")):
        sent = []
        pose = circle_pose(0, 0.0, 1.0, 0.0, 0.0)
        log = [type(pose)(0, 0.0, position[0], position[1], 0.0)]
        with pytest.raises(StartRefused, match=match):
            drive(_scenario(), CsvPoseSource(log), lambda d, sent=sent: sent.append(d) or True,
                  DriveSettings(rate=50.0, duration=1.0, spin=0.0), clock=clock,
                  sleep=clock.sleep)
        assert [decode_command(d).mode for d in sent] == [CommandMode.STOP]


def test_no_first_pose():
    clock = FakeClock()

    class Silent:
        def poll(self, now):
            return []

    with pytest.raises(StartRefused, match="no pose within first_pose_timeout = 0.5 s"):
        drive(_scenario(), Silent(), lambda d: True,
              DriveSettings(first_pose_timeout=0.5, spin=0.0), clock=clock,
              sleep=clock.sleep)


def test_cli_replays_a_pose_log_to_an_osoyoo_car(tmp_path):
    """The paper's packet on a real socket: the steady circle is 11 degrees left
    (byte 51) at PWM 100 for 0.5 m/s with 200 PWM per m/s; the last packet is a stop."""
    times = np.arange(0.0, 1.5, 0.01)
    rows = ["t,x,y,heading"] + [f"{float(p.timestamp)!r},{p.x!r},{p.y!r},{float(p.heading)!r}"
                                for p in _circle_log(times)]
    log = tmp_path / "poses.csv"
    log.write_text("\n".join(rows) + "\n")
    car = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    car.bind(("127.0.0.1", 0))
    car.setblocking(False)
    port = car.getsockname()[1]
    out = tmp_path / "out"
    try:
        code = main(["drive", "paper-circle-outside", "--start",
                     ",".join(repr(v) for v in START), "--pose", str(log), "--command",
                     f"udp://127.0.0.1:{port}", "--command-format", "osoyoo", "--pwm-gain",
                     "200", "--rate", "20", "--duration", "1.0", "--out", str(out),
                     "--no-figures", "-q"])
        packets = []
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            try:
                packets.append(car.recv(16))
            except BlockingIOError:
                if packets and packets[-1][1] == 0:
                    break
                time.sleep(0.01)
    finally:
        car.close()
    assert code == 0  # on the path throughout: converged
    # every command the loop reports sent reached the car (a loaded machine may skip
    # ticks of the 20 Hz, 1 s run: their number is the loop's, not the wall clock's)
    sent = json.loads((out / "metrics.json").read_text())["realtime"]["commands_sent"]
    assert len(packets) == sent >= 10
    assert set(packets[:-1]) == {bytes([40 + round(math.degrees(STEADY_STEER)), 100])}
    assert packets[-1] == bytes([51, 0])
    assert (out / "timing.csv").is_file() and (out / "metrics.json").is_file()
    # commands.csv: one row per packet, the fields of Command; the steady circle's angle
    table = np.genfromtxt(out / "commands.csv", delimiter=",", names=True)
    assert table.dtype.names == COMMAND_COLUMNS and len(table) == sent
    np.testing.assert_allclose(table["steering_angle"][:-1], STEADY_STEER, atol=1e-3)
    assert table["mode"][-1] == CommandMode.STOP and np.all(np.diff(table["sequence"]) == 1)


def test_the_rehearsal_before_each_tick_changes_no_command():
    """The watchdog run above (kappa_0, stop, a replan in kappa_1, kappa_0 again) sends
    the same commands with and without the rehearsal of each tick (all but the time
    stamp)."""
    times = np.concatenate([np.arange(0.0, 1.0, 0.01), np.arange(1.5, 2.5, 0.01)])
    scenario = _scenario()
    setup = build_closed_loop(resolve(scenario))
    sent = {}
    for rehearse in (True, False):
        clock = FakeClock()
        out = sent[rehearse] = []
        drive(scenario, CsvPoseSource(_circle_log(times)), lambda d, o=out: o.append(d) or True,
              DriveSettings(rate=50.0, duration=2.2, spin=0.0, rehearse=rehearse),
              clock=clock, sleep=clock.sleep, planning=SyncPlanning(setup))
    rehearsed, plain = ([replace(decode_command(d), timestamp=0.0) for d in sent[r]]
                        for r in (True, False))
    assert len(rehearsed) > 100 and {c.mode for c in rehearsed} >= {
        CommandMode.KAPPA_0, CommandMode.KAPPA_1, CommandMode.STOP}
    assert rehearsed == plain


def test_a_rehearsal_leaves_the_controller_unchanged():
    from pathinvariant.realtime.controller import RealtimeController

    setup = build_closed_loop(resolve(_scenario()))
    controller = RealtimeController(setup, SyncPlanning(setup))
    controller.start(0.0, circle_pose(0, 0.0, RADIUS, SPEED, 0.0), initial_steer=STEADY_STEER)
    controller.step(0.02, circle_pose(1, 0.02, RADIUS, SPEED, 0.02), 1, 0.02)
    z, u, t = controller.z.copy(), controller.u.copy(), controller.t
    samples = len(controller.samples)
    controller.rehearse(0.04)
    np.testing.assert_array_equal(controller.z, z)
    np.testing.assert_array_equal(controller.u, u)
    assert (controller.t, len(controller.samples)) == (t, samples)
