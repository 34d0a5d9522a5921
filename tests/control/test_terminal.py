"""The terminal phase kappa_end: rest at the end point of an open path, on the path.

Oracles: the closed form of the longitudinal chain (three poles at -p), the path's
own geometry (distance 0 and the end point), and the sign claims of the entry set
(e < 0 and v > 0 for all time)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from pathinvariant.car import Car, State
from pathinvariant.control.terminal import TerminalStop, held_stop_gains
from pathinvariant.paths import Circle
from pathinvariant.paths.graph import Polynomial, Sinusoid

CAR = Car(0.3, 0.6)
V_R = 0.5


def _drive(stop, x0, duration, samples=801):
    """The continuous closed loop of kappa_end and the extended car (RK45, tight
    tolerances), sampled at ``samples`` times."""
    t = np.linspace(0.0, duration, samples)

    def rhs(time, x):
        u1, u2 = stop(time, x)
        return CAR.extended_rhs(x, u1, u2, V_R)

    sol = solve_ivp(rhs, (0.0, duration), np.asarray(x0, dtype=float), t_eval=t,
                    rtol=1e-10, atol=1e-12)
    assert sol.success, sol.message
    return t, sol.y.T


def _on_path_start(path, lam, speed, accel=0.0):
    point = np.asarray(path.point(lam))
    tangent = np.asarray(path.tangent(lam))
    steer = math.atan(CAR.wheelbase * float(path.curvature(lam)))
    return np.array([point[0], point[1], math.atan2(tangent[1], tangent[0]), steer,
                     speed - V_R, accel])


def test_on_a_line_the_arc_length_follows_the_closed_form_and_stops_at_the_end():
    line = Polynomial([0.0], x_range=(0.0, 10.0))
    p, v0 = 2.0, 0.5
    stop = TerminalStop(CAR, line, V_R, rate=p)
    d0 = 2.0 * v0 / p  # D(v0, 0): the entry guard is 0 there
    x0 = _on_path_start(line, 10.0 - d0, v0)
    assert stop.entry_guard(x0) == pytest.approx(0.0, abs=1e-9)
    t, xs = _drive(stop, x0, 12.0)
    e_exact = -np.exp(-p * t) * (d0 + v0 * t)  # c1 = -v0, c2 = 0 (docs/mathematics.md)
    np.testing.assert_allclose(xs[:, State.PX] - 10.0, e_exact, atol=1e-8)
    speed = V_R + xs[:, State.SPEED_OFFSET]
    # (v_r + x5 rounds to 0 once v < 1e-17: ">= 0")
    assert np.all(speed >= 0) and np.all(xs[:, State.PX] < 10.0)
    assert np.max(np.abs(xs[:, State.PY])) == 0.0
    assert 10.0 - xs[-1, State.PX] < 1e-8 and speed[-1] < 1e-8
    assert np.abs(xs[:, State.ACCEL]).max() <= v0 * p  # |a| = p v0 (1 - p t) e^{-pt} <= p v0


@pytest.mark.parametrize("accel", [-0.4, 0.0, 0.6])
def test_from_the_entry_set_the_car_never_passes_the_end_nor_backs_up(accel):
    line = Polynomial([0.0], x_range=(0.0, 10.0))
    p, v0 = 2.0, 0.8
    stop = TerminalStop(CAR, line, V_R, rate=p)
    d0 = max(v0 / p, (accel + 2 * p * v0) / p**2)
    assert accel >= -p * v0  # inside the entry set
    _, xs = _drive(stop, _on_path_start(line, 10.0 - d0, v0, accel), 12.0)
    assert np.all(V_R + xs[:, State.SPEED_OFFSET] >= 0)
    assert np.all(xs[:, State.PX] < 10.0)
    assert 10.0 - xs[-1, State.PX] < 1e-8


def test_outside_the_entry_set_the_claim_is_not_made():
    """Braking harder than a = -p v: the guard refuses, and from there the same law
    does back the car up (the bound a >= -p v is needed)."""
    line = Polynomial([0.0], x_range=(0.0, 10.0))
    p, v0, accel = 2.0, 0.8, -3.0 * 2.0 * 0.8 - 1.0
    stop = TerminalStop(CAR, line, V_R, rate=p)
    x0 = _on_path_start(line, 10.0 - v0 / p, v0, accel)
    assert stop.entry_guard(x0) < 0
    _, xs = _drive(stop, x0, 4.0)
    assert np.min(V_R + xs[:, State.SPEED_OFFSET]) < 0


def test_on_a_curved_path_the_car_stays_on_it_while_it_stops():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    stop = TerminalStop(CAR, path, V_R, rate=2.0)
    lam0 = 25.0 - 0.6
    x0 = _on_path_start(path, lam0, V_R)
    d0 = stop.remaining(lam0)
    exact, _ = quad(lambda y1: math.sqrt(1.0 + math.cos(y1) ** 2), lam0, 25.0, epsabs=1e-13)
    assert d0 == pytest.approx(exact, rel=1e-10)
    _, xs = _drive(stop, x0, 12.0, samples=401)
    distance = np.asarray(path.distance(xs[:, :2]))
    assert distance.max() <= 1e-6
    end = np.asarray(path.point(25.0))
    assert np.hypot(*(xs[-1, :2] - end)) <= 1e-6
    assert np.all(np.abs(xs[:, State.STEER]) <= CAR.max_steer)


def test_a_small_lateral_error_dies_out_on_the_way_to_the_end():
    line = Polynomial([0.0], x_range=(0.0, 10.0))
    stop = TerminalStop(CAR, line, V_R, rate=0.5)
    x0 = _on_path_start(line, 7.0, V_R)
    x0[State.PY] = 0.01
    _, xs = _drive(stop, x0, 20.0)
    assert abs(xs[-1, State.PY]) < 1e-3 * 0.01 * 100  # below 1e-3 m, from 1e-2 m
    assert np.max(np.abs(xs[:, State.PY])) <= 0.01 + 1e-12


def test_remaining_arc_length_matches_the_circle_arc():
    arc = Polynomial([0.0, 0.0, 0.5], x_range=(0.0, 2.0))  # y = x^2 / 2
    stop = TerminalStop(CAR, arc, V_R)
    exact = 0.5 * (2 * math.sqrt(5) + math.asinh(2)) - 0.5 * (math.sqrt(2) + math.asinh(1))
    assert stop.remaining(1.0) == pytest.approx(exact, rel=1e-10)
    assert stop.remaining(2.0) == 0.0


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match=r"expected an open path \(a closed path never ends\)"):
        TerminalStop(CAR, Circle(1.0), V_R)
    line = Polynomial([0.0], x_range=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"rate = 0.0: expected a finite number > 0"):
        TerminalStop(CAR, line, V_R, rate=0.0)
    with pytest.raises(ValueError, match=r"steering_min_speed = -1.0: expected a speed >= 0"):
        TerminalStop(CAR, line, V_R, steering_min_speed=-1.0)
    with pytest.raises(TypeError, match=r"steering = 1: expected a SampledLocalController"):
        TerminalStop(CAR, line, V_R, steering=1)


@pytest.mark.parametrize(("d0", "accel"), [(0.3, 0.0), (0.1, 0.5), (0.05, -0.2)])
def test_a_late_start_gets_the_rate_that_stops_it_at_the_end(d0, accel):
    """On the path with d < D(v, a; p) already: p' solves D(v, a; p') = d exactly, and
    with it the car still stops at the end without passing it."""
    line = Polynomial([0.0], x_range=(0.0, 10.0))
    stop = TerminalStop(CAR, line, V_R, rate=1.0)
    v0 = 0.5
    x0 = _on_path_start(line, 10.0 - d0, v0, accel)
    fast = stop.rate_for(x0)
    assert max(v0 / fast, (accel + 2 * fast * v0) / fast**2) == pytest.approx(d0, rel=1e-12)
    assert accel >= -fast * v0

    def rhs(time, x):
        u1, u2 = stop(time, x, rate=fast)
        return CAR.extended_rhs(x, u1, u2, V_R)

    sol = solve_ivp(rhs, (0.0, 30.0 / fast), x0, rtol=1e-10, atol=1e-12, dense_output=True)
    xs = sol.sol(np.linspace(0.0, 30.0 / fast, 400)).T
    assert np.all(xs[:, State.PX] < 10.0) and np.all(V_R + xs[:, State.SPEED_OFFSET] >= 0)
    assert 10.0 - xs[-1, State.PX] < 1e-8


def test_remaining_matches_quadrature_between_the_knots():
    """The Hermite interpolation of the arc length against adaptive quadrature, at
    points between the knots, on the paper's sinusoid (curvature up to 1 1/m)."""
    wave = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    stop = TerminalStop(CAR, wave, V_R)
    lam_max = wave.domain.lam_max
    rng = np.random.default_rng(7)
    for lam in rng.uniform(0.0, lam_max, 40):
        exact, _ = quad(lambda s: float(wave.speed(s)), lam, lam_max, epsabs=1e-13,
                        epsrel=1e-13, limit=200)
        assert abs(stop.remaining(float(lam)) - exact) <= 1e-9
    d = [stop.remaining(float(lam)) for lam in np.linspace(0.0, lam_max, 2001)]
    assert np.all(np.diff(d) < 0)  # decreasing along the path


