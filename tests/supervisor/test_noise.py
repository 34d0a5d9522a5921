import numpy as np
import pytest

from pathinvariant.supervisor.noise import MeasurementNoise


def test_noise_is_held_per_sample_and_reproducible():
    a = MeasurementNoise(0.01, 0.02, 0.0, sample_period=0.1, duration=100.0, seed=3)
    b = MeasurementNoise(0.01, 0.02, 0.0, sample_period=0.1, duration=100.0, seed=3)
    x = np.zeros(6)
    np.testing.assert_array_equal(a.measure(0.31, x), b.measure(0.31, x))
    np.testing.assert_array_equal(a.measure(0.30, x), a.measure(0.39, x))
    assert not np.array_equal(a.measure(0.30, x), a.measure(0.40, x))
    noise = a.table
    assert noise[:, 0].std() == pytest.approx(0.01, rel=0.05)
    assert noise[:, 2].std() == pytest.approx(0.02, rel=0.05)
    np.testing.assert_array_equal(noise[:, 3:], 0.0)  # steer noise 0, x5, x6 never noisy


def test_noise_never_changes_the_true_state():
    noise = MeasurementNoise(0.1, 0.1, 0.1, sample_period=0.01, duration=1.0)
    x = np.ones(6)
    noise.measure(0.5, x)
    np.testing.assert_array_equal(x, 1.0)
    with pytest.raises(ValueError):
        noise.table[0, 0] = 1.0


def test_bad_noise_parameters_are_named():
    with pytest.raises(ValueError, match=r"noise.heading = -1: expected a standard deviation"):
        MeasurementNoise(0.0, -1, 0.0, sample_period=0.1, duration=1.0)
    with pytest.raises(ValueError, match=r"sample_period = 0: expected a period > 0"):
        MeasurementNoise(0.0, 0.0, 0.0, sample_period=0, duration=1.0)
