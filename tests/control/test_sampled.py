"""The sampled-data kappa_0 (control/sampled.py) against its oracles and claims.

Oracles: the exact ZOH discretization of the triple integrator (scipy expm), a brute
force check of the speed barrier over a period, the closed-form recurrence of the
linear receding-horizon law, and invariance measured at the plant's resolution (1 ms)
against the emulated continuous law in the same run.
"""

import math
from typing import NamedTuple

import numpy as np
import pytest
from scipy.linalg import expm

from pathinvariant.analysis.metrics import at_and_between_samples
from pathinvariant.car import Car, State
from pathinvariant.control import LocalController
from pathinvariant.control.sampled import (
    SampledControlStatus,
    SampledLocalController,
    hold_offset_rows,
    horizon_matrix,
    speed_floor_bound,
)
from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.paths import Circle, Ellipse, Sinusoid

CAR = Car(0.3, 0.6)
CURVED = [(Sinusoid(1.0, 1.0, x_range=(0.0, 40.0)), 1.0), (Ellipse(3.0, 1.5, rotation=0.3), 0.0)]


def on_path(path, lam):
    p, d1 = path.point(lam), path.point(lam, 1)
    return np.array([p[0], p[1], math.atan2(d1[1], d1[0]),
                     math.atan(float(path.curvature(lam)) * CAR.wheelbase), 0.0, 0.0])


class LocalClosedLoop(HybridSystem):
    """Test harness: the car under kappa_0 alone, flow only (no supervisor), with the
    steering rate or, with a servo, the angle command as u2."""

    def __init__(self, controller, servo=None):
        self.controller, self.servo = controller, servo
        if getattr(controller, "latency", 0.0) > 0:
            self.delayed_feedback = lambda t, x, pending: np.array(controller(t, x, pending))

    def feedback(self, t, x):
        return np.array(self.controller(t, x))

    def flow_map_with_input(self, t, x, u):
        car, v_r = self.controller.car, self.controller.nominal_speed
        if self.servo is not None:
            return car.servo_rhs(x, float(u[0]), float(u[1]), v_r, self.servo)
        return car.extended_rhs(x, float(u[0]), float(u[1]), v_r)

    def flow_guards(self, t, x):
        return np.array([-1.0])  # C: everywhere


def errors(sol, path, period, since):
    """(at the control instants, strictly between them) after ``since`` [s], as run's
    Metrics take them."""
    distance = np.asarray(path.distance(sol.x[:, : State.HEADING]))
    return at_and_between_samples(sol.t, distance, period, sol.t >= since)


def invariance(path, lam0, controller, period, delay=0.0, duration=14.0, since=8.0):
    x0 = on_path(path, lam0)
    sol = simulate(LocalClosedLoop(controller), x0, (0.0, duration), max_jumps=0,
                   integrator="fixed", dt=0.001, control_period=period, control_delay=delay)
    assert sol.termination_cause.name == "T_END"
    at, between = errors(sol, path, period, since)
    return Errors(at, max(at, between)), sol


class Errors(NamedTuple):
    at_samples: float  # [m] at the control instants
    between_samples: float  # [m] at every stored sample (1 ms), the instants included


