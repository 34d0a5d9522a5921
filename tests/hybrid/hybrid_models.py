"""Small hybrid systems with known solutions, used as oracles by the simulator tests."""

import numpy as np

from pathinvariant.hybrid import HybridSystem
from pathinvariant.hybrid.examples import BouncingBall

GRAVITY = BouncingBall().gravity  # [m/s^2]
__all__ = ["BouncingBall", "BouncingBallIndicatorsOnly", "HeldTimer", "ball_jump_times"]


class BouncingBallIndicatorsOnly(BouncingBall):
    """The same ball without guards: events are found from the indicators alone."""

    jump_guards = None


def ball_jump_times(h0, v0, restitution, count):
    """Analytic impact times and post-impact velocities of BouncingBall."""
    g = GRAVITY
    t = (v0 + np.sqrt(v0**2 + 2 * g * h0)) / g  # first impact
    v = np.sqrt(v0**2 + 2 * g * h0)  # impact speed
    times, velocities = [], []
    for _ in range(count):
        times.append(t)
        v = restitution * v
        velocities.append(v)
        t += 2 * v / g
    return np.array(times), np.array(velocities)


class Timer(HybridSystem):
    """tau' = 1 on C = [0, period], tau+ = 0 on D = {tau >= period}."""

    def __init__(self, period=0.7, guards=True):
        self.period = period
        if not guards:
            self.jump_guards = None

    def flow_map(self, t, x):
        return np.ones(1)

    def jump_map(self, t, x):
        return np.zeros(1)

    def in_flow_set(self, t, x):
        return 0.0 <= x[0] <= self.period

    def in_jump_set(self, t, x):
        return x[0] >= self.period

    def jump_guards(self, t, x):
        return x - self.period


class Overlap(HybridSystem):
    """x' = 1 on C = {x <= 1}; x+ = 0 on D = {x >= 0.5}: C n D = [0.5, 1] (priority test)."""

    def __init__(self, guards=True):
        if not guards:
            self.jump_guards = None
            self.flow_guards = None

    def flow_map(self, t, x):
        return np.ones(1)

    def jump_map(self, t, x):
        return np.zeros(1)

    def in_flow_set(self, t, x):
        return x[0] <= 1.0

    def in_jump_set(self, t, x):
        return x[0] >= 0.5

    def jump_guards(self, t, x):
        return x - 0.5

    def flow_guards(self, t, x):
        return x - 1.0


class HeldTimer(HybridSystem):
    """tau' = u, u = 1 + tau sampled and held; jump tau+ = 0 at tau >= 1 (guard)."""

    def feedback(self, t, x):
        return 1.0 + x

    def flow_map_with_input(self, t, x, u):
        return u

    def jump_map(self, t, x):
        return np.zeros(1)

    def jump_guards(self, t, x):
        return x - 1.0
