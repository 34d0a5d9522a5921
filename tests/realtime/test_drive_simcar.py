"""drive against simcar (its own process) on loopback: the paper's second experiment,
Fig. 5b, paper-circle-outside, with ideal actuators at 100 Hz."""

import csv
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

import pathinvariant
from pathinvariant.pipeline import load_run
from pathinvariant.realtime import DriveSettings, drive
from pathinvariant.realtime.loop import TIMING_COLUMNS
from pathinvariant.realtime.transport import UdpPoseSource, UdpSender
from pathinvariant.scenarios.overrides import as_scenario


def _simcar(port: int, truth: Path, *extra: str) -> tuple[subprocess.Popen, int]:
    env = {**os.environ, "PYTHONPATH": str(Path(pathinvariant.__file__).parents[1])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathinvariant", "simcar", "paper-circle-outside", "--listen",
         "udp://127.0.0.1:0", "--send", f"udp://127.0.0.1:{port}", "--duration", "30",
         "--out", str(truth), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline()  # "listening on udp://127.0.0.1:PORT, ..."
    found = re.search(r"listening on udp://127\.0\.0\.1:(\d+)", line)
    if not found:
        proc.kill()
        raise AssertionError(f"simcar did not start: {line!r} {proc.stderr.read()!r}")
    return proc, int(found.group(1))


def _read_truth(path: Path) -> dict:
    with open(path, encoding="utf-8") as fh:
        header = next(csv.reader(fh))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def test_drive_against_simcar_converges_with_at_most_two_switches(tmp_path):
    scenario = as_scenario("paper-circle-outside")
    source = UdpPoseSource("127.0.0.1", 0)
    truth_file = tmp_path / "truth.csv"
    proc, port = _simcar(source.address[1], truth_file)
    sender = UdpSender("127.0.0.1", port)
    try:
        # 14 s: the start lies on the workspace edge, inside the 0.1 m margin: it is
        # driven 0.12 m out of it first and planned from there (issue 9, item 1): a
        # 7.6 m plan at 1.5 v_r braking to v_r, capture at ~6.7 s, on the path by ~10 s
        result = drive(scenario, source, sender.send, DriveSettings(rate=100.0, duration=14.0))
    finally:
        proc.send_signal(signal.SIGTERM)  # simcar writes its log and exits
        proc.communicate(timeout=20)
        source.close()
        sender.close()
    m = result.run.metrics
    # Theorem 1: at most two switches; the car ends in kappa_0 on the path, safely
    assert m.mode_switches <= 2 and m.final_mode == "kappa_0"
    assert m.capture_time is not None and m.failed_plans == 0 and not m.collision
    assert m.max_abs_steer <= scenario.car.max_steer + 1e-12
    # the true car (simcar's log), not only what the controller saw
    truth = _read_truth(truth_file)
    positions = np.column_stack([truth["x"], truth["y"]])
    distance = np.asarray(scenario.build_path().distance(positions))
    moving = truth["mode"] >= 0
    t_first = truth["t"][moving][0]
    last_second = (truth["t"] > t_first + 13.0) & (truth["t"] <= t_first + 14.0)
    assert last_second.sum() > 500
    assert distance[last_second].max() < 1e-3  # the 1 mm (ideal actuators)
    assert not np.any(scenario.build_unsafe_set().contains(positions))
    # the outputs of `run`, plus timing.csv; `pathinvariant plot` reads them back
    out = tmp_path / "drive"
    names = result.save(out, figures=False)
    assert {"metrics.json", "trajectory.csv", "scenario.yaml", "timing.csv"} <= set(names)
    back = load_run(out)
    assert back.metrics == m
    np.testing.assert_allclose(back.table["x1"], result.run.table["x1"])
    header = (out / "timing.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == TIMING_COLUMNS
    rt = result.realtime
    assert rt.ticks == len(result.timing["tick"]) and rt.commands_sent == rt.ticks + 1
    assert rt.watchdog_stops == 0
    assert rt.packets["malformed"] == rt.packets["non_finite"] == rt.packets["out_of_order"] == 0
