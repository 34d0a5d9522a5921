"""Bad arguments to simulate() and the HybridSystem defaults; hybrid stays generic."""

import ast
from pathlib import Path

import numpy as np
import pytest
from hybrid_models import Timer

from pathinvariant.hybrid import HybridSystem, Priority, TerminationCause, simulate

HYBRID = Path(__file__).resolve().parents[2] / "src" / "pathinvariant" / "hybrid"


@pytest.mark.parametrize(
    "kwargs, error, pattern",
    [
        ({"system": object()}, TypeError, r"system = <object.*expected a HybridSystem"),
        ({"x0": "abc"}, TypeError, r"x0 = 'abc': expected a 1-D array of real numbers"),
        ({"x0": [[0.0]]}, ValueError, r"x0 has shape \(1, 1\): expected a non-empty 1-D"),
        ({"x0": []}, ValueError, r"x0 has shape \(0,\)"),
        ({"x0": [np.nan]}, ValueError, r"x0 = \[nan\]: expected finite values"),
        ({"t_span": 1.0}, TypeError, r"t_span = 1.0: expected a pair \(t0, t_end\)"),
        ({"t_span": (1.0, 0.0)}, ValueError, r"t_span = \(1.0, 0.0\): expected finite t0 < t_end"),
        ({"t_span": (0.0, np.inf)}, ValueError, r"t_span = .*expected finite t0 < t_end"),
        ({"max_jumps": 2.5}, TypeError, r"max_jumps = 2.5: expected an integer"),
        ({"max_jumps": True}, TypeError, r"max_jumps = True: expected an integer"),
        ({"max_jumps": -1}, ValueError, r"max_jumps = -1: expected an integer >= 0"),
        ({"priority": "flwo"}, ValueError, r"priority = 'flwo': expected Priority.JUMP"),
        ({"priority": 1}, ValueError, r"priority = 1: expected"),
        ({"integrator": "rk4"}, ValueError, r"integrator = 'rk4': expected one of"),
        ({"integrator": "fixed"}, ValueError, r"dt = None: integrator='fixed' needs a step"),
        ({"integrator": "fixed", "dt": -0.1}, ValueError, r"dt = -0.1: expected a finite"),
        ({"integrator": "fixed", "dt": "x"}, TypeError, r"dt = 'x': expected a real number"),
        ({"integrator": "fixed", "dt": 0.1, "control_period": 0.05}, ValueError,
         r"control_period = 0.05: expected >= dt = 0.1"),
        ({"integrator": "fixed", "dt": 0.1, "control_period": -1.0}, ValueError,
         r"control_period = -1.0: expected a finite number > 0"),
        ({"control_period": 0.1}, ValueError,
         r"control_period = 0.1: only used with integrator='fixed'"),
        ({"integrator": "fixed", "dt": 0.1, "control_delay": -0.01}, ValueError,
         r"control_delay = -0.01: expected a finite number >= 0"),
        ({"integrator": "fixed", "dt": 0.1, "control_delay": "1"}, TypeError,
         r"control_delay = '1': expected a real number"),
        ({"control_delay": 0.1}, ValueError,
         r"control_delay = 0.1: only used with integrator='fixed'"),
        ({"dt": 0.1}, ValueError, r"dt = 0.1: only used with integrator='fixed'"),
        ({"max_step": 0.0}, ValueError, r"max_step = 0.0: expected a number > 0"),
        ({"rtol": -1e-3}, ValueError, r"rtol = -0.001: expected a finite number > 0"),
        ({"atol": 0.0}, ValueError, r"atol = 0.0: expected finite values > 0"),
        ({"atol": [1e-6, 1e-6]}, ValueError, r"atol has shape \(2,\): expected a scalar"),
        ({"atol": "tight"}, TypeError, r"atol = 'tight': expected a real number"),
        ({"first_step": np.inf}, ValueError, r"first_step = inf: expected a finite"),
        ({"output_dt": -1.0}, ValueError, r"output_dt = -1.0: expected a finite number > 0"),
        ({"guard_xtol": 0}, ValueError, r"guard_xtol = 0: expected a finite number > 0"),
        ({"indicator_xtol": None}, TypeError, r"indicator_xtol = None: expected a real"),
        ({"method": "RK54"}, ValueError, r"method = 'RK54': expected one of \('RK23'"),
        ({"method": dict}, TypeError, r"method = <class 'dict'>: expected a solver name"),
        ({"progress": 3}, TypeError, r"progress = 3: expected a callable progress\(t\)"),
    ],
)
def test_bad_arguments_name_the_field_and_the_expectation(kwargs, error, pattern):
    arguments = {"system": Timer(0.5), "x0": [0.0], "t_span": (0.0, 1.0)}
    arguments.update(kwargs)
    system, x0, t_span = arguments.pop("system"), arguments.pop("x0"), arguments.pop("t_span")
    with pytest.raises(error, match=pattern):
        simulate(system, x0, t_span, **arguments)


