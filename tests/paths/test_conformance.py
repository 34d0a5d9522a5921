"""check_path over every path type and their reversals; a broken path must fail it."""

import numpy as np
import pytest

from pathinvariant.paths import Circle, Ellipse, check_path

NAMES = ["circle", "sinusoid-paper", "sinusoid", "polynomial", "ellipse",
         "expression-implicit", "expression-open", "spline-open", "spline-closed"]


@pytest.mark.parametrize("name", NAMES)
def test_every_path_conforms(all_paths, name):
    result = check_path(all_paths[name])
    assert result.success, result.message
    assert set(result.errors) >= {"s_on_path", "pi_on_path", "jets_fd", "distance_dense",
                                  "projection", "reversed", "derivatives_fd",
                                  "jet_components", "components", "warm_start",
                                  "inverse_speed"}


@pytest.mark.parametrize("name", ["circle", "sinusoid", "ellipse", "spline-open"])
def test_reversed_paths_conform(all_paths, name):
    result = check_path(all_paths[name].reversed(), samples=12)
    assert result.success, result.message


class _WrongHessian(Circle):
    def jet_components(self, y1, y2, foot=None):
        s, p = super().jet_components(y1, y2)
        return s, p[:3] + tuple(1.01 * h for h in p[3:6]) + p[6:]


class _WrongFloatComponents(Circle):
    """Right arrays, wrong one-point floats (a broken fast path)."""

    def jet_components(self, y1, y2, foot=None):
        s, p = super().jet_components(y1, y2)
        if isinstance(y1, float):
            p = p[:6] + (p[6] * (1.0 + 1e-9),) + p[7:]
        return s, p


class _NumpyScalarComponents(Circle):
    """Right values, but numpy scalars instead of Python floats on the one-point path."""

    def _components(self, lam, order, scalar):
        return [tuple(np.float64(v) for v in row) for row in super()._components(lam, order,
                                                                                 scalar)]


class _WrongProjection(Circle):
    def project(self, y):  # a local, not global, answer for half the plane
        return np.abs(super().project(y))


class _BlindWarmStart(Ellipse):
    """A warm start that trusts the previous foot without any check."""

    def foot(self, y, near=None):
        return near if near is not None else super().foot(y, near=near)


class _WrongInverseSpeed(Circle):
    def inverse_speed(self, lam):
        q, q1, q2 = super().inverse_speed(lam)
        return 1.01 * q, q1, q2


def test_checker_catches_a_blind_warm_start_and_a_wrong_inverse_speed():
    result = check_path(_BlindWarmStart(2.0, 1.0))
    assert not result.success and "warm_start: error inf" in result.message
    result = check_path(_WrongInverseSpeed(1.0))
    assert not result.success and "inverse_speed" in result.message


def test_checker_catches_a_wrong_hessian():
    result = check_path(_WrongHessian(1.0))
    assert not result.success
    assert "jets_fd" in result.message
    assert not bool(result)


def test_checker_catches_wrong_or_slow_float_components():
    result = check_path(_WrongFloatComponents(1.0))
    assert not result.success and "jet_components" in result.message
    assert "jets_fd" not in result.message  # the array jets are right
    result = check_path(_NumpyScalarComponents(1.0))
    assert not result.success and "components: error inf" in result.message


def test_checker_catches_a_wrong_projection():
    result = check_path(_WrongProjection(1.0))
    assert not result.success
    assert "projection" in result.message


def test_same_seed_same_result(all_paths):
    a = check_path(all_paths["ellipse"], seed=3)
    b = check_path(all_paths["ellipse"], seed=3)
    assert a.errors == b.errors
