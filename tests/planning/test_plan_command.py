"""`pathinvariant plan`: files written, exit codes, one-line errors."""

import csv
import json

import numpy as np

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
    assert "planning failed: iteration budget exhausted" in capsys.readouterr().err
    summary = json.loads((out / "planner.json").read_text())
    assert summary["success"] is False and summary["reason"] == "iteration budget exhausted"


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
