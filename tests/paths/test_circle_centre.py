import math

import numpy as np

from pathinvariant.paths import Circle


def test_pi_jet_at_the_centre_is_nan_not_an_error():
    jet = Circle(1.5).pi_jet(np.array([0.0, 0.0]))
    assert all(math.isnan(v) for v in np.ravel(jet.gradient))
    assert np.isnan(jet.hessian).all() and np.isnan(jet.third).all()