def test_horizon_matrix_is_the_exact_zoh_discretization():
    T, n = 0.05, 3
    aug = np.zeros((4, 4))
    aug[0, 1] = aug[1, 2] = aug[2, 3] = 1.0  # xi''' = v, v a held state
    step = expm(aug * T)
    a, b = step[:3, :3], step[:3, 3]
    expected = np.column_stack([np.linalg.matrix_power(a, n - 1 - j) @ b for j in range(n)])
    np.testing.assert_allclose(horizon_matrix(T, n), expected, rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize("speed, accel", [(0.5, -2.0), (0.05, -0.1), (0.3, 0.5), (0.021, -0.004),
                                          (0.02, 0.0)])
def test_speed_floor_bound_keeps_the_speed_above_the_floor_over_the_period(speed, accel):
    """From h1 = x6 + c (v - floor) >= 0 (the barrier's set S2), a jerk >= the bound keeps
    h1 >= 0 and v >= floor over the whole period (checked on 2001 points)."""
    floor, rate, T = 0.02, 5.0, 0.05
    assert accel + rate * (speed - floor) >= 0
    bound = speed_floor_bound(speed, accel, floor, rate, T)
    tau = np.linspace(0.0, T, 2001)
    for u1 in (bound, bound + 1.0):
        v = speed + accel * tau + 0.5 * u1 * tau * tau
        h1 = accel + u1 * tau + rate * (v - floor)
        assert v.min() >= floor - 1e-12
        assert h1.min() >= -1e-12
    u1 = bound - 1e-3 * (1.0 + abs(bound))  # the bound is the least such jerk
    v = speed + accel * tau + 0.5 * u1 * tau * tau
    assert (accel + u1 * tau + rate * (v - floor)).min() < 0


def test_speed_floor_bound_returns_to_the_barrier_set_in_one_period():
    speed, accel, floor, rate, T = 0.05, -0.4, 0.02, 5.0, 0.05  # h1(0) = -0.25 < 0
    u1 = speed_floor_bound(speed, accel, floor, rate, T)
    v_T = speed + accel * T + 0.5 * u1 * T * T
    assert accel + u1 * T + rate * (v_T - floor) == pytest.approx(0.0, abs=1e-12)


def test_linear_law_tends_to_the_continuous_gains():
    """On the linear chain the receding-horizon law is v = -K(T) xi with K(T) -> k."""
    k = np.array([27.0, 27.0, 9.0])
    chain = np.array([[0, 1, 0], [0, 0, 1], -k])
    gains = []
    for T in (0.05, 0.01, 0.002):
        m = horizon_matrix(T, 3)
        a3 = expm(np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0.0]]) * 3 * T)
        gains.append(-(np.linalg.solve(m, expm(chain * 3 * T) - a3))[0])
    errors = [np.abs(g - k).max() for g in gains]
    assert errors[0] > errors[1] > errors[2]
    np.testing.assert_allclose(gains[-1], k, rtol=0.02)
    assert max(np.abs(g).max() for g in gains) < 30  # no 1/T^3 deadbeat gain


def test_discrete_poles_of_the_linear_law_are_the_continuous_poles_to_order_T():
    """On the triple integrator the applied rate is v_k = K(T) xi_k; the poles z of the
    held closed loop A + B K(T) give ln(z) / T = the continuous poles (here -2, -3, -4,
    gains (24, 26, 9)) to O(T): measured 14-16 T at 20, 100 and 500 Hz."""
    k = np.array([24.0, 26.0, 9.0])
    chain = np.array([[0, 1, 0], [0, 0, 1], -k])
    errors = []
    for T in (0.05, 0.01, 0.002):
        a = expm(np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0.0]]) * T)
        b = np.array([T ** 3 / 6, T ** 2 / 2, T])
        gain = np.linalg.solve(horizon_matrix(T, 3),
                               expm(chain * 3 * T) - np.linalg.matrix_power(a, 3))[0]
        z = np.linalg.eigvals(a + np.outer(b, gain))
        assert np.abs(z).max() < 1.0
        poles = np.sort(np.log(z.astype(complex)).real / T)
        np.testing.assert_allclose(np.log(z.astype(complex)).imag, 0.0, atol=1e-12)
        errors.append(np.abs(poles - [-4.0, -3.0, -2.0]).max())
        assert errors[-1] <= 20.0 * T
    assert errors[0] > errors[1] > errors[2]


@pytest.mark.parametrize("path, lam0", CURVED)
def test_chord_jacobian_against_finite_differences(path, lam0):
    """The chord D22 M against central differences of xi after three held periods (the
    car's own RK4) in the three rates: 0.15-1.1 % off at 100 Hz, 3.6-5.2 % at 20 Hz,
    so one chord step cuts the residual about 100x at 100 Hz."""
    k0 = LocalController(CAR, path, 1.0)
    x = on_path(path, lam0)
    transverse = k0.evaluate(0.0, x).transverse
    d22 = float(transverse.decoupling_matrix[1][1])
    rate = float(k0(0.0, x)[1])
    mismatch = []
    for T in (0.01, 0.05):
        def xi_after(plan, T=T):
            state = x
            for w in plan:
                state = CAR.held_input_motion(state, 0.0, w, 1.0, T, 10)
            return np.array(k0.evaluate(0.0, np.array(state)).transverse.xi, dtype=float)

        h = 1e-5
        jacobian = np.column_stack([(xi_after(rate + h * e) - xi_after(rate - h * e)) / (2 * h)
                                    for e in np.eye(3)])
        chord = d22 * horizon_matrix(T, 3)
        mismatch.append(np.abs(np.linalg.solve(chord, jacobian) - np.eye(3)).max())
    assert mismatch[0] <= 0.02
    assert mismatch[1] <= 0.08


def test_circle_is_invariant_to_rounding():
    path = Circle(1.5)
    k0 = LocalController(CAR, path, 1.0)
    error, _ = invariance(path, 0.0, SampledLocalController(k0, 0.05), 0.05)
    assert error.between_samples < 1e-12


