import math

import numpy as np
import pytest

from pathinvariant.car import STATE_LABELS, Car, State


def test_turning_radius_and_curvature_limit():
    car = Car(wheelbase=0.3, max_steer=0.6)
    assert car.min_turning_radius == pytest.approx(0.3 / math.tan(0.6), rel=1e-15)
    assert car.max_path_curvature * car.min_turning_radius == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"wheelbase": 0.0, "max_steer": 0.5}, r"wheelbase = 0.0: expected a length > 0"),
        ({"wheelbase": -1, "max_steer": 0.5}, r"wheelbase = -1.0: expected a length > 0"),
        ({"wheelbase": 0.3, "max_steer": 1.6}, r"max_steer = 1.6: expected an angle in \(0"),
        ({"wheelbase": 0.3, "max_steer": 0.0}, r"max_steer = 0.0"),
        ({"wheelbase": float("nan"), "max_steer": 0.5}, r"wheelbase = nan: expected a finite"),
    ],
)
def test_bad_parameters_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Car(**kwargs)


def test_non_number_is_a_type_error():
    with pytest.raises(TypeError, match="wheelbase = 'long': expected a real number"):
        Car(wheelbase="long", max_steer=0.5)


def test_state_layout_declared_once():
    assert len(STATE_LABELS) == len(State) == 6
    assert [s.value for s in State] == list(range(6))


def test_extended_rhs_matches_paper_equation():
    car = Car(0.3, 0.6)
    x = np.array([1.0, 2.0, 0.7, 0.2, -0.1, 0.4])
    v_r = 0.5
    v = v_r + x[State.SPEED_OFFSET]
    expected = [v * math.cos(0.7), v * math.sin(0.7), v * math.tan(0.2) / 0.3, -0.3, 0.4, 2.0]
    np.testing.assert_allclose(car.extended_rhs(x, 2.0, -0.3, v_r), expected, rtol=1e-15)
    batch = car.extended_rhs(np.tile(x, (4, 1)), 2.0, -0.3, v_r)
    np.testing.assert_allclose(batch, np.tile(expected, (4, 1)), rtol=1e-15)


def test_steering_saturates_at_the_limit_only_outward():
    car = Car(0.3, 0.6)
    assert car.saturated_steer_rate(0.6, 1.0) == 0.0
    assert car.saturated_steer_rate(0.6, -1.0) == -1.0
    assert car.saturated_steer_rate(-0.6, -1.0) == 0.0
    assert car.saturated_steer_rate(0.0, 1.0) == 1.0
    np.testing.assert_array_equal(
        car.saturated_steer_rate(np.array([0.6, 0.0]), np.array([1.0, 1.0])), [0.0, 1.0]
    )


def test_one_state_and_many_states_give_the_same_numbers():
    car = Car(0.3, 0.6)
    rng = np.random.default_rng(1)
    xs = rng.uniform(-1, 1, size=(50, 6))
    xs[:5, State.STEER] = 0.6  # at the limit: saturation on both paths
    u1, u2 = rng.normal(size=50), rng.normal(size=50)
    batch = car.extended_rhs(xs, u1, u2, 0.5)
    for k in range(50):
        np.testing.assert_allclose(car.extended_rhs(xs[k], float(u1[k]), float(u2[k]), 0.5),
                                   batch[k], rtol=1e-15, atol=1e-15)
    kin = car.kinematic_rhs(xs[:, :4], 0.7, u2)
    for k in range(50):
        np.testing.assert_allclose(car.kinematic_rhs(xs[k, :4], 0.7, float(u2[k])), kin[k],
                                   rtol=1e-15, atol=1e-15)


def test_soft_end_stop_slows_the_steering_near_the_limit():
    car = Car(0.3, 0.6, steer_stop_gain=20.0)
    # outward: min(omega, k_s (x4_max - x4)); inward: untouched
    assert car.saturated_steer_rate(0.55, 5.0) == pytest.approx(20.0 * 0.05, rel=1e-12)
    assert car.saturated_steer_rate(0.55, 0.5) == 0.5
    assert car.saturated_steer_rate(-0.58, -3.0) == pytest.approx(-20.0 * 0.02, rel=1e-12)
    assert car.saturated_steer_rate(0.59, -3.0) == -3.0
    batch = car.saturated_steer_rate(np.array([0.55, -0.58, 0.0]), np.array([5.0, -3.0, 1.0]))
    np.testing.assert_allclose(batch, [1.0, -0.4, 1.0], rtol=1e-12)


@pytest.mark.parametrize("gain_dt", [0.2, 1.0, 2.0])
def test_rk4_with_held_rate_never_passes_the_steering_limit(gain_dt):
    """The fixed-step integrator's step (RK4, rate held) on the steering state, from every
    admissible angle and for rates up to 1e4 rad/s either way, stays within the limit."""
    from pathinvariant.hybrid.fixed_step import rk4_step

    dt = 0.01
    car = Car(0.3, 0.6, steer_stop_gain=gain_dt / dt)
    steer = np.linspace(-0.6, 0.6, 241)
    rates = np.concatenate([np.linspace(-300.0, 300.0, 241), np.geomspace(1e-4, 1e4, 60),
                            -np.geomspace(1e-4, 1e4, 60)])
    grid_steer, grid_rate = (a.ravel() for a in np.meshgrid(steer, rates))
    new, _ = rk4_step(lambda t, x, u: car.saturated_steer_rate(x, u), 0.0, grid_steer, dt,
                      (grid_rate,))
    assert np.max(np.abs(new)) <= 0.6


def test_rk4_passes_the_limit_when_the_stop_is_too_stiff_for_the_step():
    """The bound k_s dt <= 2 is not vacuous: at k_s dt = 3 the step overshoots."""
    from pathinvariant.hybrid.fixed_step import rk4_step

    dt = 0.01
    car = Car(0.3, 0.6, steer_stop_gain=3.0 / dt)
    steer, rate = np.meshgrid(np.linspace(-0.6, 0.6, 241), np.geomspace(1e-4, 1e4, 81))
    new, _ = rk4_step(lambda t, x, u: car.saturated_steer_rate(x, u), 0.0, steer.ravel(), dt,
                      (rate.ravel(),))
    assert np.max(np.abs(new)) > 0.6


def test_steer_stop_gain_is_checked():
    with pytest.raises(ValueError, match=r"steer_stop_gain = 0.0: expected a rate > 0"):
        Car(0.3, 0.6, steer_stop_gain=0.0)
