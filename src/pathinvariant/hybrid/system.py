"""The hybrid-system interface H = (C, F, D, G) and the priority rule in C n D.

A hybrid system (Goebel, Sanfelice, Teel; the paper's eq. (model:generalhybridsystem))

    x' = F(t, x)    for x in C      (flow)
    x+ = G(t, x)    for x in D      (jump)

is described by subclassing :class:`HybridSystem`. The indicator functions
``in_flow_set`` / ``in_jump_set`` are the mathematics; the optional signed guards are
*witness functions* (as in Drake) that let the simulator locate events exactly.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

__all__ = ["HybridSystem", "Priority"]


class Priority(Enum):
    """What a solution does at a point of C n D (the HyEQ Toolbox's ``rule``).

    JUMP
        Jump whenever the state is in D (HyEQ ``rule = 1``, the default).
    FLOW
        Flow while flowing is possible; jump only when the state is in D and is not
        in C, or is on the boundary of C and about to leave it (HyEQ ``rule = 2``).
    """

    JUMP = "jump"
    FLOW = "flow"


class HybridSystem:
    """Base class of a hybrid system H = (C, F, D, G) with hybrid time (t, j).

    Subclass it and define ``flow_map`` and, if the system jumps, ``jump_map`` and
    ``in_jump_set``; ``in_flow_set`` defaults to "everywhere". A system should be
    immutable: the simulator only ever changes the state.

    Required / overridable methods
    ------------------------------
    flow_map(t, x) -> ndarray (n,)
        F, the flow map [state units / s].
    jump_map(t, x) -> ndarray (n,)
        G, the jump map.
    in_flow_set(t, x) -> bool
        Indicator of the flow set C (a closed set). Default: all ``flow_guards <= 0``
        when ``flow_guards`` is defined, else True (C = whole space).
    in_jump_set(t, x) -> bool
        Indicator of the jump set D (a closed set). Default: any ``jump_guards >= 0``
        when ``jump_guards`` is defined, else False (D empty).

    Optional hooks (leave them ``None`` when not used)
    --------------------------------------------------
    jump_guards(t, x) -> ndarray (k,)
        Signed witness functions for jumps: a jump is due where one of them reaches
        >= 0 from below. The simulator locates that time by root finding on the
        solver's dense output (<= 1e-9 s) and then asks ``in_jump_set``.
    flow_guards(t, x) -> ndarray (k,)
        Signed witness functions for leaving C: the state leaves C where one of them
        becomes > 0 (from <= 0); located the same way, confirmed by ``in_flow_set``.
    feedback(t, x) -> ndarray (m,) or None
        A controller u = kappa(t, x). With it, define ``flow_map_with_input(t, x, u)``;
        ``flow_map(t, x)`` then defaults to ``flow_map_with_input(t, x, feedback(t, x))``
        (continuous feedback, used by the adaptive integrator), while the fixed-step
        integrator evaluates ``feedback`` once per step and holds u (sampled data).
        The simulator records u in ``HybridSolution.u``.
    flow_map_with_input(t, x, u) -> ndarray (n,)
        F(x, u), the flow map with the input given.
    flow_held(t, x, u, h, steps) -> ndarray (n,)
        The state after ``steps`` classical RK4 steps of length h on
        ``flow_map_with_input`` with u held (the system's own fused integrator, in
        plain floats; equal to the generic step to rounding). The fixed-step
        integrator uses it between stops where no event is located inside a step
        (``sampled_sets``).
    delayed_feedback(t, x, pending) -> ndarray (m,)
        The controller when its commands act only after a latency (``simulate(...,
        control_delay=d)``): ``pending`` is a tuple of ``(t_start, t_stop, u)``, the
        commands already issued that will act on [t, t + d), in order; the command
        returned acts from t + d. Lets a controller predict its plant over its own
        latency. Without it, ``feedback(t, x)`` is used (uncompensated latency).

    Attributes
    ----------
    sampled_sets : bool
        False (default): C and D are sets of the continuous-time state; the simulator
        locates where the solution enters D or leaves C inside a step. True: C and D
        are decided by the system's digital controller at its control instants (a
        supervisor running at the tick rate): the fixed-step integrator checks them
        there only, and between instants the state flows whatever the guards say. The
        adaptive integrator (continuous feedback, no instants) ignores it.

    Notes
    -----
    Guards and indicators must agree: the indicators decide, the guards only locate.
    Write D and C as closed sets that overlap at their common boundary (for example
    C = {h >= 0}, D = {h <= 0, v <= 0} for a bouncing ball), as the HyEQ Toolbox
    expects; an event located by root finding lies within 1e-12 s of the boundary.

    The contract that lets the simulator skip the indicators: guards are necessary
    conditions of the events,

        x in D            implies  some jump_guards(t, x) >= 0,
        all flow_guards(t, x) <= 0  implies  x in C.

    The simulator evaluates each guard function once per step end and calls
    ``in_jump_set`` / ``in_flow_set`` only where a guard is on the event side
    (>= 0 for jumps, > 0 for leaving C) or has changed sign; the indicators then
    decide (D may be smaller than {some guard >= 0}, C larger than {all <= 0}).
    The default indicators are exactly these guard tests. A set given by indicators
    alone (no guards) costs one indicator call per step.

    When C is the closure of the complement of D, C = {all g <= 0} for the jump
    guards g, say so with ``flow_guards = jump_guards`` (in the class body): the
    simulator recognises the same function and evaluates it once per step for both.

    Examples
    --------
    >>> import numpy as np
    >>> class Ball(HybridSystem):
    ...     def flow_map(self, t, x):
    ...         return np.array([x[1], -9.81])
    ...     def jump_map(self, t, x):
    ...         return np.array([0.0, -0.8 * x[1]])
    ...     def in_flow_set(self, t, x):
    ...         return x[0] >= 0
    ...     def in_jump_set(self, t, x):
    ...         return x[0] <= 0 and x[1] <= 0
    ...     def jump_guards(self, t, x):
    ...         return np.array([-x[0]])
    >>> bool(Ball().in_jump_set(0.0, np.array([0.0, -1.0])))
    True
    """

    #: optional signed witness functions of D, ``(t, x) -> ndarray (k,)``
    jump_guards = None
    #: optional signed witness functions of leaving C, ``(t, x) -> ndarray (k,)``
    flow_guards = None
    #: optional controller, ``(t, x) -> ndarray (m,) or None``
    feedback = None
    #: optional flow map with the input given, ``(t, x, u) -> ndarray (n,)``
    flow_map_with_input = None
    #: optional controller told its pending commands, ``(t, x, pending) -> ndarray (m,)``
    delayed_feedback = None
    #: optional fused flow under a held input, ``(t, x, u, h, steps) -> ndarray (n,)``
    flow_held = None
    #: C and D decided at the control instants only (see the class docstring)
    sampled_sets = False

    def flow_map(self, t: float, x: np.ndarray) -> np.ndarray:
        """F(t, x); by default ``flow_map_with_input(t, x, feedback(t, x))``."""
        if self.feedback is None or self.flow_map_with_input is None:
            raise NotImplementedError(
                f"{type(self).__name__} must define flow_map(t, x), or both "
                "feedback(t, x) and flow_map_with_input(t, x, u)"
            )
        return self.flow_map_with_input(t, x, self.feedback(t, x))

    def jump_map(self, t: float, x: np.ndarray) -> np.ndarray:
        """G(t, x); a system that can be in D must define it."""
        raise NotImplementedError(
            f"{type(self).__name__} is in its jump set at t = {t:.12g} but defines no jump_map"
        )

    def in_flow_set(self, t: float, x: np.ndarray) -> bool:
        """Indicator of C; see the class docstring for the default."""
        if self.flow_guards is None:
            return True
        return bool(np.all(np.asarray(self.flow_guards(t, x)) <= 0.0))

    def in_jump_set(self, t: float, x: np.ndarray) -> bool:
        """Indicator of D; see the class docstring for the default."""
        if self.jump_guards is None:
            return False
        return bool(np.any(np.asarray(self.jump_guards(t, x)) >= 0.0))