@pytest.mark.parametrize("path, lam0", CURVED)
def test_prediction_beats_emulation_where_the_curvature_varies(path, lam0):
    k0 = LocalController(CAR, path, 1.0)
    period = 0.05
    emulated, _ = invariance(path, lam0, k0, period)
    sampled, sol = invariance(path, lam0, SampledLocalController(k0, period), period)
    assert sampled.between_samples < emulated.between_samples / 1000
    assert emulated.between_samples > 1e-4  # the emulated law's O(T) residual


@pytest.mark.parametrize("path, lam0", CURVED)
@pytest.mark.parametrize("rate, target", [(20, 1e-6), (100, 1e-8)])
def test_issue_10_targets_between_samples(path, lam0, rate, target):
    """Issue 10: <= 1e-6 m at 20 Hz and <= 1e-8 m at 100 Hz at the plant's resolution
    (1 ms), 1 m/s. Measured: 7.8e-8 / 1.5e-10 m (sinusoid), 2.4e-8 / 3.3e-11 m (ellipse,
    this window)."""
    k0 = LocalController(CAR, path, 1.0)
    error, _ = invariance(path, lam0, SampledLocalController(k0, 1.0 / rate), 1.0 / rate)
    assert error.between_samples <= target


def hold_ripple(path, sol, since, period, speed=1.0):
    """The closed-form ripple of a held steering rate over the arc the car covered after
    ``since``: the periodic solution with xi1 = 0 at the samples swings by
    D22 b T^4 / 384 in xi1 between them (b = d w* / dt), which in distance is
    v^4 T^4 |theta''| / (384 ell cos^2 theta), theta = atan(ell kappa) the steering the
    path needs and ' = d / ds (curvature differentiated numerically on a fine grid)."""
    lam = np.asarray(path.project(sol.x[sol.t >= since][::20, : State.HEADING]))
    grid = np.linspace(lam.min() - 0.05, lam.max() + 0.05, 4001)
    speed_lam = path.speed(grid)
    theta = np.arctan(CAR.wheelbase * path.curvature(grid))
    theta_ss = np.gradient(np.gradient(theta, grid) / speed_lam, grid) / speed_lam
    ripple = (speed * period) ** 4 * np.abs(theta_ss) / (384 * CAR.wheelbase
                                                         * np.cos(theta) ** 2)
    return ripple[100:-100].max()


@pytest.mark.parametrize("path, lam0", CURVED)
def test_error_between_samples_is_the_ripple_of_the_hold(path, lam0):
    """At 20 Hz the samples are nearer the path than the hold's own ripple between them
    (measured 0.19x and 0.31x of it, sinusoid and ellipse), and the error at the plant's
    resolution is that ripple (measured 1.20x and 1.23x of the closed form)."""
    k0 = LocalController(CAR, path, 1.0)
    period = 0.05
    error, sol = invariance(path, lam0, SampledLocalController(k0, period), period)
    ripple = hold_ripple(path, sol, 8.0, period)
    assert error.at_samples < 0.5 * ripple
    assert ripple <= error.between_samples <= 1.5 * ripple


def test_hold_offset_is_carried_by_one_held_rate_per_period():
    """o(t_k) from :func:`hold_offset_rows` is a solution of the held chain
    d^3 xi1 / dt^3 = w_k - w*(t) with xi1 = 0 at every sample: one held rate per period
    takes o(t_k) exactly to o(t_k+1) (integrated exactly, Gauss-Legendre), for a cubic
    w*; and R[1] gives o three periods on."""
    T = 0.05
    coefficients = (0.2, -0.7, 1.3, -2.1)  # w* = a + b t + c t^2 + e t^3

    def needed(t):
        return sum(c * t ** i for i, c in enumerate(coefficients))

    rows = hold_offset_rows(T)

    def offset(t, which=0):
        return rows[which] @ np.array([needed(t + j * T) for j in range(4)])

    a_d = expm(np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0.0]]) * T)
    b_d = np.array([T ** 3 / 6, T ** 2 / 2, T])
    nodes, weights = np.polynomial.legendre.leggauss(6)
    s, weights = 0.5 * T * (nodes + 1.0), 0.5 * T * weights
    kernel = np.array([(T - s) ** 2 / 2, T - s, np.ones_like(s)])
    xi = offset(0.0)
    for k in range(12):
        t = k * T
        np.testing.assert_allclose(offset(t - 3 * T, 1), offset(t), rtol=1e-9, atol=1e-18)
        forced = a_d @ xi - kernel @ (weights * needed(t + s))
        held = (offset(t + T)[2] - forced[2]) / T  # the one rate that gives xi3
        xi = forced + b_d * held
        np.testing.assert_allclose(xi, offset(t + T), rtol=1e-9, atol=1e-17)
        assert abs(xi[0]) < 1e-17


