"""Many runs of the closed loop at once: N starts advanced in lockstep on numpy.

A verification sweep runs one scenario from thousands of starts. Each start is planned
as in a single run (HyRRT is per start); then :func:`simulate_batch` advances all of
them together on the fixed-step integrator's clock, one control instant at a time:

- the plant between instants: :meth:`Car.held_input_motion` over the batch (the same
  RK4 formulas as the single run's ``ClosedLoop.flow_held``), on the grid and in the
  blocks of :class:`~pathinvariant.hybrid.fixed_step.FixedStepFlow` (its own
  ``_advance``, with this module's batched ``flow_held``);
- the supervisor's guards at each instant: the path's projection of all positions at
  once and :class:`SwitchingRule`'s guards on arrays;
- kappa_0 (q = 0): the continuous kappa_0 on arrays and the sampled-data held inputs
  (:func:`pathinvariant.control.sampled_batch.held_inputs`, a convergence mask per
  start in the Broyden loop);
- kappa_1 (q = 1): pure pursuit over the batch, each start with its own plan
  (:class:`~pathinvariant.control.pure_pursuit_batch.TrackerBatch`; a start without a
  plan, or a case it leaves out, with ``ClosedLoop.feedback`` of that start's system);
- a jump (kappa_1 -> kappa_0): one start at a time, with that start's own
  ``in_jump_set`` / ``jump_map``.

What the batch does not handle, it does not approximate: a start whose run leaves the
common case (a jump that makes a new plan, a second jump in a row, the terminal phase,
a state or input that is not finite, ``max_jumps`` reached) is *detached*: its entry
in the result is None and the caller runs it with the single-run code from the start.
So every start's result is the single run's result: the samples, jumps, inputs and
step counts of :func:`pathinvariant.hybrid.simulate` (to rounding: numpy's tan and
pow may differ from libm's in the last bit; tests/supervisor/test_batch.py compares
them to 1e-12).

Systems the batch does not cover at all (:func:`batch_supported` says why): measurement
noise, a steering servo, a latency, an open path's terminal phase, a kappa_0 other than
the sampled-data one, or output times that are not control instants.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import EXTENDED_STATE_DIM, State
from pathinvariant.control.pure_pursuit_batch import TrackerBatch
from pathinvariant.control.sampled_batch import batch_supported as kappa_0_supported
from pathinvariant.control.sampled_batch import held_inputs
from pathinvariant.hybrid.fixed_step import FixedStepFlow
from pathinvariant.hybrid.flow import OutputGrid
from pathinvariant.hybrid.solution import HybridSolution, TerminationCause
from pathinvariant.supervisor.closed_loop import HYBRID_STATE_DIM, INPUT_DIM, ClosedLoop, Memory
from pathinvariant.supervisor.off_plan import off_plan_margin, roll_end
from pathinvariant.supervisor.switching import GLOBAL, LOCAL, Measurement

__all__ = ["batch_supported", "simulate_batch"]


def batch_supported(system, options: dict) -> str | None:
    """None if :func:`simulate_batch` covers this closed loop under these
    :func:`~pathinvariant.hybrid.simulate` options, else the reason it does not."""
    if type(system) is not ClosedLoop:
        return "not a ClosedLoop"
    reasons = (
        (options.get("integrator") != "fixed", "the adaptive integrator"),
        (options.get("control_delay", 0.0) != 0.0, "a control delay"),
        (options.get("control_period") is None, "no control period"),
        (not _whole_periods(options.get("output_dt"), options.get("control_period")),
         "an output spacing that is not a whole number of control periods"),
        (system.noise is not None, "measurement noise"),
        (system.servo is not None, "a steering servo"),
        (system.speed_loop is not None, "a speed loop"),
        (system.terminal is not None, "an open path's terminal phase"),
        (not kappa_0_supported(system.local_controller),
         "a kappa_0 other than the sampled-data one without latency"),
    )
    for failed, reason in reasons:
        if failed:
            return reason
    return None


def _whole_periods(output_dt, period) -> bool:
    """Whether the output times are control instants (output_dt = m T, m >= 1)."""
    if output_dt is None or period is None:
        return False
    ratio = output_dt / period
    return ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) <= 1e-9 * ratio


class _Recorder:
    """Per-start sample buffers (t, j, z, u), written a row per start and instant."""

    def __init__(self, count: int, capacity: int):
        self.t = np.empty((count, capacity))
        self.j = np.zeros((count, capacity), dtype=np.int64)
        self.z = np.empty((count, capacity, HYBRID_STATE_DIM))
        self.u = np.empty((count, capacity, INPUT_DIM))
        self.size = np.zeros(count, dtype=np.int64)

    def rows(self, starts, t, j, z, u) -> None:
        at = self.size[starts]
        self.t[starts, at] = t
        self.j[starts, at] = j
        self.z[starts, at] = z
        self.u[starts, at] = u
        self.size[starts] += 1

    def arrays(self, s: int):
        n = self.size[s]
        return (self.t[s, :n].copy(), self.j[s, :n].copy(), self.z[s, :n].copy(),
                self.u[s, :n].copy())


def simulate_batch(systems, initial_states, t_span, *, max_jumps: int = 100, dt: float,
                   control_period: float, output_dt: float, **options) -> list:
    """The solutions of N closed loops that share their car, path, kappa_0 and rule.

    Parameters
    ----------
    systems : sequence of ClosedLoop
        One per start (each with its own plans); the first one's kappa_0, path, car
        and rule serve the whole batch, so they must be the same in all.
    initial_states : array_like (N, HYBRID_STATE_DIM)
        z(0, 0) of each start (``ClosedLoop.initial_state``).
    t_span, max_jumps, dt, control_period, output_dt
        As for :func:`pathinvariant.hybrid.simulate` with ``integrator="fixed"``.
    options
        Further simulate options (``integrator``, ``control_delay``), checked by
        :func:`batch_supported`.

    Returns
    -------
    list of HybridSolution or None
        Per start, what ``simulate`` returns; None where the start was detached (run
        it alone).
    """
    options.update(dt=dt, control_period=control_period, output_dt=output_dt)
    options.setdefault("integrator", "fixed")
    for system in systems:
        reason = batch_supported(system, options)
        if reason is not None:
            raise ValueError(f"simulate_batch: {reason} (run it with simulate)")
    batch = _Batch(systems, np.array(initial_states, dtype=float), t_span, dt,
                   control_period, output_dt, max_jumps)
    return batch.run()


class _Batch:
    """The lockstep loop of :func:`simulate_batch` (see the module notes)."""

    def __init__(self, systems, z0, t_span, dt, control_period, output_dt, max_jumps):
        self.systems = list(systems)
        first = self.systems[0]
        self.kappa_0 = first.local_controller
        self.path, self.car, self.rule = first.path, first.car, first.rule
        self.v_r = first.nominal_speed
        self.t0, self.t_end = float(t_span[0]), float(t_span[1])
        self.grid = OutputGrid(self.t0, output_dt)
        self.max_jumps = max_jumps
        # the single run's clock and blocks; only its grid and _advance are used
        self.flow = FixedStepFlow(first, self.t0, self.t_end, dt, None, None, None, None,
                                  control_period=control_period)
        self.flow.flow_held = self._flow_held
        self.z = z0
        count = len(z0)
        self.live = np.ones(count, dtype=bool)
        self.j = np.zeros(count, dtype=np.int64)
        self.u = np.full((count, INPUT_DIM), np.nan)
        self.jumps = [[] for _ in range(count)]  # (t, index of the pre-jump sample)
        outputs = int(math.ceil((self.t_end - self.t0) / output_dt)) + 1
        # + the final sample at t_end and the two samples of the one jump a start keeps
        self.recorder = _Recorder(count, outputs + 3)
        # when the plan is overdue (D_replan); kappa_0 starts have no plan
        self.deadline = np.array([s.plan_deadline(z) if z[Memory.MODE] == GLOBAL else math.inf
                                  for s, z in zip(systems, z0, strict=True)])
        self.exhausted = np.array([s.replans_exhausted(z) for s, z in zip(systems, z0,
                                                                           strict=True)])
        self._block_rows = None
        self._blocked = np.zeros(count, dtype=bool)
        # kappa_1 of the starts that begin under it, packed (its plan is fixed until the
        # switch to kappa_0, the one jump a start keeps); -1: no plan (kappa_1 brakes)
        trackers = [s.plans.tracker(z) if z[Memory.MODE] == GLOBAL else None
                    for s, z in zip(systems, z0, strict=True)]
        packed = [t for t in trackers if t is not None]
        self.tracker_index = np.cumsum([t is not None for t in trackers]) - 1
        self.tracker_index[[t is None for t in trackers]] = -1
        self.trackers = TrackerBatch(packed) if packed else None
        self.roll_end = np.array([roll_end(t) for t in packed])
        self.tracking_bound = np.array([s.tracking_bound for s in self.systems])
        self.speed_servo = first.speed_servo  # ClosedLoop._control's servo and constant
        self.tau_p = first.progress_time_constant

    # -- the pieces, over the live starts --------------------------------------------
    def _flow_held(self, t, z, u, h, steps):
        """ClosedLoop.flow_held over the rows z (N', HYBRID_STATE_DIM), u (N', INPUT_DIM),
        flattened (as the flow's finiteness test expects one vector); a row that stops
        being finite keeps its state and is marked (detached after the block)."""
        z, u = z.reshape(-1, HYBRID_STATE_DIM), u.reshape(-1, INPUT_DIM)
        duration = h * steps
        x = self.car.held_input_motion([z[:, c] for c in range(EXTENDED_STATE_DIM)], u[:, 0],
                                       u[:, 1], self.v_r, duration, steps)
        z_next = z.copy()
        z_next[:, :EXTENDED_STATE_DIM] = np.column_stack(x)
        z_next[:, Memory.PROGRESS] += u[:, 2] * duration
        bad = ~np.isfinite(z_next).all(axis=1)
        if bad.any():
            z_next[bad] = z[bad]
            self._blocked[self._block_rows[bad]] = True
        return z_next.ravel()

    def _measurement(self, x) -> tuple:
        """(foot, Measurement) of the states x (N', 6), as ClosedLoop.measurement."""
        foot = self.path.foot(x[:, : State.HEADING])
        heading = x[:, State.HEADING]
        alignment = foot.tangent[:, 0] * np.cos(heading) + foot.tangent[:, 1] * np.sin(heading)
        m = Measurement(distance=np.asarray(foot.distance, dtype=float),
                        heading_alignment=alignment,
                        speed=self.v_r + x[:, State.SPEED_OFFSET],
                        steer=np.abs(x[:, State.STEER]))
        return foot, m

    def _guards(self, t, starts):
        """ClosedLoop.jump_guards of the given starts: (switch, overdue) arrays, and
        kappa_1's commands at t of those of them under it with a plan (:meth:`_tracked`;
        the off-plan guard's distances are theirs, and so are the commands of the starts
        that do not jump)."""
        z = self.z[starts]
        _, m = self._measurement(z[:, :EXTENDED_STATE_DIM])
        q = z[:, Memory.MODE]
        switch = np.where(q == GLOBAL, self.rule.enter_guard(m), self.rule.leave_guard(m))
        tracked = self._tracked(starts[(q == GLOBAL) & (self.tracker_index[starts] >= 0)])
        replanning = (q == GLOBAL) & ~self.exhausted[starts]
        late = t - self.deadline[starts]
        off = self._off_plan(t, starts[replanning], tracked)
        late[replanning] = np.where(off > late[replanning], off, late[replanning])  # max()
        overdue = np.where(replanning, np.minimum(late, m.distance - self.rule.enter_distance),
                           -1.0)
        return switch, overdue, tracked

    def _tracked(self, starts) -> tuple:
        """(starts, kappa_1's commands of them): the packed trackers at their states and
        progress (TrackerBatch.commands)."""
        if len(starts) == 0:
            return starts, None
        z = self.z[starts]
        return starts, self.trackers.commands(self.tracker_index[starts],
                                              z[:, :EXTENDED_STATE_DIM], z[:, Memory.PROGRESS])

    def _off_plan(self, t, starts, tracked) -> np.ndarray:
        """ClosedLoop.off_plan_guard of the starts (under kappa_1): the shared rule
        (supervisor/off_plan.py) on the packed trackers' distances; a row they leave
        out with its own system's guard."""
        guard = np.full(len(starts), -1.0)  # without a plan or a bound: -1
        with_plan = np.flatnonzero((self.tracker_index[starts] >= 0)
                                   & (self.tracking_bound[starts] < math.inf))
        if len(with_plan) == 0:
            return guard
        rows = np.searchsorted(tracked[0], starts[with_plan])
        cmd = tracked[1]
        index = self.tracker_index[starts[with_plan]]
        guard[with_plan] = off_plan_margin(cmd["distance"][rows],
                                           self.z[starts[with_plan], Memory.PROGRESS],
                                           self.roll_end[index],
                                           self.tracking_bound[starts[with_plan]])
        for k in with_plan[cmd["fallback"][rows]]:
            guard[k] = self.systems[starts[k]].off_plan_guard(t, self.z[starts[k]])
        return guard

    def _commands(self, t, starts, tracked=None) -> None:
        """u = kappa(q, x) for the given starts (ClosedLoop.feedback): kappa_0 and
        kappa_1 on the batch (a start without a plan, or a pure-pursuit case the packed
        trackers leave out, with its own ClosedLoop.feedback); ``tracked``: kappa_1's
        commands at t of these starts or more (from :meth:`_guards`), None: evaluate
        them."""
        q = self.z[starts, Memory.MODE]
        local = starts[q == LOCAL]
        pursued = starts[q != LOCAL]
        if len(pursued):
            alone = pursued[self.tracker_index[pursued] < 0]
            pursued = pursued[self.tracker_index[pursued] >= 0]
            if len(pursued):
                if tracked is None:
                    tracked = self._tracked(pursued)
                alone = np.concatenate([alone, self._pursue(t, pursued, tracked)])
            for s in alone:
                self.u[s] = self.systems[s].feedback(t, self.z[s])
        if len(local) == 0:
            return
        x = self.z[local, :EXTENDED_STATE_DIM]
        foot, _ = self._measurement(x)
        u1, u2 = self.kappa_0.continuous._kappa_0(t, x, foot)[:2]
        finite = np.isfinite(u1) & np.isfinite(u2)
        self._detach(local[~finite])  # the single run holds NaN: not this batch's case
        local, x, u1, u2 = local[finite], x[finite], u1[finite], u2[finite]
        if len(local):
            u1, u2 = held_inputs(self.kappa_0, [x[:, c] for c in range(EXTENDED_STATE_DIM)],
                                 u1, u2)
            self.u[local] = np.column_stack((u1, u2, np.zeros((INPUT_DIM - 2, len(local))).T))

    def _pursue(self, t, starts, tracked) -> np.ndarray:
        """ClosedLoop._control under kappa_1 for the starts (each with its plan): u from
        the packed trackers' commands (``tracked``, at t: the starts' states have not
        changed since); returns the starts they leave to the single-run code."""
        z = self.z[starts]
        x = z[:, :EXTENDED_STATE_DIM]
        progress = z[:, Memory.PROGRESS]
        rows = np.searchsorted(tracked[0], starts)
        cmd = {name: values[rows] for name, values in tracked[1].items()}
        kept = ~cmd["fallback"]
        v_cmd = cmd["speed"]
        final = kept & cmd["final_leg"]
        if final.any():  # inside U0 on the final leg: into D_1's speed band
            _, m = self._measurement(x[final])
            inside = np.zeros(len(starts), dtype=bool)
            inside[final] = m.distance < self.rule.leave_distance
            v_cmd = np.where(inside, self.v_r, v_cmd)
        stop = self.exhausted[starts] & (t >= self.deadline[starts])
        v_cmd = np.where(stop, 0.0, v_cmd)  # a replan loop was cut: brake to rest
        speed = self.v_r + x[:, State.SPEED_OFFSET]
        u1 = self.speed_servo.jerk(speed, x[:, State.ACCEL], v_cmd)
        rate = (cmd["progress"] - progress) / self.tau_p
        self.u[starts[kept]] = np.column_stack(
            (u1, cmd["steer_rate"], rate, np.zeros((INPUT_DIM - 3, len(starts))).T))[kept]
        return starts[~kept]

    def _detach(self, starts) -> None:
        self.live[starts] = False

    def _jump(self, t, s) -> bool:
        """The single run's jump of start s at t (a kappa_1 -> kappa_0 switch); False
        (detach) for any other jump or where the solution would not flow on from it."""
        system, z = self.systems[s], self.z[s].copy()
        if not system.in_jump_set(t, z) or self.j[s] >= self.max_jumps:
            return False
        self.recorder.rows(np.array([s]), t, self.j[s], z, self.u[s])  # pre-jump sample
        self.jumps[s].append((t, int(self.recorder.size[s]) - 1))
        z = system.jump_map(t, z)
        if int(z[Memory.MODE]) != LOCAL or not np.isfinite(z).all():
            return False
        if system.in_jump_set(t, z) or not system.in_flow_set(t, z):
            return False
        self.z[s] = z
        self.j[s] += 1
        return True

    # -- the loop ------------------------------------------------------------------------
    def run(self) -> list:
        flow, t = self.flow, self.t0
        starts = np.flatnonzero(self.live)
        self._commands(t, starts)  # flow.start: the first command, from z(0, 0)
        starts = np.flatnonzero(self.live)
        self.recorder.rows(starts, t, self.j[starts], self.z[starts], self.u[starts])
        switch, overdue, _ = self._guards(t, starts)
        # a start in D at t0 jumps before it flows: not the batch's case
        self._detach(starts[~((switch < 0.0) & (overdue < 0.0))])
        tol = 1e-9 * flow.h
        next_out = self.grid.first_after(t)  # the same for every start (on instants)
        while True:
            starts = np.flatnonzero(self.live)
            if len(starts) == 0:
                break
            i, _ = flow._grid_index(t)  # FixedStepFlow._run_sampled's next stop
            t_stop, instant = flow._grid_time(-(-i // flow.substeps) * flow.substeps), True
            if t_stop >= self.t_end or self.t_end - t_stop <= tol:
                t_stop, instant = self.t_end, False
            self._block_rows = starts
            _, z = flow._advance(None, t, self.z[starts].ravel(), self.u[starts].ravel(),
                                 t_stop)
            self.z[starts] = z.reshape(-1, HYBRID_STATE_DIM)
            self._detach(starts[self._blocked[starts]])
            t = t_stop
            starts = np.flatnonzero(self.live)
            if not instant:  # t_end: the final sample holds the last command
                self.recorder.rows(starts, t, self.j[starts], self.z[starts],
                                   self.u[starts])
                break
            switch, overdue, tracked = self._guards(t, starts)
            self._detach(starts[~(np.isfinite(switch) & np.isfinite(overdue))])
            jumped = np.zeros(len(self.live), dtype=bool)
            for s in starts[(switch >= 0.0) | (overdue >= 0.0)]:
                if self.live[s] and not self._jump(t, s):
                    self._detach([s])
                jumped[s] = True
            starts = np.flatnonzero(self.live)
            self._commands(t, starts, tracked)
            output = abs(next_out - t) <= tol
            if output:
                next_out = self.grid.first_after(t + tol)
            # the output sample, or a post-jump sample (with the new command)
            starts = np.flatnonzero(self.live & (output | jumped))
            self.recorder.rows(starts, t, self.j[starts], self.z[starts], self.u[starts])
        return [self._solution(s, flow) if self.live[s] else None
                for s in range(len(self.systems))]

    def _solution(self, s: int, flow) -> HybridSolution:
        t, j, z, u = self.recorder.arrays(s)
        jumps = np.array([time for time, _ in self.jumps[s]], dtype=float)
        edges = np.concatenate(([self.t0], jumps, [t[-1]]))
        return HybridSolution(
            t=t, j=j, x=z, u=u, jump_times=jumps,
            jump_indices=np.array([index for _, index in self.jumps[s]], dtype=np.int64),
            flow_lengths=np.diff(edges), termination_cause=TerminationCause.T_END,
            message=f"reached t_end = {self.t_end!r}", n_steps=flow.n_steps,
            nfev=flow.nfev)
