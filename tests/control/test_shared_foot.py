"""kappa_0 with the step's shared foot equals kappa_0 projecting for itself (the sampled
kappa_0 too, whose predictions warm-start s's projection from that foot); the speed
reference's 1/|sigma'| (path.inverse_speed) against finite differences."""

import math

import numpy as np
import pytest

from pathinvariant.car import Car
from pathinvariant.control import LocalController, SpeedReference
from pathinvariant.control.sampled import SampledLocalController
from pathinvariant.paths import Circle, Ellipse, FootTracker, Sinusoid, Spline

XS = np.linspace(0.0, 25.0, 25)
PATHS = {
    "circle": Circle(1.5),
    "sinusoid": Sinusoid(1.0, 1.0, x_range=(0.0, 25.0)),
    "ellipse": Ellipse(2.0, 1.0, rotation=0.4),
    "spline": Spline(np.column_stack([XS, np.sin(XS)])),
}


def _states(path, n=12, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi, _ = path.domain
    lam = rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), n)
    tangent = path.tangent(lam)
    pts = path.point(lam) + 0.05 * rng.uniform(-1, 1, (n, 1)) * path.normal(lam)
    heading = np.arctan2(tangent[:, 1], tangent[:, 0]) + rng.uniform(-0.3, 0.3, n)
    return np.column_stack([pts, heading, rng.uniform(-0.2, 0.2, (n, 3))])


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", list(PATHS))
def test_kappa_0_with_the_shared_foot_equals_kappa_0_alone(name, reverse):
    path = PATHS[name].reversed() if reverse else PATHS[name]
    kappa_0 = LocalController(Car(0.1, 0.6), path, 0.5)
    feet = FootTracker(path)
    for x in _states(path):
        foot = feet(x[:2])
        assert kappa_0(0.7, x, foot=foot) == kappa_0(0.7, x)
        shared, alone = kappa_0.evaluate(0.7, x, foot=foot), kappa_0.evaluate(0.7, x)
        assert shared.transverse.xi == alone.transverse.xi
        assert shared.transverse.eta == alone.transverse.eta
        assert shared.reference == alone.reference
    if not reverse and name in ("ellipse", "spline"):
        # the foot is what pi uses: the foot of another point changes the result
        x = _states(path)[0]
        other = path.foot(x[:2] + 0.3)
        assert kappa_0(0.7, x, foot=other) != kappa_0(0.7, x)


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", list(PATHS))
def test_sampled_kappa_0_and_s_with_the_shared_foot_equal_them_alone(name, reverse):
    path = PATHS[name].reversed() if reverse else PATHS[name]
    kappa = SampledLocalController(LocalController(Car(0.1, 0.6), path, 0.5), 0.01)
    feet = FootTracker(path)
    for x in _states(path, n=6):
        foot = feet(x[:2])
        assert kappa(0.7, x, foot=foot) == kappa(0.7, x)
        y = x[:2] + 0.01  # a predicted sample near the measured position
        y1, y2 = float(y[0]), float(y[1])
        assert path.s_components(y1, y2, foot) == path.s_components(y1, y2)


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", list(PATHS))
def test_inverse_speed_matches_finite_differences(name, reverse):
    path = PATHS[name].reversed() if reverse else PATHS[name]
    lo, hi, _ = path.domain
    lam = np.linspace(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), 9)
    h = 1e-4

    def q(values):
        return 1.0 / path.speed(values)

    q0, q1, q2 = path.inverse_speed(lam)
    np.testing.assert_allclose(q0, q(lam), rtol=1e-13)
    np.testing.assert_allclose(q1, (q(lam + h) - q(lam - h)) / (2 * h), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(q2, (q(lam + h) - 2 * q(lam) + q(lam - h)) / h**2, rtol=1e-4,
                               atol=1e-5)
    for j, value in enumerate(lam.tolist()):
        one = path.inverse_speed(value)
        assert all(type(v) is float for v in one)
        np.testing.assert_allclose(one, (q0[j], q1[j], q2[j]), rtol=1e-13, atol=1e-15)


def test_speed_reference_in_m_per_s_uses_the_path_speed():
    ellipse = PATHS["ellipse"]
    reference = SpeedReference(0.4, units="m/s")
    lam, eta2, eta3 = 0.3, 0.2, -0.1
    r2, r3, r3_rate = reference(1.0, ellipse, lam, eta2, eta3)
    q, q1, q2 = ellipse.inverse_speed(lam)
    assert r2 == pytest.approx(0.4 * q, rel=1e-15)
    assert r2 * float(ellipse.speed(lam)) == pytest.approx(0.4, rel=1e-14)
    assert r3 == pytest.approx(0.4 * q1 * eta2, rel=1e-15)
    assert r3_rate == pytest.approx(0.4 * (q2 * eta2**2 + q1 * eta3), rel=1e-15)
    assert not math.isnan(r3_rate)
