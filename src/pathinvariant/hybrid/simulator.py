"""simulate(): solutions of a hybrid system H = (C, F, D, G) with HyEQ semantics."""

from __future__ import annotations

import math
import numbers

import numpy as np

from pathinvariant.hybrid.events import EventDetector
from pathinvariant.hybrid.fixed_step import FixedStepFlow
from pathinvariant.hybrid.flow import FlowEnd, OutputGrid, Progress, all_finite, check_vector
from pathinvariant.hybrid.solution import HybridSolution, TerminationCause, Trajectory
from pathinvariant.hybrid.system import HybridSystem, Priority

__all__ = ["simulate"]

#: scipy's adaptive ODE solvers by name (as in solve_ivp's ``method``; scipy.integrate
#: is imported only for the adaptive integrator)
SOLVERS = ("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA")
INTEGRATORS = ("adaptive", "fixed")


def simulate(
    system: HybridSystem,
    x0,
    t_span,
    *,
    max_jumps: int = 100,
    priority: Priority | str = Priority.JUMP,
    integrator: str = "adaptive",
    dt: float | None = None,
    method="RK45",
    max_step: float = math.inf,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    first_step: float | None = None,
    output_dt: float | None = None,
    control_period: float | None = None,
    control_delay: float = 0.0,
    guard_xtol: float = 1e-12,
    indicator_xtol: float = 1e-9,
    progress=None,
    sink=None,
    chunk_rows: int = 4096,
) -> HybridSolution:
    """Simulate the hybrid system ``system`` from x0 over t_span (HyEQ semantics).

    Parameters
    ----------
    system : HybridSystem
        H = (C, F, D, G) given by ``in_flow_set``, ``flow_map``, ``in_jump_set``,
        ``jump_map`` (and optionally guards and ``feedback``).
    x0 : array_like (n,)
        Initial state x(0, 0), finite.
    t_span : (float, float)
        (t0, t_end) [s], t_end > t0.
    max_jumps : int, default 100
        At most this many jumps are taken; when one more is due the simulation stops
        with ``TerminationCause.MAX_JUMPS`` (the last sample is then in D).
    priority : Priority or {"jump", "flow"}, default Priority.JUMP
        What to do in C n D (see :class:`Priority`).
    integrator : {"adaptive", "fixed"}, default "adaptive"
        "adaptive": a scipy ODE solver with error control and event location.
        "fixed": classical RK4 on the grid t0 + k dt; inputs sampled and held.
    dt : float, optional
        Step of the fixed-step integrator [s]; required for (and only for) "fixed".
        With ``control_period`` it is the largest plant step: each control period is
        cut into ceil(control_period / dt) equal RK4 steps.
    method : str or scipy.integrate.OdeSolver subclass, default "RK45"
        Adaptive solver, as in ``solve_ivp`` ("RK45", "DOP853", "RK23", "Radau", "BDF",
        "LSODA", or a class).
    max_step, rtol, atol, first_step
        Adaptive solver options, as in ``solve_ivp`` (max_step [s], first_step [s];
        atol may be an array of shape (n,), one absolute tolerance per state).
    output_dt : float, optional
        Store samples on the grid t0 + k output_dt (from the dense output) instead of
        at every integrator step; the ends of every interval of flow (pre- and
        post-jump states, the final state) are always stored. Fixed step: output times
        on the plant's grid are stored exactly, others from the RK4 interpolant.
    control_period : float, optional
        Fixed step only: the controller's clock T [s]. ``feedback`` is evaluated at
        t0 + k T and held while the plant is integrated with steps <= dt (two clocks:
        sampled-data control with the plant's trajectory known between samples).
        Default: T = dt (one RK4 step per sample).
    control_delay : float, default 0
        Fixed step only: the command computed at t_k acts from t_k + control_delay
        [s] on (latency; whole or fractional periods). A system that defines
        ``delayed_feedback(t, x, pending)`` is told the commands still to act (see
        :class:`HybridSystem`) and can compensate; otherwise ``feedback`` is used.
    guard_xtol : float, default 1e-12
        Root-finding tolerance when locating guard crossings [s].
    indicator_xtol : float, default 1e-9
        Bisection tolerance when locating events from indicators alone [s].
    progress : callable ``progress(t)``, optional
        Called about every 1/1000 of t_span and at the end (e.g. to update tqdm).
    sink : SampleSink, optional
        Stream the samples to ``sink.write(t, j, x, u)`` in chunks of ``chunk_rows``
        instead of keeping them: the memory of a run is then bounded whatever its
        duration, and the returned solution holds only the last sample (its
        ``jump_indices`` still count the samples of the whole arc, as the sink got them).
    chunk_rows : int, default 4096
        Samples held at a time when streaming (>= 2).

    Returns
    -------
    HybridSolution
        Samples (t, j, x[, u]) with pre- and post-jump states both stored at each jump
        time, jump times, flow lengths, ``termination_cause``, ``success``, ``message``.

    Raises
    ------
    TypeError, ValueError
        For bad arguments (the message names the argument, its value and what was
        expected) and when a map returns an array of the wrong shape.

    Notes
    -----
    The simulator's loop (``blocked`` means "flowing from here is impossible")::

        record (t0, 0, x0)
        if x0 not in C and not in D: stop INITIAL_STATE_OUTSIDE
        loop:
            if t >= t_end: stop T_END               # a jump due exactly at t_end is not taken
            in_C = C(t, x) and not blocked
            if D(t, x) and (priority is JUMP or not in_C):
                if j == max_jumps: stop MAX_JUMPS
                x = G(t, x); j += 1; record (t, j, x)   # same t as the pre-jump sample
                if x not finite: stop NOT_FINITE
                blocked = False; continue
            if not in_C: stop LEFT_FLOW_AND_JUMP_SETS
            flow from (t, x), step by step, storing samples, until the first of:
                t_end;
                x enters D (priority JUMP only): located, the event point is in D;
                x leaves C: located, the event point is just outside C;
                NaN/Inf (stop NOT_FINITE) or solver failure (stop SOLVER_FAILURE)
            record the event point; (t, x) = event point
            if x left C:
                blocked = True
                if the exit is within the event resolution of the start of this flow,
                x is not in D but the start was: flow was impossible from the start
                (priority FLOW at the boundary of C): forget this flow and go back to
                the start, blocked, to jump from there
                elif x not in D: stop LEFT_FLOW_AND_JUMP_SETS

    Event location. Adaptive: with guards (``jump_guards`` / ``flow_guards``), a sign
    change over a step is root-found with Brent's method on the solver's dense output
    to ``guard_xtol`` (jump times to about 1e-12 s, limited by the dense output's
    accuracy); without guards the indicators are checked at every step end and an
    event is located by bisection on the dense output to ``indicator_xtol``. Events
    that start and end inside one step are missed (limit ``max_step``). Fixed step:
    with guards, root finding on the RK4 interpolant; without guards, jumps and exits
    happen at the grid points, up to dt after the true time.

    Cost per step: each guard function once at the step end (``flow_guards =
    jump_guards`` counts once); the indicators only where a guard is on the event
    side or changed sign (the guards are necessary conditions of the events, see
    :class:`HybridSystem`), and at every step end for a set given by its indicator
    alone. Fixed step with ``feedback``: one feedback evaluation per control instant
    (per step without ``control_period``).

    Zeno solutions and zero-length flows: every jump counts toward ``max_jumps``, so
    a Zeno solution (or a jump map that lands in D again) stops with MAX_JUMPS. Every
    pass through the loop jumps, stops, or flows to an event after which the next pass
    jumps or stops; each solver step advances t (or the solver fails). So the loop
    always ends, after at most 2 max_jumps + 2 passes.

    Non-Lipschitz flows (finite-time controllers such as x' = -sign(x) |x|^a): near the
    equilibrium an explicit solver chatters with amplitude ~atol at a steady step
    ~sqrt(atol) (no collapse, but many steps); choose atol per state (an array) at
    the accuracy you need, or use the fixed-step integrator.

    Differences from the HyEQ Toolbox: the horizon in j is "at most max_jumps jumps"
    (the solution may flow on after its last allowed jump); ``success`` is True for
    T_END and MAX_JUMPS (the hybrid time horizon was reached) and False otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> class Timer(HybridSystem):
    ...     def flow_map(self, t, x):
    ...         return np.ones(1)
    ...     def jump_map(self, t, x):
    ...         return np.zeros(1)
    ...     def jump_guards(self, t, x):
    ...         return x - 1.0
    >>> sol = simulate(Timer(), [0.0], (0.0, 3.5))
    >>> np.round(sol.jump_times, 9).tolist(), sol.termination_cause.name
    ([1.0, 2.0, 3.0], 'T_END')
    """
    x = _check_arguments(system, x0, t_span, max_jumps, integrator, dt, max_step, rtol, atol,
                         first_step, output_dt, guard_xtol, indicator_xtol, progress)
    _check_clocks(integrator, dt, control_period, control_delay)
    priority = _check_priority(priority)
    t0, t_end = float(t_span[0]), float(t_span[1])
    n = len(x)
    fixed = integrator == "fixed"
    detector = EventDetector(system, watch_jumps=priority is Priority.JUMP,
                             guard_xtol=guard_xtol, indicator_xtol=indicator_xtol,
                             locate_indicator_events=not fixed)
    capacity = int(min((t_end - t0) / (output_dt or dt), 1e7)) + 16 if fixed else 1024
    trajectory = Trajectory(n, capacity, sink, chunk_rows)
    ticker = Progress(progress, t0, t_end)
    if fixed:
        flow = FixedStepFlow(system, t0, t_end, dt, detector, trajectory,
                             OutputGrid(t0, output_dt), ticker, control_period=control_period,
                             control_delay=control_delay)
    else:
        from pathinvariant.hybrid.adaptive import AdaptiveFlow

        options = {"max_step": max_step, "rtol": rtol, "atol": atol}
        if first_step is not None:
            options["first_step"] = first_step
        flow = AdaptiveFlow(system, _check_method(method), t_end, options, detector,
                            trajectory, OutputGrid(t0, output_dt), ticker)

    t, j = t0, 0
    u = flow.start(t, x) if fixed else None
    trajectory.append(t, j, x, u)
    jump_times: list[float] = []
    jump_indices: list[int] = []
    if not (system.in_flow_set(t, x) or system.in_jump_set(t, x)):
        cause, message = TerminationCause.INITIAL_STATE_OUTSIDE, (
            f"x0 = {np.array2string(x, precision=6)} is neither in the flow set C "
            "nor in the jump set D")
    else:
        blocked = False
        while True:
            if t >= t_end:
                cause, message = TerminationCause.T_END, f"reached t_end = {t_end!r}"
                break
            in_c = not blocked and system.in_flow_set(t, x)
            if system.in_jump_set(t, x) and (priority is Priority.JUMP or not in_c):
                if j >= max_jumps:
                    cause, message = TerminationCause.MAX_JUMPS, (
                        f"max_jumps = {max_jumps} reached: another jump is due at t = {t:.12g}")
                    break
                jump_times.append(t)
                jump_indices.append(trajectory.size - 1)
                x = check_vector("jump_map", system.jump_map(t, x), n, t)
                j += 1
                if fixed:
                    u = flow.after_jump(t, x)
                trajectory.append(t, j, x, u)
                if not all_finite(x):
                    cause, message = TerminationCause.NOT_FINITE, (
                        f"the jump map returned a non-finite state at t = {t:.12g}")
                    break
                blocked = False
                continue
            if not in_c:
                cause, message = TerminationCause.LEFT_FLOW_AND_JUMP_SETS, (
                    f"the state is in neither C nor D at t = {t:.12g} (j = {j})")
                break
            start = (t, x, trajectory.size)
            end: FlowEnd = flow.run(t, x, j)
            if end.kind in ("not_finite", "solver_failure"):
                if not end.recorded:
                    trajectory.append(end.t, j, end.x, end.u)
                cause = (TerminationCause.NOT_FINITE if end.kind == "not_finite"
                         else TerminationCause.SOLVER_FAILURE)
                message = end.message
                break
            t, x = end.t, end.x
            if fixed:
                u = end.u
            trajectory.append(t, j, x, u)
            if end.kind == "exit":
                blocked = True
                if not system.in_jump_set(t, x):
                    t_start, x_start, size = start
                    zero_length = (t - t_start <= end.resolution
                                   and trajectory.size == size + 1)
                    if zero_length and system.in_jump_set(t_start, x_start):
                        trajectory.truncate(size)  # flow was impossible: jump from the start
                        t, x = t_start, x_start  # (u: the one held from the start)
                    else:
                        cause, message = TerminationCause.LEFT_FLOW_AND_JUMP_SETS, (
                            f"the state left the flow set C outside the jump set D at "
                            f"t = {t:.12g} (j = {j})")
                        break
    ticker.finish(trajectory.last_t)
    t_arr, j_arr, x_arr, u_arr = trajectory.arrays()
    if not fixed and system.feedback is not None:
        u_arr = _inputs(system, t_arr, x_arr)
    jumps = np.asarray(jump_times, dtype=float)
    edges = np.concatenate(([t0], jumps, [t_arr[-1]]))
    return HybridSolution(
        t=t_arr, j=j_arr, x=x_arr, u=u_arr, jump_times=jumps,
        jump_indices=np.asarray(jump_indices, dtype=np.int64),
        flow_lengths=np.diff(edges), termination_cause=cause, message=message,
        n_steps=flow.n_steps, nfev=flow.nfev,
    )


