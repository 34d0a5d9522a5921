"""The closed loop H = (C, F, D, G): the extended car, kappa_0, kappa_1 and the
hysteresis supervisor H_K, as a hybrid system for :func:`pathinvariant.hybrid.simulate`.

Paper eq. (data-CLS-circle) and Algorithm 1. One system serves every start: a start
that meets Lemma 1 begins in q = 0 and, by Theorem 1, never jumps; any other start
begins in q = 1 with plan 0. The hybrid state is

    z = (x1, ..., x6, q, p1, p2, p3, p4, t_p, r, s_p, o, p_end, v_p, a_p, n1, n2)

with the plant state x (layout :class:`pathinvariant.car.State`), the mode q
(:class:`~pathinvariant.supervisor.switching.Mode`) and the *plan memory*: the state
p = (p1..p4) the current motion plan starts from, the time t_p it was made, the replan
counter r, the tracker's progress s_p [m] along the plan and the count o of overdue
replans, the rate p_end of the terminal phase, the car's speed v_p and acceleration
a_p when the plan was made, and kappa_0's *command memory* n1, n2 (the quantization
errors of its last two angle commands, when it feeds them back: ``steer_schedule:
noise_shaping``). p, t_p, r, o, p_end, v_p and a_p flow with zero derivative and only
jumps replace them (a switch into kappa_1 plans again from
where the car is, Algorithm 1, line 10). The plan itself is a deterministic function
of (p, v_p, r) and the planner's root seed (it plans from the car's true speed: a car
still moving must roll to a stop before a plan that begins in reverse, one at rest need
not), so the solution records every plan: the plan memory after each jump names it
(:meth:`ClosedLoop.plan_records`); :class:`PlanBook` only memoizes that function.

Modelling choices the paper leaves open, written down here:

- kappa_1 drives the kinematic car with (v, omega) from pure pursuit. In the extended
  state the speed is v_r + x5; under kappa_1 a critically damped speed servo
  ``u1 = -(v - v_cmd) / tau^2 - 2 x6 / tau`` makes it follow the plan's speed, so the
  speed and the acceleration are the same states in both modes and are continuous
  across every switch (bumpless transfer) with the paper's jump map x+ = x. Where
  v_cmd stops or reverses the car, tau is the braking constant tau_b (a car brakes
  harder than it speeds up; the planner's roll of a moving start uses the same law).
- The tracker's progress s_p is a state of the controller, like x5 and x6: it flows
  with s_p' = (s_near - s_p) / tau_p, where s_near is the arc length of the nearest
  plan point searched only ``search_window`` ahead of s_p. So a plan that comes back
  near itself is followed in order. Its rate is the third input u3 of the closed loop.
- A failed replanning leaves q = 1 with no plan: kappa_1 then brakes to a stop and the
  run reports the planner failure (the paper assumes a plan always exists).
- The paper's Assumption 3 (kappa_1 tracks the plan, so the car reaches T10 by the
  plan's end) can fail for a real tracker. Then, ``replan_after`` seconds after the
  plan's end, the supervisor plans again from where the car is: a jump with q+ = q = 1
  that only replaces the plan memory (D_replan = {q = 1, t - t_p >= T_drive +
  replan_after, dist > c10 n_c}). The plan's end is when the car, tracking it
  perfectly, reaches it: T_drive >= T_plan, the plan driven by pure pursuit's speed law
  and the speed servo from (v_p, a_p) (:mod:`pathinvariant.supervisor.driven`: a moving
  start's roll before it reverses, the stops at cusps and v_r inside U0 take time the
  plan's own clock does not have). Such jumps are counted apart from the mode switches,
  and each one marks a violation of Assumption 3. A failed plan (no tracker) is overdue
  ``replan_after`` seconds after it was made.
- Assumption 3 enforced, not only reported: the car may not stray farther than
  ``tracking_bound`` from the plan it tracks (below the planner's clearance margin, so
  that a car within it of a plan that keeps the margin from X_u never touches X_u).
  At a control instant where the tracker's distance to its plan reaches the bound
  (outside T10; not up to the end of the first reverse leg of a plan that reverses
  in its first or second leg, where the car
  rolls on while its servo reverses it: the planner checks that roll against X_u,
  ``planning.planner._roll_problem``), the supervisor plans again from where the car
  is: the same replan jump as an overdue plan, counted with them (o) and recorded with
  its cause (:attr:`PlanRecord.cause`, ``off_plan``).
- A replan loop is cut: after ``max_replans`` overdue replans (counted by o) D_replan
  is empty, and once the last plan is overdue kappa_1 brakes the car to rest; the run
  reports the loop and its cause (the metrics' ``replan_loop``).
- Inside U0, kappa_1 commands the nominal speed v_r instead of the plan's speed, so the
  car reaches the speed band of D_1 (``SwitchingRule.speed_enter_max``); only on the
  plan's last leg (a plan with reverse gear may cross U0 before its last cusp).
- Reverse gear: at a cusp the plan's speed changes sign through a stop; the servo below
  drives the speed state v_r + x5 through zero, so speed and acceleration stay
  continuous (only the jerk u1 changes there).
- The end of an open path (``terminal`` given, q = 2): from kappa_0, where the terminal
  controller's entry guard holds (and the car is not leaving U0), the supervisor hands
  the car to kappa_end, which stops it at the end point (:mod:`pathinvariant.control.
  terminal`); the terminal phase has no jump set. The switch into it is not one of
  Theorem 1's jumps: the paper's paths have no end.
- kappa_0's command memory (n1, n2) changes once per control period. It flows at
  the rates u4, u5 held with the command, (n' - n) / T, so that it holds the new values
  when the next command is computed (over a latency, the memory is predicted through
  the pending commands like the car); every jump resets it to 0 (a fresh schedule in
  the new mode), and the other controllers hold it (rates 0).
- Measurement noise (if any) enters what the controllers and the supervisor see, never
  the true state.
- Actuators (scenario section ``actuators``). With a steering servo (``steer_angle``)
  both controllers command the steering *angle*: u2 is the angle command, the plant's
  x4' = the servo's (lag, rate limit; the command quantized by whoever issues it), and
  kappa_1 sends pure pursuit's delta instead of driving x4 towards it by a rate. With
  a latency (``simulate(..., control_delay=d)``) the closed loop predicts the car over
  the commands still pending with the car's own model (:meth:`Car.commands_motion`) and
  evaluates kappa_0 or kappa_1 at the predicted state and time
  (:meth:`ClosedLoop.delayed_feedback`); the supervisor's guards see the measured state.
  With a speed loop (``speed_interface: speed``, :class:`~pathinvariant.car.SpeedLoop`)
  u1 is a speed command in every mode: kappa_1 sends the plan's speed v_cmd (its servo
  above is then the drive's own loop), kappa_end and a sampled kappa_0 designed for the
  loop send their commands, and a kappa_0 that gives a jerk (emulation) is sent the
  command whose loop jerk at the sample is that jerk (:meth:`SpeedLoop.command_for`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from pathinvariant.car import EXTENDED_STATE_DIM, Car, SpeedLoop, State, SteeringServo
from pathinvariant.hybrid import HybridSystem
from pathinvariant.paths import FootTracker
from pathinvariant.supervisor.driven import driven_duration, inside_u0
from pathinvariant.supervisor.noise import MeasurementNoise
from pathinvariant.supervisor.off_plan import off_plan_margin, roll_end
from pathinvariant.supervisor.switching import (
    GLOBAL,
    LOCAL,
    TERMINAL,
    Measurement,
    Mode,
    SwitchingRule,
)

__all__ = ["Memory", "HYBRID_STATE_DIM", "INPUT_DIM", "PlanBook", "PlanRecord", "ClosedLoop"]


class Memory(IntEnum):
    """Indices of the supervisor's states in z (after the plant's x1..x6)."""

    MODE = EXTENDED_STATE_DIM  # q
    PLAN_X1 = EXTENDED_STATE_DIM + 1  # p: the state the plan starts from (4 entries)
    PLAN_TIME = EXTENDED_STATE_DIM + 5  # t_p [s]
    PLAN_COUNT = EXTENDED_STATE_DIM + 6  # r
    PROGRESS = EXTENDED_STATE_DIM + 7  # s_p [m], the tracker's progress along the plan
    OVERDUE = EXTENDED_STATE_DIM + 8  # o, overdue replans so far
    STOP_RATE = EXTENDED_STATE_DIM + 9  # p' [1/s] of the terminal phase, set on entry
    PLAN_SPEED = EXTENDED_STATE_DIM + 10  # v_p [m/s], the car's speed when the plan was made
    PLAN_ACCEL = EXTENDED_STATE_DIM + 11  # a_p [m/s^2], its acceleration then
    COMMAND_MEMORY = EXTENDED_STATE_DIM + 12  # kappa_0's (n1, n2) [rad] (2 entries)


HYBRID_STATE_DIM = EXTENDED_STATE_DIM + 14
#: the closed loop's inputs: u1, u2 (the car's), u3 = s_p', (u4, u5) = (n1', n2')
INPUT_DIM = 5
_PLAN = slice(Memory.PLAN_X1, Memory.PLAN_X1 + 4)
_COMMAND_MEMORY = slice(Memory.COMMAND_MEMORY, Memory.COMMAND_MEMORY + 2)


@dataclass(frozen=True)
class PlanRecord:
    """One motion plan of a solution and the jump that made it.

    Attributes
    ----------
    index : int
        r, the replan counter (0 = the first plan).
    jump : int or None
        Hybrid time j of the post-jump state that started the plan; None for the plan
        made at the start (Algorithm 1, line 3).
    time : float
        t_p [s], when the plan was made.
    start : ndarray (4,)
        p, the (measured) state it starts from.
    result : PlannerResult
    cause : str
        Why it was made: ``start`` (plan 0), ``left_u0`` (a switch from kappa_0 into
        kappa_1), ``overdue`` (Assumption 3 failed: the plan ended outside T10) or
        ``off_plan`` (the car strayed ``tracking_bound`` from the plan it tracked).
    """

    index: int
    jump: int | None
    time: float
    start: np.ndarray
    result: object
    cause: str = "start"


@dataclass
class PlanBook:
    """Memo of the deterministic function (start state, replan index, start speed) ->
    (plan, tracker).

    Parameters
    ----------
    planner : callable
        ``planner(start, index, speed) -> PlannerResult`` for a start (x1, x2, x3, x4)
        of a car moving at ``speed`` [m/s]; the same arguments must always give the
        same result (seeded per index).
    make_tracker : callable
        ``make_tracker(plan) -> kappa_1``, with ``kappa_1(t, x) -> (v, omega)`` for the
        car state x (>= 4 components).
    """

    planner: object
    make_tracker: object
    entries: dict = field(default_factory=dict)
    driven: dict = field(default_factory=dict)

    @staticmethod
    def key(z) -> tuple:
        """(p, r, v_p) of the hybrid state z's current plan: its entry in the book."""
        return (tuple(float(v) for v in z[_PLAN]), int(z[Memory.PLAN_COUNT]),
                float(z[Memory.PLAN_SPEED]))

    def _entry(self, start, index: int, speed: float):
        key = (tuple(float(v) for v in start), int(index), float(speed))
        if key not in self.entries:
            result = self.planner(np.asarray(start, dtype=float), int(index), float(speed))
            tracker = self.make_tracker(result.plan) if result else None
            self.entries[key] = (result, tracker)
        return self.entries[key]

    def result(self, start, index: int, speed: float):
        """The PlannerResult for a plan made from ``start`` at ``speed`` as replan
        number ``index``."""
        return self._entry(start, index, speed)[0]

    def tracker(self, z):
        """kappa_1 of the hybrid state z's current plan, or None if planning failed."""
        return self._entry(*self.key(z))[1]

    def duration(self, z) -> float:
        """Duration [s] of the hybrid state z's current plan (0 if planning failed)."""
        result = self._entry(*self.key(z))[0]
        return result.plan.duration if result else 0.0

    def driven_duration(self, z, clock) -> float:
        """T_drive [s] of the hybrid state z's current plan: ``clock(result, tracker,
        v_p, a_p)`` (memoized; 0 if planning failed)."""
        key = self.key(z) + (float(z[Memory.PLAN_ACCEL]),)
        if key not in self.driven:
            result, tracker = self._entry(*key[:3])
            self.driven[key] = clock(result, tracker, key[2], key[3]) if result else 0.0
        return self.driven[key]

    def result_of(self, z) -> object:
        """The PlannerResult of the hybrid state z's current plan."""
        return self._entry(*self.key(z))[0]


