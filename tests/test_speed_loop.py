"""The drive's speed loop (car.SpeedLoop) and the car's actuated motion (issue 10).

Oracles: the closed form of the critically damped loop under a held command, an ODE
solver on the actuated flow, and the held-jerk motion the actuated one must equal
without a loop."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pathinvariant.car import Car, SpeedLoop, State, SteeringServo

CAR = Car(0.3, 0.6)


def test_a_held_command_is_followed_as_the_critically_damped_closed_form():
    """v(t) = c + (v0 - c + ((v0 - c) / tau + a0) t) exp(-t / tau) for a held c."""
    loop, v_r, c = SpeedLoop(0.2), 1.0, 1.4
    x0 = [0.0, 0.0, 0.0, 0.0, -0.3, 0.5]  # v0 = 0.7, a0 = 0.5
    v0, a0 = v_r + x0[State.SPEED_OFFSET], x0[State.ACCEL]
    for t in (0.05, 0.3, 1.0):
        x = CAR.actuated_motion(x0, c, 0.0, v_r, None, loop, t, round(t / 1e-3))
        exact = c + (v0 - c + ((v0 - c) / 0.2 + a0) * t) * math.exp(-t / 0.2)
        assert v_r + x[State.SPEED_OFFSET] == pytest.approx(exact, abs=1e-11)
        assert x[State.HEADING] == 0.0 and x[State.PY] == 0.0


def test_command_for_inverts_the_loop_at_the_instant():
    loop = SpeedLoop(0.3)
    for speed, accel, jerk in ((1.0, 0.0, 0.5), (0.2, -0.4, -1.3), (0.0, 0.0, 0.0)):
        assert loop.jerk(speed, accel, loop.command_for(speed, accel, jerk)) == \
            pytest.approx(jerk, abs=1e-12)
    with pytest.raises(ValueError, match=r"time_constant = 0.0: expected a time > 0"):
        SpeedLoop(0.0)


@pytest.mark.parametrize("servo", [None, SteeringServo(0.05)])
def test_actuated_motion_against_an_ode_solver(servo):
    loop = SpeedLoop(0.2)
    x0 = [0.1, -0.2, 0.3, 0.05, 0.1, 0.2]
    u1, u2 = 1.3, 0.2
    mine = CAR.actuated_motion(x0, u1, u2, 1.0, servo, loop, 0.05, 500)  # RK4, h = 0.1 ms
    sol = solve_ivp(lambda t, y: CAR.actuated_rhs(list(y), u1, u2, 1.0, servo, loop),
                    (0.0, 0.05), x0, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(mine, sol.y[:, -1], rtol=0, atol=1e-11)


def test_without_a_loop_the_actuated_motion_is_the_held_jerk_motion():
    x0 = [0.1, -0.2, 0.3, 0.05, 0.1, 0.2]
    np.testing.assert_allclose(CAR.actuated_motion(x0, 0.3, 0.2, 1.0, None, None, 0.05, 5),
                               CAR.held_input_motion(x0, 0.3, 0.2, 1.0, 0.05, 5),
                               rtol=0, atol=1e-15)
    servo = SteeringServo(0.05, 3.0)
    np.testing.assert_allclose(
        CAR.actuated_motion(x0, 0.3, 0.25, 1.0, servo, None, 0.05, 5),
        CAR.servo_motion(x0, 0.3, 0.25, 1.0, servo, 0.05, 5), rtol=0, atol=1e-15)


class _LoopCar:
    """Test harness: kappa_0 alone (no supervisor) on the car, its speed commanded through
    ``loop`` (None: the jerk, the ideal car)."""

    def __init__(self, kappa, loop):
        from pathinvariant.hybrid import HybridSystem

        harness = self
        self.kappa, self.loop = kappa, loop

        class System(HybridSystem):
            def feedback(self, t, x):
                return np.array(harness.kappa(t, x))

            def flow_map_with_input(self, t, x, u):
                return np.array(CAR.actuated_rhs(list(x), float(u[0]), float(u[1]),
                                                 harness.kappa.nominal_speed, None,
                                                 harness.loop))

            def flow_guards(self, t, x):
                return np.array([-1.0])

        self.system = System()


def _varying_speed_invariance(loop):
    """The largest distance to the sinusoid over 7..12 s at 1 ms, kappa_0 sampled at
    20 Hz (designed for ``loop``), the speed reference 1 + 0.3 sin t [m/s]."""
    from pathinvariant.control import LocalController
    from pathinvariant.control.sampled import SampledLocalController
    from pathinvariant.control.speed_reference import SpeedReference
    from pathinvariant.hybrid import simulate
    from pathinvariant.paths import Sinusoid

    path = Sinusoid(1.0, 1.0, x_range=(0.0, 40.0))
    reference = SpeedReference("1 + 0.3*sin(t)", units="m/s")
    kappa = SampledLocalController(LocalController(CAR, path, 1.0, reference), 0.05,
                                   speed_loop=loop)
    p, d1 = path.point(1.0), path.point(1.0, 1)
    x0 = [p[0], p[1], math.atan2(d1[1], d1[0]),
          math.atan(float(path.curvature(1.0)) * CAR.wheelbase), 0.0, 0.0]
    sol = simulate(_LoopCar(kappa, loop).system, np.array(x0), (0.0, 12.0), max_jumps=0,
                   integrator="fixed", dt=0.001, control_period=0.05)
    late = sol.t >= 7.0
    speed = 1.0 + sol.x[late, State.SPEED_OFFSET]
    return float(np.max(np.asarray(path.distance(sol.x[late, :2])))), speed


def test_through_the_speed_loop_the_sampled_design_keeps_its_accuracy():
    """20 Hz, the speed varying 0.7..1.3 m/s through a 0.2 s loop, the loop in the
    prediction: within 1.5x of the ideal car (measured 2.80e-7 m against 2.87e-7 m) and
    within the issue's 20 Hz target between samples; the speed follows its reference."""
    ideal, _ = _varying_speed_invariance(None)
    looped, speed = _varying_speed_invariance(SpeedLoop(0.2))
    assert looped <= 1e-6 and looped <= 1.5 * ideal
    assert speed.min() < 0.8 and speed.max() > 1.2