def _inputs(system, t: np.ndarray, x: np.ndarray) -> np.ndarray | None:
    """feedback(t[i], x[i]) for every sample; NaN rows where it returns None."""
    rows = [system.feedback(ti, xi) for ti, xi in zip(t, x, strict=True)]
    sizes = {np.size(r) for r in rows if r is not None}
    if not sizes:
        return None
    if len(sizes) > 1:
        raise ValueError(f"feedback returned inputs of different sizes {sorted(sizes)}; "
                         "expected one size")
    u = np.full((len(rows), sizes.pop()), np.nan)
    for i, r in enumerate(rows):
        if r is not None:
            u[i] = np.ravel(r)
    return u


# -- the front door -------------------------------------------------------------------
def _positive(name: str, value, allow_none: bool = False, allow_inf: bool = False):
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} = {value!r}: expected a real number")
    ok = value > 0 and (math.isfinite(value) or (allow_inf and value == math.inf))
    if not ok:
        expected = "a number > 0" if allow_inf else "a finite number > 0"
        raise ValueError(f"{name} = {value!r}: expected {expected}")


def _check_atol(atol, n: int) -> None:
    values = np.asarray(atol)
    if isinstance(atol, bool) or values.dtype.kind not in "iuf":
        raise TypeError(f"atol = {atol!r}: expected a real number or an array of them")
    if values.shape not in ((), (n,)):
        raise ValueError(f"atol has shape {values.shape}: expected a scalar or shape ({n},) "
                         "like x0")
    if not (np.isfinite(values).all() and (values > 0).all()):
        raise ValueError(f"atol = {atol!r}: expected finite values > 0")


