"""The measurements of a run: one trajectory table and one typed :class:`Metrics` record.

A run of Algorithm 1 is one hybrid solution of the closed loop, whatever its start
(Theorem 1: a start that meets Lemma 1 begins in kappa_0 and never jumps). Everything
here is computed after the simulation, in batch, from the stored samples:

- :func:`trajectory_table`: one row per sample, the columns of :data:`COLUMNS`;
- :func:`measure`: the :class:`Metrics` of the run, each field with its unit and its
  definition (``Metrics.describe()`` lists them).

The verdict is taken from the whole run, never from its last sample: ``converged``
means the distance settled to within ``capture_tolerance`` and stayed there, in
kappa_0, over the *final window* (the last 10 % of the run and at least 5 s, or the
whole run when it is shorter), see :func:`final_window_start`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["COLUMNS", "CAPTURE_TOLERANCE", "Metrics", "measure", "measure_chunks",
           "trajectory_table", "table_rows", "arc_skeleton", "settle_time",
           "final_window_start",
           "at_and_between_samples", "distance_to_polyline"]

#: distance [m] below which the car counts as on the path
CAPTURE_TOLERANCE = 1e-6

#: the columns of trajectory.csv (and of :func:`trajectory_table`)
COLUMNS = ("t", "j", "q", "x1", "x2", "x3", "x4", "x5", "x6", "v", "omega", "distance",
           "xi1", "xi2", "xi3", "eta1", "eta2", "eta3", "eta2_ref", "u1", "u2",
           "obstacle_clearance")


def settle_time(t: np.ndarray, distance: np.ndarray, tolerance: float, start: int = 0):
    """The first time at or after sample ``start`` from which ``distance`` stays
    <= ``tolerance`` to the end of the run [s]; None if it never does.

    >>> settle_time(np.arange(4.0), np.array([1.0, 1e-7, 2e-6, 0.0]), 1e-6)
    3.0
    """
    above = np.flatnonzero(distance[start:] > tolerance)
    first = start if above.size == 0 else start + int(above[-1]) + 1
    return float(t[first]) if first < len(t) else None


def final_window_start(t0: float, t_end: float, fraction: float = 0.1,
                       minimum: float = 5.0) -> float:
    """Start [s] of the final window over which a run is judged: the last ``fraction``
    of the run and at least ``minimum`` seconds (the whole run when it is shorter).

    >>> final_window_start(0.0, 60.0), final_window_start(0.0, 30.0), final_window_start(0.0, 3.0)
    (54.0, 25.0, 0.0)
    """
    length = max(fraction * (t_end - t0), minimum)
    return float(max(t_end - length, t0))


def _m(unit: str, doc: str, default=None):
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class Metrics:
    """The figures of one run of Algorithm 1 (Theorem 1's claims in numbers).

    Every field carries its unit and definition (``Metrics.describe()``); None means
    "does not apply" (e.g. ``capture_time`` of a run that never reached kappa_0).
    """

    # verdict
    success: bool = _m("-", "complete (reached the end of the horizon), no collision, "
                       "inside the workspace, no failed plan, and on the path: converged, "
                       "or with measurement noise ended in kappa_0 without leaving U0 "
                       "after its last capture")
    converged: bool = _m("-", "in kappa_0 (or the terminal phase at the end of an open "
                         "path) and within capture_tolerance of the path over the whole "
                         "final window (settle_time <= final_window_start)")
    termination_cause: str = _m("-", "why the simulation stopped (t_end, max_jumps, ...)")
    message: str = _m("-", "the simulator's message")
    # horizon
    duration: float = _m("s", "simulated time t_end")
    samples: int = _m("-", "stored samples")
    tube: float = _m("m", "n_c, Lemma 1's neighbourhood width")
    capture_tolerance: float = _m("m", "distance that counts as on the path")
    final_window_start: float = _m("s", "start of the final window: the last 10 % of the "
                                   "run and at least 5 s")
    max_distance_final_window: float = _m("m", "largest distance to the path in the final "
                                          "window")
    control_period: float | None = _m("s", "T = 1/control_rate, the controllers' clock "
                                      "(None: evaluated continuously, adaptive)")
    max_distance_at_samples: float | None = _m(
        "m", "largest distance in the final window at the control instants t0 + k T")
    max_distance_between_samples: float | None = _m(
        "m", "largest distance in the final window at the stored samples strictly "
        "between control instants (the plant's resolution where output_dt is null, else "
        "output_dt)")
    # hybrid time
    jumps: int = _m("-", "jumps of the hybrid solution (mode switches, replans and the "
                    "switch into the terminal phase)")
    jump_times: tuple = _m("s", "times of the jumps", ())
    mode_switches: int = _m("-", "jumps between kappa_0 and kappa_1 (Theorem 1: at most "
                            "2); the switch into the terminal phase is not one")
    switches_into_local: tuple = _m("s", "times of the switches into kappa_0", ())
    overdue_replans: int = _m("-", "replans with q = 1 kept: kappa_1 did not bring the car "
                              "into T10 by its plan's end (Assumption 3 failed)")
    initial_mode: str = _m("-", "kappa_0 or kappa_1 at t = 0 (Algorithm 1, lines 1-4)")
    final_mode: str = _m("-", "kappa_0, kappa_1 or kappa_end (the terminal phase) at t_end")
    replan_loop: bool = _m("-", "the supervisor stopped replanning after max_replans "
                           "overdue replans and braked the car to rest", False)
    replan_loop_cause: str | None = _m("-", "why the plans did not bring the car into "
                                       "kappa_0: failed plans, or the entry conditions of "
                                       "D_1 that failed at the end")
    # convergence
    capture_time: float | None = _m("s", "first switch into kappa_0 (0 for a start in "
                                    "kappa_0)")
    settle_time: float | None = _m("s", "first time from which the distance stays <= "
                                   "capture_tolerance to the end")
    initial_distance: float = _m("m", "distance to the path at t = 0")
    final_distance: float = _m("m", "distance to the path at t_end")
    max_distance_after_capture: float | None = _m("m", "largest distance after capture_time")
    max_distance_after_settle: float | None = _m("m", "largest distance after settle_time")
    returns_above_tolerance: int = _m("-", "times the distance rose above capture_tolerance "
                                      "after first reaching it in the last stretch of "
                                      "kappa_0 (a sampled-data residual)", 0)
    # safety
    min_obstacle_clearance: float = _m("m", "smallest distance to an obstacle (inf without)")
    collision: bool = _m("-", "touched an obstacle or left the workspace")
    left_workspace: bool = _m("-", "some sample outside the workspace")
    path_end_reached: bool = _m("-", "kappa_0 reached the end of an open path")
    terminal_time: float | None = _m("s", "start of the terminal phase (None: never)")
    stopped_at_end: bool = _m("-", "in the terminal phase at t_end, at rest (speed <= "
                              "capture_tolerance [m/s]) at the path's end point (within "
                              "capture_tolerance)", False)
    distance_at_rest: float | None = _m("m", "distance from the path's end point at t_end, "
                                        "for a run in the terminal phase")
    speed_at_end: float | None = _m("m/s", "speed at t_end, for a run in the terminal "
                                    "phase")
    max_abs_steer: float = _m("rad", "largest |x4|")
    steer_limit: float = _m("rad", "x4_max")
    min_speed: float = _m("m/s", "smallest v_r + x5")
    max_speed: float = _m("m/s", "largest v_r + x5")
    non_finite_inputs: int = _m("-", "samples whose inputs are NaN or inf")
    # kappa_0 (None when kappa_0 never ran)
    local_time: float = _m("s", "time spent in kappa_0")
    min_speed_local: float | None = _m("m/s", "smallest v_r + x5 under kappa_0")
    min_eta2_local: float | None = _m("path units/s", "smallest eta2 under kappa_0 (the "
                                      "barrier keeps it >= barrier_delta)")
    barrier_delta: float = _m("path units/s", "delta of the barrier b = delta - eta2")
    singular_samples: int = _m("-", "samples in kappa_0 where the decoupling matrix was "
                               "singular", 0)
    qp_infeasible_samples: int = _m("-", "samples in kappa_0 where the CLF-CBF QP failed", 0)
    max_slack: float | None = _m("-", "largest CLF slack d under kappa_0")
    steer_limit_binding_time: float = _m("s", "time in kappa_0 with the steering limit "
                                         "blocking u2", 0.0)
    # planning
    plans: int = _m("-", "motion plans made", 0)
    replans: int = _m("-", "plans after the first", 0)
    off_plan_replans: int = _m("-", "replans because the car strayed supervisor."
                               "tracking_bound from its plan (Assumption 3 enforced; "
                               "counted in overdue_replans too)", 0)
    failed_plans: int = _m("-", "plans that failed", 0)
    planner_time: float = _m("s", "wall time spent planning", 0.0)
    planner_message: str | None = _m("-", "the first failed plan's message (else the "
                                     "first plan's)")
    plan_lengths: tuple = _m("m", "position length of each plan kappa_1 followed (after "
                             "the shortcut pass)", ())
    plan_lengths_before: tuple = _m("m", "the same plans' lengths as the planner found "
                                    "them, before the shortcut pass", ())
    shortcut_time: float = _m("s", "wall time of the shortcut pass over all plans", 0.0)
    tracking_errors: tuple = _m("m", "per plan with a tracker: the largest distance from "
                                "the car to the polyline pure pursuit followed (the plan, "
                                "then the path after it) while kappa_1 drove it", ())
    max_tracking_error: float | None = _m("m", "the largest of tracking_errors (None: "
                                          "kappa_1 never drove); the planner keeps "
                                          "clearance_margin from X_u for it")
    noise: bool = _m("-", "measurement noise was on", False)

    @classmethod
    def describe(cls) -> dict[str, tuple[str, str]]:
        """name -> (unit, definition) of every field."""
        return {f.name: (f.metadata["unit"], f.metadata["doc"])
                for f in dataclasses.fields(cls)}

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Metrics:
        """The record of a metrics.json (unknown keys ignored, missing ones refused)."""
        names = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in data.items() if k in names}
        for name in ("jump_times", "switches_into_local", "plan_lengths",
                     "plan_lengths_before", "tracking_errors"):
            values[name] = tuple(values.get(name) or ())
        for name in ("min_obstacle_clearance",):  # JSON has no inf: written as null
            if values.get(name) is None:
                values[name] = math.inf
        return cls(**values)


def at_and_between_samples(t, distance, period: float, where) -> tuple:
    """(largest distance at the control instants k T, largest strictly between them)
    over the samples ``where`` selects [m]; None where no sample is of that kind.

    >>> t = np.arange(0.0, 1.0001, 0.01)
    >>> d = np.abs(np.sin(np.pi * t / 0.1)) * 1e-6  # zero at the 10 Hz samples
    >>> at, between = at_and_between_samples(t, d, 0.1, t >= 0.0)
    >>> at < 1e-18, round(between * 1e6, 6)
    (True, 1.0)
    """
    phase = t / period
    on_grid = np.abs(phase - np.round(phase)) <= 1e-9 * np.maximum(1.0, np.abs(phase))
    at, between = where & on_grid, where & ~on_grid
    return (float(distance[at].max()) if at.any() else None,
            float(distance[between].max()) if between.any() else None)


def distance_to_polyline(points, vertices, chunk: int = 256) -> np.ndarray:
    """Distance [m] from each of ``points`` (M, 2) to the polyline through ``vertices``
    (N, 2), N >= 2: exact, the least distance to every segment.

    Few points or segments: every pair, in chunks of ``chunk`` points. Otherwise only
    the segments that can be the nearest (:func:`_near_segments`, blocks of segments
    in bounding balls), with the same formula per pair, so the result is the same to
    the bit.

    >>> distance_to_polyline(np.array([[0.5, 1.0], [3.0, 0.0]]), np.array([[0, 0], [1, 0]]))
    array([1., 2.])
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    vertices = np.asarray(vertices, dtype=float)
    a, d = vertices[:-1], np.diff(vertices, axis=0)
    length2 = np.maximum(np.sum(d * d, axis=1), 1e-300)
    if len(points) * len(a) <= 16 * chunk or len(points) < 4:
        return _all_segments(points, a, d, length2, chunk)
    point, segment = _near_segments(points, a, d)
    gap2 = _segment_gap2(points[point], a[segment], d[segment], length2[segment])
    least = np.full(len(points), np.inf)
    np.minimum.at(least, point, gap2)
    return np.sqrt(least)


def _segment_gap2(p, a, d, length2) -> np.ndarray:
    """Squared distance from the points p to the segments a + u d, u in [0, 1] (the
    arrays broadcast against each other, the last axis the plane's)."""
    p = p - a
    u = np.clip(np.sum(p * d, axis=-1) / length2, 0.0, 1.0)
    gap = p - u[..., None] * d
    return np.sum(gap * gap, axis=-1)


def _all_segments(points, a, d, length2, chunk: int) -> np.ndarray:
    out = np.empty(len(points))
    for lo in range(0, len(points), chunk):
        gap2 = _segment_gap2(points[lo:lo + chunk, None, :], a[None], d[None], length2)
        out[lo:lo + chunk] = np.sqrt(np.min(gap2, axis=1))
    return out


def _near_segments(points, a, d, block: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """(point index, segment index) pairs that include each point's nearest segment.

    The segments go in blocks of ``block`` consecutive ones, each inside a ball (centre
    c, radius R: its vertices' farthest from their mean; a segment lies in every ball
    that holds its ends). Every segment of a block is at least |p - c| - R and at most
    |p - c| + R from a point p, so the nearest segment is in a block whose lower bound
    is at most the least upper bound; only those blocks are searched.
    """
    count = len(a)
    blocks = -(-count // block)
    index = np.minimum(np.arange(blocks * block), count - 1).reshape(blocks, block)
    ends = np.concatenate([a[index], (a + d)[index]], axis=1)  # (blocks, 2 block, 2)
    centre = ends.mean(axis=1)
    radius = np.sqrt(np.max(np.sum((ends - centre[:, None]) ** 2, axis=-1), axis=1))
    gap = np.sqrt(np.sum((points[:, None, :] - centre[None]) ** 2, axis=-1))
    best = np.min(gap + radius, axis=1)
    near = gap - radius <= best[:, None] * (1.0 + 1e-9) + 1e-12  # room for rounding
    point, which = np.nonzero(near)
    segment = index[which].ravel()
    return np.repeat(point, block), segment


def _switch_times(solution, q: np.ndarray, into: int) -> list[float]:
    """Times of the jumps into mode ``into`` (jump_indices are pre-jump samples)."""
    return [float(solution.t[i]) for i in solution.jump_indices if q[i + 1] == into]


def trajectory_table(setup, solution) -> dict[str, np.ndarray]:
    """The samples of a closed-loop solution as named columns (:data:`COLUMNS`).

    See :func:`table_rows`, which computes them for any run of consecutive samples.
    """
    return table_rows(setup, solution.t, solution.j, solution.x, solution.u)


def table_rows(setup, t, j, z, u) -> dict[str, np.ndarray]:
    """The :data:`COLUMNS` of samples (t (N,), j (N,), z (N, 18), u (N, m) or None).

    Computed in batch, row by row (so a streamed run computes them a chunk at a time
    with the same result): the distance to the path, kappa_0's transverse coordinates
    (defined wherever the linearization is regular, NaN elsewhere), the eta2 reference
    where kappa_0 ran, the steering rate the plant applied (``omega``; ``u2`` is the
    steering rate or, with a steering servo, the angle command) and the obstacle
    clearance.
    """
    from pathinvariant.car import EXTENDED_STATE_DIM, State
    from pathinvariant.supervisor.closed_loop import Memory
    from pathinvariant.supervisor.switching import LOCAL

    t = np.asarray(t, dtype=float)
    x = z[:, :EXTENDED_STATE_DIM]
    q = z[:, Memory.MODE].astype(int)
    kappa_0 = setup.local_controller
    positions = x[:, : State.HEADING]
    with np.errstate(all="ignore"):
        ts = kappa_0.linearization(x)
    xi = np.asarray(ts.xi, dtype=float)
    eta = np.asarray(ts.eta, dtype=float)
    eta2_ref = np.full(len(t), np.nan)
    local = q == LOCAL
    if local.any():
        with np.errstate(all="ignore"):
            r2 = kappa_0.reference(t[local], kappa_0.path, eta[0, local], eta[1, local],
                                   eta[2, local])[0]
        eta2_ref[local] = np.broadcast_to(np.asarray(r2, dtype=float), (int(local.sum()),))
    u = (np.asarray(u, dtype=float)[:, :2] if u is not None
         else np.full((len(t), 2), np.nan))
    omega = setup.system.applied_steer_rate(x[:, State.STEER], u[:, 1])
    columns = {
        "t": t, "j": np.asarray(j).astype(float), "q": q.astype(float),
        **{f"x{i + 1}": x[:, i] for i in range(EXTENDED_STATE_DIM)},
        "v": kappa_0.nominal_speed + x[:, State.SPEED_OFFSET],
        "omega": np.asarray(omega, dtype=float),
        "distance": np.asarray(setup.path.distance(positions), dtype=float),
        "xi1": xi[0], "xi2": xi[1], "xi3": xi[2],
        "eta1": eta[0], "eta2": eta[1], "eta3": eta[2], "eta2_ref": eta2_ref,
        "u1": u[:, 0], "u2": u[:, 1],
        "obstacle_clearance": np.asarray(setup.unsafe_set.obstacle_clearance(positions),
                                         dtype=float),
    }
    return columns


def arc_skeleton(solution):
    """The samples of ``solution`` that its hybrid time domain turns on: the first,
    the pre- and post-jump samples of every jump, and the last (a HybridSolution of
    those rows, ``jump_indices`` renumbered), which is all :func:`measure` and
    ``plan_records`` need beside the table (a streamed run keeps only these)."""
    rows = np.unique(np.concatenate(([0], solution.jump_indices, solution.jump_indices + 1,
                                     [len(solution.t) - 1]))).astype(np.int64)
    return dataclasses.replace(
        solution, t=solution.t[rows], j=solution.j[rows], x=solution.x[rows],
        u=None if solution.u is None else solution.u[rows],
        jump_indices=np.searchsorted(rows, solution.jump_indices).astype(np.int64))


def measure(setup, solution, table: dict, plans: list) -> Metrics:
    """The :class:`Metrics` of a closed-loop solution (see the module docstring).

    Parameters
    ----------
    setup : ClosedLoopSetup
    solution : HybridSolution
    table : dict
        Its :func:`trajectory_table`.
    plans : list of PlanRecord
    """
    return measure_chunks(setup, arc_skeleton(solution), [table], plans)


def measure_chunks(setup, skeleton, chunks, plans: list) -> Metrics:
    """The :class:`Metrics` of a run from its :func:`arc_skeleton` and its table given
    as consecutive chunks of rows (an iterable of dicts of :data:`COLUMNS`, e.g. read
    back from a streamed trajectory.csv), in one pass: what depends on the whole run
    (the final window, the last switch into kappa_0) comes from the skeleton, the rest
    is reduced chunk by chunk. :func:`measure` is the one-chunk case."""
    reduction = _Reduction(setup, skeleton)
    carry = None
    for chunk in chunks:
        if carry is not None:
            chunk = {c: np.concatenate((carry[c], chunk[c])) for c in COLUMNS}
        if len(chunk["t"]) == 0:
            continue
        t = chunk["t"]
        # the last row waits for the next chunk: its time step t[i + 1] - t[i]
        reduction.add({c: v[:-1] for c, v in chunk.items()}, np.diff(t))
        carry = {c: v[-1:] for c, v in chunk.items()}
    if carry is None:
        raise ValueError("a run without samples: expected at least one row")
    reduction.add(carry, np.zeros(1))
    return reduction.metrics(plans)


def _fold(current, value, how):
    """``how(current, value)`` where either may be None (nothing seen yet)."""
    if value is None:
        return current
    return value if current is None else how(current, value)


class _Reduction:
    """The running figures of :func:`measure_chunks` (one pass over the rows)."""

    def __init__(self, setup, arc):
        from pathinvariant.supervisor.closed_loop import Memory
        from pathinvariant.supervisor.switching import LOCAL, TERMINAL

        self.setup, self.arc = setup, arc
        q = arc.x[:, Memory.MODE].astype(int)
        self.q_arc = q
        self.into_local = _switch_times(arc, q, LOCAL)
        started_local = bool(q[0] == LOCAL)
        self.capture_time = (0.0 if started_local else
                             (self.into_local[0] if self.into_local else None))
        # the last stretch on the path: in kappa_0, or in kappa_0 then the terminal phase
        self.last_local = ((self.into_local[-1] if self.into_local else 0.0)
                           if q[-1] in (LOCAL, TERMINAL) else None)
        self.window = final_window_start(float(arc.t[0]), float(arc.t[-1]))
        self.period = setup.scenario.simulation.step
        workspace = setup.unsafe_set.workspace
        self.workspace = workspace
        self.open_path = not setup.path.domain.periodic
        self.samples = 0
        self.first = None  # the first row
        self.last = None  # the last row seen
        self.max_window = None
        self.at_samples = self.between_samples = None
        self.on_path_in_window = True
        self.settle_at = None  # t of the sample after the last one above the tolerance
        self.settle_max = None  # largest distance from that sample on
        self.below = None  # the last sample of the last stretch was within tolerance
        self.returns = 0
        self.after_capture = None
        self.min_clearance = math.inf
        self.touched = False
        self.outside = False
        self.terminal_time = None
        self.path_end_reached = False
        self.max_abs_steer = -math.inf
        self.min_speed, self.max_speed = math.inf, -math.inf
        self.non_finite_inputs = 0
        self.local_time = 0.0
        self.local = None  # figures under kappa_0, once it ran
        # the plan kappa_1 tracks in each stretch of flow (jump counter j) it drives: a
        # plan starts only at a jump, so the skeleton's first sample with that j names it
        from pathinvariant.supervisor.switching import GLOBAL

        self.trackers = {}  # j -> (plan index, tracker)
        for k in np.flatnonzero(q == GLOBAL):
            j = int(arc.j[k])
            if j not in self.trackers:
                tracker = setup.system.plans.tracker(arc.x[k])
                if tracker is not None:
                    self.trackers[j] = (int(arc.x[k, Memory.PLAN_COUNT]), tracker)
        self.tracking = {}  # plan index -> largest distance to its tracked polyline

    def add(self, rows: dict, dt: np.ndarray) -> None:
        """Rows (dict of columns) and their time steps t[i + 1] - t[i] [s]."""
        from pathinvariant.car import EXTENDED_STATE_DIM, State
        from pathinvariant.supervisor.switching import LOCAL, TERMINAL

        if len(dt) == 0:
            return
        if self.first is None:
            self.first = {c: v[0] for c, v in rows.items()}
        self.last = {c: v[-1] for c, v in rows.items()}
        self.samples += len(dt)
        t, d = rows["t"], rows["distance"]
        q = rows["q"].astype(int)
        x = np.column_stack([rows[f"x{i + 1}"] for i in range(EXTENDED_STATE_DIM)])
        speed = rows["v"]
        local, terminal = q == LOCAL, q == TERMINAL
        in_window = t >= self.window
        if in_window.any():
            self.max_window = _fold(self.max_window, float(d[in_window].max()), max)
            self.on_path_in_window &= bool(np.all((local | terminal)[in_window]))
            if self.period is not None:
                at, between = at_and_between_samples(t, d, self.period, in_window)
                self.at_samples = _fold(self.at_samples, at, max)
                self.between_samples = _fold(self.between_samples, between, max)
        if self.last_local is not None:
            stretch = t >= self.last_local
            self._last_stretch(t[stretch], d[stretch])
        if self.capture_time is not None and (t >= self.capture_time).any():
            self.after_capture = _fold(self.after_capture,
                                       float(d[t >= self.capture_time].max()), max)
        clearance = rows["obstacle_clearance"]
        if len(clearance):
            self.min_clearance = min(self.min_clearance, float(clearance.min()))
        self.touched |= bool(np.any(clearance <= 0))
        if self.workspace is not None:
            inside = np.asarray(self.workspace.contains(x[:, : State.HEADING]), dtype=bool)
            self.outside |= not bool(np.all(inside))
        if self.terminal_time is None and terminal.any():
            self.terminal_time = float(t[int(np.argmax(terminal))])
        self.max_abs_steer = max(self.max_abs_steer, float(np.max(np.abs(x[:, State.STEER]))))
        self.min_speed = min(self.min_speed, float(speed.min()))
        self.max_speed = max(self.max_speed, float(speed.max()))
        inputs = np.column_stack([rows["u1"], rows["u2"]])
        self.non_finite_inputs += int(np.sum(~np.isfinite(inputs).all(1)))
        self.local_time += float(np.sum(dt[local]))
        if local.any():
            self._local(t[local], x[local], speed[local], rows["eta2"][local], dt[local])
        self._tracking(rows["j"], q, x)

    def _tracking(self, j, q, x) -> None:
        """The distance from the car to the polyline kappa_1 tracks, on its rows."""
        from pathinvariant.car import State
        from pathinvariant.supervisor.switching import GLOBAL

        driven = q == GLOBAL
        if not driven.any():
            return
        for value in np.unique(j[driven]):
            entry = self.trackers.get(int(value))
            if entry is None:  # no tracker: planning failed, kappa_1 brakes
                continue
            index, tracker = entry
            rows = driven & (j == value)
            gap = float(distance_to_polyline(x[rows, : State.HEADING], tracker.points).max())
            self.tracking[index] = max(self.tracking.get(index, 0.0), gap)

    def _last_stretch(self, t: np.ndarray, d: np.ndarray) -> None:
        """Settling and returns above the tolerance over the last stretch on the path
        (the rows at or after ``last_local``)."""
        if len(d) == 0:
            return
        above = d > CAPTURE_TOLERANCE
        rest = slice(None)
        if above.any():  # settling restarts after the last sample above the tolerance
            rest = slice(int(np.flatnonzero(above)[-1]) + 1, None)
            self.settle_at = self.settle_max = None
        if len(d[rest]):
            if self.settle_at is None:
                self.settle_at = float(t[rest][0])
            self.settle_max = _fold(self.settle_max, float(d[rest].max()), max)
        below = ~above
        if self.below is None:
            if not below.any():
                return
            below = below[int(np.argmax(below)):]
        else:
            below = np.concatenate(([self.below], below))
        self.returns += int(np.sum(below[:-1] & ~below[1:]))
        self.below = bool(below[-1])

    def _local(self, t, x, speed, eta2, dt) -> None:
        """The figures of kappa_0 over rows where it ran."""
        kappa_0 = self.setup.local_controller
        with np.errstate(all="ignore"):
            diag = kappa_0.evaluate(t, x)
        limited = np.asarray(diag.steer_limited, dtype=bool)
        slack = np.ravel(np.asarray(diag.speed.slack, dtype=float))
        old = self.local or dict(min_speed_local=math.inf, min_eta2_local=math.nan,
                                 singular_samples=0, qp_infeasible_samples=0,
                                 max_slack=math.nan, steer_limit_binding_time=0.0)
        self.local = dict(  # fmin / fmax: NaN only where every value is NaN
            min_speed_local=min(old["min_speed_local"], float(speed.min())),
            min_eta2_local=float(np.fmin.reduce(eta2, initial=old["min_eta2_local"])),
            singular_samples=old["singular_samples"] + int(np.sum(np.asarray(diag.status) == 1)),
            qp_infeasible_samples=(old["qp_infeasible_samples"]
                                   + int(np.sum(np.asarray(diag.speed.status) != 0))),
            max_slack=float(np.fmax.reduce(slack, initial=old["max_slack"])),
            steer_limit_binding_time=old["steer_limit_binding_time"] + float(np.sum(dt[limited])),
        )
        if self.open_path and not self.path_end_reached:
            from pathinvariant.car import State

            domain = self.setup.path.domain
            lam = np.asarray(self.setup.path.project(x[:, : State.HEADING]))
            self.path_end_reached = bool(np.any(np.minimum(np.abs(lam - domain.lam_min),
                                                           np.abs(lam - domain.lam_max))
                                                < 1e-6))

    def metrics(self, plans: list) -> Metrics:
        """The record, once every row has been added."""
        from pathinvariant.car import EXTENDED_STATE_DIM
        from pathinvariant.hybrid import TerminationCause
        from pathinvariant.supervisor.switching import GLOBAL, LOCAL, TERMINAL, Mode

        setup, arc, q, system = self.setup, self.arc, self.q_arc, self.setup.system
        first, last = self.first, self.last
        settled_at = self.settle_at
        converged = bool(settled_at is not None and settled_at <= self.window
                         and self.on_path_in_window)
        collision = bool(self.touched or self.outside)
        results = [p.result for p in plans]
        failed = [r for r in results if not r]
        noise = system.noise is not None
        # with noise the true distance settles at the noise level, never at 1e-6 m: there,
        # ending in kappa_0 without leaving U0 after the last capture is the success
        on_path = converged or (noise and q[-1] == LOCAL)
        stop_figures = {}
        if q[-1] == TERMINAL:
            end_point = system.terminal.end_point
            at_rest = float(np.hypot(last["x1"] - end_point[0], last["x2"] - end_point[1]))
            speed_end = float(last["v"])
            stopped = bool(at_rest <= CAPTURE_TOLERANCE and abs(speed_end) <= CAPTURE_TOLERANCE)
            stop_figures = dict(terminal_time=self.terminal_time, stopped_at_end=stopped,
                                distance_at_rest=at_rest, speed_at_end=speed_end)
        overdue = sum(1 for i in arc.jump_indices if q[i] == q[i + 1])
        replan_loop = bool(q[-1] == GLOBAL and overdue >= system.max_replans
                           and float(last["t"]) >= system.plan_deadline(arc.x[-1]))
        loop_cause = None
        if replan_loop:
            failed_now = [r for r in results[-system.max_replans - 1:] if not r]
            if failed_now:
                loop_cause = f"replanning failed: {failed_now[-1].message}"
            else:
                measured = system.measurement(arc.x[-1, :EXTENDED_STATE_DIM])
                problems = system.rule.describe_failed_entry(measured)
                if measured.distance > system.rule.enter_distance:
                    problems.insert(0, f"distance {measured.distance:.4g} m > c10 * tube = "
                                       f"{system.rule.enter_distance:.4g} m")
                loop_cause = ("the plans did not bring the car into D_1 (Assumption 3): "
                              + "; ".join(problems))
        complete = arc.termination_cause is TerminationCause.T_END
        kappa_0 = setup.local_controller
        planned = [r for r in results if r]
        reports = [getattr(r, "postprocess", None) for r in planned]
        tracking = [self.tracking[p.index] for p in plans if p.index in self.tracking]
        return Metrics(
            success=bool(complete and not collision and not failed and on_path),
            converged=converged,
            termination_cause=arc.termination_cause.value,
            message=arc.message,
            duration=float(last["t"]),
            samples=int(self.samples),
            tube=float(setup.tube),
            capture_tolerance=CAPTURE_TOLERANCE,
            final_window_start=float(self.window),
            max_distance_final_window=float(self.max_window),
            control_period=self.period,
            max_distance_at_samples=self.at_samples,
            max_distance_between_samples=self.between_samples,
            jumps=int(arc.jump_count),
            jump_times=tuple(float(v) for v in arc.jump_times),
            mode_switches=int(np.sum((np.diff(q) != 0) & (q[1:] != TERMINAL))),
            switches_into_local=tuple(self.into_local),
            overdue_replans=int(overdue),
            initial_mode=Mode(int(q[0])).controller,
            final_mode=Mode(int(q[-1])).controller,
            replan_loop=replan_loop,
            replan_loop_cause=loop_cause,
            capture_time=self.capture_time,
            settle_time=settled_at,
            initial_distance=float(first["distance"]),
            final_distance=float(last["distance"]),
            max_distance_after_capture=self.after_capture,
            max_distance_after_settle=self.settle_max if settled_at is not None else None,
            returns_above_tolerance=self.returns,
            min_obstacle_clearance=self.min_clearance,
            collision=collision,
            left_workspace=self.outside,
            path_end_reached=self.path_end_reached,
            max_abs_steer=self.max_abs_steer,
            steer_limit=float(setup.car.max_steer),
            min_speed=self.min_speed,
            max_speed=self.max_speed,
            non_finite_inputs=self.non_finite_inputs,
            local_time=self.local_time,
            barrier_delta=float(kappa_0.speed_filter.barrier_delta),
            plans=len(results),
            replans=max(len(results) - 1, 0),
            off_plan_replans=sum(1 for p in plans if getattr(p, "cause", "") == "off_plan"),
            failed_plans=len(failed),
            planner_time=float(sum(r.statistics.time_s for r in results)),
            planner_message=(failed[0].message if failed else
                             (results[0].message if results else None)),
            noise=noise,
            plan_lengths=tuple(r.plan.position_length() for r in planned),
            plan_lengths_before=tuple(
                (rep.length_before if rep is not None else r.plan.position_length())
                for r, rep in zip(planned, reports, strict=True)),
            shortcut_time=float(sum(rep.time_s for rep in reports if rep is not None)),
            tracking_errors=tuple(tracking),
            max_tracking_error=max(tracking) if tracking else None,
            **(self.local or {}),
            **stop_figures,
        )
