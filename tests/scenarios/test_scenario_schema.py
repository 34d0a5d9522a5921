"""Scenario schema: defaults, degree variants, strict one-line errors, loading."""

import math
from pathlib import Path

import numpy as np
import pytest

from pathinvariant.scenarios import Scenario, ScenarioError, builtin_names, load_scenario, registry
from pathinvariant.scenarios.scenario import read_yaml

DATA = Path(__file__).resolve().parents[1] / "data"
BASE = {"path": {"type": "circle", "radius": 1.5}, "initial_state": {"position": [0, 0]}}


def _with(**sections):
    return {**BASE, **sections}


def _problems(data):
    with pytest.raises(ScenarioError) as info:
        Scenario.from_dict(data, source="t.yaml")
    return info.value.problems


def test_defaults_fill_every_section():
    scenario = Scenario.from_dict(BASE)
    assert scenario.car.wheelbase == 0.3 and scenario.car.max_steer == 0.6
    assert scenario.obstacles == () and scenario.workspace is None
    assert scenario.initial_state.heading == 0.0 and scenario.initial_state.steer == 0.0
    np.testing.assert_array_equal(scenario.initial_state_vector(), [0, 0, 0, 0])
    resolved = scenario.resolved_dict()
    for section in ("car", "path", "obstacles", "workspace", "initial_state", "local_controller",
                    "simulation", "planner", "tracker", "supervisor", "noise"):
        assert section in resolved
    assert resolved["path"] == {"type": "circle", "reverse": False, "radius": 1.5,
                                "center": [0.0, 0.0]}


@pytest.mark.parametrize("name", builtin_names())
def test_resolved_dict_and_yaml_round_trip(name):
    scenario = load_scenario(name)
    assert Scenario.from_dict(scenario.resolved_dict()) == scenario
    text = scenario.to_yaml(header="resolved by pathinvariant")
    assert text.startswith("# resolved by pathinvariant\n")
    assert Scenario.from_dict(read_yaml(text, "x")) == scenario