def test_one_sample_of_latency_is_compensated():
    path = Ellipse(3.0, 1.5, rotation=0.3)
    k0 = LocalController(CAR, path, 1.0)
    period = 0.05
    plain, _ = invariance(path, 0.0, SampledLocalController(k0, period), period)
    late, _ = invariance(path, 0.0, SampledLocalController(k0, period, latency=period),
                         period, delay=period)
    uncompensated, _ = invariance(path, 0.0, SampledLocalController(k0, period), period,
                                  delay=period, duration=10.0, since=6.0)
    assert late.between_samples <= 2.0 * plain.between_samples
    assert uncompensated.between_samples > 10 * late.between_samples


def test_speed_stays_above_the_floor_between_samples():
    """eta2_ref = sin(t) drives the speed down to the barrier (paper Fig. 3)."""
    path = Circle(1.0)
    k0 = LocalController(CAR, path, 1.0, reference="sin(t)")
    kappa = SampledLocalController(k0, 0.05, min_speed=0.3)
    x0 = on_path(path, 0.0)
    sol = simulate(LocalClosedLoop(kappa), x0, (0.0, 8.0), max_jumps=0,
                   integrator="fixed", dt=0.001, control_period=0.05)
    speed = 1.0 + sol.x[:, State.SPEED_OFFSET]
    assert speed.min() >= 0.3 - 1e-9
    assert speed.min() < 0.32  # the floor is reached, so it was tested
    emulated = simulate(LocalClosedLoop(k0), x0, (0.0, 8.0), max_jumps=0,
                        integrator="fixed", dt=0.001, control_period=0.05)
    assert (1.0 + emulated.x[:, State.SPEED_OFFSET]).min() < 0.3  # without the floor


def test_noise_is_not_amplified_by_the_sampling_rate():
    """No high gain: the steering-rate response to a 1 mm offset hardly depends on T."""
    path = Circle(1.5)
    k0 = LocalController(CAR, path, 1.0, transverse_law=None)
    x = on_path(path, 0.0)
    x[State.PX] += 1e-3
    responses = [abs(SampledLocalController(k0, T)(0.0, x)[1]) for T in (0.05, 0.01, 0.0025)]
    continuous = abs(k0(0.0, x)[1])
    assert max(responses) < 2.0 * continuous
    assert min(responses) > 0.5 * continuous


def test_diagnostics_report_convergence():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 40.0))
    kappa = SampledLocalController(LocalController(CAR, path, 1.0), 0.01)
    result = kappa.evaluate(0.0, on_path(path, 1.0))
    assert result.status is SampledControlStatus.OK
    assert result.residual <= kappa.tolerance
    assert len(result.steering_plan) == 3
    far = on_path(path, 1.0)
    far[State.SPEED_OFFSET] = -1.0  # v = 0: the continuous law is undefined
    failed = kappa.evaluate(0.0, far)
    assert failed.status is SampledControlStatus.CONTINUOUS_FAILED and math.isnan(failed.u2)


@pytest.mark.parametrize("kwargs, match", [
    ({"period": 0.0}, r"period = 0.0: expected"),
    ({"latency": -0.1}, r"latency = -0.1: expected a time >= 0"),
    ({"min_speed": 1.0}, r"min_speed = 1.0: expected a speed in \[0, v_r = 1.0\)"),
    ({"max_iterations": 0}, r"max_iterations = 0: expected an integer >= 1"),
])
def test_bad_arguments(kwargs, match):
    k0 = LocalController(CAR, Circle(1.5), 1.0)
    arguments = {"period": 0.05, **kwargs}
    with pytest.raises(ValueError, match=match):
        SampledLocalController(k0, arguments.pop("period"), **arguments)


# -- a steering servo commanded by an angle (the steer_angle interface) ----------------
def test_servo_quantizes_clips_and_limits_the_rate():
    from pathinvariant.car import SteeringServo

    servo = SteeringServo(0.05, 2.0, math.radians(1.0))
    assert servo.command(math.radians(9.49), 0.35) == pytest.approx(math.radians(9.0))
    assert servo.command(math.radians(9.51), 0.35) == pytest.approx(math.radians(10.0))
    assert servo.command(1.0, 0.35) == 0.35
    assert servo.steer_rate(0.0, 0.01) == pytest.approx(0.2)
    assert servo.steer_rate(0.0, 0.3) == 2.0  # rate limited
    with pytest.raises(ValueError, match=r"time_constant = 0.0: expected a time > 0"):
        SteeringServo(0.0)
    with pytest.raises(ValueError, match=r"quantum = -1.0: expected a step >= 0"):
        SteeringServo(0.1, quantum=-1.0)


