"""Generic hybrid-equation simulator (HyEQ semantics); knows nothing of cars.

A hybrid system H = (C, F, D, G) is a :class:`HybridSystem` subclass; :func:`simulate`
computes a solution on its hybrid time domain and returns a :class:`HybridSolution`
(samples at hybrid times (t, j), jump times, flow lengths, termination cause).
"""

from pathinvariant.hybrid.fixed_step import rk4_interpolant, rk4_step
from pathinvariant.hybrid.simulator import simulate
from pathinvariant.hybrid.solution import HybridSolution, SampleSink, TerminationCause
from pathinvariant.hybrid.system import HybridSystem, Priority

__all__ = [
    "HybridSystem",
    "Priority",
    "TerminationCause",
    "HybridSolution",
    "simulate",
    "SampleSink",
    "rk4_step",
    "rk4_interpolant",
]
