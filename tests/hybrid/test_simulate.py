"""simulate(): HyEQ semantics checked against closed-form hybrid arcs."""

import numpy as np
import pytest
from hybrid_models import (
    BouncingBall,
    BouncingBallIndicatorsOnly,
    HeldTimer,
    Overlap,
    Timer,
    ball_jump_times,
)
from scipy.integrate import RK45

from pathinvariant.hybrid import HybridSystem, Priority, TerminationCause, simulate


def _check_jump_bookkeeping(sol):
    """Pre- and post-jump samples at the same t, j up by one; flow lengths add up."""
    idx = sol.jump_indices
    assert len(idx) == sol.jump_count
    np.testing.assert_array_equal(sol.t[idx], sol.t[idx + 1])
    np.testing.assert_array_equal(sol.t[idx], sol.jump_times)
    np.testing.assert_array_equal(sol.j[idx + 1], sol.j[idx] + 1)
    assert np.all(np.diff(sol.t) >= 0)
    assert np.all(np.diff(sol.j) >= 0)
    assert len(sol.flow_lengths) == sol.jump_count + 1
    assert sol.flow_lengths.sum() == pytest.approx(sol.t[-1] - sol.t[0], abs=1e-12)


# -- bouncing ball ----------------------------------------------------------------------
@pytest.mark.parametrize("restitution", [0.5, 0.8])
def test_ball_with_guards_jump_times_and_velocities(restitution):
    sol = simulate(BouncingBall(restitution), [1.0, 0.0], (0.0, 20.0), max_jumps=10)
    times, velocities = ball_jump_times(1.0, 0.0, restitution, 10)
    assert sol.jump_count == 10
    np.testing.assert_allclose(sol.jump_times, times, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sol.x[sol.jump_indices + 1, 1], velocities, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sol.x[sol.jump_indices, 0], 0.0, atol=1e-9)  # impact at h = 0
    _check_jump_bookkeeping(sol)


@pytest.mark.parametrize("restitution", [0.5, 0.8])
def test_ball_from_indicators_only(restitution):
    sol = simulate(BouncingBallIndicatorsOnly(restitution), [2.0, 1.0], (0.0, 20.0),
                   max_jumps=10)
    times, velocities = ball_jump_times(2.0, 1.0, restitution, 10)
    np.testing.assert_allclose(sol.jump_times, times, rtol=0, atol=1e-6)
    np.testing.assert_allclose(sol.x[sol.jump_indices + 1, 1], velocities, rtol=0, atol=1e-6)
    # every pre-jump state is in D, as the indicator says
    assert all(BouncingBall().in_jump_set(0.0, x) for x in sol.x[sol.jump_indices])
    _check_jump_bookkeeping(sol)


def test_ball_samples_follow_the_parabola_between_jumps():
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 3.0), max_jumps=50)
    times, velocities = ball_jump_times(1.0, 0.0, 0.8, 50)
    starts = np.concatenate(([0.0], times))
    v_starts = np.concatenate(([0.0], velocities))
    h_starts = np.concatenate(([1.0], np.zeros(len(times))))
    k = sol.j
    tau = sol.t - starts[k]
    h = h_starts[k] + v_starts[k] * tau - 0.5 * 9.81 * tau**2
    np.testing.assert_allclose(sol.x[:, 0], h, atol=1e-8)
    assert sol.termination_cause is TerminationCause.T_END and sol.success


def test_max_jumps_stops_with_the_state_in_d():
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=3)
    times, _ = ball_jump_times(1.0, 0.0, 0.8, 4)
    assert sol.termination_cause is TerminationCause.MAX_JUMPS
    assert sol.success
    assert "max_jumps = 3" in sol.message
    assert sol.jump_count == 3
    assert sol.t_final == pytest.approx(times[3], abs=1e-9)  # the 4th jump was due
    assert BouncingBall().in_jump_set(sol.t_final, sol.x_final)


def test_max_jumps_zero_never_jumps():
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=0)
    assert sol.jump_count == 0
    assert sol.termination_cause is TerminationCause.MAX_JUMPS
    assert sol.t_final == pytest.approx(np.sqrt(2 / 9.81), abs=1e-9)