def test_degree_variants_convert_to_radians():
    scenario = Scenario.from_dict(_with(
        car={"max_steer_deg": 30},
        initial_state={"position": [1, 2], "heading_deg": 90, "steer_deg": -10},
        path={"type": "ellipse", "a": 2, "b": 1, "rotation_deg": 45},
    ))
    assert scenario.car.max_steer == pytest.approx(math.pi / 6, rel=1e-15)
    assert scenario.initial_state.heading == pytest.approx(math.pi / 2, rel=1e-15)
    assert scenario.initial_state.steer == pytest.approx(-math.pi / 18, rel=1e-15)
    assert scenario.path.rotation == pytest.approx(math.pi / 4, rel=1e-15)
    assert "max_steer_deg" not in scenario.resolved_dict()["car"]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (_with(obstacles=[{"type": "box", "x": 0, "y": 0, "width": 1, "height": 1}] * 2
               + [{"type": "box", "x": 0, "y": 0, "width": -1, "height": 1}]),
         r"^t\.yaml: obstacles\[2\]\.width = -1: expected > 0$"),
        (_with(obstacles=[{"type": "boxx", "x": 0}]),
         r"^t\.yaml: obstacles\[0\]\.type = 'boxx': unknown type; did you mean 'box'\? "
         r"\(known: box, circle, polygon\)$"),
        (_with(obstacles=[{"x": 0}]),
         r"^t\.yaml: obstacles\[0\]\.type: missing; expected one of box, circle, polygon$"),
        (_with(obstacles=[{"type": "circle", "center": [0, 1, 2], "radius": 1}]),
         r"^t\.yaml: obstacles\[0\]\.center = \[0, 1, 2\]: expected at most 2 items, got 3$"),
        (_with(obstacles=[{"type": "circle", "center": [0, 1], "radius": "big"}]),
         r"^t\.yaml: obstacles\[0\]\.radius = 'big': expected a real number$"),
        (_with(obstacles=[{"type": "circle", "center": [0, 1], "radius": True}]),
         r"^t\.yaml: obstacles\[0\]\.radius = True: expected a real number$"),
        (_with(obstacles=[{"type": "polygon", "points": [[0, 0], [1, 1], [1, 0], [0, 1]]}]),
         r"^t\.yaml: obstacles\[0\]\.points = \[\[0, 0\], \[1, 1\], \[1, 0\], \[0, 1\]\]: "
         r"expected a simple polygon \(Self-intersection"),
        (_with(obstacles=[{"type": "polygon", "points": [[0, 0], [1, 1]]}]),
         r"^t\.yaml: obstacles\[0\]\.points = \[\[0, 0\], \[1, 1\]\]: expected at least 3 "
         r"items, got 2$"),
        (_with(obstacles={"type": "box"}),
         r"^t\.yaml: obstacles\.type: unknown key \(known keys: map, unknown, shapes\)$"),
        (_with(obstacles="boxes"), r"^t\.yaml: obstacles = 'boxes': expected a list$"),
        (_with(obstacles={"shapes": [{"type": "box", "x": 0, "y": 0, "width": -1,
                                      "height": 1}]}),
         r"^t\.yaml: obstacles\.shapes\[0\]\.width = -1: expected > 0$"),
        (_with(obstacles={"map": "no-such-map.yaml"}),
         r"^t\.yaml: obstacles\.map = 'no-such-map\.yaml': no-such-map\.yaml: cannot read "
         r"the map file"),
        (_with(path={"type": "circel", "radius": 1}),
         r"^t\.yaml: path\.type = 'circel': unknown type; did you mean 'circle'\? \(known: "
         r"circle, sinusoid, polynomial, ellipse, expression, spline\)$"),
        (_with(path={"type": "circle", "radius": 1, "radiu": 1}),
         r"^t\.yaml: path\.radiu: unknown key; did you mean 'radius'\?$"),
        (_with(path={"type": "circle"}),
         r"^t\.yaml: path\.radius: missing; this field is required$"),
        (_with(path={"type": "circle", "radius": float("inf")}),
         r"^t\.yaml: path\.radius = inf: expected a finite number$"),
        (_with(path={"type": "sinusoid", "x_range": [3, 1]}),
         r"^t\.yaml: path\.x_range = \[3, 1\]: expected \[min, max\] with min < max$"),
        (_with(path={"type": "sinusoid", "amplitude": "1"}),
         r"^t\.yaml: path\.amplitude = '1': expected a real number$"),
        (_with(path={"type": "polynomial", "coefficients": [], "x_range": [0, 1]}),
         r"^t\.yaml: path\.coefficients = \[\]: expected at least 1 items, got 0$"),
        (_with(path={"type": "spline", "waypoints": [[0, 0]]}),
         r"^t\.yaml: path\.waypoints = \[\[0, 0\]\]: expected at least 2 items, got 1$"),
        (_with(path={"type": "expression", "sigma": ["cos(lam)", 3], "domain": [0, 1]}),
         r"^t\.yaml: path\.sigma\[1\] = 3: expected a string$"),
        (_with(path={"type": "circle", "radius": 1, "reverse": "yes"}),
         r"^t\.yaml: path\.reverse = 'yes': expected true or false$"),
        (_with(pathh=1), r"^t\.yaml: pathh: unknown key; did you mean 'path'\?$"),
        (_with(zzz=1), r"^t\.yaml: zzz: unknown key \(known keys: name, description, car, "),
        (_with(car={"max_steer": 0.6, "max_steer_deg": 30}),
         r"^t\.yaml: car\.max_steer_deg = 30: give max_steer \[rad\] or max_steer_deg \[deg\], "
         r"not both$"),
        (_with(car={"max_steer_deg": 95}),
         r"^t\.yaml: car\.max_steer_deg = 95: expected an angle in \(0, 90\) \[deg\]$"),
        (_with(car={"max_steer_deg": "wide"}),
         r"^t\.yaml: car\.max_steer_deg = 'wide': expected a finite number of degrees$"),
        (_with(car={"max_steer": 1.6}), r"^t\.yaml: car\.max_steer = 1\.6: expected < 1\.5708$"),
        (_with(car={"max_ster": 0.5}),
         r"^t\.yaml: car\.max_ster: unknown key; did you mean 'max_steer'\?$"),
        (_with(car={"max_steer_degs": 0.5}),
         r"^t\.yaml: car\.max_steer_degs: unknown key; did you mean 'max_steer_deg'\?$"),
        (_with(car={"wheelbase": 0}), r"^t\.yaml: car\.wheelbase = 0: expected > 0$"),
        (_with(car=3), r"^t\.yaml: car = 3: expected a mapping \(key: value\)$"),
        (_with(workspace={"x": [1, 0], "y": [0, 1]}),
         r"^t\.yaml: workspace\.x = \[1, 0\]: expected \[min, max\] with min < max$"),
        (_with(workspace={"x": [0, 1]}),
         r"^t\.yaml: workspace\.y: missing; this field is required$"),
        (_with(initial_state={"position": [0, 0], "heading": 0, "heading_deg": 90}),
         r"^t\.yaml: initial_state\.heading_deg = 90: give heading \[rad\] or heading_deg"),
        (_with(initial_state={"position": [0, 0], "steer": 0.7}),
         r"^t\.yaml: initial_state\.steer = 0\.7: expected \|steer\| <= car\.max_steer = 0\.6 "
         r"\[rad\]$"),
        (_with(initial_state={"position": [0, 0], "headin": 1}),
         r"^t\.yaml: initial_state\.headin: unknown key; did you mean 'heading'\?$"),
        (_with(initial_state={"heading": 1}),
         r"^t\.yaml: initial_state\.position: missing; this field is required$"),
        (_with(name=3), r"^t\.yaml: name = 3: expected a string$"),
        ({"initial_state": {"position": [0, 0]}},
         r"^t\.yaml: path: missing; this field is required$"),
    ],
)
def test_one_line_error_per_problem(data, message):
    problems = _problems(data)
    assert len(problems) == 1, problems
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict(data, source="t.yaml")