# -- the sampled-data kappa_end (control/terminal.py, docs/sampled_data.md) --------------


def test_held_stop_gains_sample_the_continuous_poles():
    """The exactly discretized chain under u1 = -K x held has the characteristic
    polynomial (z - exp(-p T))^3, and K -> (p^3, 3 p^2, 3 p) as T -> 0."""
    for p, T in ((1.0, 0.05), (2.0, 0.01), (5.0, 0.05)):
        a = np.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
        b = np.array([T**3 / 6.0, 0.5 * T * T, T])
        closed = a - np.outer(b, held_stop_gains(p, T))
        z = math.exp(-p * T)
        np.testing.assert_allclose(np.poly(closed), [1.0, -3 * z, 3 * z * z, -z**3],
                                   atol=1e-12)
    gains = held_stop_gains(2.0, 1e-6)
    np.testing.assert_allclose(gains, (8.0, 12.0, 6.0), rtol=1e-5)
    # through a speed loop of lag tau: the loop's chain, sampled by the matrix exponential
    from scipy.linalg import expm

    p, T, tau = 1.0, 0.05, 0.2
    flow = np.zeros((4, 4))
    flow[0, 1] = flow[1, 2] = 1.0
    flow[2, 1], flow[2, 2], flow[2, 3] = -1 / tau**2, -2 / tau, 1 / tau**2
    step = expm(flow * T)
    closed = step[:3, :3] - np.outer(step[:3, 3], held_stop_gains(p, T, tau))
    z = math.exp(-p * T)
    np.testing.assert_allclose(np.poly(closed), [1.0, -3 * z, 3 * z * z, -z**3], atol=1e-12)


