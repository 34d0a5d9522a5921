"""The end of an open path (supervisor.path_end): the terminal phase stops the car at
the end point, on the path; the verdict counts that as success. A closed path never
ends."""

import math

import numpy as np
import pytest

from pathinvariant.analysis.metrics import CAPTURE_TOLERANCE
from pathinvariant.pipeline import run as run_algorithm_1
from pathinvariant.scenarios import ScenarioError, load_scenario
from pathinvariant.scenarios.assembly import build_closed_loop
from pathinvariant.supervisor.switching import TERMINAL
from pathinvariant.sweep.outcome import judge_run

#: class B of issue 9: a start whose run reaches the end of paper-sinusoid (y1 = 25)
CLASS_B = ("paper-sinusoid", (16.0, 3.5, 0.1))


@pytest.fixture(scope="module")
def stopped_run():
    name, start = CLASS_B
    # kappa_end begins at about 64 s (the plan drives at v_r, issue 9 item 2); with
    # p = 2 [1/s] the car rests within 10 s
    return run_algorithm_1(name, start=start, duration=80.0,
                           settings={"supervisor.stop_rate": 2.0})


def test_the_car_comes_to_rest_at_the_end_point(stopped_run):
    m = stopped_run.metrics
    assert m.terminal_time is not None and m.final_mode == "kappa_end"
    assert m.stopped_at_end and m.distance_at_rest <= CAPTURE_TOLERANCE
    assert abs(m.speed_at_end) <= CAPTURE_TOLERANCE
    end = stopped_run.setup.path.point(25.0)
    last = np.array([stopped_run.table["x1"][-1], stopped_run.table["x2"][-1]])
    assert np.hypot(*(last - end)) == pytest.approx(m.distance_at_rest, abs=1e-15)


def test_in_the_terminal_phase_the_car_stays_on_the_path_and_never_backs_up(stopped_run):
    table = stopped_run.table
    terminal = table["q"] == TERMINAL
    assert terminal.sum() > 100
    assert np.max(table["distance"][terminal]) <= CAPTURE_TOLERANCE
    # the continuous-time law never backs up (tests/control/test_terminal.py); held over
    # 5 ms steps it dips below 0 by ~1e-10 m/s as the speed dies out (measured 5.6e-11)
    assert np.min(table["v"][terminal]) >= -1e-9
    assert np.all(np.diff(table["x1"][terminal]) >= -1e-9)  # along y1, towards the end
    # never past the end by more than the sampled-data residual (measured 1.5e-7 m)
    assert np.max(table["x1"]) <= 25.0 + CAPTURE_TOLERANCE


def test_a_stop_at_the_end_is_a_success(stopped_run):
    outcome = judge_run(stopped_run)
    assert stopped_run.metrics.success and stopped_run.metrics.converged
    assert outcome.outcome == "ok", outcome.reason
    # the switch into the terminal phase is not one of Theorem 1's jumps
    assert stopped_run.metrics.mode_switches == stopped_run.metrics.jumps - 1


def test_path_end_is_validated_with_a_named_error():
    data = load_scenario("paper-sinusoid").resolved_dict()
    data["supervisor"]["path_end"] = "halt"
    with pytest.raises(ScenarioError, match=r"supervisor\.path_end = 'halt'.*'stop'.*'fail'"):
        load_scenario_from(data)


def load_scenario_from(data):
    from pathinvariant.scenarios import Scenario

    return Scenario.from_dict(data)


def test_a_closed_path_never_ends():
    setup = build_closed_loop(load_scenario("paper-circle-center"))
    assert setup.system.terminal is None
    sinusoid = build_closed_loop(load_scenario("paper-sinusoid"))
    assert sinusoid.system.terminal is not None
    assert math.isclose(sinusoid.system.terminal.end_point[0], 25.0)


def test_the_scene_figure_shows_the_stop(stopped_run):
    import matplotlib

    matplotlib.use("Agg")
    ax = stopped_run.plot("scene")
    labels = [text.get_text() for text in ax.get_legend().get_texts()]
    assert any(label.startswith("at rest at t_end") for label in labels), labels
    assert any("kappa_{end}" in label for label in labels), labels


def test_speed_enter_max_is_validated_with_a_named_error():
    from pathinvariant.scenarios import Scenario

    data = load_scenario("paper-sinusoid").resolved_dict()
    data["supervisor"]["speed_enter_max"] = 0.01
    with pytest.raises(ScenarioError, match=r"supervisor\.speed_enter_max = 0.01: a speed > "
                                            r"speed_enter = 0.05 \[m/s\]"):
        Scenario.from_dict(data)
