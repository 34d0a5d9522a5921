"""check_path over every path type and their reversals; a broken path must fail it."""

import numpy as np
import pytest

from pathinvariant.paths import Circle, Jet, check_path

NAMES = ["circle", "sinusoid-paper", "sinusoid", "polynomial", "ellipse",
         "expression-implicit", "expression-open", "spline-open", "spline-closed"]


@pytest.mark.parametrize("name", NAMES)
def test_every_path_conforms(all_paths, name):
    result = check_path(all_paths[name])
    assert result.success, result.message
    assert set(result.errors) >= {"s_on_path", "pi_on_path", "jets_fd", "distance_dense",
                                  "projection", "reversed", "derivatives_fd"}


@pytest.mark.parametrize("name", ["circle", "sinusoid", "ellipse", "spline-open"])
def test_reversed_paths_conform(all_paths, name):
    result = check_path(all_paths[name].reversed(), samples=12)
    assert result.success, result.message


class _WrongHessian(Circle):
    def pi_jet(self, y):
        jet = super().pi_jet(y)
        return Jet(jet.value, jet.gradient, 1.01 * jet.hessian, jet.third)

    def jets(self, y):
        return self.s_jet(y), self.pi_jet(y)


class _WrongProjection(Circle):
    def project(self, y):  # a local, not global, answer for half the plane
        return np.abs(super().project(y))


def test_checker_catches_a_wrong_hessian():
    result = check_path(_WrongHessian(1.0))
    assert not result.success
    assert "jets_fd" in result.message
    assert not bool(result)


def test_checker_catches_a_wrong_projection():
    result = check_path(_WrongProjection(1.0))
    assert not result.success
    assert "projection" in result.message


def test_same_seed_same_result(all_paths):
    a = check_path(all_paths["ellipse"], seed=3)
    b = check_path(all_paths["ellipse"], seed=3)
    assert a.errors == b.errors
