import numpy as np

from pathinvariant.analysis.metrics import settle_time


def test_settle_time_is_the_start_of_the_final_stretch_within_tolerance():
    t = np.arange(6.0)
    d = np.array([1.0, 1e-7, 2e-6, 1e-7, 1e-8, 0.0])  # crosses, overshoots, then settles
    assert settle_time(t, d, 1e-6) == 3.0
    assert settle_time(t, d, 1e-6, start=4) == 4.0
    assert settle_time(t, np.zeros(6), 1e-6) == 0.0
    assert settle_time(t, np.ones(6), 1e-6) is None
