"""Fuzzing the scenario files: mutations of every built-in, test and example scenario, run
through the command line in-process (``check``, then ``run`` for a short time).

Mutations: keys dropped or renamed, values replaced by wrong types, huge or tiny numbers,
NaN and infinities, deep nesting, long strings, hostile formulas, random bytes in the
text. Whatever the input, the program ends with exit 0, 1 or 2, prints no traceback and
one prefixed line per problem, and leaves the output folder either absent or complete.

The cases are derandomized (the same on every machine, so CI is reproducible) and their
number keeps the whole test within a minute on two cores. ``run`` caps the planner's
budget of the mutated file (max_iterations <= 300, time_limit <= 1 s) so each case takes
at most a few seconds; ``check`` reads the mutated file as it is. A watchdog fails a
case that hangs instead of hanging the suite.
"""

import math
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pathinvariant.cli import main
from pathinvariant.scenarios import load_scenario
from pathinvariant.scenarios.registry import builtin_file, builtin_names

HERE = Path(__file__).resolve().parent
SOURCES = [builtin_file(name) for name in builtin_names()] + sorted(
    (HERE / "data").glob("*.yaml")) + sorted(
    (HERE.parent / "examples" / "scenarios").glob("*.yaml"))
#: the sources that are YAML mappings (tests/data/syntax_error.yaml is not: it is tested
#: as is in tests/test_cli_check.py)
BASES = {path.name: yaml.safe_load(path.read_text(encoding="utf-8")) for path in SOURCES
         if path.name != "syntax_error.yaml"}

SPECIAL_VALUES = [
    None, True, False, 0, -0.0, 1, -1, 2**63, 10**30, 1e308, -1e308, 1e-308, 5e-324,
    math.nan, math.inf, -math.inf, 1.0e9, "", "0.9", "1.0e9", "yes", "x" * 10_000,
    [], {}, [[0, 0]] * 3, [1, 2, 3], {"type": "box"}, {"a": {"b": {"c": 1}}},
    "9**9**9**9", "open('/tmp/fuzz-x', 'w')", "__import__('os')", "sin(" * 40 + "t" + ")" * 40,
    "lam*" * 300 + "lam", "\x00", "\u202e", "circle", "spline",
]


def _deep(depth: int):
    value = 1.0
    for _ in range(depth):
        value = [value]
    return value


values = st.one_of(
    st.sampled_from(SPECIAL_VALUES),
    st.integers(min_value=-10**20, max_value=10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=40),
    st.integers(min_value=1, max_value=60).map(_deep),
    st.lists(st.floats(min_value=-100, max_value=100), max_size=5),
)


def _paths(node, prefix=()):
    """Every (container, key) location in the tree."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*prefix, key)
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield (*prefix, i)
            yield from _paths(value, (*prefix, i))


def _parent(tree, path):
    for part in path[:-1]:
        tree = tree[part]
    return tree


def _mutate(data, draw) -> str:
    """The YAML text of a mutated copy of the built-in ``data``."""
    tree = yaml.safe_load(yaml.safe_dump(data))
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        locations = list(_paths(tree))
        if not locations:
            break
        path = draw(st.sampled_from(locations))
        parent, key = _parent(tree, path), path[-1]
        op = draw(st.sampled_from(["scale", "scale", "scale", "replace", "replace", "drop",
                                   "rename", "add"]))
        old = parent[key]
        if op == "scale" and isinstance(old, int | float) and not isinstance(old, bool):
            # a plausible edit: most stay valid, so the run itself is fuzzed too
            parent[key] = old * draw(st.sampled_from([-1, 0, 0.5, 0.9, 1.1, 2, 10, 1e3, 1e6]))
        elif op in ("scale", "replace"):
            parent[key] = draw(values)
        elif op == "drop":
            del parent[key]
        elif op == "rename" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=12))] = parent.pop(key)
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(["limits", "extra", "type", "points", "sigma"]))] = (
                draw(values))
        else:
            parent.append(draw(values))
    text = yaml.safe_dump(tree, allow_unicode=True, sort_keys=False)
    if draw(st.integers(min_value=0, max_value=7)) == 7:  # random bytes in the text
        raw = bytearray(text.encode("utf-8"))
        at = draw(st.integers(min_value=0, max_value=len(raw)))
        raw[at:at + draw(st.integers(0, 8))] = draw(st.binary(min_size=1, max_size=8))
        return bytes(raw)
    return text.encode("utf-8")


def _capped(file: Path) -> None:
    """Cap the planner's budget of a file that loads, for the ``run`` branch."""
    try:
        data = yaml.safe_load(file.read_bytes())
    except Exception:  # noqa: BLE001 - an unreadable file is run as it is
        return
    planner = data.get("planner") if isinstance(data, dict) else None
    if isinstance(data, dict) and (planner is None or isinstance(planner, dict)):
        planner = dict(planner or {})
        iterations = planner.get("max_iterations", 20000)  # the default
        if type(iterations) is int and iterations > 300:
            planner["max_iterations"] = 300
        limit = planner.get("time_limit")
        if isinstance(limit, float | int) and not isinstance(limit, bool) and limit > 1:
            planner["time_limit"] = 1.0
        data["planner"] = planner
        file.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")


@pytest.fixture
def watchdog():
    def alarm(signum, frame):
        raise TimeoutError("a fuzz case did not finish within 20 s")

    previous = signal.signal(signal.SIGALRM, alarm)
    yield lambda: signal.alarm(20)
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _check_output(command, code, out, err):
    assert code in (0, 1, 2), (command, code, err)
    assert "Traceback" not in out + err, err
    for line in err.splitlines():
        assert line.startswith((f"pathinvariant {command}: ", "problem: ")), repr(line)


@settings(max_examples=150, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                 HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_mutated_scenarios_end_cleanly(data, tmp_path_factory, capsys, watchdog):
    name = data.draw(st.sampled_from(sorted(BASES)))
    original = BASES[name]
    folder = tmp_path_factory.mktemp("fuzz")
    file = folder / "scenario.yaml"
    file.write_bytes(_mutate(original, data.draw))

    watchdog()
    code = main(["check", str(file)])
    out, err = capsys.readouterr()
    _check_output("check", code, out, err)

    _capped(file)
    target = folder / "out"
    watchdog()
    code = main(["run", str(file), "--out", str(target), "--duration", "0.2", "--no-figures"])
    out, err = capsys.readouterr()
    _check_output("run", code, out, err)
    leftovers = sorted(p.name for p in folder.iterdir())
    assert leftovers in (["out", "scenario.yaml"], ["scenario.yaml"]), leftovers
    if target.exists():  # complete, and its scenario reads back
        written = {p.name for p in target.iterdir()}
        if code == 1 and "planner.json" in written:  # no first plan: the planner's folder
            assert {"planner.json", "plan.csv", "scenario.yaml"} <= written, written
        else:
            assert {"metrics.json", "trajectory.csv", "scenario.yaml"} <= written, written
        load_scenario(target / "scenario.yaml")
    else:
        assert code != 0


@pytest.mark.parametrize("key", ["\x1e", "a\u2028b", "x\ny", " "])
def test_a_key_with_line_separators_stays_on_one_line(key, tmp_path, capsys):
    """Found by the fuzz test: str.splitlines() also splits at \\x1e and \\u2028."""
    file = tmp_path / "s.yaml"
    data = dict(BASES["minimal.yaml"])
    data[key] = 1
    file.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    assert main(["check", str(file)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and f"{repr(key)}: unknown key" in err, err
