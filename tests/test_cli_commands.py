"""The command line a user drives: run DIR, plot DIR, show, overrides, check --json,
--quiet/--verbose, --force, and the messages a new user met."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from pathinvariant.cli import main
from pathinvariant.scenarios import builtin_names, load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out.splitlines(), err.splitlines()


def _write(tmp_path, text, name="s.yaml"):
    file = tmp_path / name
    file.write_text(text)
    return file


def test_plot_redraws_the_figures_of_a_folder_and_run_reruns_it(tmp_path, capsys):
    out = tmp_path / "a"
    code, _, _ = _run(capsys, "run", "paper-circle-outside", "--out", out, "--duration", 20,
                      "--no-progress")
    assert code == 0
    before = (out / "trajectory.csv").read_text()
    (out / "scene.png").unlink()
    code, lines, err = _run(capsys, "plot", out, "--animate", "--frames", 5, "--no-progress")
    assert code == 0 and err == [] and "redrawn" in lines[-1]
    assert (out / "scene.png").stat().st_size > 0 and (out / "local_overview.png").exists()
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == 5
    assert (out / "trajectory.csv").read_text() == before  # plot never simulates
    code, _, _ = _run(capsys, "run", out, "--out", tmp_path / "b", "--no-figures",
                      "--no-progress")
    assert code == 0
    assert (tmp_path / "b" / "trajectory.csv").read_text() == before


def test_plot_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    code, _, err = _run(capsys, "plot", tmp_path)
    assert code == 2 and len(err) == 1 and "scenario.yaml" in err[0]
    run_dir = tmp_path / "r"
    _run(capsys, "run", "paper-local-circle", "--out", run_dir, "--duration", 1,
         "--no-figures", "--no-progress")
    (run_dir / "trajectory.csv").write_text("t,x\n1,2\n")
    code, _, err = _run(capsys, "plot", run_dir)
    assert code == 2 and len(err) == 1 and "trajectory.csv: columns" in err[0]


def test_set_start_and_seed_are_validated_and_written_into_the_scenario(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, err = _run(capsys, "run", "paper-circle-center", "--out", out, "--no-figures",
                        "--set", "simulation.duration=2", "--set", "supervisor.c0=0.95",
                        "--start", "0.2,0.1,1.0", "--seed", 4, "--no-progress")
    assert code in (0, 1), err
    resolved = yaml.safe_load((out / "scenario.yaml").read_text())
    assert resolved["simulation"]["duration"] == 2.0 and resolved["supervisor"]["c0"] == 0.95
    assert resolved["initial_state"]["position"] == [0.2, 0.1]
    assert resolved["initial_state"]["heading"] == 1.0
    assert resolved["planner"]["seed"] == 4 and resolved["noise"]["seed"] == 4
    for bad, message in [
        (["--set", "supervisor.c0=high"], "supervisor.c0 = 'high': expected a real number"),
        (["--set", "car.max_ster=0.5"], "car.max_ster: unknown key; did you mean 'max_steer'?"),
        (["--set", "novalue"], "--set 'novalue': expected section.key=value"),
        (["--start", "1,2"], "--start = '1,2': expected x,y,heading[,steer]"),
        (["--duration", "-5"], "simulation.duration = -5: expected > 0"),
    ]:
        target = tmp_path / "never"
        code, lines, err = _run(capsys, "run", "paper-circle-center", "--out", target, *bad)
        assert code == 2 and len(err) == 1 and message in err[0], (bad, err)
        assert not target.exists()  # refused before anything was written


def test_an_existing_folder_is_replaced_only_with_force(tmp_path, capsys):
    out = tmp_path / "o"
    _run(capsys, "run", "paper-local-circle", "--out", out, "--duration", 10, "--no-progress")
    figures = sorted(p.name for p in out.glob("*.png"))
    assert figures
    code, _, err = _run(capsys, "run", "paper-local-circle", "--out", out, "--duration", 10,
                        "--no-figures")
    assert code == 2 and len(err) == 1 and "--force" in err[0]
    assert sorted(p.name for p in out.glob("*.png")) == figures  # nothing lost
    code, _, _ = _run(capsys, "run", "paper-local-circle", "--out", out, "--duration", 10,
                      "--no-figures", "--force")
    assert code == 0 and not list(out.glob("*.png"))


def test_a_local_run_animates_too(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, _ = _run(capsys, "run", "paper-local-circle", "--out", out, "--duration", 10,
                      "--animate", "--frames", 4, "--no-figures", "--no-progress")
    assert code == 0
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == 4
    assert not list(out.glob("*.png"))  # --no-figures: the GIF only


def test_quiet_prints_nothing_and_verbose_every_metric(tmp_path, capsys):
    code, out, err = _run(capsys, "run", "paper-local-circle", "--out", tmp_path / "q",
                          "--duration", 10, "--no-figures", "--quiet")
    assert code == 0 and out == [] and err == []
    code, out, _ = _run(capsys, "run", "paper-local-circle", "--out", tmp_path / "v",
                        "--duration", 10, "--no-figures", "--verbose")
    assert any(line.strip().startswith("settle_time = ") for line in out)
    assert "total" in out[0] and "simulation" in out[0]
    code, out, err = _run(capsys, "check", "paper-sinusoid", "--quiet")
    assert code == 0 and out == [] and err == []


def test_show_prints_yaml_that_loads_back_to_the_same_scenario(tmp_path, capsys):
    for name in builtin_names():
        code, out, err = _run(capsys, "show", name)
        assert code == 0 and err == [] and out[0].startswith(f"# {name}")
        file = _write(tmp_path, "\n".join(out) + "\n", f"{name}.yaml")
        again = load_scenario(file)
        assert again.model_copy(update={"name": name}) == load_scenario(name)
    assert any("# steering limit [rad]" in line for line in out)
    code, _, err = _run(capsys, "show", "paper-sinusiod")
    assert code == 2 and "did you mean 'paper-sinusoid'" in err[0]


def test_show_and_the_run_folder_quote_strings_that_yaml_reads_as_numbers(tmp_path, capsys):
    # name '1e3' is a float to YAML 1.2 and 'on' a bool to YAML 1.1: both must stay strings
    source = _write(tmp_path, "name: '1e3'\ndescription: 'on'\n"
                    "path: {type: circle, radius: 10}\n"
                    "initial_state: {position: [10, 0], heading: 1.5707963}\n")
    code, out, err = _run(capsys, "show", source)
    assert code == 0 and err == []
    assert any(line.startswith("name: '1e3'  #") for line in out)
    assert any(line.startswith("description: 'on'  #") for line in out)
    again = load_scenario(_write(tmp_path, "\n".join(out) + "\n", "shown.yaml"))
    assert again == load_scenario(source)
    run_dir = tmp_path / "run"
    code, _, err = _run(capsys, "run", source, "--out", run_dir, "--duration", ".5",
                        "--no-figures")
    assert code in (0, 1) and (run_dir / "scenario.yaml").is_file(), err  # 1: the verdict
    code, out, err = _run(capsys, "check", run_dir)  # a run folder, read by the loader
    assert code == 0, err
    assert load_scenario(run_dir / "scenario.yaml").name == "1e3"


def test_check_json_is_one_object(capsys):
    code, out, err = _run(capsys, "check", "paper-sinusoid", "--json")
    report = json.loads("\n".join(out))
    assert code == 0 and err == [] and report["ok"] and report["problems"] == []
    assert report["path"]["type"] == "sinusoid" and len(report["obstacles"]) == 3
    assert report["tube_m"] > 0 and report["start"]["in_workspace"] is True
    # the run budget of paper-sinusoid: 40 s at dt 5 ms, output every 10 ms
    # 40 s at the plant's 1 ms steps, a sample every 10 ms
    assert (report["budget"]["steps"], report["budget"]["samples"]) == (40000, 4001)
    assert report["budget"]["planner_iterations"] == 20000


def test_check_reports_the_planner_and_supervisor_conflict(capsys, tmp_path):
    code, out, err = _run(capsys, "check", "paper-circle-center",
                          "--set", "planner.target_distance=0.15")
    assert code == 1 and err == []
    assert any(line.startswith("problem: planner.target_distance = 0.15 m: expected below "
                               "supervisor.c10 * tube = 0.1 m") for line in out)


def test_messages_a_new_user_met(tmp_path, capsys):
    no_workspace = _write(tmp_path, "path: {type: circle, radius: 1.5}\n"
                                    "initial_state: {position: [0, 0]}\n")
    code, out, _ = _run(capsys, "check", no_workspace)
    assert "start is in an unbounded workspace (no workspace given)" in out
    cone = _write(tmp_path, "path: {type: circle, radius: 1.5}\n"
                            "obstacles: [{type: cone, x: 1, y: 1}]\n"
                            "initial_state: {position: [0, 0]}\n", "cone.yaml")
    code, _, err = _run(capsys, "check", cone)
    assert code == 2 and err == [
        f"pathinvariant check: error: {cone}: obstacles[0].type = 'cone': unknown type "
        "(known: box, circle, polygon)"]
    code, _, err = _run(capsys, "check", no_workspace, "--plot", tmp_path / "no" / "a.png")
    assert code == 2 and len(err) == 1 and "does not exist" in err[0]
    blocker = _write(tmp_path, "not a folder", "file")
    code, _, err = _run(capsys, "run", no_workspace, "--out", blocker)
    assert code == 2 and len(err) == 1 and "exists and is not a folder" in err[0]


def test_a_failed_first_plan_keeps_planner_json_and_the_tree(tmp_path, capsys):
    # a box open on its left side: the path is reachable, but not in 20 iterations
    open_box = _write(tmp_path, """
