"""One instance of every path type (and some variants) for the conformance tests."""

import math

import pytest

from pathinvariant.paths import Circle, Ellipse, Expression, Polynomial, Sinusoid, Spline


def _all_paths():
    return {
        "circle": Circle(1.5, center=(0.3, -0.2)),
        "sinusoid-paper": Sinusoid(1.0, 1.0, x_range=(0.0, 25.0)),
        "sinusoid": Sinusoid(0.7, 1.3, phase=0.2, offset=0.1, x_range=(-2.0, 6.0)),
        "polynomial": Polynomial([0.1, -0.3, 0.5, 0.2], x_range=(-1.0, 2.0)),
        "ellipse": Ellipse(2.0, 1.0, center=(0.3, -0.1), rotation=0.4),
        "expression-implicit": Expression(("2*cos(lam)", "sin(lam)"), (-math.pi, math.pi),
                                          periodic=True, implicit="y1**2/4 + y2**2 - 1"),
        "expression-open": Expression(("lam", "lam**3/3"), (-1.5, 1.5)),
        "spline-open": Spline([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)]),
        "spline-closed": Spline([(1, 0), (0, 1), (-1, 0), (0, -1.2)], closed=True),
    }


@pytest.fixture(scope="session")
def all_paths():
    return _all_paths()
