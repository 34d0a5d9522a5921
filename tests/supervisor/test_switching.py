import math

import numpy as np
import pytest

from pathinvariant.scenarios import Scenario, ScenarioError
from pathinvariant.scenarios.base import format_errors
from pathinvariant.scenarios.supervisor_config import NoiseConfig, SupervisorConfig
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, Measurement, SwitchingRule

RULE = SwitchingRule(tube=0.2, c0=0.9, c10=0.5, heading_enter=0.5, heading_exit=1.2)
ALIGNED = math.cos(0.1)


def m(distance, alignment=ALIGNED, speed=1.0):
    return Measurement(distance=distance, heading_alignment=alignment, speed=speed)


def test_distance_hysteresis_band():
    # inside the band (c10 n_c, c0 n_c) neither mode jumps: no chattering there
    for d in np.linspace(0.101, 0.179, 20):
        assert not RULE.in_jump_set(LOCAL, m(d))
        assert not RULE.in_jump_set(GLOBAL, m(d))
    assert RULE.in_jump_set(GLOBAL, m(0.1))  # T10 is closed
    assert not RULE.in_jump_set(GLOBAL, m(0.1 + 1e-12))
    edge = RULE.leave_distance  # 0.9 * 0.2 in floating point
    assert RULE.in_jump_set(LOCAL, m(edge))  # D_0 = closure of the complement of U0
    assert not RULE.in_jump_set(LOCAL, m(edge - 1e-12))


def test_flow_and_jump_sets_cover_and_meet_on_the_boundary():
    for q in (LOCAL, GLOBAL):
        for d in np.linspace(0, 0.4, 81):
            meas = m(d)
            assert RULE.in_flow_set(q, meas) or RULE.in_jump_set(q, meas)
        edge = m(RULE.enter_distance if q == GLOBAL else RULE.leave_distance)
        assert RULE.in_flow_set(q, edge) and RULE.in_jump_set(q, edge)


def test_heading_condition_gates_entry_with_its_own_band():
    on_path_wrong_way = m(0.0, alignment=-1.0)
    assert not RULE.in_jump_set(GLOBAL, on_path_wrong_way)
    assert RULE.in_jump_set(LOCAL, on_path_wrong_way)
    between = m(0.0, alignment=math.cos(0.8))  # between enter (0.5) and exit (1.2)
    assert not RULE.in_jump_set(GLOBAL, between)
    assert not RULE.in_jump_set(LOCAL, between)


def test_speed_condition_gates_entry():
    assert not RULE.in_jump_set(GLOBAL, m(0.0, speed=0.01))
    assert RULE.in_jump_set(LOCAL, m(0.0, speed=0.0))


def test_guards_are_signed_distances_to_the_jump_sets():
    assert RULE.jump_guard(GLOBAL, m(0.05)) == pytest.approx(0.05)
    assert RULE.jump_guard(LOCAL, m(0.05)) == pytest.approx(-0.13)


def test_initial_mode_follows_algorithm_1():
    assert RULE.initial_mode(m(0.15)) == LOCAL  # in closure(U0) \ T10 with q = 0
    assert RULE.initial_mode(m(0.3)) == GLOBAL
    assert RULE.initial_mode(m(0.0, alignment=-0.5)) == GLOBAL
    reasons = RULE.describe_failed_entry(m(0.3, alignment=-1.0, speed=0.0))
    assert len(reasons) == 3
    assert "heading error 180.0 deg" in reasons[1]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tube": 0.0}, r"tube = 0.0: expected a width > 0"),
        ({"tube": 0.2, "c0": 0.5, "c10": 0.5},
         r"^c10 = 0.5: expected 0 < c10 < c0 = 0.5 \(the hysteresis band\)$"),
        ({"tube": 0.2, "c0": 1.0}, r"^c0 = 1: expected 0 < c10 < c0 < 1 \(c10 = 0.5\)$"),
        ({"tube": 0.2, "heading_enter": 1.3},
         r"^heading_enter = 1.3: expected 0 < heading_enter < heading_exit = 1.2 \[rad\]$"),
        ({"tube": 0.2, "speed_exit": 0.1},
         r"^speed_exit = 0.1: expected 0 <= speed_exit < speed_enter = 0.05 \[m/s\]$"),
        ({"tube": 0.2, "speed_enter": float("nan")}, r"^speed_enter = nan: expected 0 <= "),
    ],
)
def test_bad_thresholds_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SwitchingRule(**kwargs)


@pytest.mark.parametrize("fields", [
    {"c0": 0.4, "c10": 0.6}, {"c0": 1.5}, {"c10": 0.0}, {"heading_enter": 1.3},
    {"heading_exit": 1.6}, {"speed_exit": 0.1}, {"speed_enter": -1.0}, {"speed_exit": -0.1},
])
def test_the_scenario_section_and_the_rule_refuse_with_one_check(fields):
    # one place validates the bands: the scenario names its field, the rule the same words
    with pytest.raises(ValueError) as rule:  # with the section's defaults
        SwitchingRule(tube=0.2, **{"speed_exit": SupervisorConfig().speed_exit, **fields})
    with pytest.raises(ScenarioError) as info:
        Scenario.from_dict({"path": {"type": "circle", "radius": 1.0},
                            "initial_state": {"position": [1.0, 0.0], "heading": 1.6},
                            "supervisor": fields}, source="s")
    assert info.value.problems == [f"s: supervisor.{rule.value}"]


def test_config_sections_validate_and_accept_degrees():
    assert SupervisorConfig(heading_enter_deg=30).heading_enter == pytest.approx(math.pi / 6)
    with pytest.raises(ValueError, match=r"c10 = 0.6: expected 0 < c10 < c0 = 0.4"):
        SupervisorConfig(c0=0.4, c10=0.6)
    with pytest.raises(ValueError, match="not both"):
        SupervisorConfig(heading_enter=0.3, heading_enter_deg=20)
    try:
        SupervisorConfig(hedaing_enter=0.3)
    except ValueError as exc:
        lines = format_errors(exc, SupervisorConfig, "supervisor.")
    assert lines == ["supervisor.hedaing_enter: unknown key; did you mean 'heading_enter'?"]
    assert not NoiseConfig().active and NoiseConfig(position=0.01).active
    with pytest.raises(ValueError, match="greater than or equal to 0"):
        NoiseConfig(heading=-1)


def test_plain_threshold_has_no_band_and_is_explicit():
    plain = SwitchingRule(tube=0.2, c0=0.7, c10=0.7, hysteresis=False)
    edge = plain.enter_distance
    assert plain.in_jump_set(GLOBAL, m(edge)) and plain.in_jump_set(LOCAL, m(edge))
    assert not plain.in_jump_set(GLOBAL, m(edge + 1e-9))
    assert not plain.in_jump_set(LOCAL, m(edge - 1e-9))
    with pytest.raises(ValueError, match=r"expected 0 < c10 < c0 = 0.7 \(the hysteresis"):
        SwitchingRule(tube=0.2, c0=0.7, c10=0.7)
    with pytest.raises(ValueError, match="plain threshold"):
        SwitchingRule(tube=0.2, c0=0.7, c10=0.5, hysteresis=False)


def test_a_narrow_band_is_legal_but_warned():
    with pytest.warns(UserWarning, match="narrow hysteresis band"):
        SwitchingRule(tube=0.2, c0=0.55, c10=0.5)