@pytest.mark.parametrize("ball", [BouncingBall, BouncingBallIndicatorsOnly])
def test_zeno_ball_is_cut_off_cleanly(ball):
    # e = 0.5: impacts accumulate at the Zeno time t_Z = t1 + 2 v1 / (g (1 - e)).
    g, e = 9.81, 0.5
    t1, v1 = np.sqrt(2 / g), e * np.sqrt(2 * g)
    t_zeno = t1 + 2 * v1 / (g * (1 - e))
    sol = simulate(ball(e), [1.0, 0.0], (0.0, 10.0), max_jumps=300)
    assert sol.termination_cause is TerminationCause.MAX_JUMPS
    assert sol.jump_count == 300
    assert np.isfinite(sol.x).all()
    assert sol.t_final == pytest.approx(t_zeno, abs=1e-6)
    assert sol.t_final <= t_zeno + 1e-6
    assert sol.n_steps < 10 * 300  # a few steps per bounce, no step-size collapse
    _check_jump_bookkeeping(sol)


# -- timer ---------------------------------------------------------------------------
@pytest.mark.parametrize("guards, tol", [(True, 1e-9), (False, 1e-6)])
def test_timer_jumps_periodically(guards, tol):
    period = 0.7
    sol = simulate(Timer(period, guards), [0.0], (0.0, 5.0))
    expected = period * np.arange(1, 8)  # 7 * 0.7 = 4.9 < 5
    np.testing.assert_allclose(sol.jump_times, expected, rtol=0, atol=tol)
    np.testing.assert_allclose(sol.x[sol.jump_indices + 1, 0], 0.0, atol=0)
    np.testing.assert_allclose(sol.flow_lengths[:-1], period, atol=2 * tol)
    assert sol.flow_lengths[-1] == pytest.approx(5.0 - 4.9, abs=tol)
    assert sol.termination_cause is TerminationCause.T_END
    _check_jump_bookkeeping(sol)


def test_a_jump_due_exactly_at_t_end_is_not_taken():
    class Alarm(HybridSystem):
        def flow_map(self, t, x):
            return np.zeros(1)

        def jump_map(self, t, x):
            return x + 1.0

        def in_jump_set(self, t, x):
            return t >= 1.0

    sol = simulate(Alarm(), [0.0], (0.0, 1.0))
    assert sol.jump_count == 0
    assert sol.t_final == 1.0
    assert sol.termination_cause is TerminationCause.T_END
    longer = simulate(Alarm(), [0.0], (0.0, 1.5), max_jumps=1)
    assert longer.jump_times == pytest.approx([1.0], abs=1e-8)


# -- priority in C n D ---------------------------------------------------------------
@pytest.mark.parametrize("guards", [True, False])
def test_priority_jump_jumps_as_soon_as_in_d(guards):
    sol = simulate(Overlap(guards), [0.0], (0.0, 2.2), priority=Priority.JUMP)
    np.testing.assert_allclose(sol.jump_times, [0.5, 1.0, 1.5, 2.0], atol=1e-6)
    inside = simulate(Overlap(guards), [0.7], (0.0, 1.2), priority="jump")
    np.testing.assert_allclose(inside.jump_times, [0.0, 0.5, 1.0], atol=1e-6)
    assert inside.jump_times[0] == 0.0  # x0 in C n D: jump at once


@pytest.mark.parametrize("guards", [True, False])
def test_priority_flow_flows_until_it_must_jump(guards):
    sol = simulate(Overlap(guards), [0.0], (0.0, 3.5), priority=Priority.FLOW)
    np.testing.assert_allclose(sol.jump_times, [1.0, 2.0, 3.0], atol=1e-6)
    np.testing.assert_allclose(sol.x[sol.jump_indices, 0], 1.0, atol=1e-6)
    inside = simulate(Overlap(guards), [0.7], (0.0, 2.0), priority="flow")
    np.testing.assert_allclose(inside.jump_times, [0.3, 1.3], atol=1e-6)
    _check_jump_bookkeeping(sol)


@pytest.mark.parametrize("guards", [True, False])
def test_priority_flow_jumps_at_once_where_flowing_is_impossible(guards):
    # x0 = 1 is on the boundary of C and x' = 1 points out of C: flowing is impossible.
    sol = simulate(Overlap(guards), [1.0], (0.0, 1.5), priority=Priority.FLOW)
    np.testing.assert_allclose(sol.jump_times, [0.0, 1.0], atol=1e-6)
    assert sol.x[sol.jump_indices[0] + 1, 0] == 0.0
    assert sol.termination_cause is TerminationCause.T_END
    _check_jump_bookkeeping(sol)


