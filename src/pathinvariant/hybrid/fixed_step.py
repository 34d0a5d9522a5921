"""Intervals of flow with classical fixed-step RK4 and sample-and-hold inputs."""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.blas import daxpy

from pathinvariant.hybrid.events import EventDetector
from pathinvariant.hybrid.flow import FlowEnd, Progress, all_finite, check_vector
from pathinvariant.hybrid.solution import Trajectory

__all__ = ["FixedStepFlow", "rk4_step", "rk4_interpolant"]


def rk4_step(f, t: float, x: np.ndarray, h: float, args: tuple = ()):
    """One classical Runge-Kutta step of order 4.

    Parameters
    ----------
    f : callable ``f(t, x, *args) -> ndarray (n,)``
    t : float
        Start of the step [s].
    x : ndarray (n,)
    h : float
        Step length [s].
    args : tuple, optional
        Extra arguments of f, held over the step (e.g. the sampled input u).

    Returns
    -------
    x_new : ndarray (n,)
        State at t + h.
    k : tuple of 4 array_like (n,)
        The stage slopes k1..k4 as f returned them (for :func:`rk4_interpolant`).

    Notes
    -----
    x_new = x + h (k1 + 2 k2 + 2 k3 + k4) / 6. For the small states of hybrid
    systems the cost is the number of array operations, not their size, so each
    "y + a k" is one BLAS ``daxpy`` call (three times cheaper than numpy's multiply
    and add; it reads any float array-like) on a copy of x: x and the stages are
    never changed (f may keep them).
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    h2 = 0.5 * h
    h6 = h / 6.0
    h3 = 2.0 * h6
    k1 = f(t, x, *args)
    k2 = f(t + h2, daxpy(k1, x.copy(), n, h2), *args)
    k3 = f(t + h2, daxpy(k2, x.copy(), n, h2), *args)
    k4 = f(t + h, daxpy(k3, x.copy(), n, h), *args)
    x_new = daxpy(k1, x.copy(), n, h6)
    daxpy(k2, x_new, n, h3)
    daxpy(k3, x_new, n, h3)
    daxpy(k4, x_new, n, h6)
    return x_new, (k1, k2, k3, k4)


def rk4_interpolant(t: float, x: np.ndarray, h: float, k):
    """Continuous extension of order 3 of an RK4 step, from its stages alone.

    x(t + theta h) = x + h sum_i b_i(theta) k_i with b1 = theta - 3 theta^2/2 +
    2 theta^3/3, b2 = b3 = theta^2 - 2 theta^3/3, b4 = -theta^2/2 + 2 theta^3/3
    (Hairer, Norsett, Wanner, Solving ODE I, sec. II.6); equals the RK4 step at
    theta = 1 and is exact for quadratic solutions.

    Returns
    -------
    callable ``x_of(s) -> ndarray (n,)`` for s in [t, t + h].
    """
    k1, k2, k3, k4 = (np.asarray(k_i, dtype=float) for k_i in k)
    k23 = k2 + k3

    def x_of(s: float) -> np.ndarray:
        th = (s - t) / h
        th2, th3 = th * th, th * th * th
        b1 = th - 1.5 * th2 + (2.0 / 3.0) * th3
        b23 = th2 - (2.0 / 3.0) * th3
        b4 = -0.5 * th2 + (2.0 / 3.0) * th3
        return x + h * (b1 * k1 + b23 * k23 + b4 * k4)

    return x_of


class FixedStepFlow:
    """Integrates one interval of flow with RK4 on the grid t0 + k dt (sampled data).

    When the system defines ``feedback``, u = feedback(t_k, x_k) is computed once at the
    start of each step and held over the four stages (``flow_map_with_input``). After
    a jump inside a step, u is recomputed from the post-jump state and the step is
    finished to the next grid point, so the sampling grid is kept.

    Events: with guards, located inside the step by root finding on the RK4 interpolant;
    from indicators alone, at step ends (grid points) only.
    """

    def __init__(self, system, t0: float, t_end: float, dt: float, output_every: int,
                 detector: EventDetector, trajectory: Trajectory, progress: Progress) -> None:
        self.system = system
        self.t0 = t0
        self.t_end = t_end
        self.dt = dt
        self.output_every = output_every
        self.detector = detector
        self.trajectory = trajectory
        self.progress = progress
        self.sampled = system.feedback is not None
        self.n_steps = 0
        self.nfev = 0

    def input(self, t: float, x: np.ndarray):
        """The input held from (t, x) on: feedback(t, x), or None without feedback."""
        return self.system.feedback(t, x) if self.sampled else None

    def _next_grid_index(self, t: float) -> int:
        r = (t - self.t0) / self.dt
        k = round(r)
        return k + 1 if abs(r - k) <= 1e-9 * max(1.0, abs(r)) else math.floor(r) + 1

    def run(self, t: float, x: np.ndarray, j: int, u) -> FlowEnd:
        """Flow from (t, x) with held input u until an event, t_end or NaN/Inf.

        Stores the samples strictly after t and before the returned end.
        """
        system, dt, t0, t_end = self.system, self.dt, self.t0, self.t_end
        sampled, every = self.sampled, self.output_every
        if sampled:
            f, args = system.flow_map_with_input, (u,)
        else:
            f, args = system.flow_map, ()
        check_vector("flow_map_with_input" if sampled else "flow_map", f(t, x, *args),
                     len(x), t)
        detector, trajectory, progress = self.detector, self.trajectory, self.progress
        detector.start(t, x)
        k = self._next_grid_index(t)
        steps = 0
        try:
            while True:
                t_next = t0 + k * dt
                if t_next >= t_end or t_end - t_next <= 1e-9 * dt:
                    t_next = t_end
                h = t_next - t
                x_new, stages = rk4_step(f, t, x, h, args)
                steps += 1
                if not all_finite(x_new):
                    return FlowEnd("not_finite", t, x, u=u, recorded=trajectory.last_t == t,
                                   message=f"the state is not finite after t = {t:.12g}")
                event = detector.check(
                    t, t_next, x_new, lambda t=t, x=x, h=h, stages=stages: rk4_interpolant(
                        t, x, h, stages))
                if event is not None:
                    return FlowEnd(event.kind, event.t, event.x, u=u,
                                   resolution=event.resolution)
                if t_next == t_end:
                    return FlowEnd("t_end", t_end, x_new, u=u)
                t, x = t_next, x_new
                if sampled:
                    u = system.feedback(t, x)  # sample and hold
                    args = (u,)
                if k % every == 0:
                    trajectory.append(t, j, x, u)
                progress.tick(t)
                k += 1
        finally:
            self.n_steps += steps
            self.nfev += 4 * steps
