"""C and D decided at the control instants (``sampled_sets``), and the fused flow under a
held input (``flow_held``).

Oracles: the same system with its sets checked at every plant step (the continuous
detector), the generic RK4 step, closed forms of a timer and of a held-input integrator.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.hybrid.fixed_step import rk4_step


class Timer(HybridSystem):
    """x' = 1 (a held u = 1), reset to 0 when x >= 0.0123."""

    def __init__(self, sampled_sets):
        self.sampled_sets = sampled_sets

    def feedback(self, t, x):
        return np.ones(1)

    def flow_map_with_input(self, t, x, u):
        return u

    def jump_guards(self, t, x):
        return np.array([x[0] - 0.0123])

    def jump_map(self, t, x):
        return np.zeros(1)


@pytest.mark.parametrize("sampled_sets", [False, True])
def test_a_supervisor_at_the_tick_rate_jumps_at_the_first_instant_in_d(sampled_sets):
    sol = simulate(Timer(sampled_sets), [0.0], (0.0, 0.1), integrator="fixed", dt=0.001,
                   control_period=0.01)
    if sampled_sets:  # x crosses 0.0123 at t = 0.0123; the controller sees it at 0.02
        np.testing.assert_allclose(sol.jump_times, [0.02, 0.04, 0.06, 0.08, 0.1][:len(
            sol.jump_times)], atol=1e-12)
        assert len(sol.jump_times) == 4  # t_end = 0.1 ends the run before the 5th
    else:  # located inside the step by root finding
        np.testing.assert_allclose(sol.jump_times[:3], [0.0123, 0.0246, 0.0369], atol=1e-9)


class HeldLinear(HybridSystem):
    """x' = A x + b u with u = -k x sampled: no sets; the two flow paths must agree."""

    A = np.array([[0.0, 1.0], [-2.0, -0.3]])

    def __init__(self, sampled_sets, fused):
        self.sampled_sets = sampled_sets
        if fused:
            self.flow_held = self._flow_held

    def feedback(self, t, x):
        return np.array([-1.5 * x[0] - 0.4 * x[1]])

    def flow_map_with_input(self, t, x, u):
        return self.A @ x + np.array([0.0, u[0]])

    def _flow_held(self, t, x, u, h, steps):
        for m in range(steps):  # a different code path: the generic step, one at a time
            x, _ = rk4_step(self.flow_map_with_input, t + m * h, x, h, (u,))
        return x


@pytest.mark.parametrize("output_dt", [0.01, 0.0037, None])
@pytest.mark.parametrize("delay", [0.0, 0.0042])
@pytest.mark.parametrize("fused", [False, True])
def test_blocks_between_stops_give_the_step_by_step_trajectory(output_dt, delay, fused):
    options = dict(integrator="fixed", dt=0.001, control_period=0.01, output_dt=output_dt,
                   control_delay=delay)
    span = (0.0, 0.30005)  # t_end off the plant's grid
    reference = simulate(HeldLinear(False, False), [1.0, 0.0], span, **options)
    blocks = simulate(HeldLinear(True, fused), [1.0, 0.0], span, **options)
    assert blocks.t.shape == reference.t.shape
    np.testing.assert_allclose(blocks.t, reference.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(blocks.x, reference.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(blocks.u, reference.u, rtol=0, atol=1e-12)
    assert blocks.n_steps == reference.n_steps


class BlowUp(HybridSystem):
    """x' = x^2 (u held, unused) from x = 1: x = 1 / (1 - t), infinite at t = 1."""

    sampled_sets = True

    def feedback(self, t, x):
        return np.zeros(1)

    def flow_map_with_input(self, t, x, u):
        return x * x


def test_a_block_that_overflows_ends_at_the_last_finite_step():
    with np.errstate(over="ignore", invalid="ignore"):
        sol = simulate(BlowUp(), [1.0], (0.0, 2.0), integrator="fixed", dt=0.001,
                       control_period=0.05, output_dt=0.05)
    assert sol.termination_cause.value == "not_finite"
    assert np.isfinite(sol.x).all()
    assert 0.99 < sol.t[-1] < 1.01  # the step where RK4 overflows, not the block start
    assert "not finite" in sol.message


def _closed_loop(servo):
    from pathinvariant.pipeline import run

    settings = {"actuators.interface": "steer_angle"} if servo else None
    return run("paper-circle-center", duration=0.05, settings=settings).setup.system


@pytest.mark.parametrize("servo", [False, True])
def test_closed_loop_flow_held_equals_the_generic_rk4(servo):
    system = _closed_loop(servo)
    rng = np.random.default_rng(3)
    limit = system.car.max_steer
    for _ in range(25):
        z = system.initial_state([*rng.uniform(-2, 2, 2), rng.uniform(-3, 3),
                                  rng.uniform(-limit, limit), 0.0, 0.0])
        z[4:6] = rng.uniform(-0.5, 0.5, 2)
        u = np.array([rng.uniform(-2, 2), rng.uniform(-30, 30), *rng.uniform(-1, 1, 3)])
        if servo:  # an angle command, inside the limit as the servo's command() keeps it
            u[1] = rng.uniform(-limit, limit)
        else:  # a rate, often past the soft end stop; or none
            u[1] = rng.choice([u[1], 0.0])
        expected = z
        for m in range(10):
            expected, _ = rk4_step(system.flow_map_with_input, 0.001 * m, expected, 0.001,
                                   (u,))
        got = system.flow_held(0.0, z, u, 0.001, 10)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
        assert abs(got[3]) <= limit  # the soft end stop holds inside the fused step too


def test_a_sampled_run_imports_no_scipy():
    """scipy is for the adaptive integrator and for locating events inside a step."""
    code = """
import sys, numpy as np
from pathinvariant.hybrid import HybridSystem, simulate
class Timer(HybridSystem):
    sampled_sets = True
    def feedback(self, t, x): return np.ones(1)
    def flow_map_with_input(self, t, x, u): return u
    def jump_guards(self, t, x): return np.array([x[0] - 0.0123])
    def jump_map(self, t, x): return np.zeros(1)
sol = simulate(Timer(), [0.0], (0, 1), integrator="fixed", dt=1e-3, control_period=1e-2)
assert len(sol.jump_times) == 49
print(sorted(m for m in sys.modules if m.split(".")[0] == "scipy"))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("x, finite", [([1.0, 2.0], True), ([1e308, 1e308], True),
                                       ([math.inf, 1.0], False), ([-math.inf, math.inf], False),
                                       ([1.0, math.nan], False)])
def test_all_finite_without_blas(x, finite):
    from pathinvariant.hybrid.flow import all_finite

    assert all_finite(np.array(x)) is finite
