"""The held angle's offset o through a first-order servo (control/sampled.py,
servo_hold_offset_rows; issue 10).

Oracle: an ODE solver on the servo chain xi''' = D22 (x4' - w*), x4' = (delta - x4) / tau:
from o(t_k), the one angle command that keeps xi1(t_k + T) = 0 must land on o(t_k + T),
the rows evaluated one period later."""


import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pathinvariant.control.sampled import servo_hold_offset_rows


def _w_star(t):  # a cubic: the rows are exact for it
    return 0.4 - 0.7 * t + 0.9 * t * t - 0.5 * t**3


def _steer_star(t):  # x4* with x4*' = w*, x4*(0) = 0.1
    return 0.1 + 0.4 * t - 0.35 * t * t + 0.3 * t**3 - 0.125 * t**4


@pytest.mark.parametrize(("period", "tau"), [(0.05, 0.05), (0.01, 0.05), (0.05, 0.02)])
def test_one_held_angle_per_period_carries_the_offset_to_the_next_sample(period, tau):
    d22, T = 1.7, period
    rows = servo_hold_offset_rows(T, tau)

    def offset(t0):
        return d22 * rows[0] @ np.array([_w_star(t0 + j * T) for j in range(4)])

    o0, o1 = offset(0.0), offset(T)
    assert o0[0] == 0.0 and o1[0] == 0.0

    def after(delta):  # (xi1, xi2, xi3, x4) at T; xi3 = D22 (x4 - x4*) + const
        x4_0 = _steer_star(0.0) + o0[2] / d22

        def f(t, z):
            x4_rate = (delta - z[3]) / tau
            return [z[1], z[2], d22 * (x4_rate - _w_star(t)), x4_rate]

        sol = solve_ivp(f, (0.0, T), [0.0, o0[1], o0[2], x4_0], rtol=1e-12, atol=1e-15)
        return sol.y[:, -1]

    a, b = after(0.0), after(1.0)
    delta = -a[0] / (b[0] - a[0])  # xi1 is affine in the held command
    end = after(delta)
    assert abs(end[0]) < 1e-15
    scale = np.abs(o1).max()
    np.testing.assert_allclose(end[1:3], o1[1:3], rtol=0, atol=1e-7 * scale)
    # and the rows are 3T apart: o(t_k + 3T) from R[1] is o at 3T from R[0]
    later = d22 * rows[1] @ np.array([_w_star(j * T) for j in range(4)])
    np.testing.assert_allclose(later, offset(3 * T), rtol=0, atol=1e-9 * scale)


def test_the_offset_is_not_the_held_rates():
    """Through a servo the angle, not the rate, is held: the offsets differ (the rate's
    xi3 offset is 0 for a constant w*, the servo's is not)."""
    from pathinvariant.control.sampled import hold_offset_rows

    T = 0.05
    constant = np.ones(4)
    assert abs(hold_offset_rows(T)[0, 2] @ constant) < 1e-15
    assert abs(servo_hold_offset_rows(T, 0.05)[0, 2] @ constant) > 1e-3  # 4.1e-3


class _ServoCar:
    """kappa_0 alone (no supervisor) on the car whose steering follows the servo."""

    def __init__(self, kappa, servo):
        from pathinvariant.hybrid import HybridSystem

        class System(HybridSystem):
            def feedback(self, t, x):
                return np.array(kappa(t, x))

            def flow_map_with_input(self, t, x, u):
                return kappa.car.servo_rhs(x, float(u[0]), float(u[1]), kappa.nominal_speed,
                                           servo)

            def flow_guards(self, t, x):
                return np.array([-1.0])

        self.system = System()


@pytest.mark.parametrize(("path_name", "rate", "bound"), [("sinusoid", 20, 1e-6),
                                                          ("ellipse", 100, 1e-8)])
def test_the_servo_design_meets_the_issue_targets(path_name, rate, bound):
    """Through a 50 ms, 5 rad/s servo, started on the path at 1 m/s, plant at 1 ms: the
    issue's targets between samples (measured 3.6e-7 m on the sinusoid at 20 Hz, 3.3e-9
    on the ellipse at 100 Hz; without the servo's offset 3.4e-4 and 1.0e-4, with the
    offset but the model's RK4 at tau / 10, 6.0e-8 on the ellipse at 100 Hz)."""
    import math

    from pathinvariant.car import Car, SteeringServo
    from pathinvariant.control import FiniteTimeTransverseLaw, LocalController
    from pathinvariant.control.sampled import SampledLocalController
    from pathinvariant.hybrid import simulate
    from pathinvariant.paths import Ellipse, Sinusoid

    car = Car(0.3, 0.6)
    path, lam = ((Sinusoid(1.0, 1.0, x_range=(0.0, 40.0)), 1.0) if path_name == "sinusoid"
                 else (Ellipse(3.0, 1.5, rotation=0.3), 0.0))
    servo = SteeringServo(0.05, 5.0)
    k0 = LocalController(car, path, 1.0,
                         transverse_law=FiniteTimeTransverseLaw((27.0, 27.0, 9.0), 0.9))
    kappa = SampledLocalController(k0, 1.0 / rate, servo=servo)
    p, d1 = path.point(lam), path.point(lam, 1)
    x0 = np.array([p[0], p[1], math.atan2(d1[1], d1[0]),
                   math.atan(float(path.curvature(lam)) * car.wheelbase), 0.0, 0.0])
    sol = simulate(_ServoCar(kappa, servo).system, x0, (0.0, 10.0), max_jumps=0,
                   integrator="fixed", dt=0.001, control_period=1.0 / rate)
    late = sol.t >= 4.0
    assert np.asarray(path.distance(sol.x[late, :2])).max() <= bound


