"""Small hybrid systems to learn the interface from, test with and benchmark."""

from __future__ import annotations

import numpy as np

from pathinvariant.hybrid.system import HybridSystem

__all__ = ["BouncingBall"]


class BouncingBall(HybridSystem):
    """The HyEQ textbook ball: x = (height [m], velocity [m/s]).

    C = {h >= 0}, F = (v, -g); D = {h <= 0, v <= 0}, G = (0, -e v), with a signed guard
    -h for exact impact times.
    """

    def __init__(self, restitution: float = 0.8, gravity: float = 9.81):
        self.restitution = float(restitution)
        self.gravity = float(gravity)  # [m/s^2]

    def flow_map(self, t, x):
        return np.array([x[1], -self.gravity])

    def jump_map(self, t, x):
        return np.array([0.0, -self.restitution * x[1]])

    def in_flow_set(self, t, x):
        return x[0] >= 0.0

    def in_jump_set(self, t, x):
        return x[0] <= 0.0 and x[1] <= 0.0

    def jump_guards(self, t, x):
        return np.array([-x[0]])
