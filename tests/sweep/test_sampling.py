
"""Samples of a sweep: uniform over the free workspace, grids, CSV, --vary, replay."""

from __future__ import annotations

import math
import re
import shlex

import numpy as np
import pytest
import shapely
from scipy.stats import kstest

from pathinvariant.cli import build_parser
from pathinvariant.scenarios import ScenarioError, load_scenario
from pathinvariant.scenarios.overrides import parse_start
from pathinvariant.sweep.sampling import (
    Sample,
    cross,
    grid_starts,
    parse_vary,
    read_starts_csv,
    sample_seed,
    sample_starts,
)

SCENE = load_scenario("paper-circle-center")


def _clearance_oracle(scenario, points):
    """Distance to the unsafe set by shapely: obstacles and the workspace boundary."""
    obstacles = shapely.union_all([o.build().geometry() for o in scenario.obstacles])
    ws = scenario.build_workspace().geometry()
    pts = shapely.points(points)
    return np.minimum(shapely.distance(pts, obstacles), shapely.distance(pts, ws.boundary))


def test_uniform_starts_keep_the_clearance_and_are_reproducible():
    starts = np.array(sample_starts(SCENE, 2000, seed=3, clearance=0.25))
    assert starts.shape == (2000, 4) and np.all(starts[:, 3] == 0.0)
    assert np.all(_clearance_oracle(SCENE, starts[:, :2]) >= 0.25 - 1e-6)  # rounding 1e-6
    assert np.array_equal(np.round(starts, 6), starts)
    # uniform heading on [-pi, pi) and uniform x over the free part (a fixed seed: exact)
    assert kstest(starts[:, 2], "uniform", args=(-math.pi, 2 * math.pi)).pvalue > 1e-3
    again = sample_starts(SCENE, 2000, seed=3, clearance=0.25)
    assert [tuple(s) for s in starts] == again
    assert sample_starts(SCENE, 10, seed=3, clearance=0.25) == again[:10]
    assert sample_starts(SCENE, 10, seed=4, clearance=0.25) != again[:10]


def test_steer_is_sampled_within_the_limit_only_when_asked():
    starts = np.array(sample_starts(SCENE, 500, seed=0, steer=True))
    assert np.all(np.abs(starts[:, 3]) <= SCENE.car.max_steer)
    assert np.std(starts[:, 3]) > 0.2  # uniform on [-0.6, 0.6]: std 0.346


def test_grid_leaves_out_points_near_the_unsafe_set():
    starts = grid_starts(SCENE, (14, 8, 4), clearance=0.2)
    xs = -3.5 + (np.arange(14) + 0.5) * 0.5
    ys = -2.0 + (np.arange(8) + 0.5) * 0.5
    points = np.array([(x, y) for x in xs for y in ys])
    free = int(np.sum(_clearance_oracle(SCENE, points) >= 0.2))
    assert len(starts) == 4 * free and 0 < free < len(points)
    assert sorted({round(s[2], 6) for s in starts}) == sorted(
        round(h, 6) for h in (-math.pi, -math.pi / 2, 0.0, math.pi / 2))


def test_bad_sampling_arguments_are_named():
    with pytest.raises(ValueError, match="samples = 0: expected an integer >= 1"):
        sample_starts(SCENE, 0)
    with pytest.raises(ValueError, match="paper-local-circle: has no workspace"):
        sample_starts(load_scenario("paper-local-circle"), 3)
    with pytest.raises(ValueError, match="no free start found"):
        sample_starts(SCENE, 3, clearance=5.0, max_tries=3)
    with pytest.raises(ValueError, match=r"grid = \(0, 1, 1\): expected three integers"):
        grid_starts(SCENE, (0, 1, 1))


def test_starts_csv(tmp_path):
    file = tmp_path / "s.csv"
    file.write_text("x,y,heading\n1.5,0.5,0.25\n-1,2,3\n")
    assert read_starts_csv(file) == [(1.5, 0.5, 0.25, 0.0), (-1.0, 2.0, 3.0, 0.0)]
    file.write_text("x,y\n1,2\n")
    with pytest.raises(ValueError, match=r"expected a header x,y,heading\[,steer\]"):
        read_starts_csv(file)
    file.write_text("x,y,heading\n1,oops,2\n")
    with pytest.raises(ValueError, match="line 2: y = 'oops': expected a finite number"):
        read_starts_csv(file)


