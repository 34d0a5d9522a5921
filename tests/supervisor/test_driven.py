"""The driven duration T_drive of a plan (supervisor/driven.py) against closed forms and
against the closed loop: the overdue deadline of Assumption 3 counts from it."""

import math

import numpy as np
import pytest

from pathinvariant import Car
from pathinvariant.car import SpeedLoop
from pathinvariant.control.pure_pursuit import PurePursuit
from pathinvariant.supervisor.driven import driven_duration

CAR = Car(0.3, 0.6)


def _line(length, speed, n=201):
    x = np.linspace(0.0, length, n)
    return PurePursuit(CAR, np.column_stack([x, np.zeros(n)]), np.full(n, speed))


def test_a_car_at_the_plan_speed_keeps_the_plan_clock():
    tracker = _line(4.0, 0.8)
    t = driven_duration(tracker, 4.0, SpeedLoop(0.2), 0.8, 0.0)
    assert t == pytest.approx(4.0 / 0.8, abs=0.011)


def test_a_car_at_rest_lags_by_the_servo_step_response():
    """From rest, the critically damped loop's distance is
    s(t) = v (t - 2 tau + (2 tau + t) e^{-t/tau}): the end is reached where s = L,
    about 2 tau later than the plan's clock."""
    v, tau, length = 0.5, 0.2, 3.0

    def s(t):
        return v * (t - 2 * tau + (2 * tau + t) * math.exp(-t / tau))

    t = driven_duration(_line(length, v), length, SpeedLoop(tau), 0.0, 0.0)
    assert t == pytest.approx(_root(lambda t: s(t) - length), abs=0.02)
    assert t == pytest.approx(length / v + 2 * tau, abs=0.02)


def test_inside_u0_on_the_last_leg_the_car_drives_at_v_r():
    tracker = _line(2.0, 1.0)
    inside = np.ones(len(tracker.points), dtype=bool)
    t = driven_duration(tracker, 2.0, SpeedLoop(0.2), 0.5, 0.0, inside=inside,
                        nominal_speed=0.5)
    assert t == pytest.approx(2.0 / 0.5, abs=0.011)


def _root(f, lo=0.0, hi=60.0):
    """The root of an increasing f on [lo, hi] (bisection)."""
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return lo


def test_a_cusp_costs_the_servo_reversal():
    """Forward 1 m, back 1 m at 0.5 m/s (tau 0.2 s, cusp tolerance 0.01 m). The first
    leg is done 0.01 m before its end, at t1 = 0.99 / 0.5; then the command steps from
    +0.5 to -0.5 and, along the second leg, the car's speed is the step response
    w(t) = 0.5 - (1 + t/tau) e^{-t/tau}, so its distance there is
    d(t) = 0.01 + 0.5 t - (2 tau - (2 tau + t) e^{-t/tau}), and T = t1 + (d = 1)."""
    tau = 0.2
    x = np.concatenate([np.linspace(0.0, 1.0, 101), np.linspace(1.0, 0.0, 101)[1:]])
    speeds = np.concatenate([np.full(100, 0.5), np.full(101, -0.5)])
    tracker = PurePursuit(CAR, np.column_stack([x, np.zeros(len(x))]), speeds)
    back = _root(lambda t: 0.01 + 0.5 * t - (2 * tau - (2 * tau + t) * math.exp(-t / tau))
                 - 1.0)
    t = driven_duration(tracker, 2.0, SpeedLoop(tau), 0.5, 0.0)
    assert t == pytest.approx(0.99 / 0.5 + back, abs=0.02)
    assert t > 4.0 + 0.7  # the plan's own clock (4 s) misses the reversal


def test_a_plan_the_model_does_not_finish_within_the_limit_has_no_driven_duration():
    """Speed 0.5 m/s on the first half of a 2 m line, 1 mm/s on the second: the end
    is about 1000 s away, past a 30 s limit, so the model says so (None) instead of
    returning its integration limit as if it were the deadline."""
    n = 201
    x = np.linspace(0.0, 2.0, n)
    speeds = np.where(x < 1.0, 0.5, 1e-3)
    tracker = PurePursuit(CAR, np.column_stack([x, np.zeros(n)]), speeds)
    assert driven_duration(tracker, 2.0, SpeedLoop(0.2), 0.5, 0.0, limit=30.0) is None
    # the same line at 0.5 m/s throughout is reached (the stop above is the command's)
    moving = PurePursuit(CAR, np.column_stack([x, np.zeros(n)]), np.full(n, 0.5))
    assert driven_duration(moving, 2.0, SpeedLoop(0.2), 0.5, 0.0, limit=30.0) == \
        pytest.approx(4.0, abs=0.011)
