"""Shared pieces of the realtime tests: a simulated clock and poses of a car driving
exactly along a circle (the closed form the controller must reproduce)."""

import math
from concurrent.futures import Future

import numpy as np

from pathinvariant.realtime.messages import Pose


class FakeClock:
    """A monotonic clock that advances only when the code sleeps (and by ``tick`` per
    read, so busy waits end)."""

    def __init__(self, start: float = 100.0, tick: float = 0.0):
        self.now = start
        self.tick = tick

    def __call__(self) -> float:
        self.now += self.tick
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(seconds, 0.0)


def circle_pose(k: int, t: float, radius: float, speed: float, stamp: float) -> Pose:
    """Pose number k of a car at ``speed`` counterclockwise on a circle about the origin,
    at time t since it passed (radius, 0)."""
    theta = float(speed * t / radius)
    return Pose(k, float(stamp), radius * math.cos(theta), radius * math.sin(theta),
                theta + math.pi / 2)


class SyncPlanning:
    """The planning worker's interface, planning at once in this process (tests)."""

    def __init__(self, setup):
        self.planner = setup.system.plans.planner
        self.requests = []

    def submit(self, start, index, speed):
        self.requests.append((np.array(start), int(index)))
        future = Future()
        future.set_result((self.planner(np.asarray(start, dtype=float), int(index),
                                        float(speed)), 0.0))
        return future

    def close(self):
        pass
