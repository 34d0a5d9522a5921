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
