"""``pathinvariant drive`` against ``pathinvariant simcar`` on loopback: loop timing and
what the true car achieves.

Each case runs simcar in its own process (``python -m pathinvariant simcar``, 1 kHz
plant, poses at 120 Hz) and the drive loop in this process, on paper-circle-outside
(start (3.5, -1.2), kappa_1 first, then kappa_0 on the circle):

- ``100 Hz ideal``: the struct command with its held rates, ideal actuators. At each
  of ``--cuts`` (seconds) the pose stream is cut for 0.3 s (a wrapper around the socket
  drops every pose), so the watchdog stops the car and the loop resumes with a replan
  made in the worker process while the loop keeps ticking: the deadline misses of the
  ticks with a plan pending are counted separately.
- ``20 Hz paper car``: the paper's experiment: wheelbase 0.27 m, steering +-0.35 rad,
  circle r = 1.7 m, 0.1 m/s, the two-byte OSOYOO command (1-degree steps; PWM 1000 per
  m/s), a steering servo with a 0.1 s lag and a 3 rad/s rate limit, a 0.1 s speed lag.

- ``100 Hz ideal, baseline: no rehearsal``: the first case without the rehearsal of each
  tick before its deadline (``DriveSettings.rehearse = False``): what the rehearsal buys.

Baseline measured in the same process: an empty loop at the same rate (the same wait
on the monotonic clock and one UDP send a tick, no controller), whose jitter is the
floor this machine gives; ``x floor`` is the loop's p99 jitter over the floor's.

Accuracy is the *true* car's distance to the path (simcar's log), over the last
``--window`` seconds: max and RMS.

Run:

    PYTHONPATH=src python benchmarks/realtime.py [--duration 20] [--cuts 8 11 14] [--priority 50]
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pathinvariant
from pathinvariant.realtime import DriveSettings, OsoyooFormat, drive
from pathinvariant.realtime.clock import realtime_priority, wait_until
from pathinvariant.realtime.loop import percentiles
from pathinvariant.realtime.transport import UdpPoseSource, UdpSender
from pathinvariant.scenarios.overrides import apply_overrides, as_scenario

PAPER_CAR = {"car.wheelbase": 0.27, "car.max_steer": 0.35, "path.radius": 1.7,
             "local_controller.nominal_speed": 0.1}


class CutSource:
    """A pose source that loses every pose for ``length`` seconds from each time in
    ``cuts`` [s after its first poll]."""

    def __init__(self, source, cuts=(), length: float = 0.3):
        self.source, self.cuts, self.length, self.start = source, tuple(cuts), length, None

    def poll(self, now):
        items = self.source.poll(now)
        self.start = self.start if self.start is not None else now
        if any(c <= now - self.start < c + self.length for c in self.cuts):
            return []
        return items


def simcar(scenario_args, pose_port: int, truth: Path, knobs) -> tuple:
    """simcar in its own process; its command port."""
    env = {**os.environ, "PYTHONPATH": str(Path(pathinvariant.__file__).parents[1])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathinvariant", "simcar", "paper-circle-outside",
         *scenario_args, "--listen", "udp://127.0.0.1:0", "--send",
         f"udp://127.0.0.1:{pose_port}", "--duration", "600", "--out", str(truth), *knobs],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    found = re.search(r"udp://127\.0\.0\.1:(\d+)", proc.stdout.readline())
    if not found:
        raise RuntimeError(f"simcar did not start: {proc.stderr.read()}")
    return proc, int(found.group(1))


def floor_loop(rate: float, seconds: float, spin: float, priority) -> dict:
    """The empty loop: wait, send, repeat; its tick jitter [s]."""
    sender = UdpSender("127.0.0.1", 9)  # discard port: nobody listens
    period, jitter = 1.0 / rate, []
    with realtime_priority(priority):
        t0 = time.monotonic()
        for k in range(int(seconds * rate)):
            target = t0 + k * period
            wait_until(target, spin, time.monotonic, time.sleep)
            jitter.append(time.monotonic() - target)
            sender.send(b"x" * 60)
    sender.close()
    return percentiles(jitter)


def case(name, settings_overrides, rate, duration, cuts, knobs, command_format, window,
         priority, rehearse=True):
    scenario = apply_overrides(as_scenario("paper-circle-outside"),
                               settings=settings_overrides or None)
    scenario_args = [a for key, value in (settings_overrides or {}).items()
                     for a in ("--set", f"{key}={value}")]
    source = UdpPoseSource("127.0.0.1", 0)
    with tempfile.TemporaryDirectory() as tmp:
        truth_file = Path(tmp) / "truth.csv"
        proc, port = simcar(scenario_args, source.address[1], truth_file,
                            [*knobs, "--command-format", command_format,
                             *(["--priority", str(priority)] if priority else [])])
        sender = UdpSender("127.0.0.1", port)
        settings = DriveSettings(rate=rate, duration=duration, command_format=command_format,
                                 osoyoo=OsoyooFormat(1000.0), priority=priority,
                                 rehearse=rehearse)
        try:
            result = drive(scenario, CutSource(source, cuts), sender.send, settings)
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.communicate(timeout=60)
            source.close()
            sender.close()
        data = np.loadtxt(truth_file, delimiter=",", skiprows=1, ndmin=2)
    t, xy, mode = data[:, 0], data[:, 1:3], data[:, 8]
    distance = np.asarray(scenario.build_path().distance(xy))
    t_first = t[mode >= 0][0]
    last = (t > t_first + duration - window) & (t <= t_first + duration)
    timing, m, rt = result.timing, result.run.metrics, result.realtime
    planning = timing["planning"] > 0
    return {
        "case": name, "rt": rt, "m": m,
        "misses_planning": int(np.sum(timing["deadline_miss"][planning])),
        "ticks_planning": int(planning.sum()),
        "true_max": float(distance[last].max()),
        "true_rms": float(np.sqrt(np.mean(distance[last] ** 2))),
        "min_clearance": float(np.min(scenario.build_unsafe_set().obstacle_clearance(xy))),
        "left_workspace": bool(np.any(~np.asarray(scenario.build_workspace().contains(xy)))),
    }


def ms(d) -> str:
    return " / ".join("   -  " if d[k] is None else f"{d[k] * 1e3:6.3f}" for k in
                      ("p50", "p99", "max"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="100 Hz case [s]")
    parser.add_argument("--paper-duration", type=float, default=60.0, help="20 Hz case [s]")
    parser.add_argument("--cuts", type=float, nargs="*", default=[8.0, 11.0, 14.0],
                        help="cut the poses for 0.3 s at these times (100 Hz case) [s]")
    parser.add_argument("--window", type=float, default=3.0, help="accuracy window [s]")
    parser.add_argument("--spin", type=float, default=0.0005)
    parser.add_argument("--priority", type=int, default=None,
                        help="SCHED_FIFO priority of the loops (drive, simcar, floor)")
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"priority: {'SCHED_FIFO ' + str(args.priority) if args.priority else 'normal'}")
    floor = floor_loop(100.0, 5.0, args.spin, args.priority)
    print(f"floor (empty 100 Hz loop, 5 s): jitter p50/p99/max {ms(floor)} ms")
    rows = [
        case("100 Hz ideal", {}, 100.0, args.duration, args.cuts, [], "binary", args.window,
             args.priority),
        case("100 Hz ideal, baseline: no rehearsal", {}, 100.0, args.duration, args.cuts, [],
             "binary", args.window, args.priority, rehearse=False),
        case("20 Hz paper car", PAPER_CAR, 20.0, args.paper_duration, (),
             ["--steer-lag", "0.1", "--steer-rate-limit", "3.0", "--speed-lag", "0.1",
              "--steer-step-deg", "1"], "osoyoo", args.window, args.priority),
    ]
    for r in rows:
        rt, m = r["rt"], r["m"]
        print(f"\n== {r['case']}: {rt.ticks} ticks, stop: {rt.stop_reason}")
        print(f"  tick jitter       p50/p99/max {ms(rt.jitter)} ms   "
              f"(x floor p99: {rt.jitter['p99'] / floor['p99']:.2f})")
        print(f"  pose->command     p50/p99/max {ms(rt.latency)} ms")
        print(f"  compute           p50/p99/max {ms(rt.compute)} ms")
        if r is not rows[0] and r["case"].startswith("100 Hz"):
            base = rows[0]["rt"]
            print(f"  rehearsed / this: latency p50 {base.latency['p50'] / rt.latency['p50']:.2f}, "
                  f"p99 {base.latency['p99'] / rt.latency['p99']:.2f}")
        print(f"  pose age          p50/p99/max {ms(rt.pose_age)} ms")
        print(f"  deadline misses {rt.deadline_misses} (skipped ticks {rt.skipped_ticks}); "
              f"with a plan pending: {r['misses_planning']} of {r['ticks_planning']} ticks; "
              f"planning {ms(rt.planning_time)} ms")
        print(f"  packets {rt.packets}; watchdog stops {rt.watchdog_stops}")
        print(f"  switches {m.mode_switches}, jumps {m.jumps}, capture "
              f"{m.capture_time}, final mode {m.final_mode}")
        print(f"  TRUE distance to the path, last {args.window:g} s: max "
              f"{r['true_max']:.3g} m, rms {r['true_rms']:.3g} m; min obstacle clearance "
              f"{r['min_clearance']:.3g} m, left the workspace: {r['left_workspace']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