def _held_stop(stop, x0, period, duration, rate=None, plant_step=1e-3):
    """kappa_end evaluated every ``period`` and held; the plant (the car's RK4) at
    ``plant_step``. Returns the states at the plant's resolution."""
    steps = round(period / plant_step)
    x = [float(v) for v in x0]
    xs = [x]
    for k in range(round(duration / period)):
        u1, u2 = stop(k * period, np.array(x), rate=rate)
        for _ in range(steps):
            x = CAR.held_input_motion(x, u1, u2, V_R, plant_step, 1)
            xs.append(x)
    return np.array(xs)


def _sampled_stop(path, period, rate):
    from pathinvariant.control import FiniteTimeTransverseLaw, LocalController
    from pathinvariant.control.sampled import SampledLocalController

    k0 = LocalController(CAR, path, V_R, transverse_law=FiniteTimeTransverseLaw(
        (27.0, 27.0, 9.0), 0.9))
    return TerminalStop(CAR, path, V_R, rate=rate,
                        steering=SampledLocalController(k0, period))


@pytest.mark.parametrize(("period", "rate", "duration"), [(0.05, 1.0, 30.0),
                                                          (0.01, 2.0, 15.0)])
def test_sampled_stop_on_the_sinusoid_stays_on_the_path_between_samples(period, rate,
                                                                        duration):
    """Held at 20 Hz and 100 Hz, the plant at 1 ms: within 1e-6 m of the path during the
    whole stop and at rest at the end point; never past it, never backing up. The
    continuous law emulated under the same hold leaves the path by more."""
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    stop = _sampled_stop(path, period, rate)
    d0 = 2.0 * V_R / rate  # D(v_r, 0; p): the entry guard is 0 there
    lam0 = 25.0
    while stop.remaining(lam0) < d0:
        lam0 -= 1e-4
    x0 = _on_path_start(path, lam0, V_R)
    xs = _held_stop(stop, x0, period, duration)
    distance = np.asarray(path.distance(xs[:, :2]))
    assert distance.max() <= 1e-6
    speed = V_R + xs[:, State.SPEED_OFFSET]
    assert speed.min() >= 0.0 and abs(speed[-1]) <= 1e-6
    end = np.asarray(path.point(25.0))
    assert np.hypot(*(xs[-1, :2] - end)) <= 1e-6
    along = np.asarray([path.foot(x[:2]).lam for x in xs[::100]])
    assert np.all(along < 25.0)
    emulated = _held_stop(TerminalStop(CAR, path, V_R, rate=rate), x0, period, duration)
    assert np.asarray(path.distance(emulated[:, :2])).max() > 3.0 * distance.max()
