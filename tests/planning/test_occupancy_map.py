"""Occupancy-grid maps (ROS map_server format): reading, cell states, exact geometry,
distance-transform bounds, free-space connectivity, planning on a map."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pathinvariant.planning.free_space import free_space_connectivity
from pathinvariant.planning.obstacles import Box, UnsafeSet
from pathinvariant.planning.occupancy_map import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    MapError,
    OccupancyMap,
    load_map,
)

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "warehouse"


def _write_map(folder, pixels, name="m", suffix=".pgm", **fields):
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(folder / f"{name}{suffix}")
    meta = {"image": f"{name}{suffix}", "resolution": 0.1, "origin": [1.0, 2.0, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196, **fields}
    text = "".join(f"{k}: {v}\n" for k, v in meta.items())
    (folder / f"{name}.yaml").write_text(text)
    return folder / f"{name}.yaml"


def _brute_clearance(points, grid_map):
    """Signed distance to the union of occupied squares, square by square."""
    rows, cols = np.nonzero(grid_map.occupied)
    r = grid_map.resolution
    lo = grid_map.lower + r * np.column_stack([cols, rows])
    from pathinvariant.planning.obstacle_index import box_signed_distance

    out = box_signed_distance(points[:, None, :], lo, lo + r).min(axis=1)
    if grid_map.unknown_occupied:
        out = np.minimum(out, -box_signed_distance(points, grid_map.lower, grid_map.upper))
    return out


def test_pixels_follow_map_server_rules_and_row_zero_is_the_bottom(tmp_path):
    # top-left pixel black (occupied), bottom-right grey 205 (unknown), the rest white
    pixels = np.full((3, 4), 254)
    pixels[0, 0] = 0
    pixels[2, 3] = 205
    grid_map = load_map(_write_map(tmp_path, pixels))
    assert grid_map.shape == (3, 4) and grid_map.resolution == 0.1
    assert grid_map.cells[2, 0] == OCCUPIED  # top row of the image is the top of the map
    assert grid_map.cells[0, 3] == UNKNOWN
    assert grid_map.counts() == {"free": 10, "occupied": 1, "unknown": 1}
    np.testing.assert_allclose(grid_map.upper, [1.4, 2.3])
    unsafe = UnsafeSet(occupancy_map=grid_map)
    assert unsafe.contains([1.05, 2.25]) and unsafe.contains([1.35, 2.05])
    assert not unsafe.contains([1.2, 2.15])
    assert unsafe.contains([0.5, 2.15])  # the outside of the map is unknown, hence occupied
    free = UnsafeSet(occupancy_map=load_map(tmp_path / "m.yaml", unknown="free"))
    assert not free.contains([1.35, 2.05]) and not free.contains([0.5, 2.15])


def test_negate_and_png_with_alpha(tmp_path):
    pixels = np.zeros((2, 2, 4), dtype=np.uint8)
    pixels[..., 3] = 255
    pixels[0, 0, :3] = 255  # white, negated: occupied
    pixels[1, 1, 3] = 0  # transparent: unknown
    Image.fromarray(pixels, "RGBA").save(tmp_path / "a.png")
    (tmp_path / "a.yaml").write_text("image: a.png\nresolution: 0.5\norigin: [0, 0, 0]\n"
                                     "negate: 1\n")
    cells = load_map(tmp_path / "a.yaml").cells
    np.testing.assert_array_equal(cells, [[FREE, UNKNOWN], [OCCUPIED, FREE]])


def test_raw_mode(tmp_path):
    path = _write_map(tmp_path, [[0, 100, 50, 255]], mode="raw")
    np.testing.assert_array_equal(load_map(path).cells, [[FREE, OCCUPIED, UNKNOWN, UNKNOWN]])


def test_rectangles_cover_exactly_the_occupied_cells():
    rng = np.random.default_rng(5)
    for _ in range(40):
        cells = np.where(rng.random((rng.integers(1, 25), rng.integers(1, 25))) < 0.5,
                         OCCUPIED, FREE)
        cells[rng.random(cells.shape) < 0.1] = UNKNOWN
        grid_map = OccupancyMap(cells, 0.2, (-1.0, 3.0))
        lo, hi = grid_map.rectangles()
        count = np.zeros(cells.shape, dtype=int)
        for a, b in zip(lo, hi, strict=True):
            c0, r0 = np.round((a - grid_map.lower) / 0.2).astype(int)
            c1, r1 = np.round((b - grid_map.lower) / 0.2).astype(int)
            count[r0:r1, c0:c1] += 1
        np.testing.assert_array_equal(count, grid_map.occupied.astype(int))


@pytest.mark.parametrize("unknown", ["occupied", "free"])
def test_map_clearance_is_exact_and_the_distance_transform_a_lower_bound(unknown):
    rng = np.random.default_rng(11)
    cells = np.where(rng.random((30, 40)) < 0.08, OCCUPIED, FREE)
    cells[5:9, 20:24] = UNKNOWN
    grid_map = OccupancyMap(cells, 0.05, (0.3, -0.2), unknown=unknown)
    unsafe = UnsafeSet(occupancy_map=grid_map)
    points = np.random.default_rng(1).uniform(-0.2, 2.5, (3000, 2))
    expected = _brute_clearance(points, grid_map)
    got = unsafe.obstacle_clearance(points)
    outside = expected > 0  # exact distance outside; inside only the sign is exact
    np.testing.assert_allclose(got[outside], expected[outside], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(got <= 0, expected <= 0)
    np.testing.assert_array_equal(unsafe.contains(points), expected <= 0)
    # the map's distance transform: a lower bound within a cell's diagonal of the truth
    centres = grid_map.cell_centres().reshape(-1, 2)
    bound = grid_map.clearance_bounds().reshape(-1)
    exact = _brute_clearance(centres, grid_map)
    assert np.all(bound <= exact + 1e-12)
    free = exact > 0
    assert np.all(exact[free] - bound[free] <= 0.05 * np.sqrt(2) + 1e-12)


def test_map_errors_name_file_field_and_expectation(tmp_path):
    good = _write_map(tmp_path, [[0, 254]])
    with pytest.raises(MapError, match=r"m\.yaml: resolution = -1\.0: expected a cell size > 0"):
        load_map(_write_map(tmp_path, [[0]], resolution=-1))
    with pytest.raises(MapError, match=r"origin yaw = 0\.5: expected 0"):
        load_map(_write_map(tmp_path, [[0]], origin=[0, 0, 0.5]))
    with pytest.raises(MapError, match=r"mode = 'fuzzy': expected trinary, scale or raw"):
        load_map(_write_map(tmp_path, [[0]], mode="fuzzy"))
    with pytest.raises(MapError, match=r"free_thresh = 0\.9, occupied_thresh = 0\.65: expected"):
        load_map(_write_map(tmp_path, [[0]], free_thresh=0.9))
    (tmp_path / "k.yaml").write_text("resolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match=r"k\.yaml: image: missing"):
        load_map(tmp_path / "k.yaml")
    (tmp_path / "x.yaml").write_text(good.read_text() + "colour: red\n")
    with pytest.raises(MapError, match=r"x\.yaml: colour: unknown key"):
        load_map(tmp_path / "x.yaml")
    (tmp_path / "bad.pgm").write_text("not an image")
    (tmp_path / "b.yaml").write_text("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match=r"image = 'bad\.pgm': cannot read .*not an image"):
        load_map(tmp_path / "b.yaml")
    with pytest.raises(MapError, match=r"cannot read the map file"):
        load_map(tmp_path / "none.yaml")


def test_free_space_connectivity_finds_where_the_path_is_cut_off():
    # a 4 m x 3 m room split by a wall at x in [2, 2.1] with a door that can be closed
    cells = np.full((30, 40), FREE)
    cells[:, 20] = OCCUPIED
    open_map = cells.copy()
    open_map[12:18, 20] = FREE  # a 0.6 m door
    path = np.column_stack([np.full(100, 3.5), np.linspace(0.5, 2.5, 100)])
    start = (0.8, 1.5)
    conn = free_space_connectivity(UnsafeSet(occupancy_map=OccupancyMap(open_map, 0.1, (0, 0))),
                                   start, path, margin=0.1, cell=0.1)
    assert conn.connected
    closed = free_space_connectivity(UnsafeSet(occupancy_map=OccupancyMap(cells, 0.1, (0, 0))),
                                     start, path, margin=0.1, cell=0.1)
    assert not closed.connected
    # the reachable space ends just left of the wall (x = 2), 1.5 m from the path at x = 3.5
    assert 1.8 < closed.cut_point[0] < 2.0
    assert closed.path_point[0] == pytest.approx(3.5)
    assert closed.gap == pytest.approx(3.5 - closed.cut_point[0])
    # a door narrower than twice the margin is closed for the planner, once the grid
    # resolves it (cells of 0.1 m can meet F in the door; cells of 0.02 m cannot)
    narrow = cells.copy()
    narrow[14:15, 20] = FREE  # 0.1 m
    narrow_set = UnsafeSet(occupancy_map=OccupancyMap(narrow, 0.1, (0, 0)))
    assert free_space_connectivity(narrow_set, start, path, margin=0.1, cell=0.1).connected
    assert not free_space_connectivity(narrow_set, start, path, margin=0.1,
                                       cell=0.02).connected


def test_plan_on_the_example_map_is_valid_against_the_true_cells():
    from pathinvariant.planning.planner import plan_scenario
    from pathinvariant.planning.validation import resimulate_car_plan
    from pathinvariant.scenarios import load_scenario

    scenario = load_scenario(EXAMPLE / "warehouse-run.yaml")
    grid_map = scenario.build_map()
    result = plan_scenario(scenario, seed=2)
    assert result and result.validation.valid
    _, states, _ = resimulate_car_plan(result.plan, scenario.build_car())
    assert np.max(np.hypot(*np.diff(states[:, :2], axis=0).T)) <= 0.002 + 1e-12
    # oracle: every re-simulated position lies in a free cell, away from the box
    row, col = grid_map.cell_of(states[:, :2])
    ny, nx = grid_map.shape
    assert np.all((row >= 0) & (row < ny) & (col >= 0) & (col < nx))
    assert not grid_map.occupied[row, col].any()
    box = Box(6.2, 2.4, 0.4, 0.4)
    assert not box.contains(states[:, :2]).any()