def test_vector_atol_is_accepted():
    sol = simulate(Timer(0.5), [0.0], (0.0, 1.0), atol=np.array([1e-9]))
    assert sol.termination_cause is TerminationCause.T_END


def test_feedback_without_flow_map_with_input_is_refused_for_fixed_step():
    class OnlyFeedback(HybridSystem):
        def feedback(self, t, x):
            return -x

        def flow_map(self, t, x):
            return -x

    with pytest.raises(ValueError, match="defines feedback but not flow_map_with_input"):
        simulate(OnlyFeedback(), [1.0], (0.0, 1.0), integrator="fixed", dt=0.1)
    # the adaptive integrator only needs flow_map
    assert simulate(OnlyFeedback(), [1.0], (0.0, 1.0)).u is not None


def test_priority_accepts_names():
    for name, priority in [("jump", Priority.JUMP), ("FLOW", Priority.FLOW)]:
        a = simulate(Timer(0.5), [0.0], (0.0, 1.2), priority=name)
        b = simulate(Timer(0.5), [0.0], (0.0, 1.2), priority=priority)
        np.testing.assert_array_equal(a.jump_times, b.jump_times)


# -- HybridSystem defaults -----------------------------------------------------------
def test_default_sets_come_from_the_guards():
    class Guarded(HybridSystem):
        def jump_guards(self, t, x):
            return np.array([x[0] - 1.0, -x[0] - 1.0])

        def flow_guards(self, t, x):
            return np.array([x[0] - 2.0])

    s = Guarded()
    assert s.in_jump_set(0.0, np.array([1.0])) and s.in_jump_set(0.0, np.array([-1.5]))
    assert not s.in_jump_set(0.0, np.array([0.5]))
    assert s.in_flow_set(0.0, np.array([2.0])) and not s.in_flow_set(0.0, np.array([2.1]))


def test_default_sets_without_guards_are_everything_and_nothing():
    class Ode(HybridSystem):
        def flow_map(self, t, x):
            return -x

    s = Ode()
    assert s.in_flow_set(0.0, np.ones(1)) and not s.in_jump_set(0.0, np.ones(1))
    sol = simulate(s, [1.0], (0.0, 1.0))
    assert sol.x_final[0] == pytest.approx(np.exp(-1.0), rel=1e-7)


def test_flow_map_defaults_to_feedback_and_flow_map_with_input():
    class Loop(HybridSystem):
        def feedback(self, t, x):
            return 2.0 * x

        def flow_map_with_input(self, t, x, u):
            return -u

    np.testing.assert_array_equal(Loop().flow_map(0.0, np.array([1.5])), [-3.0])
    with pytest.raises(NotImplementedError, match="must define flow_map"):
        HybridSystem().flow_map(0.0, np.zeros(1))


def test_feedback_returning_none_leaves_nan_rows():
    class Sometimes(HybridSystem):
        def feedback(self, t, x):
            return None if t < 0.5 else np.array([1.0, 2.0])

        def flow_map_with_input(self, t, x, u):
            return np.zeros(1)

    for kwargs in ({}, {"integrator": "fixed", "dt": 0.1}):
        sol = simulate(Sometimes(), [0.0], (0.0, 1.0), **kwargs)
        early = sol.t < 0.5 - 1e-9
        assert np.isnan(sol.u[early]).all()
        np.testing.assert_array_equal(sol.u[sol.t > 0.55], [[1.0, 2.0]] * (sol.t > 0.55).sum())


# -- architecture --------------------------------------------------------------------
@pytest.mark.parametrize("path", sorted(HYBRID.glob("*.py")), ids=lambda p: p.name)
def test_hybrid_imports_nothing_outside_hybrid(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path.name}: use absolute imports"
            names.append(node.module)
    ours = [n for n in names if n.split(".")[0] == "pathinvariant"]
    bad = [n for n in ours if not n.startswith("pathinvariant.hybrid")]
    assert not bad, f"{path.name} imports {bad}"
    assert not any(n.split(".")[0] == "matplotlib" for n in names)
    if path.name == "simulator.py":  # the scan sees the package's own imports
        assert "pathinvariant.hybrid.system" in ours


def test_docstring_examples_run():
    import doctest

    import pathinvariant.hybrid.simulator as simulate_module
    import pathinvariant.hybrid.system as system_module

    for module in (simulate_module, system_module):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0
