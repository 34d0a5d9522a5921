"""Event detection and location within one integrator step (simulator internal).

Two kinds of event end an interval of flow: a *jump event* (the state enters the jump
set D; watched under ``Priority.JUMP`` only) and an *exit event* (the state leaves the
flow set C). Each is detected at the end of every step and, when detected, located
inside the step on the integrator's continuous extension ``x(t)``:

- with signed guards (witness functions): a guard that changes sign over the step is
  root-found with Brent's method to ``guard_xtol`` and the root is then moved, by at
  most a few ``guard_xtol``, to the side where the event holds; the indicator function
  must confirm the event there, otherwise it was a false alarm and flow goes on;
- from the indicator functions alone: bisection on ``x(t)`` to ``indicator_xtol``
  (or no location at all, the event being put at the step end, for the fixed-step
  integrator: ``locate_indicator_events=False``).

A guard that is already >= 0 at the start of a step (for instance a bouncing ball
that has just bounced, -h = 0) cannot show a sign change; then the indicator at the
step end is consulted, and a detected event is located by bisection (refined by root
finding where a guard does change sign inside the bisection bracket).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pathinvariant.hybrid.system import HybridSystem

__all__ = ["Event", "EventDetector"]

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Event:
    """A located event: ``kind`` is "jump" (x in D) or "exit" (x left C)."""

    t: float
    x: np.ndarray
    kind: str
    resolution: float  # bound on |t - true event time| [s]


def _guard_vector(guards, t, x) -> np.ndarray:
    g = np.asarray(guards(t, x), dtype=float)
    return g if g.ndim == 1 else np.atleast_1d(g)


def _same_function(a, b) -> bool:
    """a and b are one function: the same object, or methods of one function and object."""
    if a is b:
        return True
    func_a, func_b = getattr(a, "__func__", None), getattr(b, "__func__", None)
    return (func_a is not None and func_a is func_b
            and getattr(a, "__self__", None) is getattr(b, "__self__", None))


def _none_reached(g: np.ndarray, strict: bool) -> bool:
    """True when no guard is >= 0 (> 0 when strict): then no event is possible.

    A plain-float max (small k: cheaper than numpy reductions); a NaN first entry
    makes the max NaN and the answer False, so the full test decides then (NaN
    guards never trigger an event there either).
    """
    values = g.tolist() if g.ndim == 1 else g.ravel().tolist()
    if not values:
        return True
    top = max(values)
    return top <= 0.0 if strict else top < 0.0


class EventDetector:
    """Watches an interval of flow for the first jump event and the first exit event.

    Parameters
    ----------
    system : HybridSystem
    watch_jumps : bool
        Detect entries into D (``Priority.JUMP``); under ``Priority.FLOW`` only exits
        from C end a flow.
    guard_xtol : float
        Root-finding tolerance on guards [s].
    indicator_xtol : float
        Bisection tolerance on indicators [s].
    locate_indicator_events : bool
        False puts events found from indicators alone (no guards) at step ends
        (fixed-step integrator); guard events are always located.
    """

    def __init__(self, system, watch_jumps: bool, guard_xtol: float, indicator_xtol: float,
                 locate_indicator_events: bool = True) -> None:
        self.system = system
        self.watch_jumps = watch_jumps
        self.jump_guards = system.jump_guards if watch_jumps else None
        self.flow_guards = system.flow_guards
        # C given by the very function that gives D (C = closure of the complement of D,
        # written flow_guards = jump_guards): one evaluation per step serves both.
        self.shared_guards = (self.jump_guards is not None
                              and _same_function(self.flow_guards, self.jump_guards))
        self.guard_xtol = guard_xtol
        # Skip the indicator calls where C is everything / D is empty (the defaults).
        self.d_empty = (system.jump_guards is None
                        and type(system).in_jump_set is HybridSystem.in_jump_set)
        self.c_everything = (system.flow_guards is None
                             and type(system).in_flow_set is HybridSystem.in_flow_set)
        self.indicator_xtol = indicator_xtol
        self.locate_indicator_events = locate_indicator_events
        self._g = None  # jump-guard values at the start of the current step
        self._f = None  # flow-guard values at the start of the current step

    # -- predicates: True where the event holds ------------------------------------
    def _in_d(self, t, x) -> bool:
        return bool(self.system.in_jump_set(t, x))

    def _out_of_c(self, t, x) -> bool:
        return not self.system.in_flow_set(t, x)

    def start(self, t: float, x: np.ndarray) -> None:
        """Begin a new interval of flow at (t, x)."""
        if self.jump_guards is not None:
            self._g = _guard_vector(self.jump_guards, t, x)
        if self.flow_guards is not None:
            self._f = self._g if self.shared_guards else _guard_vector(self.flow_guards, t, x)

    def check(self, t_a: float, t_b: float, x_b: np.ndarray,
              dense: Callable[[], Callable[[float], np.ndarray]]) -> Event | None:
        """Look for the first event in the step [t_a, t_b] that ended at x_b.

        ``dense()`` returns the step's continuous extension x(t) (built only if needed).
        Returns the earliest located event, or None (then the step is accepted as flow).

        Each guard function is called once at the step end (once in all when
        ``flow_guards`` is ``jump_guards``); where no guard has reached the event side
        (all jump guards < 0, all flow guards <= 0) nothing else is evaluated, since
        the guards are necessary conditions of the events (see :class:`HybridSystem`).
        """
        jump = None
        g_b = None
        if self.watch_jumps and not self.d_empty:
            if self.jump_guards is not None:
                g_b = _guard_vector(self.jump_guards, t_b, x_b)
                if _none_reached(g_b, False):
                    self._g = g_b
                    if self.shared_guards:  # all < 0: no flow guard > 0 either
                        self._f = g_b
                        return None
                else:
                    jump = self._with_guards(self.jump_guards, self._g, g_b, False,
                                             self._in_d, "jump", t_a, t_b, x_b, dense)
                    self._g = g_b
            else:
                jump = self._with_indicator(self._in_d, "jump", t_a, t_b, x_b, dense)
        if jump is not None:
            # Only an exit clearly before the jump matters (at the jump x is in D):
            # look for one on the step truncated just before the jump.
            t_b = max(t_a, jump.t - 2.0 * jump.resolution)
            if t_b == t_a:
                return jump
            x_b = dense()(t_b)
            g_b = None  # the guards at the end of the step do not hold at the new t_b
        if self.c_everything:
            return jump
        if self.flow_guards is not None:
            if self.shared_guards and g_b is not None:
                f_b = g_b
            else:
                f_b = _guard_vector(self.flow_guards, t_b, x_b)
            leave = None
            if not _none_reached(f_b, True):
                leave = self._with_guards(self.flow_guards, self._f, f_b, True,
                                          self._out_of_c, "exit", t_a, t_b, x_b, dense)
            self._f = f_b
        else:
            leave = self._with_indicator(self._out_of_c, "exit", t_a, t_b, x_b, dense)
        return jump if leave is None else leave

    def at_instant(self, t: float, x: np.ndarray) -> str | None:
        """The event at a sampling instant, for sets decided there only
        (``sampled_sets``): "jump" (x in D, watched), "exit" (x not in C) or None.
        Each guard function is evaluated once; the indicators only where a guard is
        on the event side."""
        g = None
        if self.watch_jumps and not self.d_empty:
            if self.jump_guards is not None:
                g = _guard_vector(self.jump_guards, t, x)
                if not _none_reached(g, False) and self._in_d(t, x):
                    return "jump"
            elif self._in_d(t, x):
                return "jump"
        if self.c_everything:
            return None
        if self.flow_guards is not None:
            f = g if (self.shared_guards and g is not None) else _guard_vector(
                self.flow_guards, t, x)
            if _none_reached(f, True):
                return None
        return "exit" if self._out_of_c(t, x) else None

    # -- location ---------------------------------------------------------------------
    def _with_indicator(self, holds, kind, t_a, t_b, x_b, dense) -> Event | None:
        if not holds(t_b, x_b):
            return None
        if not self.locate_indicator_events:
            return Event(t_b, x_b, kind, t_b - t_a)
        x_of = dense()
        _, t_hi = _bisect(lambda t: holds(t, x_of(t)), t_a, t_b, self.indicator_xtol)
        return Event(t_hi, x_b if t_hi == t_b else x_of(t_hi), kind, self.indicator_xtol)

    def _with_guards(self, guards, g_a, g_b, strict, holds, kind, t_a, t_b, x_b,
                     dense) -> Event | None:
        crossed = _crossed(g_a, g_b, strict)
        if crossed.any():
            x_of = dense()
            roots = sorted(
                _guard_root(guards, x_of, i, t_a, t_b, strict, self.guard_xtol)
                for i in np.flatnonzero(crossed)
            )
            for r in roots:
                x_r = x_of(r)
                if holds(r, x_r):
                    return Event(r, x_r, kind, self.guard_xtol)
        stuck = (g_a > 0) & (g_b > 0) if strict else (g_a >= 0) & (g_b >= 0)
        if stuck.any() and holds(t_b, x_b):
            # No sign change to root-find: bisect on the indicator, then refine.
            x_of = dense()
            t_lo, t_hi = _bisect(lambda t: holds(t, x_of(t)), t_a, t_b, self.indicator_xtol)
            x_lo, x_hi = x_of(t_lo), x_of(t_hi)
            inner = _crossed(_guard_vector(guards, t_lo, x_lo),
                             _guard_vector(guards, t_hi, x_hi), strict)
            for i in np.flatnonzero(inner):
                r = _guard_root(guards, x_of, i, t_lo, t_hi, strict, self.guard_xtol)
                x_r = x_of(r)
                if holds(r, x_r):
                    return Event(r, x_r, kind, self.guard_xtol)
            return Event(t_hi, x_hi, kind, self.indicator_xtol)
        return None


def _crossed(g_a: np.ndarray, g_b: np.ndarray, strict: bool) -> np.ndarray:
    """Guards that reach >= 0 from < 0 (jump) or > 0 from <= 0 (strict, leaving C)."""
    if strict:
        return (g_a <= 0) & (g_b > 0)
    return (g_a < 0) & (g_b >= 0)


def _guard_root(guards, x_of, i, t_a, t_b, strict, xtol) -> float:
    """Time in [t_a, t_b] where guard i crosses, on the event side, within ~xtol."""

    def g(t):
        return _guard_vector(guards, t, x_of(t))[i]

    g_a, g_b = g(t_a), g(t_b)  # on x(t), which may differ from the step's ends by rounding
    if (g_a > 0) if strict else (g_a >= 0):
        return t_a
    if (g_b <= 0) if strict else (g_b < 0):
        return t_b
    from scipy.optimize import brentq  # only where an event is located

    r = brentq(g, t_a, t_b, xtol=xtol, rtol=4 * _EPS)
    step = xtol
    # Move onto the event side (g >= 0, or g > 0 when strict); t_b is on it.
    while r < t_b and ((g(r) <= 0) if strict else (g(r) < 0)):
        r = min(r + step, t_b)
        step *= 2
    return r


def _bisect(holds, t_lo: float, t_hi: float, xtol: float) -> tuple[float, float]:
    """Shrink [t_lo, t_hi] (holds(t_hi) True) to width <= xtol around a switch to True."""
    while t_hi - t_lo > xtol:
        mid = 0.5 * (t_lo + t_hi)
        if not t_lo < mid < t_hi:
            break
        if holds(mid):
            t_hi = mid
        else:
            t_lo = mid
    return t_lo, t_hi
