"""The ``limits`` section and the run budget: closed forms of the estimate, refusals that
name the numbers and the field lifting them, and raising a bound lifts it."""

import pytest

from pathinvariant.cli import main
from pathinvariant.scenarios import Scenario, ScenarioError, load_scenario
from pathinvariant.scenarios.budget import (
    CSV_ROW_BYTES,
    SAMPLE_BYTES,
    STEP_SECONDS,
    estimate_budget,
)

BASE = {"path": {"type": "circle", "radius": 1.0},
        "initial_state": {"position": [2.0, 0.0], "heading_deg": 90}}


def _scenario(**sections):
    return Scenario.from_dict({**BASE, **sections}, source="s")


def _problems(**sections):
    with pytest.raises(ScenarioError) as info:
        _scenario(**sections)
    return info.value.problems


def test_budget_of_a_fixed_step_run_is_the_closed_form():
    s = _scenario(simulation={"duration": 40.0, "dt": 0.005, "output_dt": 0.01})
    b = estimate_budget(s)
    assert (b.steps, b.samples) == (8000, 4001)
    assert b.memory_bytes == 4001 * SAMPLE_BYTES and b.seconds == 8000 * STEP_SECONDS
    assert b.disk_bytes == 4001 * CSV_ROW_BYTES
    assert b.planner_samples == 20000 * 40 * 20
    assert b.lines()[:2] == [
        "run budget: 40 s simulated in 8,000 steps of 5 ms, 4,001 stored samples, ~4.8 MB in "
        "memory or ~1.6 MB streamed to disk, ~0.4 s (estimate)",
        "trajectory: streamed to trajectory.csv (limits.disk_bytes = 5,000,000,000) when the "
        "run writes a folder, else held in memory (limits.samples = 500,000) "
        "(simulation.stream = auto)"]
    held = estimate_budget(_scenario(simulation={"duration": 40.0, "stream": False}))
    assert held.lines()[1] == ("trajectory: held in memory (limits.samples = 500,000) "
                               "(simulation.stream = false)")


def test_budget_of_an_adaptive_run_is_a_lower_bound_or_unknown():
    b = estimate_budget(_scenario(simulation={"integrator": "adaptive", "max_step": 0.1,
                                              "duration": 10.0}))
    assert b.steps == 100 and b.samples == 1001 and b.seconds is None
    assert "at least 100 adaptive steps" in b.lines()[0]
    b = estimate_budget(_scenario(simulation={"integrator": "adaptive", "output_dt": None}))
    assert b.steps is None and b.samples is None


def test_the_issue_duration_is_refused_with_the_numbers_and_the_option():
    assert _problems(simulation={"duration": 1.0e9}) == [
        "s: simulation.duration = 1e+09: 1e+12 steps (duration / dt = 1e+09 s / 0.001 s, "
        "~1.59 years) exceed limits.steps = 2,000,000; shorten the run or raise limits.steps"]


def test_raising_the_bounds_lifts_them():
    # 1e5 s at the plant's 1 ms: 1e8 steps; held in memory, its 1e7 samples are refused
    assert _problems(simulation={"duration": 1e5, "stream": False},
                     limits={"steps": 10**8}) == [
        "s: simulation.duration = 100000: 10,000,001 samples held in memory (output_dt = "
        "0.01 s, ~12 GB) exceed limits.samples = 500,000; raise simulation.output_dt or "
        "limits.samples, or set simulation.stream: auto and write a folder (run --out DIR)"]
    # streamed (the default when the run writes a folder), limits.disk_bytes bounds it
    assert _scenario(simulation={"duration": 1e5}, limits={"steps": 10**8})
    assert _problems(simulation={"duration": 1e5}, limits={"steps": 10**8,
                                                          "disk_bytes": 10**9}) == [
        "s: simulation.duration = 100000: 10,000,001 samples (output_dt = 0.01 s) streamed "
        "to ~4 GB of trajectory.csv exceed limits.disk_bytes = 1,000,000,000; raise "
        "simulation.output_dt or limits.disk_bytes"]
    s = _scenario(simulation={"duration": 1e5, "output_dt": 1.0}, limits={"steps": 10**8})
    assert estimate_budget(s).steps == 10**8


@pytest.mark.parametrize("sections, message", [
    ({"obstacles": [{"type": "circle", "center": [5, 5], "radius": 0.1}] * 3,
      "limits": {"obstacles": 2}},
     "s: len(obstacles) = 3: expected at most limits.obstacles = 2 (raise it to allow more)"),
    ({"path": {"type": "spline", "waypoints": [[0, 0], [1, 0.5], [2, 0], [3, 0.5]]},
      "limits": {"waypoints": 3}},
     "s: len(path.waypoints) = 4: expected at most limits.waypoints = 3 (raise it to allow "
     "more)"),
    ({"obstacles": [{"type": "polygon", "points": [[5, 5], [6, 5], [6, 6], [5, 6]]}],
      "limits": {"polygon_vertices": 3}},
     "s: len(obstacles[0].points) = 4: expected at most limits.polygon_vertices = 3 (raise "
     "it to allow more)"),
    ({"planner": {"max_iterations": 300_000}},
     "s: planner.max_iterations = 300000: expected at most limits.planner_iterations = "
     "200,000 (raise it to allow more)"),
    ({"planner": {"candidates": 10_000}},
     "s: planner.max_iterations = 20000: 20,000 iterations x 10000 candidates x 20 "
     "samples_per_edge = 4e+09 propagated states (~2.22 h) exceed limits.planner_samples = "
     "100,000,000; raise it to allow more"),
    ({"limits": {"steps": 0}}, "s: limits.steps = 0: expected >= 1"),
    ({"limits": {"steps": "10"}}, "s: limits.steps = '10': expected an integer"),
    ({"limits": {"stepz": 10}}, "s: limits.stepz: unknown key; did you mean 'steps'?"),
])
def test_counts_beyond_their_limit(sections, message):
    assert _problems(**sections) == [message]