def test_priority_flow_with_jump_map_back_into_c_n_d_is_bounded_by_max_jumps():
    class Stuck(Overlap):
        def jump_map(self, t, x):
            return np.ones(1)  # back to the boundary point: a zero-length-flow loop

    sol = simulate(Stuck(), [1.0], (0.0, 1.0), priority=Priority.FLOW, max_jumps=5)
    assert sol.termination_cause is TerminationCause.MAX_JUMPS
    assert sol.jump_count == 5
    assert sol.t_final < 1e-6


# -- termination causes --------------------------------------------------------------
def test_initial_state_outside_c_and_d():
    sol = simulate(Timer(0.7), [-1.0], (0.0, 1.0))
    assert sol.termination_cause is TerminationCause.INITIAL_STATE_OUTSIDE
    assert not sol.success
    assert "neither in the flow set C nor in the jump set D" in sol.message
    assert len(sol.t) == 1 and sol.x[0, 0] == -1.0


class Runaway(HybridSystem):
    """x' = 1 on C = {x <= 1}, D empty: the state leaves C u D at t = 1 - x0."""

    def __init__(self, guards):
        if not guards:
            self.flow_guards = None

    def flow_map(self, t, x):
        return np.ones(1)

    def in_flow_set(self, t, x):
        return x[0] <= 1.0

    def flow_guards(self, t, x):
        return x - 1.0


@pytest.mark.parametrize("guards, tol", [(True, 1e-9), (False, 1e-6)])
def test_leaving_c_outside_d(guards, tol):
    sol = simulate(Runaway(guards), [0.25], (0.0, 5.0))
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert not sol.success
    assert sol.t_final == pytest.approx(0.75, abs=tol)
    assert "left the flow set C" in sol.message


class NanFlow(HybridSystem):
    """x' = 1 until x > 1, where the flow map returns NaN."""

    def flow_map(self, t, x):
        return np.ones(1) if x[0] <= 1.0 else np.full(1, np.nan)


@pytest.mark.parametrize("integrator, dt", [("adaptive", None), ("fixed", 0.01)])
def test_nan_in_the_flow_map_is_reported(integrator, dt):
    sol = simulate(NanFlow(), [0.0], (0.0, 3.0), integrator=integrator, dt=dt)
    assert sol.termination_cause is TerminationCause.NOT_FINITE
    assert not sol.success
    assert "not finite" in sol.message
    assert sol.t_final == pytest.approx(1.0, abs=0.02)
    assert np.isfinite(sol.x).all()  # the last good state is kept


def test_nan_from_the_jump_map_is_reported():
    class BadTimer(Timer):
        def jump_map(self, t, x):
            return np.full(1, np.inf)

    sol = simulate(BadTimer(0.5), [0.0], (0.0, 3.0))
    assert sol.termination_cause is TerminationCause.NOT_FINITE
    assert "jump map" in sol.message
    assert sol.jump_times == pytest.approx([0.5])


class FailingSolver(RK45):
    def _step_impl(self):
        return False, "forced failure"


def test_solver_failure_is_reported():
    sol = simulate(Timer(0.5), [0.0], (0.0, 3.0), method=FailingSolver)
    assert sol.termination_cause is TerminationCause.SOLVER_FAILURE
    assert not sol.success
    assert "forced failure" in sol.message
    assert len(sol.t) == 1


def test_wrong_shapes_from_the_maps_are_errors():
    class WideFlow(Timer):
        def flow_map(self, t, x):
            return np.ones(2)

    class WideJump(Timer):
        def jump_map(self, t, x):
            return np.zeros(3)

    with pytest.raises(ValueError, match=r"flow_map returned an array of shape \(2,\).*\(1,\)"):
        simulate(WideFlow(), [0.0], (0.0, 1.0))
    with pytest.raises(ValueError, match=r"jump_map returned an array of shape \(3,\)"):
        simulate(WideJump(), [0.0], (0.0, 1.0))


def test_missing_jump_map_is_an_error():
    class NoJumpMap(HybridSystem):
        def flow_map(self, t, x):
            return np.ones(1)

        def in_jump_set(self, t, x):
            return True

    with pytest.raises(NotImplementedError, match="defines no jump_map"):
        simulate(NoJumpMap(), [0.0], (0.0, 1.0))


# -- non-Lipschitz right-hand side ---------------------------------------------------
class FiniteTime(HybridSystem):
    """x' = -sign(x) |x|^(1/2): x = (1 - t/2)^2 for t <= 2 from x0 = 1, then 0."""

    def flow_map(self, t, x):
        return -np.sign(x) * np.sqrt(np.abs(x))


