"""Bad parameters: errors naming the parameter, the value and what was expected."""

import math

import numpy as np
import pytest

from pathinvariant.car import Car
from pathinvariant.paths import (
    Circle,
    Ellipse,
    Expression,
    PathError,
    Polynomial,
    Sinusoid,
    Spline,
)


@pytest.mark.parametrize(
    ("build", "error", "match"),
    [
        (lambda: Circle(0.0), PathError, r"radius = 0\.0: expected a length > 0"),
        (lambda: Circle(-1), PathError, r"radius = -1: expected a length > 0"),
        (lambda: Circle(float("nan")), PathError, r"radius = nan: expected a finite number"),
        (lambda: Circle("big"), TypeError, r"radius = 'big': expected a real number"),
        (lambda: Circle(1.0, center=(1, 2, 3)), PathError,
         r"center = \(1, 2, 3\): expected a point"),
        (lambda: Circle(1.0, center=(0, math.inf)), PathError, r"center = .*expected finite"),
        (lambda: Sinusoid(math.inf, 1.0), PathError, r"amplitude = inf: expected a finite number"),
        (lambda: Sinusoid(1.0, None), TypeError, r"wavenumber = None: expected a real number"),
        (lambda: Sinusoid(1.0, 1.0, x_range=(5.0, 1.0)), PathError,
         r"x_range = \(5\.0, 1\.0\): expected x_min < x_max"),
        (lambda: Sinusoid(1.0, 1.0, x_range=3.0), TypeError, r"x_range = 3\.0: expected \(x_min"),
        (lambda: Polynomial([], (0, 1)), PathError, r"coefficients = \[\]: expected at least one"),
        (lambda: Polynomial([1.0, math.nan], (0, 1)), PathError, r"coefficients\[1\] = nan"),
        (lambda: Polynomial(3, (0, 1)), TypeError, r"coefficients = 3: expected a sequence"),
        (lambda: Ellipse(0.0, 1.0), PathError, r"a = 0\.0: expected a semi-axis > 0"),
        (lambda: Ellipse(1.0, -2.0), PathError, r"b = -2\.0: expected a semi-axis > 0"),
        (lambda: Expression(("cos(lam", "sin(lam)"), (0, 1)), PathError,
         r"sigma\[0\] = 'cos\(lam': not a formula"),
        (lambda: Expression(("cos(t)", "sin(lam)"), (0, 1)), PathError,
         r"sigma\[0\] = 'cos\(t\)': the name 't' is not allowed; allowed: numbers, lam, "),
        (lambda: Expression(("lam", 3), (0, 1)), TypeError,
         r"sigma\[1\] = 3: expected a formula \(a string\)"),
        (lambda: Expression(("lam", "lam"), (1, 0)), PathError, r"domain = \(1, 0\): expected"),
        (lambda: Expression(("cos(lam)", "sin(lam)"), (0, 6), periodic=True), PathError,
         r"periodic=True: sigma or sigma' differ by .* expected a closed curve"),
        (lambda: Expression(("cos(lam)", "sin(lam)"), (0, 2 * math.pi), periodic=True,
                            implicit="y1**2 + y2**2 - 2"), PathError,
         r"implicit = 'y1\*\*2 \+ y2\*\*2 - 2': not zero on the curve"),
        (lambda: Expression(("lam", "lam"), (0, 1), implicit="x + y"), PathError,
         r"implicit = 'x \+ y': the name 'x' is not allowed; allowed: numbers, y1, y2, "),
        (lambda: Expression(("cos(lam)", "sin(2*lam)"), (0, 2 * math.pi), periodic=True),
         PathError, r"crosses itself near \(0, 0\)"),
        (lambda: Expression(("lam**2", "lam**3"), (-1, 1)), PathError,
         r"sigma'\(lam\) = 0 at lam = .*expected a regular curve"),
        (lambda: Spline([(0, 0), (1, 1)]), PathError, r"2 distinct points given; .* at least 3"),
        (lambda: Spline([(0, 0), (1, 1), (1, 1), (2, 0)]), PathError,
         r"waypoints\[1\] and waypoints\[2\] are the same point \[1\.0, 1\.0\]"),
        (lambda: Spline([(0, 0), (2, 2), (2, 0), (0, 2)]), PathError,
         r"waypoints: the curve crosses itself near"),
        (lambda: Spline([(0, 0), (1, math.nan), (2, 0)]), PathError,
         r"waypoints: expected finite coordinates, got \[1\.0, nan\]"),
        (lambda: Spline([1, 2, 3]), PathError, r"waypoints has shape \(3,\): expected \(n, 2\)"),
        (lambda: Spline([(0, 0), (1, 0), (1, 1)], closed="yes"), TypeError,
         r"closed = 'yes': expected True or False"),
    ],
)
def test_bad_parameters(build, error, match):
    with pytest.raises(error, match=match):
        build()


def test_errors_subclass_value_error():
    assert issubclass(PathError, ValueError)


def test_bad_point_shape():
    with pytest.raises(ValueError, match=r"y has shape \(3,\): expected positions of shape"):
        Circle(1.0).jets(np.zeros(3))
    with pytest.raises(ValueError, match=r"y has shape \(4, 3\)"):
        Sinusoid(1.0, 1.0).distance(np.zeros((4, 3)))


def test_check_feasible_names_both_numbers():
    car = Car(wheelbase=0.3, max_steer=0.6)  # limit tan(0.6)/0.3 = 2.28 1/m
    Circle(1.5).check_feasible(car)
    with pytest.raises(PathError, match=r"K_max = 3\.33333 1/m is not below .*"
                       r"tan\(max_steer\)/wheelbase = 2\.28\d* 1/m"):
        Circle(0.3).check_feasible(car)


def test_tube_checks_name_the_numbers():
    car = Car(wheelbase=0.3, max_steer=0.6)  # min turning radius 0.4385 m
    path = Circle(1.5)
    assert path.max_tube(car) == pytest.approx(car.min_turning_radius)
    assert Circle(0.45).max_tube(car) == pytest.approx(car.min_turning_radius)
    assert Sinusoid(1.0, 1.0, x_range=(0, 25)).max_tube(Car(2.0, 0.6)) == pytest.approx(1.0)
    path.check_tube(0.3, car)
    with pytest.raises(PathError, match=r"tube = 0\.5 m is not below the car's minimum turning "
                       r"radius wheelbase/tan\(max_steer\) = 0\.4385"):
        path.check_tube(0.5, car)
    with pytest.raises(PathError, match=r"tube = 0\.25 m is not below 1/K_max = 0\.2 m"):
        Circle(0.2).check_tube(0.25, Car(2.0, 0.6))
    with pytest.raises(PathError, match=r"tube = -0\.1: expected a width > 0"):
        path.check_tube(-0.1, car)
    with pytest.raises(PathError, match=r"tube = inf: expected a finite number"):
        path.check_tube(math.inf, car)
