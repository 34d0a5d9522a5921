"""Scenario files read by the YAML 1.2 core schema, with bounded structure and size."""

import math

import pytest

from pathinvariant.cli import main
from pathinvariant.scenarios import ScenarioError, load_scenario
from pathinvariant.scenarios.yaml_loader import check_structure, read_real, read_yaml


@pytest.mark.parametrize("text, value", [
    ("1.0e9", 1.0e9), ("1e-3", 1e-3), (".5", 0.5), ("-.5", -0.5), ("-0.0", -0.0),
    ("+12.5", 12.5), ("1.0e+9", 1.0e9), ("3.", 3.0), ("1E3", 1000.0),
])
def test_floats_as_users_write_them(text, value):
    got = read_yaml(f"x: {text}", "s")["x"]
    assert type(got) is float and got == value and math.copysign(1, got) == math.copysign(
        1, value)


@pytest.mark.parametrize("text, value", [
    ("-0", 0), ("010", 10), ("0o17", 15), ("0x1F", 31), ("+7", 7), ("123", 123),
])
def test_integers_are_yaml_1_2(text, value):
    got = read_yaml(f"x: {text}", "s")["x"]
    assert type(got) is int and got == value


@pytest.mark.parametrize("text, value", [
    ("yes", "yes"), ("on", "on"), ("off", "off"), ("1:30", "1:30"), ("1_000", "1_000"),
    ("2024-01-01", "2024-01-01"), ("0b101", "0b101"), ("inf", "inf"), ("nan", "nan"),
])
def test_yaml_1_1_surprises_stay_strings(text, value):
    assert read_yaml(f"x: {text}", "s")["x"] == value


@pytest.mark.parametrize("text, value", [
    ("true", True), ("False", False), ("TRUE", True), ("~", None), ("null", None), ("", None),
])
def test_booleans_and_null(text, value):
    assert read_yaml(f"x: {text}", "s")["x"] is value


def test_special_floats_are_read_then_refused_where_they_make_no_sense(tmp_path):
    assert math.isinf(read_yaml("x: -.inf", "s")["x"])
    assert math.isnan(read_yaml("x: .NaN", "s")["x"])
    file = tmp_path / "s.yaml"
    file.write_text("path: {type: circle, radius: .inf}\ninitial_state: {position: [.nan, 0]}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(file)
    assert info.value.problems == [
        f"{file}: path.radius = inf: expected a finite number",
        f"{file}: initial_state.position[0] = nan: expected a finite number",
    ]


def test_the_issue_duration_is_a_number(tmp_path):
    file = tmp_path / "s.yaml"
    file.write_text("path: {type: circle, radius: 1.0}\ninitial_state: {position: [2, 0]}\n"
                    "simulation: {duration: 1.0e3}\n")
    assert load_scenario(file).simulation.duration == 1000.0


def test_duplicate_keys_and_unhashable_keys_are_one_line():
    with pytest.raises(ScenarioError, match=r"^s:2:1: YAML syntax error: key 'a' given twice "
                                            r"\(first on line 1\)"):
        read_yaml("a: 1\na: 2\n", "s")
    with pytest.raises(ScenarioError, match=r"a key must be a plain value"):
        read_yaml("? [1, 2]\n: 3\n", "s")


def test_python_tags_are_refused():
    with pytest.raises(ScenarioError, match=r"^s:1:4: YAML syntax error: could not determine "
                                            r"a constructor"):
        read_yaml("x: !!python/object/apply:os.system ['touch /tmp/y']", "s")


def test_alias_bomb_is_refused_without_expanding_it():
    lines = ["a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, 9):
        lines.append(f"{chr(97 + i)}: &{chr(97 + i)} [{', '.join(['*' + chr(96 + i)] * 10)}]")
    data = read_yaml("\n".join(lines), "bomb")  # 10**9 values once expanded
    with pytest.raises(ScenarioError, match=r"^bomb: more than 1,000,000 values \(YAML aliases "
                                            r"expanded\); raise limits.file_values$"):
        check_structure(data, "bomb", 1_000_000)


def test_a_cycle_is_bounded_too():
    data = read_yaml("a: &a [*a]", "cyc")
    with pytest.raises(ScenarioError, match=r"nested deeper than 32 levels"):
        check_structure(data, "cyc", 10**6)


def test_deep_nesting_is_one_line(tmp_path, capsys):
    file = tmp_path / "deep.yaml"
    file.write_text("path: " + "[" * 5000 + "]" * 5000 + "\ninitial_state: {}\n")
    assert main(["check", str(file)]) == 2
    err = capsys.readouterr().err.splitlines()
    # libyaml's parser stops at 1000 flow levels, PyYAML's own at Python's recursion limit
    assert err in ([f"pathinvariant check: error: {file}: nested too deeply for the YAML "
                    "reader; expected at most 32 levels"],
                   [f"pathinvariant check: error: {file}:1:1006: YAML syntax error: exceeded "
                    "maximum nesting depth (while increasing flow level started on line 1)"])


def test_size_and_encoding_of_the_file(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * 2000 + "\n")
    with pytest.raises(ScenarioError, match=r"larger than 1,000 bytes"):
        load_scenario(big, max_bytes=1000)
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"path: \xff\xfe\n")
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte 6: b'\\xff'\)"):
        load_scenario(binary)


@pytest.mark.parametrize("text, value", [("1e9", 1e9), (".5", 0.5), ("-0", 0.0), ("20", 20.0)])
def test_numbers_given_as_text(text, value):
    assert read_real(text, "--duration") == value


@pytest.mark.parametrize("text", ["inf", "nan", "-inf", "1_000", "ten", "", "1e999", "0x"])
def test_text_that_is_not_a_finite_number(text):
    with pytest.raises(ValueError, match=r"^--duration = .*: expected a finite number"):
        read_real(text, "--duration")


def test_the_resolved_scenario_reads_back_equal(tmp_path):
    """Strings that look like numbers or booleans in either YAML version are quoted."""
    from pathinvariant.scenarios import Scenario

    s = Scenario.from_dict({
        "name": "1e3", "description": "yes",
        "path": {"type": "expression", "sigma": ["0x1F*0+lam", ".5"], "domain": [0, 1]},
        "initial_state": {"position": [0.5, 1.0]},
        "local_controller": {"eta2_reference": "1e-3"}, "simulation": {"rtol": 1e-9}})
    file = tmp_path / "scenario.yaml"
    file.write_text(s.to_yaml(header="resolved"), encoding="utf-8")
    again = load_scenario(file)
    assert again == s and again.name == "1e3" and again.local_controller.eta2_reference == "1e-3"
