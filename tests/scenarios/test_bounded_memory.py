"""Parameters that used to ask for unbounded memory: a tiny target_distance (the target
set's raster) and a very long path (every sampled structure along it)."""

import numpy as np
import pytest

from pathinvariant.paths import Sinusoid
from pathinvariant.planning.target_set import TargetSet
from pathinvariant.scenarios import Scenario, ScenarioError


def test_a_tiny_target_distance_keeps_the_raster_bounded_and_conservative():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    target = TargetSet(path, 1e-6, 0.2, 0.6)  # cells of 1e-6 m would be 45.7 TiB
    origin, cell, mask = target.index
    assert mask.size <= 4200**2
    lam = np.linspace(0.0, 25.0, 2001)
    on_path = np.column_stack([path.point(lam), np.arctan(np.cos(lam)), np.zeros_like(lam)])
    assert target.maybe_contains(on_path).all()  # a superset: never misses the tube
    assert target.contains(on_path).all()
    off = on_path.copy()
    off[:, 1] += 1e-3
    assert not target.contains(off).any()  # the exact test is unchanged


def test_a_path_longer_than_its_limit_is_refused_when_built():
    data = {"path": {"type": "sinusoid", "x_range": [0, 1.0e7]},
            "initial_state": {"position": [0, 5]}}
    scenario = Scenario.from_dict(data, source="s")
    with pytest.raises(ScenarioError) as info:
        scenario.build_path()
    assert info.value.problems == [
        "path: length 1.22e+07 m exceeds limits.path_length = 10,000 m (sampled every "
        "centimetre by the planner and the checks; raise limits.path_length)"]
    data["limits"] = {"path_length": 2e7}
    # raised: it builds (and the planner would then sample 1e9 points: the user asked)
    assert Scenario.from_dict(data).build_path().length == pytest.approx(1.2160e7, rel=1e-3)


def test_check_refuses_a_path_beyond_its_limit_as_a_scenario_error(tmp_path, capsys):
    # exit 2 (the scenario is refused), as for run, not 1 (an assumption that fails)
    from pathinvariant.cli import main

    file = tmp_path / "long.yaml"
    file.write_text("path: {type: sinusoid, x_range: [0, 1.0e7]}\n"
                    "initial_state: {position: [0, 5]}\n")
    assert main(["check", str(file)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == ("pathinvariant check: error: long: path: length 1.22e+07 m "
                                 "exceeds limits.path_length = 10,000 m (sampled every "
                                 "centimetre by the planner and the checks; raise "
                                 "limits.path_length)\n")


def test_obstacles_far_apart_keep_the_clearance_grid_bounded_and_a_lower_bound():
    from pathinvariant.planning.car_problem import ClearanceGrid
    from pathinvariant.planning.obstacles import Box, CircleObstacle, UnsafeSet

    unsafe = UnsafeSet((Box(0.0, 0.0, 0.5, 0.5), CircleObstacle((2.5e6, 3.0), 0.4)), None)
    grid = ClearanceGrid(unsafe, 0.1)  # at 0.1 m: 25 million x 50 cells (5 GiB)
    assert grid.values.size <= 2 * 2**20  # ~2**20, up to the rounding of a thin box
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-1, 2.5e6 + 1, 4000), rng.uniform(-1, 4, 4000)])
    near = np.column_stack([rng.uniform(-1, 2, 2000), rng.uniform(-1, 2, 2000)])
    points = np.vstack([points, near])
    exact = np.asarray(unsafe.obstacle_clearance(points))
    assert np.all(grid.lower_bound(points) <= exact + 1e-12)
