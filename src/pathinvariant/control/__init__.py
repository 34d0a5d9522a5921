"""Controllers: a controller is a function of (t, x).

- :class:`TransverseLinearization`: xi, eta, L_f^3 and the decoupling matrix along a path.
- :class:`FiniteTimeTransverseLaw`: kappa_xi.
- :class:`SpeedFilter` (kappa_eta, the CLF-CBF QP) with :class:`SpeedReference`.
- :class:`LocalController`: kappa_0 = (kappa_xi, kappa_eta).
"""

from pathinvariant.control.finite_time import FiniteTimeTransverseLaw, bhat_bernstein_exponents
from pathinvariant.control.local import LocalController, LocalControlResult, LocalControlStatus
from pathinvariant.control.speed_filter import (
    ActiveConstraints,
    QPStatus,
    SpeedFilter,
    SpeedFilterSolution,
    solve_speed_qp,
)
from pathinvariant.control.speed_reference import SpeedProfile, SpeedReference
from pathinvariant.control.transverse import (
    TransverseLinearization,
    TransverseState,
    TransverseStatus,
)

__all__ = [
    "ActiveConstraints",
    "FiniteTimeTransverseLaw",
    "LocalControlResult",
    "LocalControlStatus",
    "LocalController",
    "QPStatus",
    "SpeedFilter",
    "SpeedFilterSolution",
    "SpeedProfile",
    "SpeedReference",
    "TransverseLinearization",
    "TransverseState",
    "TransverseStatus",
    "bhat_bernstein_exponents",
    "solve_speed_qp",
]
