"""Intervals of flow with an adaptive scipy ODE solver and exact event location."""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.blas import daxpy

try:  # scipy's Runge-Kutta dense output (private location, stable since scipy 1.0)
    from scipy.integrate._ivp.rk import RkDenseOutput
except ImportError:  # pragma: no cover
    RkDenseOutput = ()

from pathinvariant.hybrid.events import EventDetector
from pathinvariant.hybrid.flow import FlowEnd, OutputGrid, Progress, all_finite, check_vector
from pathinvariant.hybrid.solution import Trajectory

__all__ = ["AdaptiveFlow"]


class AdaptiveFlow:
    """Integrates one interval of flow at a time with a scipy ``OdeSolver``.

    One solver object per interval of flow (the state is discontinuous at jumps), driven
    step by step with ``solver.step()``; events are located on ``solver.dense_output()``.

    Parameters
    ----------
    system : HybridSystem
    solver_class : type
        A ``scipy.integrate.OdeSolver`` subclass (RK45, DOP853, ...).
    t_end : float
        End of t_span [s].
    solver_options : dict
        ``max_step``, ``rtol``, ``atol`` (and ``first_step``) for the solver.
    detector : EventDetector
    trajectory : Trajectory
    grid : OutputGrid
    progress : Progress
    """

    def __init__(self, system, solver_class, t_end: float, solver_options: dict,
                 detector: EventDetector, trajectory: Trajectory, grid: OutputGrid,
                 progress: Progress) -> None:
        self.system = system
        self.solver_class = solver_class
        self.t_end = t_end
        self.solver_options = solver_options
        self.detector = detector
        self.trajectory = trajectory
        self.grid = grid
        self.progress = progress
        self.n_steps = 0
        self.nfev = 0

    def run(self, t: float, x: np.ndarray, j: int) -> FlowEnd:
        """Flow from (t, x) at jump count j until an event, t_end or a failure.

        Stores the samples strictly after t and before the returned end.
        """
        n = len(x)
        solver = self.solver_class(self.system.flow_map, t, x, self.t_end,
                                   **self.solver_options)
        try:
            f0 = solver.f
        except AttributeError:  # LSODA keeps no f
            f0 = None
        if f0 is not None:
            check_vector("flow_map", f0, n, t)
            if not np.isfinite(f0).all():
                self.nfev += solver.nfev
                return FlowEnd("not_finite", t, x, recorded=True,
                               message=f"flow_map is not finite at t = {t:.12g}")
        stages = getattr(solver, "K", None)
        if isinstance(stages, np.ndarray):
            stages.fill(0.0)  # allocated empty; after a failure NaN there means NaN in F
        self.detector.start(t, x)
        every_step = self.grid.dt is None
        next_out = math.inf if every_step else self.grid.first_after(t)
        trajectory = self.trajectory
        t_a, x_a = t, x
        try:
            while True:
                message = solver.step()
                if solver.status == "failed":
                    return self._failure(solver, t_a, x_a, message)
                self.n_steps += 1
                t_b, x_b = solver.t, solver.y
                if not all_finite(x_b):
                    return FlowEnd("not_finite", t_a, x_a, recorded=trajectory.last_t == t_a,
                                   message=f"the state is not finite after t = {t_a:.12g}")
                memo = []

                def dense(memo=memo, solver=solver):
                    if not memo:
                        memo.append(_fast_dense(solver.dense_output()))
                    return memo[0]

                event = self.detector.check(t_a, t_b, x_b, dense)
                t_stop = t_b if event is None else event.t
                finished = event is None and solver.status == "finished"
                if every_step:
                    if event is None and not finished:
                        trajectory.append(t_b, j, x_b)
                elif t_stop >= next_out:
                    times = self.grid.inside(t_a, t_stop, include_hi=event is None and
                                             not finished)
                    if len(times):
                        trajectory.extend(times, j, dense()(times))
                        next_out = self.grid.first_after(times[-1])
                if event is not None:
                    return FlowEnd(event.kind, event.t, event.x, resolution=event.resolution)
                if finished:
                    return FlowEnd("t_end", t_b, x_b)
                self.progress.tick(t_b)
                t_a, x_a = t_b, x_b
        finally:
            self.nfev += solver.nfev

    def _failure(self, solver, t_a, x_a, message) -> FlowEnd:
        """Solver failed: NaN/Inf in the flow map (NOT_FINITE) or a genuine failure."""
        stages = getattr(solver, "K", None)
        if stages is not None and not np.isfinite(stages).all():
            kind, text = "not_finite", f"the flow map is not finite near t = {t_a:.12g}"
        else:
            f = np.asarray(self.system.flow_map(t_a, x_a), dtype=float)
            if not np.isfinite(f).all():
                kind, text = "not_finite", f"the flow map is not finite at t = {t_a:.12g}"
            else:
                kind, text = "solver_failure", f"the ODE solver failed at t = {t_a:.12g}: {message}"
        return FlowEnd(kind, t_a, x_a, recorded=self.trajectory.last_t == t_a, message=text)


def _fast_dense(dense_output):
    """``x(t)`` from a scipy dense output: (n,) for a float t, (k, n) for an array of k.

    scipy's RK dense output evaluates y_old + h Q (s, s^2, ..., s^m), s = (t - t_old)
    / h, the powers by cumulative products. For a float t the same sum with the powers
    as plain floats and one BLAS ``daxpy`` is several times faster than calling the
    object (event location calls it many times; a single output time takes this path
    too). Other solvers' dense outputs are called as they are.
    """
    if not isinstance(dense_output, RkDenseOutput):
        def x_of(t):
            y = dense_output(t)
            return y.T if np.ndim(t) else y
        return x_of
    t_old, h, q, y_old = dense_output.t_old, dense_output.h, dense_output.Q, dense_output.y_old
    n, m = q.shape

    def at(t: float) -> np.ndarray:
        s = (t - t_old) / h
        powers = [s]
        for _ in range(m - 1):
            powers.append(powers[-1] * s)
        return daxpy(q.dot(powers), y_old.copy(), n, h)

    def x_of(t):
        if not isinstance(t, np.ndarray) or t.ndim == 0:
            return at(float(t))
        if len(t) == 1:
            return at(float(t[0]))[None, :]
        return y_old + h * ((((t[:, None] - t_old) / h) ** np.arange(1, m + 1)) @ q.T)

    return x_of
