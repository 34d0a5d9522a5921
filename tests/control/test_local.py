"""LocalController kappa_0: one formula for one state and many, diagnostics, speed units."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pathinvariant.car import Car, State
from pathinvariant.control import (
    ActiveConstraints,
    LocalController,
    LocalControlStatus,
    QPStatus,
    SpeedProfile,
    SpeedReference,
    TransverseStatus,
)
from pathinvariant.paths import Circle, Ellipse, Sinusoid

CAR = Car(0.3, 0.6)


def _near_path(path, n, seed):
    """States a few cm off the path, heading along it, moderate steer and speed offset."""
    rng = np.random.default_rng(seed)
    lo, hi, _ = path.domain
    lam = rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), n)
    point, tangent = path.point(lam), path.tangent(lam)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=-1)
    x = np.empty((n, 6))
    x[:, :2] = point + rng.uniform(-0.05, 0.05, (n, 1)) * normal
    x[:, State.HEADING] = np.arctan2(tangent[:, 1], tangent[:, 0]) + rng.uniform(-0.3, 0.3, n)
    x[:, State.STEER] = rng.uniform(-0.4, 0.4, n)
    x[:, State.SPEED_OFFSET] = rng.uniform(-0.2, 0.2, n)
    x[:, State.ACCEL] = rng.uniform(-0.5, 0.5, n)
    return x


CONTROLLERS = {
    "circle, eta2 sin(t)": lambda: LocalController(CAR, Circle(1.0), 1.0, reference="sin(t)"),
    "sinusoid, 0.5 m/s": lambda: LocalController(CAR, Sinusoid(1.0, 1.0, x_range=(0, 25)),
                                                 0.5),
    "ellipse, m/s formula": lambda: LocalController(
        CAR, Ellipse(2.0, 1.2), 0.6,
        reference=SpeedReference("0.6 + 0.1*cos(t)", units="m/s")),
}


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_one_state_equals_the_batched_evaluation(name):
    """__call__ on one state (float formulas) and evaluate on many (numpy) agree, and
    the float path returns Python floats (no numpy scalars)."""
    k = CONTROLLERS[name]()
    x = _near_path(k.path, 40, seed=1)
    t = np.linspace(0.0, 7.0, len(x))
    batch = k.evaluate(t, x)
    assert np.all(np.asarray(batch.status) == LocalControlStatus.OK)
    for i in range(len(x)):
        u1, u2 = k(float(t[i]), x[i])
        assert type(u1) is float and type(u2) is float
        assert u1 == pytest.approx(batch.u1[i], rel=1e-11, abs=1e-11)
        assert u2 == pytest.approx(batch.u2[i], rel=1e-11, abs=1e-11)
        one = k.evaluate(float(t[i]), x[i])
        assert one.reference == pytest.approx([float(r[i]) for r in batch.reference],
                                              rel=1e-12, abs=1e-12)
        assert one.speed.slack == pytest.approx(batch.speed.slack[i], rel=1e-9, abs=1e-12)
        assert int(one.speed.active) == int(batch.speed.active[i])


def test_one_state_diagnostics_are_enums_and_flags():
    k = CONTROLLERS["circle, eta2 sin(t)"]()
    x = np.array([1.02, 0.0, math.pi / 2, 0.1, 0.0, 0.0])
    res = k.evaluate(0.3, x)
    assert res.status is LocalControlStatus.OK
    assert res.transverse.status is TransverseStatus.REGULAR
    assert isinstance(res.speed.status, QPStatus) and res.speed.status is QPStatus.OPTIMAL
    assert isinstance(res.speed.active, ActiveConstraints)
    assert res.steer_limited is False
    assert (res.u1, res.u2) == k(0.3, x)
    assert res.xi == res.transverse.xi and res.eta == res.transverse.eta


def test_steering_limit_is_flagged_where_the_plant_blocks_u2():
    """steer_limited: |x4| at x4_max and u2 pushing outwards (the plant then stops x4)."""
    k = CONTROLLERS["circle, eta2 sin(t)"]()
    x = np.array([[x1, 0.0, math.pi / 2 + dh, steer, 0.0, 0.0] for x1 in (0.8, 1.2)
                  for dh in (-0.8, -0.4, 0.4, 0.8)
                  for steer in (CAR.max_steer, -CAR.max_steer)])
    batch = k.evaluate(0.0, x)
    flags = []
    for i in range(len(x)):
        res = k.evaluate(0.0, x[i])
        outwards = res.u2 * x[i, State.STEER] > 0
        assert res.steer_limited is bool(outwards)
        assert batch.steer_limited[i] == outwards
        flags.append(outwards)
    assert any(flags) and not all(flags)
    inside = x[0].copy()
    inside[State.STEER] = 0.5 * CAR.max_steer
    assert k.evaluate(0.0, inside).steer_limited is False


def test_tangential_chain_is_exact_where_the_steering_limit_slows_u2():
    """eta3' = v_par along the car's flow with the steering rate the plant applies, also
    where the steering limit slows u2 (issue 9, the paper-sinusoid "speed" class): the
    speed barrier eta2 >= delta needs the third derivative of pi to equal v_par. Oracle:
    eta3 at x -+ h F(x) (the car's own right-hand side, saturation included), central
    difference; inside the limit the linearizing u1 is kept (both chains exact)."""
    k = CONTROLLERS["sinusoid, 0.5 m/s"]()
    h = 1e-6
    states = [[6.86, 0.53, 1.19, -CAR.max_steer, 0.03, -0.5],  # at the limit, pushed out
              [7.0, 0.62, 0.30, CAR.max_steer, -0.1, 0.2],
              [7.0, 0.70, 0.70, 0.2, 0.0, 0.0]]  # inside it
    limited = []
    for x in map(np.array, states):
        res = k.evaluate(0.0, x)
        assert res.status is LocalControlStatus.OK
        dx = CAR.extended_rhs(x, res.u1, res.u2, k.nominal_speed)
        after = k.evaluate(0.0, x + h * dx).transverse.eta[2]
        before = k.evaluate(0.0, x - h * dx).transverse.eta[2]
        assert (after - before) / (2 * h) == pytest.approx(res.speed.v_par, rel=1e-5,
                                                           abs=1e-5)
        limited.append(res.steer_limited)
    assert limited == [True, True, False]


def test_singular_states_give_nan_and_the_reason_in_both_paths():
    k = CONTROLLERS["circle, eta2 sin(t)"]()
    stopped = np.array([1.0, 0.0, math.pi / 2, 0.0, -1.0, 0.0])  # v_r + x5 = 0
    u1, u2 = k(0.0, stopped)
    assert math.isnan(u1) and math.isnan(u2)
    res = k.evaluate(0.0, stopped)
    assert res.status is LocalControlStatus.SINGULAR
    assert res.transverse.status is TransverseStatus.ZERO_SPEED
    batch = k.evaluate(0.0, np.stack([stopped, stopped * 0 + [1.0, 0, 1.5, 0, 0, 0]]))
    assert batch.status.tolist() == [LocalControlStatus.SINGULAR, LocalControlStatus.OK]
    assert np.isnan(batch.u1[0]) and np.isfinite(batch.u1[1])


@pytest.mark.parametrize("path", [Sinusoid(1.0, 1.0, x_range=(0, 25)), Ellipse(2.0, 1.2),
                                  Circle(1.5)], ids=repr)
def test_speed_in_metres_per_second_is_converted_through_the_path_speed(path):
    """r2 = v / |sigma'(eta1)|, and r3, r3' are its time derivatives along eta1' = eta2,
    eta2' = eta3 (central differences of a quadratic eta1(t))."""
    ref = SpeedReference("0.5 + 0.2*sin(t)", units="m/s")
    lo, hi, _ = path.domain
    for lam0 in np.linspace(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo), 5):
        e2, e3, t0 = 0.4, -0.3, 0.7
        r2, r3, r3_rate = ref(t0, path, float(lam0), e2, e3)
        assert r2 == pytest.approx((0.5 + 0.2 * math.sin(t0)) / float(path.speed(lam0)),
                                   rel=1e-12)
        h = 1e-4

        def r_at(dt, lam0=lam0, e2=e2, e3=e3, t0=t0):
            return ref(t0 + dt, path, float(lam0 + e2 * dt + 0.5 * e3 * dt * dt),
                       e2 + e3 * dt, e3)

        assert r3 == pytest.approx((r_at(h)[0] - r_at(-h)[0]) / (2 * h), rel=1e-6)
        assert r3_rate == pytest.approx((r_at(h)[1] - r_at(-h)[1]) / (2 * h), rel=1e-5,
                                        abs=1e-8)
        lam = np.array([lam0, lam0])
        batch = ref(np.array([t0, t0]), path, lam, np.full(2, e2), np.full(2, e3))
        assert np.allclose(np.asarray(batch), np.array([[r2] * 2, [r3] * 2, [r3_rate] * 2]),
                           rtol=1e-12, atol=0)


def test_speed_profiles_return_floats_and_arrays():
    for profile in (SpeedProfile.expression("1 + t"), SpeedProfile.constant(2)):
        values = profile(0.5)
        assert all(type(v) is float for v in values)
        arrays = profile(np.array([0.5, 1.0]))
        assert all(np.shape(v) == (2,) for v in arrays)
    assert SpeedProfile.expression("1 + t")(0.5) == (1.5, 1.0, 0.0)
    assert SpeedProfile.constant(2)(0.5) == (2.0, 0.0, 0.0)