def test_finite_time_system_adaptive_reaches_zero_and_stays():
    sol = simulate(FiniteTime(), [1.0], (0.0, 6.0), atol=1e-6)
    assert sol.termination_cause is TerminationCause.T_END
    assert np.isfinite(sol.x).all()
    assert sol.n_steps < 1000  # no step-size collapse at the non-Lipschitz point
    before = sol.t <= 1.9
    np.testing.assert_allclose(sol.x[before, 0], (1 - sol.t[before] / 2) ** 2, atol=1e-6)
    assert np.abs(sol.x[sol.t >= 2.1, 0]).max() < 1e-5  # reached 0 and stays


@pytest.mark.parametrize("atol", [1e-10, 1e-8])
def test_finite_time_step_size_settles_near_zero(atol):
    # Near x = 0 the explicit solver chatters with amplitude ~ atol and a steady step
    # ~ sqrt(atol): bounded below, no collapse, no NaN.
    sol = simulate(FiniteTime(), [1.0], (0.0, 2.5), atol=atol)
    assert sol.termination_cause is TerminationCause.T_END
    assert np.isfinite(sol.x).all()
    assert np.diff(sol.t).min() > 0.1 * np.sqrt(atol)
    assert np.abs(sol.x[sol.t >= 2.1, 0]).max() < 10 * atol


def test_finite_time_system_fixed_step():
    dt = 0.01
    sol = simulate(FiniteTime(), [1.0], (0.0, 6.0), integrator="fixed", dt=dt)
    assert np.isfinite(sol.x).all()
    assert sol.n_steps == 600
    assert np.abs(sol.x[sol.t >= 2.1, 0]).max() < dt**2  # chatter bounded by O(dt^2)


# -- fixed step and sampled data -----------------------------------------------------
class Exponential(HybridSystem):
    """x' = cos(t) x: x = x0 exp(sin t)."""

    def flow_map(self, t, x):
        return np.cos(t) * x


def test_rk4_is_fourth_order():
    errors = []
    for dt in (0.1, 0.05, 0.025):
        sol = simulate(Exponential(), [1.0], (0.0, 2.0), integrator="fixed", dt=dt)
        assert sol.n_steps == round(2.0 / dt)
        errors.append(abs(sol.x_final[0] - np.exp(np.sin(2.0))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 16.0, rtol=0.1)


def test_fixed_step_grid_and_partial_last_step():
    sol = simulate(Exponential(), [1.0], (0.0, 1.05), integrator="fixed", dt=0.1)
    np.testing.assert_allclose(sol.t, np.append(0.1 * np.arange(11), 1.05), atol=1e-12)
    assert sol.x_final[0] == pytest.approx(np.exp(np.sin(1.05)), rel=1e-5)


class HeldIntegrator(HybridSystem):
    """x' = u with u = -x sampled and held: x_{k+1} = (1 - dt) x_k exactly."""

    def feedback(self, t, x):
        return -x

    def flow_map_with_input(self, t, x, u):
        return u


def test_sampled_data_input_is_held_over_the_step():
    dt = 0.1
    sol = simulate(HeldIntegrator(), [2.0], (0.0, 1.0), integrator="fixed", dt=dt)
    k = np.arange(11)
    np.testing.assert_allclose(sol.t, dt * k, atol=1e-12)
    np.testing.assert_allclose(sol.x[:, 0], 2.0 * (1 - dt) ** k, rtol=1e-12)
    # u[i] is the value held on the step that starts at sample i (the last: the one before)
    np.testing.assert_allclose(sol.u[:-1, 0], -sol.x[:-1, 0], rtol=1e-12)
    assert sol.u[-1, 0] == pytest.approx(-sol.x[-2, 0], rel=1e-12)


def test_adaptive_feedback_is_continuous_and_recorded():
    sol = simulate(HeldIntegrator(), [2.0], (0.0, 1.0))
    np.testing.assert_allclose(sol.x[:, 0], 2.0 * np.exp(-sol.t), rtol=1e-7)
    np.testing.assert_allclose(sol.u, -sol.x, rtol=0, atol=0)


def test_no_feedback_means_no_inputs():
    assert simulate(Timer(0.5), [0.0], (0.0, 1.0)).u is None


def test_fixed_step_ball_with_guards_is_exact_for_parabolas():
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=6,
                   integrator="fixed", dt=0.01)
    times, velocities = ball_jump_times(1.0, 0.0, 0.8, 6)
    np.testing.assert_allclose(sol.jump_times, times, atol=1e-9)
    np.testing.assert_allclose(sol.x[sol.jump_indices + 1, 1], velocities, atol=1e-9)
    _check_jump_bookkeeping(sol)
    # the sampling grid is kept after a jump inside a step
    flow_samples = np.setdiff1d(sol.t[:-1], sol.jump_times)  # the last one: 7th jump due
    np.testing.assert_allclose(flow_samples / 0.01, np.round(flow_samples / 0.01), atol=1e-9)