@pytest.mark.parametrize("row, problem", [
    ("1,.nan,2", "y = '.nan': expected a finite number"),
    ("1,2,inf", "heading = 'inf': expected a finite number"),
    ("1_000,2,3", "x = '1_000': expected a finite number"),
    ("1,2", "heading missing"),
    ("1,2,3,1e999", "steer = '1e999': expected a finite number (within 1.8e308)"),
])
def test_starts_csv_reads_numbers_like_a_scenario(tmp_path, row, problem):
    file = tmp_path / "s.csv"
    file.write_text("x,y,heading,steer\n0.5,1e-1,.5,0\n" + row + "\n")
    with pytest.raises(ValueError, match=f"line 3: {re.escape(problem)}"):
        read_starts_csv(file)
    file.write_text("x,y,heading,steer\n0.5,1e-1,.5,-0\n")
    assert read_starts_csv(file) == [(0.5, 0.1, 0.5, 0.0)]


def test_starts_csv_is_bounded(tmp_path):
    file = tmp_path / "s.csv"
    file.write_text("x,y,heading\n" + "1,2,3\n" * 11)
    with pytest.raises(ValueError, match="11 rows; expected at most 10"):
        read_starts_csv(file, max_rows=10)
    with pytest.raises(ValueError, match="larger than 20 bytes"):
        read_starts_csv(file, max_bytes=20)
    file.write_bytes(b"x,y,heading\n\xff,2,3\n")
    with pytest.raises(ValueError, match="not UTF-8 text"):
        read_starts_csv(file)


def test_vary_crosses_every_start_with_every_value():
    assert parse_vary("noise.seed=1..3") == ("noise.seed", [1, 2, 3])
    assert parse_vary("simulation.control_rate=20,null") == ("simulation.control_rate",
                                                              [20, None])
    for bad, message in (("seed=1..3", "expected section.key"), ("noise.seed=3..1", "A <= B"),
                         ("noise.seed=a..b", "two integers")):
        with pytest.raises(ScenarioError, match=message):
            parse_vary(bad)
    samples = cross([(0, 0, 0, 0), (1, 1, 1, 0)], seed=5,
                    vary=[("noise.seed", [1, 2]), ("simulation.control_rate", [20, 50, 100])])
    assert len(samples) == 12 and [s.index for s in samples] == list(range(12))
    assert samples[7].start == (1.0, 1.0, 1.0, 0.0)
    assert dict(samples[7].settings) == {"noise.seed": 1, "simulation.control_rate": 50}
    assert samples[7].seed == sample_seed(5, 7) != sample_seed(5, 8)


def test_a_varied_seed_wins_over_the_root_seed():
    plain = Sample(0, (1.0, 2.0, 0.5, 0.0), 42)
    assert plain.run_arguments() == {"start": (1.0, 2.0, 0.5, 0.0), "seed": 42,
                                     "settings": None}
    noisy = Sample(1, (1.0, 2.0, 0.5, 0.0), 42, (("noise.seed", 7),))
    assert noisy.run_arguments() == {"start": (1.0, 2.0, 0.5, 0.0), "seed": None,
                                     "settings": {"noise.seed": 7, "planner.seed": 42}}
    words = shlex.split(noisy.command("s.yaml"))
    assert "--seed" not in words and "noise.seed=7" in words and "planner.seed=42" in words


def test_the_printed_command_gives_back_the_exact_start():
    start = tuple(sample_starts(SCENE, 1, seed=11, steer=True)[0])
    sample = Sample(3, start, 123456789)
    words = shlex.split(sample.command("paper-circle-center", "out"))
    args = build_parser().parse_args(words[1:])
    assert parse_start(args.start) == start and args.seed == 123456789
    assert args.scenario == "paper-circle-center" and args.out == "out"
