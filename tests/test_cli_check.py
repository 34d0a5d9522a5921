"""CLI `pathinvariant scenarios` and `pathinvariant check`: output lines and exit codes."""

import re
from pathlib import Path

import pytest

from pathinvariant.cli import main
from pathinvariant.scenarios import builtin_names

DATA = Path(__file__).resolve().parent / "data"


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out.splitlines(), err.splitlines()


def test_scenarios_lists_each_builtin_on_one_line(capsys):
    code, out, err = _run(capsys, "scenarios")
    assert code == 0 and err == []
    assert [line.split()[0] for line in out] == builtin_names()
    line = next(x for x in out if x.startswith("paper-sinusoid "))
    assert re.fullmatch(r"paper-sinusoid\s+Paper Fig\. 4: sinusoid y2 = sin\(y1\).*", line)


def test_check_builtin_prints_the_report_and_exits_0(capsys):
    code, out, err = _run(capsys, "check", "paper-circle-center")
    assert code == 0 and err == []
    text = "\n".join(out)
    assert "path: circle, length 9.4248 m, lam in [-3.142, 3.142], closed" in out
    assert ("max curvature K_max: 0.6667 1/m (car limit tan(max_steer)/wheelbase = "
            "2.2805 1/m): ok") in out
    assert "minimum turning radius: 0.4385 m" in out
    assert "  [0] box x=1 y=0 width=0.2 height=0.2: 0.2834 m (nearest path point (1.48, 0.2466))" \
        in out
    assert "largest admissible tube: < 0.2834 m (limited by obstacles[0])" in out
    assert "start: (0, 0), heading 0 rad (0 deg), steer 0 rad" in out
    assert re.search(r"start is inside the workspace \(edge 2\.0000 m away\); outside the "
                     r"obstacles \(nearest 0\.5831 m away\)", text)
    assert out[-1] == "ok: the assumptions hold"


@pytest.mark.parametrize("name", builtin_names())
def test_check_every_builtin_exits_0(capsys, name):
    code, out, err = _run(capsys, "check", name)
    assert code == 0, err
    assert out[-1] == "ok: the assumptions hold"


def test_check_too_close_obstacle_exits_1_with_one_problem_line(capsys):
    code, out, err = _run(capsys, "check", str(DATA / "too_close.yaml"), "--tube", "0.25")
    assert code == 1
    problems = [line for line in out if line.startswith("problem: ")]
    assert problems == ["problem: obstacles[0] (box x=1.2 y=-0.1 width=0.2 height=0.2) is "
                        "0.2 m from the path, within the tube 0.25 m (at path point (1, 0))"]
    assert err == []  # the report and its problems: one stream, in order
    assert out.index(problems[0]) > out.index("tube: 0.25 m")
    assert "tube: 0.25 m" in out
    assert out[-1] == "1 problem(s): the assumptions do not hold"
    assert _run(capsys, "check", str(DATA / "too_close.yaml"), "--tube", "0.15")[0] == 0


def test_check_invalid_file_exits_2_one_line_per_problem(capsys):
    code, out, err = _run(capsys, "check", str(DATA / "bad_fields.yaml"))
    assert code == 2 and out == []
    assert len(err) == 3
    assert all(line.startswith("pathinvariant check: error: ") for line in err)
    assert err[1].endswith("bad_fields.yaml: obstacles[2].width = -1: expected > 0")
    assert "Traceback" not in "\n".join(err)


def test_check_yaml_syntax_error_exits_2(capsys):
    code, _, err = _run(capsys, "check", str(DATA / "syntax_error.yaml"))
    assert code == 2 and len(err) == 1
    assert re.search(r"syntax_error\.yaml:5:1: YAML syntax error", err[0])


def test_check_unknown_name_did_you_mean(capsys):
    code, _, err = _run(capsys, "check", "paper-circle-centre")
    assert code == 2
    assert err == [
        "pathinvariant check: error: scenario 'paper-circle-centre' is neither a built-in nor "
        "a file; did you mean 'paper-circle-center'? (built-ins: "
        + ", ".join(builtin_names()) + "; or give the path of a YAML file)"
    ]


def test_check_plot_writes_a_png(capsys, tmp_path):
    target = tmp_path / "scene.png"
    code, out, _ = _run(capsys, "check", "paper-sinusoid", "--plot", str(target))
    assert code == 0
    assert f"scene drawn to {target}" in out
    data = target.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_module_entry_point_runs(tmp_path):
    import subprocess
    import sys

    src = Path(__file__).resolve().parents[1] / "src"
    result = subprocess.run(
        [sys.executable, "-m", "pathinvariant", "check", "paper-circle-outside"],
        capture_output=True, text=True, env={"PYTHONPATH": str(src), "PATH": ""},
        check=False, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "start is inside the workspace, on its edge" in result.stdout


def test_check_notes_a_run_that_would_reach_the_end_of_an_open_path(tmp_path, capsys):
    from pathinvariant.cli import main

    file = tmp_path / "long.yaml"
    file.write_text(
        "path: {type: sinusoid, amplitude: 1.0, x_range: [0, 25]}\n"
        "initial_state: {position: [1, 0.84], heading: 0.7}\n"
        "local_controller: {nominal_speed: 1.0}\n"
        "simulation: {duration: 60}\n"
    )
    assert main(["check", str(file)]) == 0
    out = capsys.readouterr().out
    assert "note: at the nominal speed 1 m/s the car covers 60 m in 60 s" in out
    assert main(["check", "paper-sinusoid"]) == 0
    assert "note:" not in capsys.readouterr().out


def test_check_json_reports_the_map_and_the_free_space(capsys):
    import json

    from PIL import Image

    example = Path(__file__).resolve().parents[1] / "examples" / "warehouse"
    assert main(["check", str(example / "warehouse-run.yaml"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    grid = report["map"]
    with Image.open(example / "warehouse.pgm") as image:
        width, height = image.size
    assert grid["cells_x_y"] == [width, height] == [240, 160]
    assert grid["resolution_m"] == 0.05 and grid["size_m"] == [12.0, 8.0]
    assert grid["free"] + grid["occupied"] + grid["unknown"] == width * height
    assert grid["unknown_as"] == "occupied" and grid["path_clearance_m"] > 0.5
    assert report["shape_count"] == 1
    assert report["path_clearance_m"] == pytest.approx(report["obstacles"][0]["clearance_m"])
    free = report["free_space"]
    assert free["connected"] is True and free["clearance_margin_m"] == 0.1
    assert free["cut_point"] is None


def test_check_text_names_both_path_clearances_of_a_map_scenario(capsys):
    """The text report's clearance lines agree with the JSON report's numbers."""
    import json

    scenario = Path(__file__).resolve().parents[1] / "examples" / "warehouse" / "warehouse-run.yaml"
    assert main(["check", str(scenario), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert main(["check", str(scenario)]) == 0
    lines = capsys.readouterr().out.splitlines()
    grid = next(line for line in lines if line.startswith("path clearance from the map's"))
    shapes = next(line for line in lines if line.startswith("path clearance from all obstacles"))
    assert f"{report['map']['path_clearance_m']:.4f} m (at path point (" in grid
    assert f"{report['path_clearance_m']:.4f} m (at path point (" in shapes
