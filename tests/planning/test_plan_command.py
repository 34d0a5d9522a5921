"""`pathinvariant plan`: files written, exit codes, one-line errors."""

import csv
import json
import math
import re

import numpy as np
import pytest

from pathinvariant.cli import main


def test_plan_writes_csv_json_and_figure(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", "paper-circle-center", "--seed", "3", "--out", str(out)]) == 0
    assert "exact" in capsys.readouterr().out
    summary = json.loads((out / "planner.json").read_text())
    for key in ("status", "reason", "algorithm", "seed", "iterations", "nodes", "time_s",
                "length_m", "min_clearance_m", "end_distance_m", "end_heading_error_rad"):
        assert key in summary
    assert summary["status"] == "exact" and summary["seed"] == 3
    assert summary["algorithm"] == "hyrrt"
    assert summary["end_distance_m"] <= 0.05 and summary["min_clearance_m"] > 0
    with open(out / "plan.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "j", "x1", "x2", "x3", "x4", "v", "omega"]
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(data[0, 2:6], [0, 0, 0, 0])
    length = np.sum(np.hypot(*np.diff(data[:, 2:4], axis=0).T))
    assert abs(length - summary["length_m"]) < 1e-9
    assert (out / "plan.png").stat().st_size > 10_000
    assert (out / "scenario.yaml").exists()


def test_failed_plan_exits_1_with_message(tmp_path, capsys):
    scenario = tmp_path / "blocked.yaml"
    scenario.write_text(
        "path: {type: circle, radius: 1.5}\n"
        "workspace: {x: [-3, 3], y: [-3, 3]}\n"
        "initial_state: {position: [2.5, 2.5], heading: 0.0}\n"
        "planner: {max_iterations: 5}\n"
    )
    out = tmp_path / "out"
    assert main(["plan", str(scenario), "--out", str(out), "--no-figure"]) == 1
    err = capsys.readouterr().err
    match = re.fullmatch(
        r"pathinvariant plan: error: planning failed: no motion into the target set \(within "
        r"planner\.target_distance = 0\.05 m of the path, heading within "
        r"planner\.target_heading = 0\.2 rad\): the planner spent its budget of "
        r"planner\.max_iterations = 5 iterations; its (\d+) tree vertices "
        r"came within ([\d.]+) m of the path, heading (\d+) deg off, at \(([-\d.e]+), "
        r"([-\d.e]+)\) m; raise planner\.max_iterations, or give the car more room \(move "
        r"obstacles or the start, or lower planner\.clearance_margin = 0\.1 m\)\n", err)
    assert match, err
    summary = json.loads((out / "planner.json").read_text())
    assert summary["success"] is False and summary["reason"] == "iteration budget exhausted"
    # the distance given is the reported point's distance from the circle of radius 1.5
    # (both printed to 3 significant digits)
    distance, x, y = (float(match[i]) for i in (2, 4, 5))
    assert distance == pytest.approx(abs(math.hypot(x, y) - 1.5), abs=0.01)
    assert distance > 0.05 and int(match[1]) == summary["nodes"]


def test_a_start_in_an_obstacle_and_a_walled_in_start_are_said_so(tmp_path, capsys):
    walls = ("obstacles:\n"
             "  - {type: box, x: 0.3, y: -0.5, width: 0.2, height: 1.0}\n"
             "  - {type: box, x: -0.5, y: 0.3, width: 1.0, height: 0.2}\n"
             "  - {type: box, x: -0.5, y: -0.5, width: 1.0, height: 0.2}\n"
             "  - {type: box, x: -0.5, y: -0.5, width: 0.2, height: 1.0}\n")
    scenario = tmp_path / "walled.yaml"
    scenario.write_text("path: {type: circle, radius: 1.5}\nworkspace: {x: [-3, 3], y: [-3, 3]}\n"
                        + walls + "initial_state: {position: [0, 0]}\n"
                        "planner: {max_iterations: 300}\n")
    out = str(tmp_path / "out")
    assert main(["plan", str(scenario), "--out", out, "--no-figure"]) == 1
    err = capsys.readouterr().err
    # the room inside the walls is [-0.3, 0.3]^2, 0.1 m margin: free up to |x|, |y| < 0.2,
    # the nearest path point is on the diagonal at 1.5 (-1, -1) / sqrt 2
    match = re.fullmatch(
        r"pathinvariant plan: error: planning failed: the path cannot be reached from the "
        r"start: the free space the car may use \(clearance > planner\.clearance_margin = "
        r"0\.1 m\) ends at \(([-\d.]+), ([-\d.]+)\) m, ([\d.]+) m short of the path at "
        r"\(([-\d.]+), ([-\d.]+)\) m; give the car more room \(move obstacles or the "
        r"start, or lower planner\.clearance_margin = 0\.1 m\)\n", err)
    assert match, err
    cx, cy, gap, px, py = (float(match[i]) for i in range(1, 6))
    assert max(abs(cx), abs(cy)) <= 0.3 and math.hypot(px, py) == pytest.approx(1.5, abs=0.01)
    assert gap == pytest.approx(math.hypot(px - cx, py - cy), abs=0.01)
    assert main(["plan", str(scenario), "--out", out, "--no-figure", "--force",
                 "--set", "initial_state.position=[0.4,0]"]) == 1
    assert capsys.readouterr().err == (
        "pathinvariant plan: error: planning failed: the start (0.4, 0) m lies inside "
        "obstacles[0] (box x=0.3 y=-0.5 width=0.2 height=1): move the start "
        "(initial_state.position for the first plan) into the free space\n")


def test_bad_scenario_is_one_line_and_writes_nothing(tmp_path, capsys):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(
        "path: {type: circle, radius: 1.5}\n"
        "initial_state: {position: [0, 0], heading: 0.0}\n"
        "planner: {speed_bounds: [1.0, 0.5], algoritm: hyrrt}\n"
    )
    out = tmp_path / "out"
    assert main(["plan", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "planner.algoritm: unknown key; did you mean 'algorithm'?" in err
    assert not out.exists()


def test_planner_section_errors(tmp_path, capsys):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(
        "path: {type: circle, radius: 1.5}\n"
        "initial_state: {position: [0, 0], heading: 0.0}\n"
        "planner: {speed_bounds: [1.0, 0.5]}\n"
    )
    assert main(["plan", str(scenario), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "planner.speed_bounds = [1, 0.5]: expected [v_min, v_max] with 0 < v_min" in err