def test_model_level_check_of_another_section_is_one_readable_line():
    problems = _problems(_with(supervisor={"c0": 0.3, "c10": 0.5}))
    assert problems == ["t.yaml: supervisor.c10 = 0.5: expected 0 < c10 < c0 = 0.3 (the "
                        "hysteresis band)"]


def test_several_problems_each_on_its_own_line():
    with pytest.raises(ScenarioError) as info:
        load_scenario(DATA / "bad_fields.yaml")
    source = str(DATA / "bad_fields.yaml")
    assert info.value.problems == [
        f"{source}: car.max_ster: unknown key; did you mean 'max_steer'?",
        f"{source}: obstacles[2].width = -1: expected > 0",
        f"{source}: initial_state.heading = 'north': expected a real number",
    ]
    assert str(info.value) == "\n".join(info.value.problems)
    assert isinstance(info.value, ValueError)


def test_not_a_mapping():
    with pytest.raises(ScenarioError, match=r"^t\.yaml: expected a mapping of sections "
                                            r"\(car, path, obstacles, \.\.\.\), got list$"):
        Scenario.from_dict([1, 2], source="t.yaml")


def test_yaml_syntax_error_names_file_and_line():
    # libyaml's parser says "did not find expected", PyYAML's own "expected"
    with pytest.raises(ScenarioError, match=r"syntax_error\.yaml:5:1: YAML syntax error: "
                                            r"(did not find )?expected ',' or '\]'.*started "
                                            r"on line 3\)$"):
        load_scenario(DATA / "syntax_error.yaml")


def test_duplicate_key_refused_with_both_lines():
    with pytest.raises(ScenarioError, match=r"^f\.yaml:3:1: YAML syntax error: key 'path' "
                                            r"given twice \(first on line 1\)"):
        read_yaml("path: {type: circle, radius: 1}\ncar: {}\npath: {type: circle}\n", "f.yaml")


def test_unknown_builtin_did_you_mean():
    with pytest.raises(ScenarioError, match=r"^scenario 'paper-sinusoi' is neither a built-in "
                                            r"nor a file; did you mean 'paper-sinusoid'\?"):
        load_scenario("paper-sinusoi")


def test_missing_file():
    with pytest.raises(ScenarioError, match=r"nope\.yaml: cannot read the file"):
        load_scenario("nope.yaml")


def test_file_name_becomes_the_default_name_and_minimal_file_loads():
    scenario = load_scenario(DATA / "minimal.yaml")
    assert scenario.name == "minimal"
    assert scenario.initial_state.heading == pytest.approx(math.pi / 2)
    assert load_scenario(DATA / "too_close.yaml").name == "too-close"


def test_scenario_is_frozen():
    scenario = Scenario.from_dict(BASE)
    with pytest.raises(ValueError, match="frozen"):
        scenario.name = "other"


