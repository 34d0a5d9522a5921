"""Intervals of flow with classical fixed-step RK4 and sample-and-hold inputs."""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from pathinvariant.hybrid.events import EventDetector
from pathinvariant.hybrid.flow import FlowEnd, OutputGrid, Progress, all_finite, check_vector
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
    x_new = x + h (k1 + 2 k2 + 2 k3 + k4) / 6; x and the stages are never changed
    (f may keep them). A system that integrates its own flow in plain floats
    (``flow_held``) avoids this generic step where no dense output is needed.
    """
    x = np.asarray(x, dtype=float)
    h2 = 0.5 * h
    k1 = np.asarray(f(t, x, *args), dtype=float)
    k2 = np.asarray(f(t + h2, x + h2 * k1, *args), dtype=float)
    k3 = np.asarray(f(t + h2, x + h2 * k2, *args), dtype=float)
    k4 = np.asarray(f(t + h, x + h * k3, *args), dtype=float)
    x_new = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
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
    """Integrates intervals of flow with RK4 under a sampled-data controller.

    Two clocks. The controller's clock: ``feedback`` is evaluated at the control
    instants t0 + k T (T = ``control_period``; without one T = dt, one step per
    sample), and its output is held until the next. The plant's clock: each control
    period is cut into ceil(T / dt) equal RK4 steps, so the plant is integrated at
    <= dt whatever T is, and the trajectory is known between control instants.

    With ``control_delay`` d > 0, the command computed at t_k acts from t_k + d on (a
    computation or transport latency of whole or fractional periods); until then the
    commands issued before keep acting, and the RK4 grid is split at every activation
    instant so that no step straddles a change of input. If the system defines
    ``delayed_feedback(t, x, pending)``, it is called instead of ``feedback`` with
    ``pending`` = the commands that will act on [t, t + d), a tuple of
    ``(t_start, t_stop, u)``, so a controller can predict over its own latency. The
    first command acts from t0 (there is none before it).

    After a jump, the controller is evaluated at the post-jump state (its command acts
    at once without a delay, from t + d with one), and the control grid is kept.

    Events: with guards, located inside a step by root finding on the RK4 interpolant;
    from indicators alone, at step ends only. A system whose C and D are decided by
    its digital controller (``sampled_sets = True``) is checked at the control
    instants only, as that controller does: between them the plant flows with the
    input held, in blocks of RK4 steps (the system's own ``flow_held`` when it has
    one), and no event is looked for inside a block.
    """

    def __init__(self, system, t0: float, t_end: float, dt: float, detector: EventDetector,
                 trajectory: Trajectory, grid: OutputGrid, progress: Progress, *,
                 control_period: float | None = None, control_delay: float = 0.0) -> None:
        self.system = system
        self.t0 = t0
        self.t_end = t_end
        self.period = dt if control_period is None else control_period
        self.substeps = max(1, math.ceil(self.period / dt * (1.0 - 1e-12)))
        self.h = self.period / self.substeps  # the plant's step [s]
        self.delay = float(control_delay)
        self.detector = detector
        self.trajectory = trajectory
        self.grid = grid
        self.progress = progress
        self.sampled = system.feedback is not None
        self._predictive = self.delay > 0 and system.delayed_feedback is not None
        self.sampled_sets = bool(system.sampled_sets)
        self.flow_held = system.flow_held if self.sampled else None
        self.active = None  # the input acting on the plant now
        self.queue: deque = deque()  # commands issued, not yet acting: (t_activate, u)
        self.n_steps = 0
        self.nfev = 0

    # -- the controller's clock -------------------------------------------------------
    def _command(self, t: float, x: np.ndarray):
        if not self._predictive:
            return self.system.feedback(t, x)
        return self.system.delayed_feedback(t, x, self.pending(t))

    def pending(self, t: float) -> tuple:
        """The commands acting on [t, t + control_delay): ``((t_start, t_stop, u), ...)``."""
        segments, start, u = [], t, self.active
        for t_on, u_next in self.queue:
            if t_on > start:
                segments.append((start, t_on, u))
            start, u = max(start, t_on), u_next
        if t + self.delay > start:
            segments.append((start, t + self.delay, u))
        return tuple(segments)

    def start(self, t: float, x: np.ndarray):
        """The first command: computed at (t0, x0), acting from t0. Returns it."""
        self.queue.clear()
        self.active = None
        if self.sampled:  # nothing is pending before the first command
            self.active = (self.system.delayed_feedback(t, x, ()) if self._predictive
                           else self.system.feedback(t, x))
        return self.active

    def after_jump(self, t: float, x: np.ndarray):
        """A command from the post-jump state; returns the input acting at t."""
        if self.sampled:
            self._issue(t, x)
        return self.active

    def _issue(self, t: float, x: np.ndarray) -> None:
        u = self._command(t, x)
        if self.delay == 0.0:
            self.active = u
        else:
            self.queue.append((t + self.delay, u))

    def _activate(self, t: float) -> None:
        tol = 1e-9 * self.h
        while self.queue and self.queue[0][0] <= t + tol:
            self.active = self.queue.popleft()[1]

    # -- the plant's clock ------------------------------------------------------------
    def _grid_index(self, t: float) -> tuple[int, bool]:
        """(i, on): the first plant grid index with t0 + i h > t, and whether t is on
        the grid (within rounding)."""
        r = (t - self.t0) / self.h
        i = round(r)
        on = abs(r - i) <= 1e-9 * max(1.0, abs(r))
        return (i + 1 if on else math.floor(r) + 1), on

    def _grid_time(self, i: int) -> float:
        k, m = divmod(i, self.substeps)  # control instant k, sub-step m (no drift)
        return self.t0 + k * self.period + m * self.h

    def run(self, t: float, x: np.ndarray, j: int) -> FlowEnd:
        """Flow from (t, x) with the commands held until an event, t_end or NaN/Inf.

        Stores the samples strictly after t and before the returned end.
        """
        system, t_end, sampled = self.system, self.t_end, self.sampled
        f = system.flow_map_with_input if sampled else system.flow_map
        u = self.active
        args = (u,) if sampled else ()
        check_vector("flow_map_with_input" if sampled else "flow_map", f(t, x, *args),
                     len(x), t)
        if self.sampled_sets:
            return self._run_sampled(f, t, x, j)
        detector, trajectory, progress, grid = (self.detector, self.trajectory,
                                                self.progress, self.grid)
        every_step = grid.dt is None
        next_out = math.inf if every_step else grid.first_after(t)
        detector.start(t, x)
        i, _ = self._grid_index(t)
        substeps, tol = self.substeps, 1e-9 * self.h
        steps = 0
        try:
            while True:
                t_next = self._grid_time(i)
                on_grid = True
                if self.queue and self.queue[0][0] < t_next - tol:
                    t_next, on_grid = self.queue[0][0], False  # an activation in between
                if t_next >= t_end or t_end - t_next <= tol:
                    t_next = t_end
                h = t_next - t
                x_new, stages = rk4_step(f, t, x, h, args)
                steps += 1
                if not all_finite(x_new):
                    return FlowEnd("not_finite", t, x, u=u, recorded=trajectory.last_t == t,
                                   message=f"the state is not finite after t = {t:.12g}")

                def dense(t=t, x=x, h=h, stages=stages):
                    return rk4_interpolant(t, x, h, stages)

                event = detector.check(t, t_next, x_new, dense)
                t_stop = t_next if event is None else event.t
                if next_out < t_stop - tol:  # output times inside the step: interpolated
                    x_of = dense()
                    while next_out < t_stop - tol:
                        trajectory.append(next_out, j, x_of(next_out), u)
                        next_out = grid.first_after(next_out + tol)
                if event is not None:
                    return FlowEnd(event.kind, event.t, event.x, u=u,
                                   resolution=event.resolution)
                if t_next == t_end:
                    return FlowEnd("t_end", t_end, x_new, u=u)
                t, x = t_next, x_new
                if on_grid:
                    if sampled and i % substeps == 0:
                        self._issue(t, x)  # a control instant: sample and hold
                    i += 1
                if sampled:
                    self._activate(t)
                    u = self.active
                    args = (u,)
                if every_step:
                    trajectory.append(t, j, x, u)
                elif abs(next_out - t) <= tol:
                    trajectory.append(t, j, x, u)
                    next_out = grid.first_after(t + tol)
                progress.tick(t)
        finally:
            self.n_steps += steps
            self.nfev += 4 * steps

    # -- C and D decided at the control instants ----------------------------------------
    def _run_sampled(self, f, t: float, x: np.ndarray, j: int) -> FlowEnd:
        """:meth:`run` for ``sampled_sets``: C and D checked at the control instants
        only; between stops (control instants, activations of delayed commands, output
        times, t_end) the plant is advanced in one block on its RK4 grid."""
        t_end, grid, trajectory, progress = self.t_end, self.grid, self.trajectory, self.progress
        substeps, tol = self.substeps, 1e-9 * self.h
        every_step = grid.dt is None
        next_out = math.inf if every_step else grid.first_after(t)
        u = self.active
        while True:
            i, _ = self._grid_index(t)
            t_grid = self._grid_time(i)  # the next point of the plant's grid
            t_stop, instant = self._grid_time(-(-i // substeps) * substeps), True
            if self.queue and self.queue[0][0] < t_stop - tol:
                t_stop, instant = self.queue[0][0], False  # a delayed command takes over
            if every_step and t_grid < t_stop - tol:
                t_stop, instant = t_grid, False
            if t_stop >= t_end or t_end - t_stop <= tol:
                t_stop, instant = t_end, False
            dense_step = False
            if next_out < t_stop - tol:  # an output before the stop
                k, on = self._grid_index(next_out)
                below = self._grid_time(k - 1)  # the last point of the grid <= next_out
                if on or below > t + tol:  # stop on the grid there
                    t_stop, instant = below, False
                else:  # the step that holds it: taken alone, the outputs interpolated
                    dense_step = True
                    if t_grid < t_stop - tol:
                        t_stop, instant = t_grid, False
            if dense_step:
                x_new, stages = rk4_step(f, t, x, t_stop - t, (u,) if self.sampled else ())
                self._count(1)
                if all_finite(x_new):
                    x_of = rk4_interpolant(t, x, t_stop - t, stages)
                    while next_out < t_stop - tol:
                        trajectory.append(next_out, j, x_of(next_out), u)
                        next_out = grid.first_after(next_out + tol)
                t_done = t_stop
            else:
                t_done, x_new = self._advance(f, t, x, u, t_stop)
            if not all_finite(x_new) or t_done < t_stop:
                t_last, x_last = (t, x) if t_done >= t_stop else (t_done, x_new)
                return FlowEnd("not_finite", t_last, x_last, u=u,
                               recorded=trajectory.last_t == t_last,
                               message=f"the state is not finite after t = {t_last:.12g}")
            t, x = t_stop, x_new
            if t_stop == t_end:
                return FlowEnd("t_end", t_end, x, u=u)
            if instant:
                kind = self.detector.at_instant(t, x)
                if kind is not None:
                    return FlowEnd(kind, t, x, u=u)
                if self.sampled:
                    self._issue(t, x)  # sample and hold
            if self.sampled:
                self._activate(t)
                u = self.active
            if every_step or abs(next_out - t) <= tol:
                trajectory.append(t, j, x, u)
                if not every_step:
                    next_out = grid.first_after(t + tol)
            progress.tick(t)

    def _advance(self, f, t: float, x: np.ndarray, u, t_stop: float):
        """(t_reached, x) from (t, x) to t_stop on the plant's grid with u held: a
        partial step onto the grid, whole steps in one block, a partial step off it.
        When the state stops being finite, (the last time it was, that state)."""
        i, on = self._grid_index(t)
        k, on_stop = self._grid_index(t_stop)
        first = i - 1 if on else i  # the first point of the grid >= t
        last = k - 1  # the last point of the grid <= t_stop
        if last < first:  # t and t_stop inside one step of the grid
            pieces = [(t, t_stop, 1)]
        else:
            pieces = []
            if not on:
                pieces.append((t, self._grid_time(first), 1))
            if last > first:
                pieces.append((self._grid_time(first), self._grid_time(last), last - first))
            if not on_stop:
                pieces.append((self._grid_time(last), t_stop, 1))
        for a, b, n in pieces:
            if b <= a:
                continue
            x_next = self._block(f, a, x, u, (b - a) / n, n)
            if not all_finite(x_next):
                return self._last_finite(f, a, x, u, (b - a) / n, n)
            x = x_next
        return t_stop, x

    def _block(self, f, t: float, x: np.ndarray, u, h: float, n: int) -> np.ndarray:
        """n RK4 steps of h from (t, x) with u held."""
        self._count(n)
        if self.flow_held is not None:
            return self.flow_held(t, x, u, h, n)
        args = (u,) if self.sampled else ()
        for m in range(n):
            x, _ = rk4_step(f, t + m * h, x, h, args)
        return x

    def _last_finite(self, f, t: float, x: np.ndarray, u, h: float, n: int):
        """The block again, step by step, up to the last finite state."""
        for m in range(n):
            x_next = self._block(f, t + m * h, x, u, h, 1)
            if not all_finite(x_next):
                return t + m * h, x
            x = x_next
        return t + n * h, x

    def _count(self, steps: int) -> None:
        self.n_steps += steps
        self.nfev += 4 * steps