def test_formula_limits_reach_paths_and_speed_references():
    path = {"type": "expression", "sigma": ["lam", "0.001*lam**150"], "domain": [0, 1]}
    assert _problems(path=path) == [
        "s: path.sigma[1] = '0.001*lam**150': exponent 150 exceeds 100 (raise "
        "limits.formula_exponent)"]
    s = _scenario(path=path, limits={"formula_exponent": 200})
    assert s.build_path().point(0.5)[1] == pytest.approx(0.001 * 0.5**150, rel=1e-12)
    long = "+".join(["0.001*sin(t)"] * 100)
    assert _problems(local_controller={"eta2_reference": long})[0].endswith(
        "1299 characters; expected at most 1000 (raise limits.formula_length)")
    s = _scenario(local_controller={"eta2_reference": long}, limits={"formula_length": 2000})
    reference = s.local_controller.reference(s.limits.formula())
    assert reference.profile(0.3)[0] == pytest.approx(0.1 * 0.29552020666133955, rel=1e-12)


@pytest.mark.parametrize("section, message", [
    ({"supervisor": {"c0": "0.9"}}, "s: supervisor.c0 = '0.9': expected a real number"),
    ({"supervisor": {"c10": True}}, "s: supervisor.c10 = True: expected a real number"),
    ({"supervisor": {"replan_after": float("inf")}},
     "s: supervisor.replan_after = inf: expected a finite number"),
    ({"supervisor": {"heading_exit_deg": "a lot"}},
     "s: supervisor.heading_exit_deg = 'a lot': expected a finite number of degrees"),
    ({"noise": {"position": "0.01"}}, "s: noise.position = '0.01': expected a real number"),
    ({"noise": {"seed": 1.5}}, "s: noise.seed = 1.5: expected an integer"),
    ({"noise": {"seed": "1"}}, "s: noise.seed = '1': expected an integer"),
    ({"simulation": {"max_jumps": "3"}}, "s: simulation.max_jumps = '3': expected an integer"),
])
def test_supervisor_noise_and_counts_are_strict(section, message):
    assert _problems(**section) == [message]


def test_supervisor_degrees_still_work():
    s = _scenario(supervisor={"heading_enter_deg": 20, "heading_exit_deg": 60})
    assert s.supervisor.heading_enter == pytest.approx(0.3490658503988659)


def test_check_prints_the_budget_and_run_refuses_beyond_it(tmp_path, capsys):
    assert main(["check", "paper-sinusoid"]) == 0
    out = capsys.readouterr().out.splitlines()
    # the plant's steps of 1 ms (the controllers run at 200 Hz)
    assert ("run budget: 40 s simulated in 40,000 steps of 1 ms, 4,001 stored samples, "
            "~4.8 MB in memory or ~1.6 MB streamed to disk, ~2 s (estimate)") in out
    assert any(line.startswith("planner budget: at most 20,000 iterations, 16,000,000 "
                               "propagated states") for line in out)
    out_dir = tmp_path / "out"
    assert main(["run", "paper-sinusoid", "--out", str(out_dir), "--duration", "1e9"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == ["pathinvariant run: error: command line: simulation.duration = 1e+09: 1e+12 "
                   "steps (duration / dt = 1e+09 s / 0.001 s, ~1.59 years) exceed limits.steps "
                   "= 2,000,000; shorten the run or raise limits.steps"]
    assert not out_dir.exists()


def test_every_builtin_is_well_within_its_limits():
    from pathinvariant.scenarios import builtin_names

    for name in builtin_names():
        b = estimate_budget(load_scenario(name))
        assert b.steps <= 100_000 and b.samples <= 100_000, name


def test_the_remedy_a_refusal_names_works_from_the_command_line(tmp_path, capsys):
    # a file beyond limits.steps: --set limits.steps=... lifts it (applied before the
    # file is checked), a bound it does not lift is still named, and a bad bound is refused
    file = tmp_path / "long.yaml"
    file.write_text("path: {type: circle, radius: 1.0}\n"
                    "initial_state: {position: [2.0, 0.0], heading_deg: 90}\n"
                    "simulation: {duration: 1.0e+5, dt: 0.01, output_dt: 1.0}\n")
    assert main(["check", str(file)]) == 2
    assert "exceed limits.steps = 2,000,000; shorten the run or raise limits.steps" in \
        capsys.readouterr().err
    assert main(["check", str(file), "--set", "limits.steps=10000000"]) == 0
    assert "run budget: 100000 s simulated in 10,000,000 steps of 10 ms, 100,001 stored " \
        "samples" in capsys.readouterr().out
    assert main(["check", str(file), "--set", "limits.steps=10000000", "--set",
                 "limits.samples=1000", "--set", "simulation.output_dt=0.01", "--set",
                 "simulation.stream=false"]) == 2
    assert ("exceed limits.samples = 1,000; raise simulation.output_dt or limits.samples, "
            "or set simulation.stream: auto and write a folder (run --out DIR)") in \
        capsys.readouterr().err
    assert main(["check", str(file), "--set", "limits.steps=10000000", "--set",
                 "limits.disk_bytes=1000000"]) == 2
    assert ("100,001 samples (output_dt = 1 s) streamed to ~40 MB of trajectory.csv "
            "exceed limits.disk_bytes = 1,000,000; raise simulation.output_dt or "
            "limits.disk_bytes") in capsys.readouterr().err
    assert main(["check", str(file), "--set", "limits.steps=1e7"]) == 2
    assert "limits.steps = 1e+07: expected an integer" in capsys.readouterr().err
