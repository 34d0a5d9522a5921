"""Scenarios with an occupancy map: the obstacles section, check, the scene."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from pathinvariant.scenarios import Scenario, ScenarioError, assess_scenario, load_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "warehouse"


def test_example_loads_with_the_map_relative_to_the_scenario_file():
    scenario = load_scenario(EXAMPLE / "warehouse-run.yaml")
    grid_map = scenario.build_map()
    assert grid_map.shape == (160, 240) and grid_map.resolution == 0.05
    assert Path(scenario.obstacles.map).is_absolute()
    unsafe = scenario.build_unsafe_set()
    assert len(unsafe.obstacles) == 1 and unsafe.occupancy_map is grid_map
    assert unsafe.contains([0.1, 4.0]) and unsafe.contains([11.0, 7.0])  # wall, unknown
    assert unsafe.contains([6.4, 2.6])  # the box given as a shape
    assert not unsafe.contains([5.0, 4.0])
    again = Scenario.from_dict(scenario.resolved_dict())
    assert again == scenario


def test_list_form_and_section_form_build_the_same_world():
    base = load_scenario("paper-sinusoid").resolved_dict()
    as_list = Scenario.from_dict(base)
    as_section = Scenario.from_dict({**base, "obstacles": {"shapes": base["obstacles"]}})
    assert as_list.build_obstacles() == as_section.build_obstacles()
    assert as_list.build_map() is None and as_section.build_map() is None


def test_unknown_free_changes_the_map(tmp_path):
    text = (EXAMPLE / "warehouse-run.yaml").read_text().replace(
        "unknown: occupied", "unknown: free").replace(
        "warehouse.yaml", str(EXAMPLE / "warehouse.yaml"))
    (tmp_path / "s.yaml").write_text(text)
    unsafe = load_scenario(tmp_path / "s.yaml").build_unsafe_set()
    assert not unsafe.contains([11.0, 7.0])


def test_bad_map_field_is_one_line_naming_it(tmp_path):
    data = yaml.safe_load((EXAMPLE / "warehouse-run.yaml").read_text())
    data["obstacles"]["map"] = "missing.yaml"
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError,
                       match=r"obstacles\.map = .*missing\.yaml: cannot read the map file"):
        load_scenario(tmp_path / "s.yaml")
    data["obstacles"]["map"] = str(EXAMPLE / "warehouse.yaml")
    data["obstacles"]["unknown"] = "maybe"
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match=r"obstacles\.unknown = 'maybe': expected"):
        load_scenario(tmp_path / "s.yaml")


def test_check_reports_the_map_and_a_reachable_path():
    from pathinvariant.scenarios.checks import format_world

    report = assess_scenario(load_scenario(EXAMPLE / "warehouse-run.yaml"))
    assert report.ok, report.problems
    # the left wall ends at x = 0.15, the path starts at x = 1
    assert report.map_clearance.distance == pytest.approx(0.85, abs=1e-6)
    assert report.connectivity.connected
    lines = format_world(report)
    assert any("240 x 160 cells at 0.05 m" in line for line in lines)
    assert any("reachable from the start" in line for line in lines)


def test_check_reports_a_path_cut_off_from_the_start_before_planning():
    data = yaml.safe_load((EXAMPLE / "warehouse-run.yaml").read_text())
    data["obstacles"]["map"] = str(EXAMPLE / "warehouse.yaml")
    # close the bottom aisle: a wall from the outer wall up to the first shelf
    data["obstacles"]["shapes"].append({"type": "box", "x": 2.5, "y": 0.1, "width": 0.3,
                                        "height": 1.3})
    data["obstacles"]["shapes"].append({"type": "box", "x": 0.1, "y": 1.9, "width": 1.0,
                                        "height": 0.1})
    report = assess_scenario(Scenario.from_dict(data))
    assert not report.connectivity.connected
    cut = [p for p in report.problems if "cannot be reached from the start" in p]
    assert len(cut) == 1
    x, y = report.connectivity.cut_point
    assert x < 2.5 and y < 2.0  # inside the closed-off corner


def test_many_shapes_list_only_the_nearest():
    base = load_scenario("paper-sinusoid").resolved_dict()
    rng = np.random.default_rng(0)
    boxes = [{"type": "box", "x": float(x), "y": float(y), "width": 0.1, "height": 0.1}
             for x, y in zip(rng.uniform(0, 25, 400), rng.uniform(3.5, 5.5, 400), strict=True)]
    scenario = Scenario.from_dict({**base, "obstacles": boxes})
    report = assess_scenario(scenario)
    assert report.shape_count == 400 and len(report.obstacles) == 20
    from pathinvariant.planning.obstacles import min_along_path

    every = min_along_path(scenario.build_path(), scenario.build_unsafe_set().obstacle_clearance)
    assert report.path_clearance.distance == pytest.approx(every.distance, abs=1e-9)
    # the listed ones are the nearest: every other box is farther (oracle: shapely)
    import shapely

    from pathinvariant.planning.target_set import sample_path

    line = shapely.LineString(sample_path(scenario.build_path(), 1e-3)[1])
    distances = shapely.distance(line, [o.geometry() for o in scenario.build_obstacles()])
    listed = {o.index for o in report.obstacles}
    farthest_listed = max(distances[i] for i in listed)
    assert all(distances[i] >= farthest_listed - 1e-6 for i in range(400) if i not in listed)


def test_scene_draws_the_map_underneath():
    pytest.importorskip("matplotlib")
    from pathinvariant.viz.scene import plot_scenario

    scenario = load_scenario(EXAMPLE / "warehouse-run.yaml")
    handles = plot_scenario(scenario)
    image = handles.map
    assert image is not None and image.get_zorder() < handles.obstacles[0].get_zorder()
    assert image.get_extent() == [0.0, 12.0, 0.0, 8.0]
    shade = image.get_array()
    assert shade.shape == (160, 240) and shade[0, 0] == 2 and shade[80, 120] == 0
