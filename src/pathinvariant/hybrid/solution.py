"""The result of a hybrid simulation: a hybrid arc sampled on its hybrid time domain."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

__all__ = ["HybridSolution", "TerminationCause"]


class TerminationCause(Enum):
    """Why a simulation stopped (the HyEQ Toolbox's ``TerminationCause``)."""

    #: t reached the end of t_span.
    T_END = "t_end"
    #: a jump was due but max_jumps jumps had already been taken.
    MAX_JUMPS = "max_jumps"
    #: the state left C without being in D: the solution cannot be continued.
    LEFT_FLOW_AND_JUMP_SETS = "left_flow_and_jump_sets"
    #: the state, the flow map or the jump map became NaN or infinite.
    NOT_FINITE = "not_finite"
    #: the ODE solver failed (e.g. required step size below the spacing of floats).
    SOLVER_FAILURE = "solver_failure"
    #: x0 is neither in C nor in D.
    INITIAL_STATE_OUTSIDE = "initial_state_outside"

    @property
    def success(self) -> bool:
        """True when the solution reached its hybrid time horizon (t_span end or
        max_jumps), False when it stopped for a failure."""
        return self in (TerminationCause.T_END, TerminationCause.MAX_JUMPS)


@dataclass(frozen=True, repr=False, eq=False)
class HybridSolution:
    """A solution (hybrid arc) sampled at hybrid times (t[i], j[i]).

    At each jump the pre-jump and the post-jump states are both stored, at the same t,
    with j incremented by one: ``t[i] == t[i + 1]`` and ``j[i + 1] == j[i] + 1``.

    Attributes
    ----------
    t : ndarray (N,)
        Ordinary time [s], non-decreasing.
    j : ndarray (N,) of int
        Jump counter.
    x : ndarray (N, n)
        State.
    u : ndarray (N, m) or None
        Input recorded when the system defines ``feedback`` (None otherwise; rows where
        ``feedback`` returned None hold NaN). Adaptive integrator: ``feedback(t[i], x[i])``.
        Fixed step: the value held on the step that starts at sample i; at the last
        sample of a flow interval (pre-jump, final), the value held on the step that
        ended there.
    jump_times : ndarray (J,)
        Times of the jumps [s].
    jump_indices : ndarray (J,) of int
        Index of each pre-jump sample (the post-jump sample follows it).
    flow_lengths : ndarray (J + 1,)
        Length of each interval of flow [s] (zero-length intervals included).
    termination_cause : TerminationCause
    success : bool
        ``termination_cause.success``.
    message : str
        Human-readable reason for the termination.
    n_steps : int
        Integrator steps taken (accepted steps; fixed step: RK4 steps).
    nfev : int
        Flow-map evaluations by the integrator.
    """

    t: np.ndarray
    j: np.ndarray
    x: np.ndarray
    u: np.ndarray | None
    jump_times: np.ndarray
    jump_indices: np.ndarray
    flow_lengths: np.ndarray
    termination_cause: TerminationCause
    message: str
    n_steps: int = 0
    nfev: int = 0
    success: bool = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "success", self.termination_cause.success)

    @property
    def jump_count(self) -> int:
        """Number of jumps J."""
        return len(self.jump_times)

    @property
    def t_final(self) -> float:
        """Last time [s]."""
        return float(self.t[-1])

    @property
    def x_final(self) -> np.ndarray:
        """Last state."""
        return self.x[-1]

    def __repr__(self) -> str:
        return (
            f"HybridSolution({len(self.t)} samples, t in [{self.t[0]:.6g}, {self.t[-1]:.6g}], "
            f"{self.jump_count} jumps, {self.termination_cause.name}, success={self.success})"
        )


class Trajectory:
    """Growable preallocated buffers for (t, j, x[, u]) samples (simulator internal)."""

    def __init__(self, n: int, capacity: int = 1024) -> None:
        self.n = n
        self.size = 0
        self._t = np.empty(capacity)
        self._j = np.empty(capacity, dtype=np.int64)
        self._x = np.empty((capacity, n))
        self._u: np.ndarray | None = None
        self._u_row: tuple | None = None  # shape (m,) of u once it has been stored

    def _grow(self, needed: int) -> None:
        capacity = max(2 * len(self._t), needed)
        s = self.size
        t, j = np.empty(capacity), np.empty(capacity, dtype=np.int64)
        x = np.empty((capacity, self.n))
        t[:s], j[:s], x[:s] = self._t[:s], self._j[:s], self._x[:s]
        self._t, self._j, self._x = t, j, x
        if self._u is not None:
            u = np.full((capacity, self._u.shape[1]), np.nan)
            u[:s] = self._u[:s]
            self._u = u

    def append(self, t: float, j: int, x: np.ndarray, u=None) -> None:
        """Store one sample (u only for fixed-step runs of systems with feedback)."""
        i = self.size
        if i == len(self._t):
            self._grow(i + 1)
        self._t[i] = t
        self._j[i] = j
        self._x[i] = x
        if u is not None:
            if type(u) is np.ndarray and u.shape == self._u_row:
                self._u[i] = u  # the usual case: a float array of the size seen before
            else:
                self._store_u(i, u)
        self.size = i + 1

    def extend(self, t: np.ndarray, j: int, x: np.ndarray) -> None:
        """Store several samples of one flow interval; x has shape (len(t), n)."""
        k = len(t)
        if k == 0:
            return
        i = self.size
        if i + k > len(self._t):
            self._grow(i + k)
        self._t[i : i + k] = t
        self._j[i : i + k] = j
        self._x[i : i + k] = x
        self.size = i + k

    def _store_u(self, i: int, u) -> None:
        u = np.ravel(np.asarray(u, dtype=float))
        if self._u is None:
            self._u = np.full((len(self._t), u.size), np.nan)
            self._u_row = (u.size,)
        if u.size != self._u.shape[1]:
            raise ValueError(
                f"feedback returned an input of size {u.size} at sample {i}; "
                f"expected size {self._u.shape[1]} as before"
            )
        self._u[i] = u

    def truncate(self, size: int) -> None:
        """Forget the samples from index ``size`` on."""
        if self._u is not None:
            self._u[size : self.size] = np.nan
        self.size = size

    @property
    def last_t(self) -> float:
        return float(self._t[self.size - 1])

    def arrays(self):
        """Copies (t, j, x, u) trimmed to the stored samples; u None if never stored."""
        s = self.size
        u = None if self._u is None else self._u[:s].copy()
        return self._t[:s].copy(), self._j[:s].copy(), self._x[:s].copy(), u