path: {type: circle, radius: 1.5}
obstacles:
  - {type: box, x: 0.3, y: -0.5, width: 0.2, height: 1.0}
  - {type: box, x: -0.5, y: 0.3, width: 1.0, height: 0.2}
  - {type: box, x: -0.5, y: -0.5, width: 1.0, height: 0.2}
workspace: {x: [-3, 3], y: [-3, 3]}
initial_state: {position: [0, 0]}
planner: {max_iterations: 20}
""")
    out = tmp_path / "o"
    code, lines, err = _run(capsys, "run", open_box, "--out", out, "--no-progress")
    assert code == 1 and len(err) == 1 and err[0].startswith(
        "pathinvariant run: error: no first plan: no motion into the target set (within "
        "planner.target_distance = 0.05 m of the path, heading within "
        "planner.target_heading = 0.2 rad): the planner spent its budget of "
        "planner.max_iterations = 20 iterations; its ")
    assert err[0].endswith("raise planner.max_iterations, or give the car more room (move "
                           "obstacles or the start, or lower planner.clearance_margin = 0.1 m)")
    summary = json.loads((out / "planner.json").read_text())
    assert summary["success"] is False and (out / "plan.png").stat().st_size > 0
    assert (out / "scenario.yaml").exists()
    assert lines[-1] == f"plan.csv, planner.json, plan.png and scenario.yaml written to {out}"
    # without figures the line names only what is there
    bare = tmp_path / "bare"
    code, lines, err = _run(capsys, "run", open_box, "--out", bare, "--no-progress",
                            "--no-figures")
    assert code == 1 and not (bare / "plan.png").exists()
    assert lines[-1] == f"plan.csv, planner.json and scenario.yaml written to {bare}"


def test_a_start_walled_in_is_refused_before_planning(tmp_path, capsys):
    boxed = _write(tmp_path, """
