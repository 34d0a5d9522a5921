"""Sampled-data control with two clocks: controller at control_period, plant at <= dt.

Oracles: closed-form solutions of held-input linear systems between samples, and the
recurrences of whole and fractional control delays.
"""

import math

import numpy as np
import pytest
from hybrid_models import HeldTimer

from pathinvariant.hybrid import HybridSystem, simulate


class HeldIntegrator(HybridSystem):
    """x' = u, u = -x sampled: x(t_k + tau) = x_k (1 - tau), x_{k+1} = (1 - T) x_k."""

    def feedback(self, t, x):
        return -x

    def flow_map_with_input(self, t, x, u):
        return u


class HeldLag(HybridSystem):
    """x' = -x + u, u = -2 x_k held: x(t_k + tau) = u + (x_k - u) exp(-tau)."""

    def feedback(self, t, x):
        return -2.0 * x

    def flow_map_with_input(self, t, x, u):
        return -x + u


def _sample_index(t, period):
    return np.floor(t / period + 1e-9).astype(int)


def test_plant_is_integrated_between_samples_at_its_own_step():
    period, dt = 0.1, 0.01
    sol = simulate(HeldIntegrator(), [2.0], (0.0, 1.0), integrator="fixed", dt=dt,
                   control_period=period)
    np.testing.assert_allclose(sol.t, dt * np.arange(101), atol=1e-12)  # the plant's grid
    k = _sample_index(sol.t, period)
    x_k = 2.0 * (1 - period) ** k
    tau = sol.t - k * period
    np.testing.assert_allclose(sol.x[:, 0], x_k * (1 - tau), rtol=1e-12)
    # u is held over each control period and sampled at its start only
    np.testing.assert_allclose(sol.u[:-1, 0], -x_k[:-1], rtol=1e-12)
    assert sol.n_steps == 100


def test_held_lag_between_samples_matches_the_closed_form():
    period, dt = 0.05, 0.001
    sol = simulate(HeldLag(), [1.0], (0.0, 2.0), integrator="fixed", dt=dt,
                   control_period=period)
    x_k, exact = 1.0, []
    k_of = _sample_index(sol.t, period)
    samples = [1.0]
    for _ in range(k_of.max() + 1):
        u = -2.0 * samples[-1]
        samples.append(u + (samples[-1] - u) * math.exp(-period))
    for t, k in zip(sol.t, k_of, strict=True):
        x_k = samples[k]
        exact.append(-2 * x_k + (x_k + 2 * x_k) * math.exp(-(t - k * period)))
    np.testing.assert_allclose(sol.x[:, 0], exact, rtol=0, atol=1e-13)


def test_any_control_period_works_with_any_output_spacing():
    """1/30 s is no multiple of 0.01 s: the output grid is interpolated on the plant's."""
    period = 1.0 / 30.0
    sol = simulate(HeldIntegrator(), [2.0], (0.0, 1.0), integrator="fixed", dt=0.001,
                   control_period=period, output_dt=0.01)
    np.testing.assert_allclose(sol.t, 0.01 * np.arange(101), atol=1e-12)
    k = _sample_index(sol.t, period)
    expected = 2.0 * (1 - period) ** k * (1 - (sol.t - k * period))
    np.testing.assert_allclose(sol.x[:, 0], expected, rtol=1e-12)  # linear: interpolant exact


def test_one_sample_of_delay_gives_the_delayed_recurrence():
    period = 0.1
    sol = simulate(HeldIntegrator(), [1.0], (0.0, 1.0), integrator="fixed", dt=0.01,
                   control_period=period, control_delay=period)
    x = [1.0, 1.0 - period]  # the first command acts from t0
    for _ in range(9):
        x.append(x[-1] - period * x[-2])  # x_{k+1} = x_k + T u_{k-1}
    at_samples = sol.x[np.isclose(sol.t / period, np.round(sol.t / period), atol=1e-9), 0]
    np.testing.assert_allclose(at_samples, x, rtol=1e-12)


def test_fractional_delay_splits_the_period():
    period = 0.1
    sol = simulate(HeldIntegrator(), [1.0], (0.0, 1.0), integrator="fixed", dt=0.01,
                   control_period=period, control_delay=0.3 * period)
    x = [1.0, 1.0 - period]
    for _ in range(9):  # x_{k+1} = x_k - 0.3 T x_{k-1} - 0.7 T x_k
        x.append(x[-1] - 0.3 * period * x[-2] - 0.7 * period * x[-1])
    at_samples = sol.x[np.isclose(sol.t / period, np.round(sol.t / period), atol=1e-9), 0]
    np.testing.assert_allclose(at_samples, x, rtol=1e-12)
    # the activation instants t_k + 0.3 T are grid points of the plant (a kink is stored)
    kinks = 0.1 * np.arange(1, 10) + 0.03
    assert all(np.isclose(sol.t, tk, atol=1e-12).any() for tk in kinks)


class PredictingIntegrator(HeldIntegrator):
    """Compensates its latency: u = -x(t + d), x(t + d) predicted from the pending inputs."""

    def __init__(self):
        self.seen = []

    def delayed_feedback(self, t, x, pending):
        self.seen.append((t, pending))
        predicted = x + sum((stop - start) * u for start, stop, u in pending)
        return -predicted


@pytest.mark.parametrize("delay_samples", [1.0, 1.5, 2.0])
def test_prediction_over_the_latency_restores_the_delay_free_loop(delay_samples):
    period = 0.1
    delay = delay_samples * period
    system = PredictingIntegrator()
    sol = simulate(system, [1.0], (0.0, 2.0), integrator="fixed", dt=0.01,
                   control_period=period, control_delay=delay)
    # the pending segments tile [t, t + d) exactly
    for t, pending in system.seen[1:]:
        assert pending[0][0] == pytest.approx(t, abs=1e-12)
        assert pending[-1][1] == pytest.approx(t + delay, abs=1e-12)
        for (_, stop, _), (start, _, _) in zip(pending[:-1], pending[1:], strict=True):
            assert stop == pytest.approx(start, abs=1e-12)
    # at the activation instants a_k = t_k + d the loop is x(a_{k+1}) = (1 - T) x(a_k)
    activations = delay + period * np.arange(3, 15)
    x_a = np.array([np.interp(a, sol.t, sol.x[:, 0]) for a in activations])
    np.testing.assert_allclose(x_a[1:] / x_a[:-1], 1 - period, rtol=1e-10)


def test_the_feedback_is_evaluated_once_per_control_period():
    calls = []

    class Counting(HeldIntegrator):
        def feedback(self, t, x):
            calls.append(t)
            return -x

    simulate(Counting(), [1.0], (0.0, 1.0), integrator="fixed", dt=0.001,
             control_period=0.05)
    np.testing.assert_allclose(calls, 0.05 * np.arange(20), atol=1e-12)


def test_after_a_jump_the_command_is_recomputed_and_the_control_grid_kept():
    sol = simulate(HeldTimer(), [0.0], (0.0, 2.0), integrator="fixed", dt=0.01,
                   control_period=0.1, max_jumps=3)
    post = sol.jump_indices + 1
    np.testing.assert_allclose(sol.u[post, 0], 1.0)
    changes = np.flatnonzero(np.diff(sol.u[:, 0]) != 0) + 1
    on_grid = np.isclose(sol.t[changes] / 0.1, np.round(sol.t[changes] / 0.1), atol=1e-9)
    at_jump = np.isin(changes, post)
    assert np.all(on_grid | at_jump)
    assert sol.jump_count == 2  # tau reaches 1 after about 0.7 s each time