class ClosedLoop(HybridSystem):
    """The closed-loop hybrid system of the paper, eq. (data-CLS-circle).

    Parameters
    ----------
    car : Car
    path : Path
    local_controller : callable
        kappa_0, ``(t, x) -> (u1, u2)`` for the 6-state x; one whose ``carries_memory``
        is true is called as ``shaped_step(t, x, memory) -> (u1, u2, memory')``
        (:class:`~pathinvariant.control.sampled.SampledLocalController`), its memory
        kept in z (n1, n2).
    plans : PlanBook
        The motion plans and their trackers kappa_1 (pure pursuit).
    rule : SwitchingRule
    nominal_speed : float
        v_r [m/s].
    noise : MeasurementNoise, optional
    speed_time_constant : float
        tau of kappa_1's speed servo [s].
    braking_time_constant : float, optional
        tau_b of kappa_1's speed servo while it stops or reverses the car [s]
        (:class:`~pathinvariant.car.SpeedLoop`; the planner's roll uses the same);
        None: tau.
    replan_after : float
        Time past a plan's end [s] after which kappa_1 plans again if the car has not
        reached T10 (see the module docstring).
    progress_time_constant : float
        tau_p of the tracker's progress state [s] (see the module docstring).
    servo : SteeringServo, optional
        The steering is commanded by an angle through this servo (``steer_angle``; see
        the module docstring); None: by its rate (the paper's model).
    prediction_step : float
        Largest RK4 step [s] of the prediction over a latency; with a servo at most
        :meth:`SteeringServo.model_step` (the lag resolved, as in kappa_0's model).
    max_replans : int
        Overdue replans before the supervisor stops replanning (a replan loop).
    terminal : TerminalStop, optional
        kappa_end for the end of an open path; None: kappa_0 drives on to the end.
    tracking_bound : float
        Largest distance [m] between the car and the plan it tracks before the
        supervisor plans again (see the module docstring); ``inf``: never.
    end_room : float
        With ``terminal``: the arc length [m] before the path's end within which the
        car does not enter kappa_0 (D_1 and the start; the planner's X_f leaves the
        same stretch out), so that kappa_0 settles before the stop begins; 0: none.
    speed_loop : SpeedLoop, optional
        The speed is commanded through the drive's speed loop (``speed_interface:
        speed``; see the module docstring): u1 is a speed command in every mode. None:
        u1 is the jerk (the paper's model).
    """

    def __init__(self, car: Car, path, local_controller, plans: PlanBook,
                 rule: SwitchingRule, nominal_speed: float,
                 noise: MeasurementNoise | None = None, speed_time_constant: float = 0.2,
                 replan_after: float = 3.0, progress_time_constant: float = 0.05,
                 servo: SteeringServo | None = None, prediction_step: float = 0.01,
                 max_replans: int = 3, terminal=None, tracking_bound: float = math.inf,
                 speed_loop: SpeedLoop | None = None, end_room: float = 0.0,
                 braking_time_constant: float | None = None):
        if isinstance(max_replans, bool) or not isinstance(max_replans, int) or max_replans < 0:
            raise ValueError(f"max_replans = {max_replans!r}: expected an integer >= 0")
        self.max_replans = max_replans
        self.terminal = terminal
        if not tracking_bound > 0:  # NaN too
            raise ValueError(f"tracking_bound = {tracking_bound!r}: expected a distance > 0 "
                             "[m] (inf: no bound)")
        self.tracking_bound = float(tracking_bound)
        if not (math.isfinite(end_room) and end_room >= 0):
            raise ValueError(f"end_room = {end_room!r}: expected an arc length >= 0 [m]")
        self.end_room = float(end_room)
        for name, value in (("speed_time_constant", speed_time_constant),
                            ("replan_after", replan_after),
                            ("progress_time_constant", progress_time_constant),
                            ("prediction_step", prediction_step)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a time > 0 [s]")
        self.replan_after = float(replan_after)
        self.car = car
        self.path = path
        self.local_controller = local_controller
        self.plans = plans
        self.rule = rule
        self.nominal_speed = float(nominal_speed)
        self.noise = noise
        self.speed_time_constant = float(speed_time_constant)
        #: kappa_1's speed servo: the critically damped loop of a speed command
        self.speed_servo = SpeedLoop(self.speed_time_constant, braking_time_constant)
        self.progress_time_constant = float(progress_time_constant)
        # one warm-started projection per step, shared by the guards and kappa_0 (a memo
        # of path.foot: it changes costs, not results)
        self._feet = FootTracker(path)
        if servo is not None and not isinstance(servo, SteeringServo):
            raise TypeError(f"servo = {servo!r}: expected a SteeringServo or None")
        self.servo = servo
        if speed_loop is not None and not isinstance(speed_loop, SpeedLoop):
            raise TypeError(f"speed_loop = {speed_loop!r}: expected a SpeedLoop or None")
        self.speed_loop = speed_loop
        self.prediction_step = float(prediction_step)
        # the latency's model steps as kappa_0's does: a servo's lag resolved
        self._model_step = (self.prediction_step if servo is None
                            else servo.model_step(self.prediction_step))

    def rebuilt(self, **changes) -> ClosedLoop:
        """The same closed loop with some parts replaced (constructor arguments by name),
        e.g. the robot loop's own plan book and kappa_0, without measurement noise."""
        parts = dict(car=self.car, path=self.path, local_controller=self.local_controller,
                     plans=self.plans, rule=self.rule, nominal_speed=self.nominal_speed,
                     noise=self.noise, speed_time_constant=self.speed_time_constant,
                     replan_after=self.replan_after,
                     progress_time_constant=self.progress_time_constant, servo=self.servo,
                     prediction_step=self.prediction_step, max_replans=self.max_replans,
                     terminal=self.terminal, tracking_bound=self.tracking_bound,
                     speed_loop=self.speed_loop, end_room=self.end_room,
                     braking_time_constant=self.speed_servo.braking_time_constant)
        unknown = set(changes) - set(parts)
        if unknown:
            raise TypeError(f"rebuilt(): unknown part(s) {sorted(unknown)}; expected some "
                            f"of {sorted(parts)}")
        parts.update(changes)
        return ClosedLoop(**parts)

    # -- what the controllers see ----------------------------------------------------

    def measured(self, t: float, z: np.ndarray) -> np.ndarray:
        """The plant state as measured at time t."""
        x = z[:EXTENDED_STATE_DIM]
        return self.noise.measure(t, x) if self.noise is not None else x

    def measurement(self, x: np.ndarray) -> Measurement:
        """Distance to the path, heading alignment, speed and room before the end of an
        open path of a (measured) state."""
        foot = self._feet(x[: State.HEADING])
        heading = float(x[State.HEADING])
        tangent = foot.tangent
        tangent_1, tangent_2 = float(tangent[0]), float(tangent[1])
        alignment = tangent_1 * math.cos(heading) + tangent_2 * math.sin(heading)
        room = math.inf
        if self.terminal is not None and self.end_room > 0:
            room = self.terminal.remaining(float(foot.lam)) - self.end_room
        return Measurement(
            distance=float(foot.distance),
            heading_alignment=alignment,
            speed=self.nominal_speed + float(x[State.SPEED_OFFSET]),
            steer=abs(float(x[State.STEER])),
            room=room,
        )

    # -- H = (C, F, D, G) ------------------------------------------------------------

    def feedback(self, t: float, z: np.ndarray) -> np.ndarray:
        """kappa(q, x) = q kappa_1(x) + (1 - q) kappa_0(x), paper eq. (Hyb-control-3),
        as the extended car's inputs (u1 -> x6, u2 -> x4) and the progress rate u3."""
        return self._control(t, self.measured(t, z), z, z[_COMMAND_MEMORY])

    def delayed_feedback(self, t: float, z: np.ndarray, pending: tuple) -> np.ndarray:
        """kappa(q, x) for a command that acts only after the ``pending`` ones
        ``((t_start, t_stop, u), ...)`` (a latency): evaluated at the state the car's own
        model predicts for the instant it starts to act (see the module docstring)."""
        x = self.measured(t, z)
        memory = z[_COMMAND_MEMORY]
        if pending:
            x = np.array(self.car.commands_motion(x, pending, self.nominal_speed, self.servo,
                                                  self._model_step, self.speed_loop))
            for start, stop, u in pending:  # the memory's held rates, exact
                memory = memory + (stop - start) * np.asarray(u[3:])
            t = float(pending[-1][1])
        return self._control(t, x, z, memory)

    def _control(self, t: float, x: np.ndarray, z: np.ndarray, memory) -> np.ndarray:
        """kappa(q, x) at the (measured or predicted) plant state x; q and the plan
        memory from z, kappa_0's command memory (n1, n2) as it will be when the command
        acts."""
        q = int(z[Memory.MODE])
        loop = self.speed_loop
        if q == LOCAL:
            kappa_0, foot = self.local_controller, self._feet(x[: State.HEADING])
            rates = (0.0, 0.0)
            if getattr(kappa_0, "carries_memory", False):
                n1, n2 = float(memory[0]), float(memory[1])
                u1, u2, (m1, m2) = kappa_0.shaped_step(t, x, (n1, n2), foot=foot)
                rates = ((m1 - n1) / kappa_0.period, (m2 - n2) / kappa_0.period)
            else:
                u1, u2 = kappa_0(t, x, foot=foot)
            if loop is not None and getattr(kappa_0, "speed_loop", None) is None:
                # a kappa_0 that gives a jerk (emulation): the command with that loop jerk
                u1 = loop.command_for(self.nominal_speed + float(x[State.SPEED_OFFSET]),
                                      float(x[State.ACCEL]), u1)
            return np.array([u1, u2, 0.0, *rates], dtype=float)
        if q == TERMINAL:
            u1, u2 = self.terminal(t, x, rate=float(z[Memory.STOP_RATE]))
            return np.array([u1, u2, 0.0, 0.0, 0.0], dtype=float)
        tracker = self.plans.tracker(z)
        speed = self.nominal_speed + x[State.SPEED_OFFSET]
        progress_rate = 0.0
        angle = float(x[State.STEER])
        if tracker is None:  # planning failed: brake to a stop, hold the steering
            v_cmd, omega = 0.0, 0.0
        else:
            progress = float(z[Memory.PROGRESS])
            cmd = tracker.command(x, progress)
            v_cmd, omega = cmd.speed, cmd.steer_rate
            if self.servo is not None:
                angle = cmd.steer_target
            progress_rate = (cmd.progress - progress) / self.progress_time_constant
            if cmd.final_leg and self.measurement(x).distance < self.rule.leave_distance:
                v_cmd = self.nominal_speed  # inside U0: into D_1's speed band
        if self.replans_exhausted(z) and t >= self.plan_deadline(z):
            v_cmd = 0.0  # a replan loop was cut: brake to rest
        if self.servo is not None:  # the steering angle interface: send delta itself
            omega = self.servo.command(angle, self.car.max_steer)
        if loop is not None:  # the drive's speed loop takes the speed itself
            return np.array([v_cmd, omega, progress_rate, 0.0, 0.0], dtype=float)
        u1 = self.speed_servo.jerk(speed, x[State.ACCEL], v_cmd)
        return np.array([u1, omega, progress_rate, 0.0, 0.0], dtype=float)

    def flow_map_with_input(self, t: float, z: np.ndarray, u: np.ndarray) -> np.ndarray:
        """F(z) = (F_P(x, kappa(q, x)), 0, s_p'): of the memory only the progress flows."""
        dz = np.zeros(HYBRID_STATE_DIM)
        x = z[:EXTENDED_STATE_DIM]
        if self.speed_loop is not None:
            dz[:EXTENDED_STATE_DIM] = self.car.actuated_rhs(x.tolist(), float(u[0]), float(u[1]),
                                                            self.nominal_speed, self.servo,
                                                            self.speed_loop)
        elif self.servo is None:
            dz[:EXTENDED_STATE_DIM] = self.car.extended_rhs(x, u[0], u[1], self.nominal_speed)
        else:
            dz[:EXTENDED_STATE_DIM] = self.car.servo_rhs(x, u[0], u[1], self.nominal_speed,
                                                         self.servo)
        dz[Memory.PROGRESS] = u[2]
        dz[_COMMAND_MEMORY] = u[3:]
        return dz

    def flow_held(self, t: float, z: np.ndarray, u: np.ndarray, h: float,
                  steps: int) -> np.ndarray:
        """z after ``steps`` RK4 steps of h with u held: the car's own fused RK4 in
        plain floats (:meth:`Car.held_input_motion`, :meth:`Car.servo_motion`); the
        memory is constant and the progress moves at its held rate u3 (exact)."""
        values = z.tolist()  # plain floats: the same sums as on the array, cheaper
        x = values[:EXTENDED_STATE_DIM]
        u1, u2, u3, u4, u5 = u.tolist()
        duration = h * steps
        if self.speed_loop is not None:
            x = self.car.actuated_motion(x, u1, u2, self.nominal_speed, self.servo,
                                         self.speed_loop, duration, steps)
        elif self.servo is None:
            x = self.car.held_input_motion(x, u1, u2, self.nominal_speed, duration, steps)
        else:
            x = self.car.servo_motion(x, u1, u2, self.nominal_speed, self.servo, duration,
                                      steps)
        values[:EXTENDED_STATE_DIM] = x
        values[Memory.PROGRESS] += u3 * duration
        values[Memory.COMMAND_MEMORY] += u4 * duration
        values[Memory.COMMAND_MEMORY + 1] += u5 * duration
        return np.array(values)

    def applied_steer_rate(self, steer, u2):
        """x4' the plant applies for the input u2 (a rate, or the servo's angle
        command); floats or arrays."""
        if self.servo is None:
            return self.car.saturated_steer_rate(steer, u2)
        return self.servo.steer_rate(steer, u2)

    def plan_deadline(self, z: np.ndarray) -> float:
        """t_p + T_drive + replan_after [s]: when the current plan is overdue."""
        return float(z[Memory.PLAN_TIME] + self.plans.driven_duration(z, self._drive)
                     + self.replan_after)

    def _drive(self, result, tracker, speed: float, accel: float) -> float:
        """T_drive [s] of a plan: the later of its own clock T_plan and its driven
        duration (:func:`~pathinvariant.supervisor.driven.driven_duration`); T_plan for a
        tracker that does not give its speed law (or a plan without positions), and
        where the driven model never reaches the plan's end (then the plan is overdue
        on its own clock, and the overdue replan is counted in the run's metrics)."""
        plan = result.plan
        if (getattr(tracker, "speed_at", None) is None or plan.duration == 0
                or not hasattr(plan, "position_length")):
            return float(plan.duration)
        inside = inside_u0(self.path, tracker.points, self.rule.leave_distance)
        servo = self.speed_loop or self.speed_servo
        drive = driven_duration(tracker, plan.position_length(), servo, speed, accel,
                                inside=inside, nominal_speed=self.nominal_speed,
                                limit=10.0 * plan.duration + 60.0)
        return float(plan.duration) if drive is None else max(float(plan.duration), drive)

    def replans_exhausted(self, z: np.ndarray) -> bool:
        """max_replans overdue replans made: D_replan is empty from here on."""
        return int(z[Memory.OVERDUE]) >= self.max_replans

    def off_plan_guard(self, t: float, z: np.ndarray) -> float:
        """>= 0 where the (measured) car is ``tracking_bound`` or farther from the plan
        it tracks (the tracker's nearest plan point from the carried progress); -1
        without a bound, without a plan, outside kappa_1, or during the roll before a
        reverse leg (the rule :func:`~pathinvariant.supervisor.off_plan.off_plan_margin`,
        shared with the batch of runs)."""
        if self.tracking_bound == math.inf or int(z[Memory.MODE]) != GLOBAL:
            return -1.0
        tracker = self.plans.tracker(z)
        if tracker is None:
            return -1.0
        progress = float(z[Memory.PROGRESS])
        cmd = tracker.command(self.measured(t, z), progress)
        return float(off_plan_margin(cmd.distance_to_plan, progress, roll_end(tracker),
                                     self.tracking_bound))

    def jump_guards(self, t: float, z: np.ndarray) -> np.ndarray:
        """(switch guard of D_q, overdue-plan guard of D_replan, terminal guard);
        >= 0 on the sets."""
        q = int(z[Memory.MODE])
        x = self.measured(t, z)
        m = self.measurement(x)
        overdue = -1.0
        if q == GLOBAL and not self.replans_exhausted(z):
            # Assumption 3 fails only outside T10: inside it kappa_1 is bringing the
            # speed and steering into D_1's bands, a new plan would not help
            late = max(t - self.plan_deadline(z), self.off_plan_guard(t, z))
            overdue = min(late, m.distance - self.rule.enter_distance)
        terminal = -1.0
        if q == LOCAL and self.terminal is not None:
            terminal = self.terminal.entry_guard(x, self._feet(x[: State.HEADING]))
        return np.array([self.rule.jump_guard(q, m), overdue, terminal])

    #: C = {all guards <= 0}, the closure of the complement of D (D = {any guard >= 0},
    #: the default indicators): the simulator evaluates the guards once per step
    flow_guards = jump_guards

    #: the supervisor is part of the digital controller: under a control period its
    #: sets are checked at the control instants, as a robot's loop does
    sampled_sets = True

    def jump_map(self, t: float, z: np.ndarray) -> np.ndarray:
        """G(z): q+ = 1 - q, x+ = x; entering kappa_1 starts a new plan from here. An
        overdue plan (q = 1, not yet in D_1) is replaced by a new one, q+ = q. From
        kappa_0, the terminal guard alone (not leaving U0) hands over to kappa_end."""
        z_next = z.copy()
        q = int(z[Memory.MODE])
        switch, _, terminal = self.jump_guards(t, z)
        if q == LOCAL:
            q_next = GLOBAL if (switch >= 0.0 or terminal < 0.0) else TERMINAL
        else:
            q_next = LOCAL if switch >= 0.0 else GLOBAL
            if q_next == GLOBAL:
                z_next[Memory.OVERDUE] = z[Memory.OVERDUE] + 1
        z_next[Memory.MODE] = q_next
        z_next[_COMMAND_MEMORY] = 0.0
        if q_next == TERMINAL:
            z_next[Memory.STOP_RATE] = self.terminal.rate_for(self.measured(t, z))
        if q_next == GLOBAL:
            seen = self.measured(t, z)
            z_next[_PLAN] = seen[: State.SPEED_OFFSET]
            z_next[Memory.PLAN_SPEED] = self.nominal_speed + seen[State.SPEED_OFFSET]
            z_next[Memory.PLAN_ACCEL] = seen[State.ACCEL]
            z_next[Memory.PLAN_TIME] = t
            z_next[Memory.PLAN_COUNT] = z[Memory.PLAN_COUNT] + 1
            z_next[Memory.PROGRESS] = 0.0
        return z_next

    # -- the plans of a solution -------------------------------------------------------

    def plan_records(self, solution) -> list[PlanRecord]:
        """Every plan of a solution of this system, with the jump that made it.

        The plan memory of the first sample (q = 1 at the start) and of each post-jump
        sample that changed the replan counter r name the plans; each is looked up in
        the deterministic (start, index, speed) -> plan function.
        """
        z = solution.x
        rows = [(0, None, "start")] if int(z[0, Memory.MODE]) == GLOBAL else []
        for i in solution.jump_indices:
            if z[i + 1, Memory.PLAN_COUNT] != z[i, Memory.PLAN_COUNT]:
                rows.append((int(i) + 1, int(solution.j[i + 1]),
                             self._replan_cause(float(solution.t[i]), z[i])))
        return [PlanRecord(index=int(z[k, Memory.PLAN_COUNT]), jump=jump,
                           time=float(z[k, Memory.PLAN_TIME]), start=z[k, _PLAN].copy(),
                           result=self.plans.result_of(z[k]), cause=cause)
                for k, jump, cause in rows]

    def _replan_cause(self, t: float, z: np.ndarray) -> str:
        """PlanRecord.cause of the plan made by a jump from the pre-jump state z."""
        if int(z[Memory.MODE]) != GLOBAL:
            return "left_u0"
        return "off_plan" if self.off_plan_guard(t, z) >= 0.0 else "overdue"

    # -- Algorithm 1, line 1-4 ---------------------------------------------------------

    def initial_state(self, x0, t0: float = 0.0, *, local_allowed: bool = True) -> np.ndarray:
        """z(0, 0): kappa_0 if the supervisor's entry bands hold at x0 and
        ``local_allowed`` (the caller's check of the local controller's own hypotheses,
        e.g. Lemma 1's barrier conditions), else kappa_1 with plan 0."""
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (EXTENDED_STATE_DIM,):
            raise ValueError(f"x0 shape {x0.shape}: expected ({EXTENDED_STATE_DIM},)")
        z = np.zeros(HYBRID_STATE_DIM)
        z[:EXTENDED_STATE_DIM] = x0
        seen = self.measured(t0, z)
        q = self.rule.initial_mode(self.measurement(seen)) if local_allowed else GLOBAL
        z[Memory.MODE] = Mode(q)
        z[_PLAN] = seen[: State.SPEED_OFFSET]
        z[Memory.PLAN_SPEED] = self.nominal_speed + seen[State.SPEED_OFFSET]
        z[Memory.PLAN_ACCEL] = seen[State.ACCEL]
        z[Memory.PLAN_TIME] = t0
        z[Memory.PLAN_COUNT] = 0 if q == GLOBAL else -1  # -1: no plan made yet
        return z
