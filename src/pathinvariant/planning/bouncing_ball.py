"""An actuated bouncing ball: the hybrid example of HyRRT (Wang and Sanfelice, CDC 2022,
Section VI), used to exercise the planner's jump regime.

State x = (x1, x2): height [m] and vertical velocity [m/s].

    flow:  x1' = x2, x2' = -gamma             on C = {x1 >= 0}
    jump:  x1+ = 0,  x2+ = -lam x2 + u        on D = {x1 = 0, x2 <= 0}, u in [0, u_max]

The jump input u is the kick given at each impact; flows have no input. The planning
task: reach a band of heights [h_lo, h_hi], which needs several kicks when the ball
starts low.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.hybrid import HybridSystem

__all__ = ["ActuatedBouncingBall", "BouncingBallProblem"]


class ActuatedBouncingBall(HybridSystem):
    """The ball as a :class:`~pathinvariant.hybrid.HybridSystem` (jump input u = 0 in
    ``jump_map``; :meth:`jump_map_with_input` takes the kick).

    Parameters
    ----------
    gravity : float
        gamma [m/s^2], > 0.
    restitution : float
        lam, in (0, 1].
    """

    def __init__(self, gravity: float = 9.81, restitution: float = 0.8):
        if not gravity > 0:
            raise ValueError(f"gravity = {gravity!r}: expected > 0 [m/s^2]")
        if not 0 < restitution <= 1:
            raise ValueError(f"restitution = {restitution!r}: expected a number in (0, 1]")
        self.gravity = float(gravity)
        self.restitution = float(restitution)

    def flow_map(self, t, x):
        return np.array([x[1], -self.gravity])

    def jump_map(self, t, x):
        return self.jump_map_with_input(t, x, 0.0)

    def jump_map_with_input(self, t, x, u):
        return np.array([0.0, -self.restitution * x[1] + float(np.ravel(u)[0])])

    def in_flow_set(self, t, x) -> bool:
        return bool(x[0] >= 0.0)

    def in_jump_set(self, t, x) -> bool:
        return bool(abs(x[0]) <= 1e-12 and x[1] <= 0.0)


class _BallValidation:
    def __init__(self, valid, safe, message, end):
        self.valid, self.safe, self.message, self.end = valid, safe, message, end


class BouncingBallProblem:
    """Reach heights in [h_lo, h_hi] with the actuated ball (a :class:`PlanningProblem`
    for :func:`~pathinvariant.planning.hyrrt.hyrrt` with jumps).

    Parameters
    ----------
    ball : ActuatedBouncingBall
    band : (float, float)
        Target heights [h_lo, h_hi] [m].
    max_kick : float
        u_max [m/s].
    max_duration : float
        T_m [s].
    box : (float, float)
        Sampling box: heights in [0, box[0]], velocities in [-box[1], box[1]].
    samples_per_edge : int
    """

    state_dim = 2
    input_dim = 0
    has_jumps = True
    domain_radius = None

    def __init__(self, ball: ActuatedBouncingBall, band=(3.9, 4.1), max_kick=3.0,
                 max_duration=1.0, box=(6.0, 12.0), samples_per_edge=16):
        self.ball = ball
        self.band = (float(band[0]), float(band[1]))
        self.max_kick = float(max_kick)
        self.max_duration = float(max_duration)
        self.box = (float(box[0]), float(box[1]))
        self.samples_per_edge = int(samples_per_edge)

    # hybrid data, vectorized
    def in_flow_set(self, states):
        return np.asarray(states)[..., 0] >= 0.0

    def in_jump_set(self, states):
        states = np.asarray(states)
        return (np.abs(states[..., 0]) <= 1e-12) & (states[..., 1] <= 0.0)

    def jump_map(self, x, u):
        return self.ball.jump_map_with_input(0.0, x, u)

    # sampling
    def sample_flow_state(self, rng):
        r = rng.random(2)
        return np.array([r[0] * self.box[0], (2 * r[1] - 1) * self.box[1]])

    def sample_jump_state(self, rng):
        return np.array([0.0, -rng.random() * self.box[1]])

    def sample_target_state(self, rng):
        r = rng.random(2)
        lo, hi = self.band
        return np.array([lo + r[0] * (hi - lo), (2 * r[1] - 1) * self.box[1]])

    def sample_flow_inputs(self, rng, count):
        return np.zeros((count, 0)), self.max_duration * (1.0 - rng.random(count))

    def sample_jump_input(self, rng):
        return np.array([rng.random() * self.max_kick])

    # propagation: closed form, stopped at the impact (where the flow leaves C)
    def propagate(self, x, inputs, durations):
        g = self.ball.gravity
        h, v = float(x[0]), float(x[1])
        impact = (v + math.sqrt(v * v + 2.0 * g * max(h, 0.0))) / g
        duration = np.minimum(durations, impact)
        tau = duration[:, None] * np.linspace(0.0, 1.0, self.samples_per_edge + 1)[None, :]
        states = np.empty(tau.shape + (2,))
        states[..., 0] = h + v * tau - 0.5 * g * tau**2
        states[..., 1] = v - g * tau
        at_impact = np.isclose(duration, impact, rtol=0, atol=1e-15) | (duration >= impact)
        states[at_impact, -1, 0] = 0.0  # land exactly on D
        return tau, states

    def safe_prefix(self, times, states, inputs, last):
        below = states[..., 0] < -1e-9  # below the floor: outside C
        first_below = np.where(below.any(axis=1), np.argmax(below, axis=1), below.shape[1])
        return np.where(times[:, 1] > 0, np.clip(np.minimum(first_below - 1, last), 0, None), 0)

    def state_safe(self, x) -> bool:
        return bool(np.asarray(x)[0] >= 0.0)

    def in_target(self, states):
        h = np.asarray(states)[..., 0]
        return (h >= self.band[0]) & (h <= self.band[1])

    def ends_allowed(self, inputs):
        return np.ones(len(inputs), dtype=bool)  # any flow may end a plan

    def target_gap(self, states):
        h = np.asarray(states)[..., 0]
        return np.maximum(self.band[0] - h, 0.0) + np.maximum(h - self.band[1], 0.0)

    def metric(self, vertices, x):
        d = vertices - x
        return d[:, 0] ** 2 + 0.1 * d[:, 1] ** 2

    def cells(self, states):
        keys = np.floor(np.asarray(states) / np.array([0.05, 0.1])).astype(np.int64)
        return list(map(tuple, keys.tolist()))

    def validate(self, plan):
        """Replay the plan: RK4 flows (exact for this quadratic motion) and the jump map
        with the plan's jump inputs; every sample in C, jumps only from D, end in the band."""
        x = np.array(plan.states[0], dtype=float)
        jumps = iter(plan.jump_inputs)
        knots = plan.knots
        for a, b in zip(knots[:-1], knots[1:], strict=True):
            if plan.j[b] != plan.j[a]:
                if not self.ball.in_jump_set(0.0, x):
                    return _BallValidation(False, False, f"jump from {x} outside D", x)
                x = self.ball.jump_map_with_input(0.0, x, next(jumps))
                continue
            duration = float(plan.t[b] - plan.t[a])
            n = max(int(math.ceil(duration / 1e-3)), 1)
            h = duration / n
            for _ in range(n):
                k1 = self.ball.flow_map(0, x)
                k2 = self.ball.flow_map(0, x + 0.5 * h * k1)
                k3 = self.ball.flow_map(0, x + 0.5 * h * k2)
                k4 = self.ball.flow_map(0, x + h * k3)
                x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
                if x[0] < -1e-9:
                    return _BallValidation(False, False, "flow leaves C", x)
            x[0] = max(x[0], 0.0) if abs(x[0]) < 1e-9 else x[0]
        reached = bool(self.in_target(x))
        return _BallValidation(reached, True, "ok" if reached else "end outside the band", x)