def _held_chain_bias(period, tau, drift, rows_drift=(0.0, 0.0, 0.0), duration=20.0):
    """The sampled design (target from the offset, three held commands meeting it after
    3T) on the linear chain xi''' = d' - f . xi, d = x4 - x4*_0 (x4*_0' = w0, a sum of two
    sines), through the servo (tau > 0; the rows of servo_hold_offset_rows with
    ``rows_drift``) or by held rates (tau = 0; hold_offset_rows), discretized exactly:
    max |xi1| at the samples over the second half. The design is given w* = w0 + f . xi
    at the predicted samples (as the car's is), or w0 alone where the rows carry f."""
    from scipy.linalg import expm

    from pathinvariant.control.sampled import hold_offset_rows

    (a1, w1), (a2, w2, phase) = (0.3, 1.3), (0.1, 2.9, 0.4)
    f = np.asarray(drift, float)
    # z = (xi1, xi2, xi3, d, sin w1 t, cos w1 t, sin(w2 t + phase), cos(...), command)
    flow = np.zeros((9, 9))
    flow[0, 1] = flow[1, 2] = 1.0
    flow[4, 5], flow[5, 4], flow[6, 7], flow[7, 6] = w1, -w1, w2, -w2
    w0 = np.zeros(9)
    w0[4], w0[6] = a1, a2
    steer = np.zeros(9)  # x4' (the servo's, x4 = x4*_0 + d), or the held rate
    if tau > 0:
        steer[8], steer[3], steer[5], steer[7] = 1 / tau, -1 / tau, a1 / w1 / tau, a2 / w2 / tau
    else:
        steer[8] = 1.0
    flow[3] = flow[2] = steer - w0
    flow[2, :3] -= f
    step = expm(flow * period)
    k = np.array([27.0, 27.0, 9.0])  # the linear law (s + 3)^3 as the target's chain
    phi = expm(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], -k]) * 3 * period)
    rows = (servo_hold_offset_rows(period, tau, drift=rows_drift) if tau > 0
            else hold_offset_rows(period))
    given = f if not any(rows_drift) else np.zeros(3)  # the part of w* the rows lack

    def residual(z, plan):
        states = [z]
        for command in plan:
            s = states[-1].copy()
            s[8] = command
            states.append(step @ s)
        w_star = np.array([w0 @ s + given @ s[:3] for s in states])
        return states[3][:3] - (rows[1] @ w_star + phi @ (z[:3] - rows[0] @ w_star))

    z = np.zeros(9)
    z[5], z[6], z[7] = 1.0, np.sin(phase), np.cos(phase)
    xi1 = []
    for _ in range(round(duration / period)):
        r0 = residual(z, np.zeros(3))  # affine in the plan: one solve meets the target
        jacobian = np.column_stack([residual(z, np.eye(3)[j]) - r0 for j in range(3)])
        z = z.copy()
        z[8] = np.linalg.solve(jacobian, -r0)[0]
        z = step @ z
        xi1.append(z[0])
    return np.abs(xi1[len(xi1) // 2:]).max()


def test_the_servo_bias_is_the_drifts_state_dependence():
    """What the servo design leaves at 20 Hz (5-8x the held rates' on the car, growing as
    the lag shrinks): on the linear chain the offset is right while w* is given (f = 0:
    the rates' level at every lag); a drift that depends on the transverse state,
    w* = w0 + f . xi, costs the held rates 12x and the servo 110-900x, more the faster the
    servo, as on the car; the rows computed with that f bring it back (measured 6.1e-6
    against 2.3e-8 m at tau = 50 ms; docs/sampled_data.md, "the servo's bias")."""
    T, f = 0.05, (1.0, -1.0, 1.0)
    rate_given, rate = _held_chain_bias(T, 0.0, (0.0, 0.0, 0.0)), _held_chain_bias(T, 0.0, f)
    assert rate_given < 5e-8 and rate < 20 * rate_given  # 1.5e-8, 1.8e-7
    servo = {}
    for tau in (0.02, 0.05, 0.1):
        assert _held_chain_bias(T, tau, (0.0, 0.0, 0.0)) < 5e-8  # 2.8e-8, 2.3e-8, 1.9e-8
        servo[tau] = _held_chain_bias(T, tau, f)
        assert servo[tau] > 10 * rate  # 2.5e-5, 6.1e-6, 2.1e-6
        assert _held_chain_bias(T, tau, f, rows_drift=f) < 5e-8
    assert servo[0.02] > servo[0.05] > servo[0.1]