path: {type: circle, radius: 1.5}
obstacles:
  - {type: box, x: 0.3, y: -0.5, width: 0.2, height: 1.0}
  - {type: box, x: -0.5, y: 0.3, width: 1.0, height: 0.2}
  - {type: box, x: -0.5, y: -0.5, width: 1.0, height: 0.2}
  - {type: box, x: -0.5, y: -0.5, width: 0.2, height: 1.0}
workspace: {x: [-3, 3], y: [-3, 3]}
initial_state: {position: [0, 0]}
""")
    out = tmp_path / "o"
    code, lines, err = _run(capsys, "run", boxed, "--out", out, "--no-progress")
    assert code == 2 and len(err) == 1 and not out.exists()
    assert err[0].startswith("pathinvariant run: error: the path cannot be reached from "
                             "the start: the free space with clearance > 0.1 m "
                             "(planner.clearance_margin) reachable from the start ends at ")
    # a start inside a wall, and one the car cannot turn away from the workspace edge
    code, lines, err = _run(capsys, "run", boxed, "--out", out, "--no-progress",
                            "--set", "initial_state.position=[0.4,0]")
    assert code == 2 and not out.exists() and err == [
        "pathinvariant run: error: start (0.4, 0) m is inside obstacles[0] (box x=0.3 y=-0.5 "
        "width=0.2 height=1): move initial_state.position into the free space"]
    code, lines, err = _run(capsys, "run", boxed, "--out", out, "--no-progress",
                            "--set", "initial_state.position=[2.5,0.05]",
                            "--set", "planner.reverse_speed=0")
    assert code == 1 and len(err) == 1, err
    assert err[0].startswith("pathinvariant run: error: no first plan: no motion into the "
                             "target set (within planner.target_distance = 0.05 m of the path")
    assert ("the search got stuck after " in err[0] and err[0].endswith(
        "give the car room to turn (it drives forward only (planner.reverse_speed = 0), on "
        "circles of radius >= 0.439 m): move obstacles or the start (initial_state.position, "
        "initial_state.heading), or lower planner.clearance_margin = 0.1 m"))


@pytest.mark.parametrize("name", ["warehouse-loop", "lane-change", "ellipse-track"])
def test_the_example_scenarios_run_to_the_path(tmp_path, capsys, name):
    out = tmp_path / name
    code, lines, err = _run(capsys, "run", EXAMPLES / f"{name}.yaml", "--out", out,
                            "--no-figures", "--no-progress")
    metrics = json.loads((out / "metrics.json").read_text())
    assert code == 0, err
    assert metrics["converged"] and metrics["mode_switches"] <= 2
    assert metrics["min_obstacle_clearance"] > 0 and not metrics["left_workspace"]
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert rows[-1, 0] == pytest.approx(load_scenario(EXAMPLES / f"{name}.yaml")
                                        .simulation.duration)