def test_paper_builtins_values():
    sinusoid = load_scenario("paper-sinusoid")
    assert (sinusoid.path.type, sinusoid.path.amplitude, sinusoid.path.x_range) == (
        "sinusoid", 1.0, (0.0, 25.0))
    assert [(o.x, o.y, o.width, o.height) for o in sinusoid.obstacles] == [
        (1, 2, 0.5, 0.5), (3, 2.5, 0.5, 0.5), (4, 1, 0.5, 0.5)]
    assert (sinusoid.workspace.x, sinusoid.workspace.y) == ((-1, 26), (-3, 6))
    np.testing.assert_array_equal(sinusoid.initial_state_vector(), [1, 5, 0, 0])
    center = load_scenario("paper-circle-center")
    outside = load_scenario("paper-circle-outside")
    for circle in (center, outside):
        assert (circle.path.type, circle.path.radius) == ("circle", 1.5)
        assert [(o.x, o.y, o.width, o.height) for o in circle.obstacles] == [
            (1, 0, 0.2, 0.2), (-0.5, 0.5, 0.2, 0.2), (0.2, 0.6, 0.2, 0.2), (2.5, 0, 0.5, 0.5)]
        assert (circle.workspace.x, circle.workspace.y) == ((-3.5, 3.5), (-2, 2))
        assert (circle.car.wheelbase, circle.car.max_steer) == (0.3, 0.6)
    np.testing.assert_array_equal(center.initial_state_vector(), [0, 0, 0, 0])
    np.testing.assert_array_equal(outside.initial_state_vector()[:2], [3.5, -1.2])
    assert outside.initial_state.heading == pytest.approx(math.pi)  # see its YAML comment


def test_registry_lists_files_dropped_into_the_folder(tmp_path, monkeypatch):
    (tmp_path / "zz-extra.yaml").write_text(
        "description: dropped in\npath: {type: circle, radius: 2}\n"
        "initial_state: {position: [0, 0]}\n")
    (tmp_path / "notes.txt").write_text("not a scenario")
    monkeypatch.setattr(registry, "builtin_dir", lambda: tmp_path)
    assert registry.builtin_names() == ["zz-extra"]
    scenario = load_scenario("zz-extra")
    assert (scenario.name, scenario.description, scenario.path.radius) == (
        "zz-extra", "dropped in", 2.0)


def test_build_objects():
    scenario = load_scenario("paper-circle-center")
    car = scenario.build_car()
    assert (car.wheelbase, car.max_steer) == (0.3, 0.6)
    path = scenario.build_path()
    assert path.max_curvature == pytest.approx(1 / 1.5)
    unsafe = scenario.build_unsafe_set()
    assert len(unsafe.obstacles) == 4 and unsafe.workspace.x == (-3.5, 3.5)
    assert unsafe.contains([1.1, 0.1]) and not unsafe.contains([0.0, 0.0])
    assert unsafe.contains([3.6, 0.0])


def test_reverse_flag_reverses_the_direction_of_travel():
    forward = Scenario.from_dict(BASE).build_path()
    backward = Scenario.from_dict(
        _with(path={"type": "circle", "radius": 1.5, "reverse": True})).build_path()
    y = np.array([1.5, 0.0])
    t_fwd = forward.tangent(forward.project(y))
    t_bwd = backward.tangent(backward.project(y))
    np.testing.assert_allclose(t_fwd, [0, 1], atol=1e-12)
    np.testing.assert_allclose(t_bwd, [0, -1], atol=1e-12)


def test_build_path_error_is_a_scenario_error():
    scenario = Scenario.from_dict(_with(
        name="s", path={"type": "spline", "waypoints": [[0, 0], [0, 0], [1, 1], [2, 0]]}))
    with pytest.raises(ScenarioError, match=r"^s: path \(spline\): waypoints\[0\] and "
                                            r"waypoints\[1\] are the same point"):
        scenario.build_path()


@pytest.mark.parametrize(
    "path",
    [
        {"type": "circle", "radius": 2.0, "center": [1, -1]},
        {"type": "sinusoid", "amplitude": 0.5, "wavenumber": 2.0, "x_range": [0, 3]},
        {"type": "polynomial", "coefficients": [0, 0, 0.1], "x_range": [-2, 2]},
        {"type": "ellipse", "a": 2.0, "b": 1.0},
        {"type": "expression", "sigma": ["2*cos(lam)", "sin(lam)"],
         "domain": [0, 6.283185307179586], "periodic": True},
        {"type": "spline", "waypoints": [[0, 0], [1, 1], [2, 0], [3, 1]]},
    ],
    ids=lambda p: p["type"],
)
def test_every_path_type_builds_its_path(path):
    built = Scenario.from_dict(_with(path=path)).build_path()
    assert type(built).__name__.lower() == path["type"]
    assert built.length > 0