def _check_arguments(system, x0, t_span, max_jumps, integrator, dt, max_step, rtol, atol,
                     first_step, output_dt, guard_xtol, indicator_xtol, progress):
    if not isinstance(system, HybridSystem):
        raise TypeError(f"system = {system!r}: expected a HybridSystem instance")
    try:
        x = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"x0 = {x0!r}: expected a 1-D array of real numbers") from None
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"x0 has shape {x.shape}: expected a non-empty 1-D array")
    if not np.isfinite(x).all():
        raise ValueError(f"x0 = {x0!r}: expected finite values")
    try:
        t0, t_end = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise TypeError(f"t_span = {t_span!r}: expected a pair (t0, t_end) of numbers") from None
    if not (math.isfinite(t0) and math.isfinite(t_end) and t_end > t0):
        raise ValueError(f"t_span = {t_span!r}: expected finite t0 < t_end")
    if isinstance(max_jumps, bool) or not isinstance(max_jumps, numbers.Integral):
        raise TypeError(f"max_jumps = {max_jumps!r}: expected an integer")
    if max_jumps < 0:
        raise ValueError(f"max_jumps = {max_jumps!r}: expected an integer >= 0")
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r}: expected one of {INTEGRATORS}")
    if integrator == "fixed":
        if dt is None:
            raise ValueError("dt = None: integrator='fixed' needs a step dt > 0 [s]")
        _positive("dt", dt)
        _positive("output_dt", output_dt, allow_none=True)
        if system.feedback is not None and system.flow_map_with_input is None:
            raise ValueError(f"{type(system).__name__} defines feedback but not "
                             "flow_map_with_input(t, x, u), which integrator='fixed' needs "
                             "to hold u over a step")
    else:
        if dt is not None:
            raise ValueError(f"dt = {dt!r}: only used with integrator='fixed'; "
                             "use max_step or first_step with integrator='adaptive'")
        _positive("max_step", max_step, allow_inf=True)
        _positive("rtol", rtol)
        _check_atol(atol, len(x))
        _positive("first_step", first_step, allow_none=True)
        _positive("output_dt", output_dt, allow_none=True)
    _positive("guard_xtol", guard_xtol)
    _positive("indicator_xtol", indicator_xtol)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress = {progress!r}: expected a callable progress(t) or None")
    return x


