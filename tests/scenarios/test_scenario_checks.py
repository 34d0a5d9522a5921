"""The paper's assumptions checked on scenarios: clearances against closed forms."""

import math
import re
from pathlib import Path

import pytest

from pathinvariant.scenarios import (
    Scenario,
    assess_scenario,
    builtin_names,
    check_scenario,
    load_scenario,
)

DATA = Path(__file__).resolve().parents[1] / "data"
UNIT_CIRCLE = {"type": "circle", "radius": 1.0}


def _scenario(**sections):
    data = {"name": "t", "path": UNIT_CIRCLE, "initial_state": {"position": [0.0, -1.5]},
            "workspace": {"x": [-2, 2], "y": [-2, 2]}}
    data.update(sections)
    return Scenario.from_dict(data)


@pytest.mark.parametrize("name", builtin_names())
def test_builtins_check_clean(name):
    assert check_scenario(load_scenario(name)) == []


def test_paper_circle_clearances_closed_form():
    report = assess_scenario(load_scenario("paper-circle-center"))
    # the far corner of each box from the centre, minus the radius 1.5
    corners = [(1.2, 0.2), (-0.5, 0.7), (0.4, 0.8)]
    for item, corner in zip(report.obstacles, corners, strict=False):
        assert item.clearance.distance == pytest.approx(1.5 - math.hypot(*corner), abs=1e-9)
    assert report.obstacles[3].clearance.distance == pytest.approx(1.0, abs=1e-9)
    assert report.workspace_clearance.distance == pytest.approx(0.5, abs=1e-9)
    assert report.max_tube == pytest.approx(1.5 - math.hypot(1.2, 0.2), abs=1e-9)
    assert report.max_tube_reason == "obstacles[0]"
    assert report.max_curvature == pytest.approx(1 / 1.5)
    assert report.curvature_limit == pytest.approx(math.tan(0.6) / 0.3)


def test_paper_sinusoid_tube_limited_by_turning_radius():
    report = assess_scenario(load_scenario("paper-sinusoid"))
    assert report.max_tube == pytest.approx(0.3 / math.tan(0.6))
    assert report.max_tube_reason == "minimum turning radius"
    # box [0] spans y >= 2 over x1 in [1, 1.5]; sin <= 1, so its clearance is just over 1
    assert 1.0 < report.obstacles[0].clearance.distance < 1.01
    assert report.workspace_clearance.distance == pytest.approx(1.0, abs=1e-9)


def test_too_close_obstacle_refused_with_its_distance():
    scenario = load_scenario(DATA / "too_close.yaml")
    assert check_scenario(scenario, tube=0.15) == []
    problems = check_scenario(scenario, tube=0.25)
    assert len(problems) == 1
    problem = problems[0]
    assert re.search(r"obstacles\[0\] \(box x=1\.2 y=-0\.1 width=0\.2 height=0\.2\) is "
                     r"0\.2 m from the path, within the tube 0\.25 m \(at path point \(1, 0\)\)",
                     problem), problem
    report = assess_scenario(scenario, tube=0.25)
    assert report.obstacles[0].clearance.distance == pytest.approx(0.2, abs=1e-10)
    assert report.max_tube == pytest.approx(0.2, abs=1e-10)


def _only_problem(scenario, tube=None):
    problems = check_scenario(scenario, tube)
    assert len(problems) == 1, problems
    return problems[0]


@pytest.mark.parametrize(
    ("sections", "tube", "message"),
    [
        ({"obstacles": [{"type": "circle", "center": [1.0, 0.0], "radius": 0.1}]}, None,
         r"^obstacles\[0\] \(circle center=\(1, 0\) radius=0\.1\) touches or crosses the path: "
         r"clearance -0\.1 m at path point \(1, 0\)$"),
        ({"path": {"type": "circle", "radius": 2.5}, "initial_state": {"position": [0, 0]}},
         None, r"^the path leaves the workspace x in \[-2, 2\], y in \[-2, 2\] by 0\.5 m"),
        ({}, 0.3, None),
        ({}, 0.5, r"^tube = 0\.5 m is not below the car's minimum turning radius"),
        ({"path": {"type": "circle", "radius": 0.3}, "initial_state": {"position": [0, -1]}},
         None, r"K_max = 3\.33333 1/m is not below the car's limit tan\(max_steer\)/wheelbase "
               r"= 2\.28046 1/m"),
        ({"initial_state": {"position": [0.0, 3.0]}}, None,
         r"^start \(0, 3\) m is outside the workspace \(by 1 m\): move "
         r"initial_state\.position into the free space$"),
        ({"obstacles": [{"type": "box", "x": 0, "y": -1.6, "width": 0.2, "height": 0.1}]}, None,
         r"^start \(0, -1\.5\) m is inside obstacles\[0\] \(box x=0 y=-1\.6 width=0\.2 "
         r"height=0\.1\): move initial_state\.position into the free space$"),
        ({"initial_state": {"position": [2.0, -1.5], "heading": 0.0}}, None,
         r"^start \(2, -1\.5\) m lies on the workspace edge x1 = 2 with heading 0 rad pointing "
         r"out of the workspace"),
        ({"initial_state": {"position": [0.5, -2.0], "heading": -1.0}}, None,
         r"^start \(0\.5, -2\) m lies on the workspace edge x2 = -2 with heading -1 rad"),
    ],
)
def test_each_failed_assumption_is_one_line(sections, tube, message):
    scenario = _scenario(**sections)
    if message is None:
        assert check_scenario(scenario, tube) == []
        return
    problem = _only_problem(scenario, tube)
    assert re.search(message, problem), problem


def test_tube_must_stay_inside_the_workspace():
    scenario = _scenario(path={"type": "circle", "radius": 1.9},  # 0.1 m from the edge
                         planner={"target_distance": 0.02})  # below c10 * tube
    assert check_scenario(scenario, tube=0.05) == []
    problem = _only_problem(scenario, 0.3)
    assert re.search(r"^the tube 0\.3 m leaves the workspace .*: "
                     r"the path comes within 0\.1 m of its edge", problem), problem


def test_heading_along_the_edge_is_fine():
    scenario = _scenario(initial_state={"position": [2.0, -1.5], "heading": math.pi / 2})
    assert check_scenario(scenario) == []
    assert assess_scenario(scenario).start.leaves_workspace is None


def test_tube_defaults_to_the_tube_a_run_uses():
    scenario = load_scenario(DATA / "too_close.yaml")
    car, path = scenario.build_car(), scenario.build_path()
    resolved = scenario.local_controller.resolved_tube(car, path)
    assert assess_scenario(scenario).tube == pytest.approx(resolved)
    assert check_scenario(scenario) == check_scenario(scenario, tube=resolved)
    assert check_scenario(scenario)  # 0.8 x the turning-radius limit reaches the box


def test_unbuildable_path_reported_as_a_problem():
    scenario = _scenario(path={"type": "spline", "waypoints": [[0, 0], [0, 0], [1, 1]]})
    problems = check_scenario(scenario)
    assert len(problems) == 1 and problems[0].startswith("t: path (spline): ")