def test_fixed_step_without_guards_jumps_at_grid_points():
    dt = 0.01
    sol = simulate(BouncingBallIndicatorsOnly(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=4,
                   integrator="fixed", dt=dt)
    times, _ = ball_jump_times(1.0, 0.0, 0.8, 1)
    assert sol.jump_times[0] == pytest.approx(np.ceil(times[0] / dt) * dt, abs=1e-12)
    np.testing.assert_allclose(sol.jump_times / dt, np.round(sol.jump_times / dt), atol=1e-9)
    _check_jump_bookkeeping(sol)


def test_sampled_data_input_recomputed_after_a_jump():
    sol = simulate(HeldTimer(), [0.0], (0.0, 2.0), integrator="fixed", dt=0.1, max_jumps=2)
    post = sol.jump_indices + 1
    np.testing.assert_allclose(sol.u[post, 0], 1.0)  # feedback at the post-jump state
    np.testing.assert_allclose(sol.u[sol.jump_indices, 0], sol.u[sol.jump_indices - 1, 0])


# -- output and progress -------------------------------------------------------------
@pytest.mark.parametrize("integrator, dt", [("adaptive", None), ("fixed", 0.001)])
def test_output_dt_samples_on_a_grid_plus_jumps(integrator, dt):
    sol = simulate(Timer(0.7), [0.0], (0.0, 2.0), output_dt=0.05, integrator=integrator, dt=dt)
    grid = 0.05 * np.arange(41)
    at_jumps = np.zeros(len(sol.t), bool)
    at_jumps[sol.jump_indices] = at_jumps[sol.jump_indices + 1] = True
    # every other sample is a grid point, and every grid point is sampled
    np.testing.assert_allclose(sol.t[~at_jumps] / 0.05, np.round(sol.t[~at_jumps] / 0.05),
                               atol=1e-8)
    assert np.abs(grid[:, None] - sol.t[None, :]).min(axis=1).max() < 1e-9
    assert at_jumps.sum() == 2 * 2  # jumps at 0.7 and 1.4
    np.testing.assert_allclose(sol.x[:, 0], sol.t - 0.7 * sol.j, atol=1e-9)


def test_progress_is_called_with_increasing_times_up_to_t_end():
    seen = []
    simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 3.0), progress=seen.append, max_jumps=50)
    assert len(seen) > 2
    assert np.all(np.diff(seen) >= 0)
    assert seen[-1] == 3.0


def test_solution_summary():
    sol = simulate(Timer(0.7), [0.0], (0.0, 1.0))
    assert "1 jumps" in repr(sol) and "T_END" in repr(sol)
    assert sol.nfev > 0 and sol.n_steps > 0


@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau", "LSODA"])
def test_other_scipy_methods(method):
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=4, method=method)
    times, _ = ball_jump_times(1.0, 0.0, 0.8, 4)
    np.testing.assert_allclose(sol.jump_times, times, atol=1e-7)


def test_ball_under_flow_priority_is_the_same_arc():
    # C n D = {h = 0, v <= 0}: flowing from there leaves C, so both priorities agree;
    # here the exit from C (indicator, bisection) triggers the jump.
    sol = simulate(BouncingBall(0.8), [1.0, 0.0], (0.0, 20.0), max_jumps=10,
                   priority=Priority.FLOW)
    times, velocities = ball_jump_times(1.0, 0.0, 0.8, 10)
    np.testing.assert_allclose(sol.jump_times, times, atol=1e-7)
    np.testing.assert_allclose(sol.x[sol.jump_indices + 1, 1], velocities, atol=1e-7)


def test_fixed_step_zeno_ball_with_guards_accumulates():
    g, e = 9.81, 0.5
    t_zeno = np.sqrt(2 / g) + 2 * e * np.sqrt(2 * g) / (g * (1 - e))
    sol = simulate(BouncingBall(e), [1.0, 0.0], (0.0, 10.0), max_jumps=200,
                   integrator="fixed", dt=0.01)
    assert sol.termination_cause is TerminationCause.MAX_JUMPS
    assert sol.t_final == pytest.approx(t_zeno, abs=1e-6)