def _check_clocks(integrator, dt, control_period, control_delay) -> None:
    fixed = integrator == "fixed"
    if control_period is not None:
        if not fixed:
            raise ValueError(f"control_period = {control_period!r}: only used with "
                             "integrator='fixed' (the adaptive integrator evaluates the "
                             "feedback continuously)")
        _positive("control_period", control_period)
        if control_period < dt * (1.0 - 1e-12):
            raise ValueError(f"control_period = {control_period!r}: expected >= dt = {dt!r} "
                             "(dt is the largest plant step inside a control period)")
    if isinstance(control_delay, bool) or not isinstance(control_delay, numbers.Real):
        raise TypeError(f"control_delay = {control_delay!r}: expected a real number [s]")
    if not (math.isfinite(control_delay) and control_delay >= 0):
        raise ValueError(f"control_delay = {control_delay!r}: expected a finite number >= 0 [s]")
    if control_delay > 0 and not fixed:
        raise ValueError(f"control_delay = {control_delay!r}: only used with integrator='fixed'")


def _check_priority(priority) -> Priority:
    if isinstance(priority, Priority):
        return priority
    if isinstance(priority, str):
        for p in Priority:
            if priority.lower() in (p.value, p.name.lower()):
                return p
    raise ValueError(f"priority = {priority!r}: expected Priority.JUMP, Priority.FLOW, "
                     "'jump' or 'flow'")


def _check_method(method):
    from scipy import integrate

    if isinstance(method, str):
        if method not in SOLVERS:
            raise ValueError(f"method = {method!r}: expected one of {SOLVERS} or an "
                             "OdeSolver subclass")
        return getattr(integrate, method)
    if isinstance(method, type) and issubclass(method, integrate.OdeSolver):
        return method
    raise TypeError(f"method = {method!r}: expected a solver name or an OdeSolver subclass")
