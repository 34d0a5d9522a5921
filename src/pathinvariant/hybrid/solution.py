"""The result of a hybrid simulation: a hybrid arc sampled on its hybrid time domain."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

import numpy as np

__all__ = ["HybridSolution", "TerminationCause", "SampleSink"]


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


class SampleSink(Protocol):
    """Where a streaming :class:`Trajectory` sends its samples, a chunk at a time."""

    def write(self, t: np.ndarray, j: np.ndarray, x: np.ndarray, u: np.ndarray | None) -> None:
        """Take the samples (t (k,), j (k,), x (k, n), u (k, m) or None), in order;
        they are final (never truncated afterwards) and the arrays are not kept by the
        trajectory (copy what must outlive the call)."""


class Trajectory:
    """Growable preallocated buffers for (t, j, x[, u]) samples (simulator internal).

    ``size`` counts every sample stored since the start. With a ``sink`` the buffers
    hold one chunk of ``chunk_rows`` samples: when they are full, all samples but the last go to the
    sink (the last stays for ``last_t`` and for ``truncate``, which the simulator only
    uses to forget the sample it has just stored), and :meth:`arrays` sends the rest and
    returns the last sample alone.
    """

    def __init__(self, n: int, capacity: int = 1024, sink: SampleSink | None = None,
                 chunk_rows: int = 4096) -> None:
        self.sink = sink
        if sink is not None:
            if isinstance(chunk_rows, bool) or not isinstance(chunk_rows, int) or (
                    chunk_rows < 2):
                raise ValueError(f"chunk_rows = {chunk_rows!r}: expected an integer >= 2")
            capacity = chunk_rows  # the simulator's estimate of the whole run is not used
        self.n = n
        self.size = 0
        self.base = 0  # index (in the whole arc) of the first sample in the buffers
        self._sent = 0  # samples given to the sink
        self._t = np.empty(capacity)
        self._j = np.empty(capacity, dtype=np.int64)
        self._x = np.empty((capacity, n))
        self._u: np.ndarray | None = None
        self._u_row: tuple | None = None  # shape (m,) of u once it has been stored

    def _make_room(self, needed: int) -> None:
        """Room for ``needed`` samples in the buffers (counted from their start)."""
        if self.sink is not None:
            extra = needed - (self.size - self.base)  # samples about to be stored
            self._flush(keep=1)
            needed = self.size - self.base + extra
            if needed <= len(self._t):
                return
        capacity = max(2 * len(self._t), needed)
        s = self.size - self.base
        t, j = np.empty(capacity), np.empty(capacity, dtype=np.int64)
        x = np.empty((capacity, self.n))
        t[:s], j[:s], x[:s] = self._t[:s], self._j[:s], self._x[:s]
        self._t, self._j, self._x = t, j, x
        if self._u is not None:
            u = np.full((capacity, self._u.shape[1]), np.nan)
            u[:s] = self._u[:s]
            self._u = u

    def _flush(self, keep: int) -> None:
        """Send the buffered samples but the last ``keep`` (>= 1) to the sink."""
        s = self.size - self.base
        k = s - keep
        if k <= 0:
            return
        self.sink.write(self._t[:k], self._j[:k], self._x[:k],
                        None if self._u is None else self._u[:k])
        self._t[:keep], self._j[:keep], self._x[:keep] = self._t[k:s], self._j[k:s], self._x[k:s]
        if self._u is not None:
            self._u[:keep] = self._u[k:s]
            self._u[keep:] = np.nan
        self.base += k
        self._sent = self.base

    def append(self, t: float, j: int, x: np.ndarray, u=None) -> None:
        """Store one sample (u only for fixed-step runs of systems with feedback)."""
        i = self.size - self.base
        if i == len(self._t):
            self._make_room(i + 1)
            i = self.size - self.base
        self._t[i] = t
        self._j[i] = j
        self._x[i] = x
        if u is not None:
            if type(u) is np.ndarray and u.shape == self._u_row:
                self._u[i] = u  # the usual case: a float array of the size seen before
            else:
                self._store_u(i, u)
        self.size += 1

    def extend(self, t: np.ndarray, j: int, x: np.ndarray) -> None:
        """Store several samples of one flow interval; x has shape (len(t), n)."""
        k = len(t)
        if k == 0:
            return
        piece = len(self._t) - 1  # streaming: what fits beside the sample kept back
        if self.sink is not None and k > piece:
            for a in range(0, k, piece):
                self.extend(t[a : a + piece], j, x[a : a + piece])
            return
        i = self.size - self.base
        if i + k > len(self._t):
            self._make_room(i + k)
            i = self.size - self.base
        self._t[i : i + k] = t
        self._j[i : i + k] = j
        self._x[i : i + k] = x
        self.size += k

    def _store_u(self, i: int, u) -> None:
        u = np.ravel(np.asarray(u, dtype=float))
        if self._u is None:
            self._u = np.full((len(self._t), u.size), np.nan)
            self._u_row = (u.size,)
        if u.size != self._u.shape[1]:
            raise ValueError(
                f"feedback returned an input of size {u.size} at sample {self.base + i}; "
                f"expected size {self._u.shape[1]} as before"
            )
        self._u[i] = u

    def truncate(self, size: int) -> None:
        """Forget the samples from index ``size`` on (only samples still buffered)."""
        if size < self._sent:
            raise RuntimeError(f"cannot forget sample {size}: samples before {self._sent} "
                               "were already streamed")
        if self._u is not None:
            self._u[size - self.base : self.size - self.base] = np.nan
        self.size = size

    @property
    def last_t(self) -> float:
        return float(self._t[self.size - self.base - 1])

    def arrays(self):
        """Copies (t, j, x, u) trimmed to the stored samples; u None if never stored.

        Streaming: every sample goes to the sink and the last one is returned alone.
        """
        if self.sink is not None and self.size > self._sent:
            self._flush(keep=1)
            self.sink.write(self._t[:1], self._j[:1], self._x[:1],
                            None if self._u is None else self._u[:1])
            self._sent = self.size
        s = self.size - self.base
        u = None if self._u is None else self._u[:s].copy()
        return self._t[:s].copy(), self._j[:s].copy(), self._x[:s].copy(), u
