"""Paths: parametric sigma(lam) and implicit s(y) forms with derivative jets.

Every path type gives sigma and its derivatives, the implicit function s(y) and the
tangential coordinate pi(y) with their jets (value, gradient, Hessian, third
derivatives), the global projection, distance, curvature and the paper's feasibility
checks (Assumption 2, tube width). ``Expression`` imports sympy only when built;
``check_path`` is the conformance checker run over every path type in the tests.
"""

from pathinvariant.paths.base import ClosedFormPath, Domain, Jet, Path, PathError
from pathinvariant.paths.circle import Circle
from pathinvariant.paths.conformance import PathCheckResult, check_path
from pathinvariant.paths.ellipse import Ellipse
from pathinvariant.paths.expression import Expression
from pathinvariant.paths.graph import GraphPath, Polynomial, Sinusoid
from pathinvariant.paths.projected import ProjectedPath
from pathinvariant.paths.reversed import ReversedPath
from pathinvariant.paths.spline import Spline
from pathinvariant.paths.tracker import FootTracker

__all__ = [
    "Circle",
    "ClosedFormPath",
    "Domain",
    "Ellipse",
    "Expression",
    "FootTracker",
    "GraphPath",
    "Jet",
    "Path",
    "PathCheckResult",
    "PathError",
    "Polynomial",
    "ProjectedPath",
    "ReversedPath",
    "Sinusoid",
    "Spline",
    "check_path",
]