def test_the_loop_brakes_with_its_braking_lag_where_the_command_stops_or_reverses():
    """jerk = (c - v) / tau^2 - 2 a / tau with tau_b where c v <= 0 (v != 0): floats and
    arrays alike; the default (None) is one law."""
    loop, v, a = SpeedLoop(0.2, 0.1), np.array([0.5, 0.5, 0.5, -0.4, 0.0]), 0.3
    c = np.array([0.8, -0.5, 0.0, 0.2, 0.5])
    tau = np.array([0.2, 0.1, 0.1, 0.1, 0.2])
    expected = (c - v) / tau**2 - 2 * a / tau
    np.testing.assert_allclose(loop.jerk(v, a, c), expected, rtol=1e-15)
    for k in range(len(v)):
        assert loop.jerk(float(v[k]), a, float(c[k])) == pytest.approx(expected[k], rel=1e-15)
    assert SpeedLoop(0.2).jerk(0.5, a, -0.5) == pytest.approx(-1.0 / 0.04 - 2 * a / 0.2)
    assert (loop.braking, SpeedLoop(0.2).braking) == (0.1, 0.2)


@pytest.mark.parametrize(("braking", "message"), [
    (0.0, r"braking_time_constant = 0.0: expected a time in \(0, time_constant = 0.2\]"),
    (0.3, r"braking_time_constant = 0.3: expected a time in \(0, time_constant = 0.2\]"),
    (math.nan, r"braking_time_constant = nan"),
])
def test_a_braking_lag_outside_zero_to_tau_is_refused(braking, message):
    with pytest.raises(ValueError, match=message):
        SpeedLoop(0.2, braking)
