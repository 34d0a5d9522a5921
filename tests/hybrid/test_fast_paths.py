"""The simulator's shortcuts change no result: guard fast path, shared guards, BLAS RK4,
fast dense output."""

import numpy as np
import pytest
from scipy.integrate import DOP853, RK23, RK45

from pathinvariant.hybrid import HybridSystem, Priority, rk4_interpolant, rk4_step, simulate
from pathinvariant.hybrid.adaptive import _fast_dense
from pathinvariant.hybrid.flow import all_finite

PERIOD = 0.7  # [s]


class SharedTimer(HybridSystem):
    """tau' = 1; D = {tau >= p}, C = {tau <= p} = closure of the complement of D.

    ``flow_guards = jump_guards``: one function gives both sets (default indicators).
    Counts guard calls (test instrumentation only).
    """

    def __init__(self):
        self.guard_calls = 0

    def flow_map(self, t, x):
        return np.ones(1)

    def jump_map(self, t, x):
        return np.zeros(1)

    def jump_guards(self, t, x):
        self.guard_calls += 1
        return x - PERIOD

    flow_guards = jump_guards


class SeparateTimer(SharedTimer):
    """The same sets with C given by a second function of the same values."""

    def flow_guards(self, t, x):
        self.guard_calls += 1
        return x - PERIOD


RUNS = [("adaptive", None, {"max_step": 0.01}), ("fixed", 0.01, {})]


@pytest.mark.parametrize("integrator, dt, options", RUNS)
def test_flow_guards_equal_to_jump_guards_are_evaluated_once_per_step(integrator, dt,
                                                                      options):
    shared, separate = SharedTimer(), SeparateTimer()
    sols = [simulate(s, [0.0], (0.0, 2.0), integrator=integrator, dt=dt, **options)
            for s in (shared, separate)]
    for sol in sols:  # tau = t - p j, jumps at p and 2 p located to 1e-9
        np.testing.assert_allclose(sol.jump_times, [PERIOD, 2 * PERIOD], atol=1e-9)
        np.testing.assert_allclose(sol.x[:, 0], sol.t - PERIOD * sol.j, atol=1e-9)
    np.testing.assert_array_equal(sols[0].t, sols[1].t)
    np.testing.assert_array_equal(sols[0].x, sols[1].x)
    steps = sols[0].n_steps
    assert steps >= 200
    # one call per step end, plus a bounded number per event (location, confirmation)
    assert steps <= shared.guard_calls <= steps + 60
    assert separate.guard_calls >= 2 * steps


def test_shared_guards_under_flow_priority_jump_on_leaving_c():
    sol = simulate(SharedTimer(), [0.0], (0.0, 2.0), priority=Priority.FLOW,
                   integrator="fixed", dt=0.01)
    np.testing.assert_allclose(sol.jump_times, [PERIOD, 2 * PERIOD], atol=1e-9)


class NanGuardTimer(SharedTimer):
    """A NaN guard next to a real one: the NaN never fires, the real one still does."""

    flow_guards = None

    def __init__(self, nan_first):
        super().__init__()
        self.nan_first = nan_first

    def jump_guards(self, t, x):
        g = (np.nan, x[0] - PERIOD)
        return np.array(g if self.nan_first else g[::-1])


@pytest.mark.parametrize("nan_first", [True, False])
@pytest.mark.parametrize("integrator, dt, options", RUNS)
def test_a_nan_guard_does_not_hide_a_crossing(nan_first, integrator, dt, options):
    sol = simulate(NanGuardTimer(nan_first), [0.0], (0.0, 1.0), integrator=integrator,
                   dt=dt, **options)
    np.testing.assert_allclose(sol.jump_times, [PERIOD], atol=1e-9)


class CountedIndicatorTimer(HybridSystem):
    """Indicators written out (and counted); the guard only says where they may hold."""

    def __init__(self):
        self.indicator_calls = 0

    def flow_map(self, t, x):
        return np.ones(1)

    def jump_map(self, t, x):
        return np.zeros(1)

    def in_jump_set(self, t, x):
        self.indicator_calls += 1
        return x[0] >= PERIOD

    def jump_guards(self, t, x):
        return x - PERIOD


@pytest.mark.parametrize("integrator, dt, options", RUNS)
def test_indicators_are_called_only_where_a_guard_reached_zero(integrator, dt, options):
    system = CountedIndicatorTimer()
    sol = simulate(system, [0.0], (0.0, 2.0), integrator=integrator, dt=dt, **options)
    np.testing.assert_allclose(sol.jump_times, [PERIOD, 2 * PERIOD], atol=1e-9)
    assert sol.n_steps >= 200
    assert system.indicator_calls <= 5 * (sol.jump_count + 1)  # never once per step