def test_servo_motion_is_rk4_on_the_servo_flow():
    from pathinvariant.car import SteeringServo
    from pathinvariant.hybrid import rk4_step

    servo = SteeringServo(0.05, 3.0)
    x = np.array([0.1, 0.2, 0.3, 0.1, 0.05, 0.2])
    mine = CAR.servo_motion(x.tolist(), 0.3, 0.25, 1.0, servo, 0.05, 5)
    z = x.copy()
    for _ in range(5):
        z, _ = rk4_step(lambda t, y: CAR.servo_rhs(y, 0.3, 0.25, 1.0, servo), 0.0, z, 0.01)
    np.testing.assert_allclose(mine, z, rtol=0, atol=1e-15)


def test_servo_horizon_matrix_against_an_ode_solver():
    from scipy.integrate import solve_ivp

    from pathinvariant.control.sampled import _servo_horizon_matrix

    T, tau = 0.05, 0.08
    m = _servo_horizon_matrix(T, tau)
    for j in range(3):
        def f(t, z, j=j):
            delta = 1.0 if j * T <= t < (j + 1) * T else 0.0
            rate = (delta - z[3]) / tau
            return [z[1], z[2], rate, rate]
        sol = solve_ivp(f, (0, 3 * T), np.zeros(4), rtol=1e-12, atol=1e-14, max_step=T / 50)
        np.testing.assert_allclose(m[:, j], sol.y[:3, -1], rtol=1e-7, atol=1e-12)


def test_servo_design_keeps_a_quantized_car_near_the_path():
    """The paper's car, 1-degree steering steps, 0.1 m/s: within 1e-4 m (measured 1.3e-5)."""
    from pathinvariant.car import SteeringServo

    car = Car(0.27, 0.35)
    path = Circle(1.7)
    servo = SteeringServo(0.05, 5.0, math.radians(1.0))
    kappa = SampledLocalController(LocalController(car, path, 0.1), 0.05, servo=servo)

    x0 = np.array([1.7, 0.0, math.pi / 2, math.atan(0.27 / 1.7), 0.0, 0.0])
    sol = simulate(LocalClosedLoop(kappa, servo), x0, (0.0, 60.0), max_jumps=0, integrator="fixed",
                   dt=0.001, control_period=0.05)
    late = sol.t > 30
    commands = np.degrees(sol.u[late, 1])
    np.testing.assert_allclose(commands, np.round(commands), atol=1e-9)  # whole degrees
    assert len(np.unique(np.round(commands))) >= 2  # the required 9.025 deg is dithered
    assert np.asarray(path.distance(sol.x[late, :2])).max() < 1e-4


def test_plans_past_the_steering_limit_fall_back_to_the_emulated_input():
    """local-sinusoid at 20 Hz (start 0.15 m off the path): the horizon asks for steering
    past x4_max early on; those plans are refused and the continuous law's input is held,
    so the run converges with |x4| <= x4_max (before the rule: x4 reached 6e12 rad; before
    the clip at the limit, 0.6003 rad)."""
    import pathinvariant as pi

    run = pi.run("local-sinusoid", settings={"simulation.control_rate": 20})
    m = run.metrics
    assert m.converged and m.jumps == 0 and m.max_abs_steer <= m.steer_limit + 1e-12
    kappa = run.setup.local_controller
    assert isinstance(kappa, SampledLocalController)
    x = run.solution.x[:, :6]
    instants = np.flatnonzero(np.isclose(run.solution.t / 0.05, np.round(run.solution.t / 0.05),
                                         rtol=0, atol=1e-9) & (run.solution.t < 2.0))
    statuses = []
    for i in instants:
        step = kappa.evaluate(run.solution.t[i], x[i])
        statuses.append(step.status)
        if step.status == SampledControlStatus.STEER_LIMIT:
            lim, x4 = CAR.max_steer, x[i, State.STEER]  # the emulated input, held, and
            assert step.u2 == min(max(float(step.continuous.u2), (-lim - x4) / 0.05),
                                  (lim - x4) / 0.05)  # x4 stopped at the limit at T
            assert np.abs(np.cumsum(step.steering_plan) * 0.05 + x[i, State.STEER]).max() > (
                CAR.max_steer)  # the refused plan did leave the range
    assert SampledControlStatus.STEER_LIMIT in statuses
    assert statuses[-1] == SampledControlStatus.OK