# -- RK4 -------------------------------------------------------------------------------
def _textbook_rk4(f, t, x, h, u):
    k1 = f(t, x, u)
    k2 = f(t + h / 2, x + h / 2 * k1, u)
    k3 = f(t + h / 2, x + h / 2 * k2, u)
    k4 = f(t + h, x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _rotation_with_input(t, x, u):
    return np.array([-x[1] + u[0], x[0] + np.sin(t)])


def test_rk4_step_matches_the_textbook_formula_and_changes_no_input():
    x = np.array([1.0, -0.5])
    u = np.array([0.3])
    seen = []

    def f(t, y, u):
        seen.append((y, y.copy()))
        return _rotation_with_input(t, y, u)

    x_before = x.copy()
    x_new, stages = rk4_step(f, 0.2, x, 0.1, (u,))
    np.testing.assert_allclose(x_new, _textbook_rk4(_rotation_with_input, 0.2, x, 0.1, u),
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(x, x_before)  # x is not changed
    assert len(seen) == 4
    for passed, copy in seen:  # the arrays given to f are not changed afterwards
        np.testing.assert_array_equal(passed, copy)
    assert all(s is not x_new for s, _ in seen)
    # the interpolant ends at the step's result and starts at x
    x_of = rk4_interpolant(0.2, x, 0.1, stages)
    np.testing.assert_allclose(x_of(0.3), x_new, rtol=0, atol=1e-15)
    np.testing.assert_allclose(x_of(0.2), x, rtol=0, atol=0)


def test_rk4_step_accepts_lists_from_f():
    def f(t, y):
        return [-y[0], 2.0]  # a list, not an array

    x_new, stages = rk4_step(f, 0.0, [1.0, 0.0], 0.5)
    assert x_new[0] == pytest.approx(1 - 0.5 + 0.125 - 0.5**3 / 6 + 0.5**4 / 24, abs=1e-15)
    assert x_new[1] == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(rk4_interpolant(0.0, np.array([1.0, 0.0]), 0.5, stages)(0.5),
                               x_new, atol=1e-15)


@pytest.mark.parametrize("x, finite", [
    (np.ones(13), True),
    (np.array([1.0, np.nan, 2.0]), False),
    (np.array([np.inf, 1.0]), False),
    (np.array([-np.inf, np.inf]), False),
    (np.array([1e200, -1e200]), True),  # x.x overflows, every entry is finite
    (np.arange(13.0)[::3], True),  # a strided view
])
def test_all_finite(x, finite):
    assert all_finite(x) is finite


# -- recorded inputs ---------------------------------------------------------------------
class ListFeedback(HybridSystem):
    """x' = u, u = -x held; feedback returns a list, then (once) an input of size 3."""

    def __init__(self, bad_after=None):
        self.bad_after = bad_after

    def feedback(self, t, x):
        if self.bad_after is not None and t > self.bad_after:
            return np.zeros(3)
        return [-x[0], 0.0]

    def flow_map_with_input(self, t, x, u):
        return np.array([u[0]])


def test_inputs_given_as_lists_are_recorded():
    sol = simulate(ListFeedback(), [1.0], (0.0, 0.5), integrator="fixed", dt=0.1)
    assert sol.u.shape == (6, 2)
    np.testing.assert_allclose(sol.u[:-1, 0], -sol.x[:-1, 0], rtol=1e-15)


def test_an_input_changing_size_is_an_error():
    with pytest.raises(ValueError, match=r"feedback returned an input of size 3 at sample "
                                         r"\d+; expected size 2 as before"):
        simulate(ListFeedback(bad_after=0.25), [1.0], (0.0, 0.5), integrator="fixed",
                 dt=0.1)


# -- adaptive dense output ------------------------------------------------------------------
@pytest.mark.parametrize("solver_class", [RK23, RK45, DOP853])
def test_fast_dense_output_equals_scipys(solver_class):
    solver = solver_class(lambda t, y: np.array([y[1], -y[0] + np.cos(3 * t)]), 0.0,
                          np.array([1.0, 0.0]), 10.0, max_step=0.3)
    for _ in range(3):
        solver.step()
    reference = solver.dense_output()
    x_of = _fast_dense(reference)
    t_a, t_b = solver.t_old, solver.t
    mid = 0.3 * t_a + 0.7 * t_b
    for t in (mid, np.float64(mid), t_a, t_b):  # one time: shape (n,)
        np.testing.assert_allclose(x_of(t), reference(t), rtol=1e-14, atol=1e-15)
    for times in (np.array([mid]), np.linspace(t_a, t_b, 4)):  # k times: shape (k, n)
        np.testing.assert_allclose(x_of(times), reference(times).T, rtol=1e-14, atol=1e-15)
