"""kappa_0 for sampled data: the held inputs chosen on the car's own model.

A car is commanded at a fixed rate and holds each command until the next (zero-order
hold, ZOH). Emulating the continuous kappa_0 (evaluating it at the samples and holding
it) leaves a transverse error of order T where the curvature varies. This design keeps
kappa_0's closed loop as the *target* and chooses the held inputs so that the car, as
its own model predicts it, reaches that target at the samples (docs/sampled_data.md):

1. (latency) predict the state at the instant the new command starts to act, through
   the commands still pending (``pending``, from the simulator or the robot's loop);
2. evaluate the continuous kappa_0 there: the tangential input u1 (CLF-CBF speed filter,
   then limited so that the speed stays >= ``min_speed`` over the whole period, not
   only at the samples) and the first guess of the steering rate u2;
3. target: xi_ref = o(t + 3T) + Phi_3T(xi - o(t)), the continuous chain
   xi''' = kappa_xi(xi) (paper eq. (v_trans), integrated by RK4) run for N periods on
   the deviation from o, the transverse state the hold itself imposes at the samples
   (:func:`hold_offset_rows`: the held chain's solution that keeps xi1 = 0 at every
   sample, from the steering rate the path needs at the four predicted samples; with
   a steering servo, :func:`servo_hold_offset_rows`, the held angle's);
4. solve for N held steering rates (w_1..w_N) with the car's own model such that the
   predicted xi after N periods equals xi_ref: N = 3 equations (xi1, xi2, xi3; the
   relative degree) in 3 unknowns, by a chord-Newton iteration whose Jacobian is the
   exact ZOH discretization of the triple integrator scaled by L_g2 L_f^2 alpha;
5. apply w_1 only and start again at the next sample (receding horizon).

On the linear chain the law this gives is linear, v_k = -K(T) xi_k, with K(T) -> the
continuous gains as T -> 0 (no 1/T^3 deadbeat gain: noise is amplified like the
continuous design's), and its poles are those of the continuous closed loop to O(T).
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from pathinvariant._checks import finite_float, positive_float
from pathinvariant.car import SpeedLoop, SteeringServo
from pathinvariant.control._backend import ARRAY, SCALAR
from pathinvariant.control.local import LocalController, LocalControlResult
from pathinvariant.control.transverse import lie_derivatives

__all__ = ["SampledLocalController", "SampledControlResult", "SampledControlStatus",
           "ServoEmulation", "STEER_SCHEDULES", "hold_offset_rows", "horizon_matrix",
           "noise_shaped_command", "servo_hold_offset_rows", "speed_floor_bound"]

#: how quantized angle commands are chosen (:class:`SampledLocalController`)
STEER_SCHEDULES = ("nearest", "noise_shaping")


class SampledControlStatus(IntEnum):
    """Outcome of one sampled-data kappa_0 step."""

    OK = 0
    #: the continuous kappa_0 is undefined at the (predicted) state: see ``continuous``
    CONTINUOUS_FAILED = 1
    #: the horizon equations were not solved to ``tolerance`` in ``max_iterations``
    #: (the plan is held if its residual is <= ``accept_residual``, else the fallback)
    NOT_CONVERGED = 2
    #: the plan would drive the steering past +-x4_max (where the model's saturation makes
    #: the horizon equations singular): the fallback is held
    STEER_LIMIT = 3


class SampledControlResult(NamedTuple):
    """One sampled-data kappa_0 step with its diagnostics.

    Attributes
    ----------
    u1, u2 : the held inputs, u1 -> x6 [m/s^3], u2 -> x4 [rad/s] (NaN on failure).
    status : SampledControlStatus.
    iterations : chord-Newton iterations taken.
    residual : max(|r1|, T |r2|, T^2 |r3|) [m], r = xi_pred - xi_ref, after the last iteration.
    steering_plan : (w_1, ..., w_N), the held steering rates over the horizon.
    xi_target : xi_ref, the continuous chain's state after N periods, from the hold's
        offset o.
    speed_limited : True where u1 was raised to keep the speed >= min_speed.
    continuous : LocalControlResult of kappa_0 at the (predicted) state.
    """

    u1: float
    u2: float
    status: SampledControlStatus
    iterations: int
    residual: float
    steering_plan: tuple
    xi_target: tuple
    speed_limited: bool
    continuous: LocalControlResult


def horizon_matrix(period: float, horizon: int) -> np.ndarray:
    """M with xi_N = A^N xi_0 + M (v_1..v_N) for the triple integrator under ZOH.

    A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]], B = (T^3/6, T^2/2, T) (the exact
    discretization of xi''' = v with v held over each period T); column j is
    A^(N-1-j) B. Shape (3, N).
    """
    T = positive_float("period", period)
    a = np.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    b = np.array([T ** 3 / 6.0, 0.5 * T * T, T])
    return np.column_stack([np.linalg.matrix_power(a, horizon - 1 - j) @ b
                            for j in range(horizon)])


def hold_offset_rows(period: float) -> np.ndarray:
    """R with o(t_k) = D22 R[0] w and o(t_k + 3T) = D22 R[1] w, w = (w*(t_k + jT)), j = 0..3.

    o is the transverse state (xi1, xi2, xi3) at the sample instants of the periodic
    solution of the held chain d^3 xi1 / dt^3 = D22 (w_k - w*(t)) that keeps xi1 = 0 at
    every sample (w* the steering rate the path needs, w_k the held rates):
    o = (0, -T^4 c / 90, T^4 e / 60 - T^2 b / 12), with b, c, e the first derivative,
    the second / 2 and the third / 6 of w* at that instant (exact for a cubic w*, and to
    O(T^4) for a linearly varying D22; docs/sampled_data.md). Here w* is the cubic
    through its values at t_k + jT, so R is linear in them. Shape (2, 3, 4).
    """
    T = positive_float("period", period)
    nodes = np.linalg.inv(np.array([[(j * T) ** i for i in range(4)] for j in range(4)]))
    rows = []
    for tau in (0.0, 3.0 * T):
        b = nodes[1] + 2.0 * tau * nodes[2] + 3.0 * tau * tau * nodes[3]
        c = nodes[2] + 3.0 * tau * nodes[3]
        rows.append([np.zeros(4), -T ** 4 * c / 90.0, T ** 4 * nodes[3] / 60.0 - T * T * b / 12.0])
    return np.array(rows)


def servo_hold_offset_rows(period: float, time_constant: float, *, degree: int = 6,
                           span: int = 10, drift=(0.0, 0.0, 0.0)) -> np.ndarray:
    """:func:`hold_offset_rows` for angle commands through a first-order servo of lag tau.

    The held chain is then xi3' = (D22 (delta_k - x4*(t)) - xi3) / tau - D22 w*(t) (x4*
    the path's steering, x4*' = w*; the servo's x4' = (delta_k - x4) / tau, rate limit
    and quantization left out). Its solution that keeps xi1 = 0 at every sample, for w*
    the cubic through its values at t_k + jT, is found as polynomials in t of the
    commands and of (xi2, xi3) at the samples (degree ``degree``, fitted to the exact
    one-period map at 2 ``span`` + 1 samples, a consistent linear system). Same shape
    and use as :func:`hold_offset_rows` (docs/sampled_data.md, "the servo's offset").

    ``drift`` = f makes w* = w0(t) + f . xi depend on the transverse state, as the car's
    does (L_f^3 alpha depends on xi); the rows are then in the values of w0. The
    controller uses f = 0 (w* as given): the state dependence is what the servo design
    leaves at 20 Hz (docs/sampled_data.md, "the servo's bias").
    """
    T = positive_float("period", period)
    tau = positive_float("time_constant", time_constant)
    # one period of (xi1, xi2, xi3, r = x4* - x4*(t_k), w*, w*', w*'', w*''', nu) with
    # nu = delta_k - x4*(t_k) held, per unit D22
    flow = np.zeros((9, 9))
    flow[0, 1] = flow[1, 2] = flow[3, 4] = flow[4, 5] = flow[5, 6] = flow[6, 7] = 1.0
    flow[2, 2], flow[2, 3], flow[2, 4], flow[2, 8] = -1.0 / tau, -1.0 / tau, -1.0, 1.0 / tau
    flow[2, :3] -= drift  # xi3' = x4' - w*, r' = w*: w* - w0 = f . xi in both
    flow[3, :3] += drift
    from scipy.linalg import expm  # here: a run without this controller needs no scipy

    step = expm(flow * T)
    n = degree + 1

    def powers(t):
        return np.array([t**i for i in range(n)])

    rows = np.zeros((2, 3, 4))  # per basis w*(t) = t^m first, then to values at t_k + jT
    for m in range(4):
        equations, values = [], []
        for k in range(-span, span + 1):
            t = k * T
            start = np.zeros((9, 3 * n))  # (xi2, xi3, nu) = (Q, R, P)(t_k), xi1 = 0
            start[1, :n], start[2, n:2 * n], start[8, 2 * n:] = powers(t), powers(t), powers(t)
            exogenous = np.zeros(9)
            exogenous[4:8] = [math.perm(m, d) * t ** (m - d) if d <= m else 0.0
                              for d in range(4)]
            end = np.zeros((3, 3 * n))
            end[1, :n], end[2, n:2 * n] = powers(t + T), powers(t + T)
            equations.append((step @ start)[:3] - end)
            values.append(-(step @ exogenous)[:3])
        solution = np.linalg.lstsq(np.vstack(equations), np.concatenate(values), rcond=None)[0]
        for e, t in enumerate((0.0, 3.0 * T)):
            rows[e, 1, m] = powers(t) @ solution[:n]
            rows[e, 2, m] = powers(t) @ solution[n:2 * n]
    nodes = np.linalg.inv(np.array([[(j * T) ** i for i in range(4)] for j in range(4)]))
    return rows @ nodes


def noise_shaped_command(servo: SteeringServo, angle: float, max_steer: float,
                         memory) -> tuple:
    """(command, memory'): second-order error feedback of the servo's quantization.

    ``memory`` = (n_1, n_2), the quantization errors of the last two commands [rad]. The
    command is the grid angle nearest to a = angle + 2 n_1 - n_2 and n_0 = a - command, so
    the commands sent are angle - (1 - z^-1)^2 n: the sum of their errors is n_0 - n_1
    and its sum n_0, both bounded by the quantum. The car's lateral error is the double
    integral of the steering error, so it sees n_0 (at most quantum / 2) instead of the
    growing sum of a constant rounding error (docs/sampled_data.md, "The paper's car").
    n_0 is kept within +-quantum / 2: at the steering limit the clip's part is dropped,
    never carried (no wind-up). A non-finite angle is passed on with the memory
    unchanged.
    """
    n_1, n_2 = memory
    wanted = angle + 2.0 * n_1 - n_2
    if not math.isfinite(wanted):
        return wanted, (n_1, n_2)
    command = servo.command(wanted, max_steer)
    half = 0.5 * servo.quantum
    return command, (min(max(wanted - command, -half), half), n_1)


def speed_floor_bound(speed: float, accel: float, floor: float, rate: float,
                      period: float) -> float:
    """The least jerk u1 that keeps the speed >= ``floor`` over a whole held period.

    With h = v - floor and h1 = h' + c h (c = ``rate``), h1 >= 0 on [0, T] implies
    h(t) >= h(0) e^{-c t} >= 0 between the samples, not only at them (floats, or
    arrays of one start per entry). Under a held u1,
    h1(tau) = h1(0) + (u1 + c x6) tau + c u1 tau^2 / 2, so h1 >= 0 on (0, T] reads
    u1 >= f(tau) = -(h1(0) + c x6 tau) / (tau + c tau^2 / 2) for every tau in (0, T];
    the maximum of f is at tau = T or where f' = 0, the roots of
    (c x6 c / 2) tau^2 + h1(0) c tau + h1(0) = 0.

    From h1(0) >= 0 (the barrier's set S2) every u1 >= the bound keeps h1 >= 0 on the
    whole period, so h1(T) >= 0 again: the guarantee holds sample after sample. When
    h1(0) < 0 (outside S2) the bound brings h1 back to 0 at tau = T (f(T); the speed may
    dip below the floor within that period).
    """
    h1 = accel + rate * (speed - floor)
    a = rate * accel

    def f(tau):
        return -(h1 + a * tau) / (tau * (1.0 + 0.5 * rate * tau))

    xp = SCALAR if type(h1) is float else ARRAY
    bound = f(period)
    qa, qb, qc = 0.5 * a * rate, h1 * rate, h1
    real = (qa != 0.0) & (qb * qb - 4.0 * qa * qc >= 0.0)  # f' = 0 has real roots
    if xp.all(xp.logical_not(real)):
        return bound
    qa = xp.where(real, qa, 1.0)
    root = xp.sqrt(xp.where(real, qb * qb - 4.0 * qa * qc, 0.0))
    for tau in ((-qb + root) / (2.0 * qa), (-qb - root) / (2.0 * qa)):
        inside = real & (0.0 < tau) & (tau <= period)
        value = f(xp.where(inside, tau, period))  # f(period) = bound where outside
        bound = xp.where(value > bound, value, bound)
    return bound


class SampledLocalController:
    """kappa_0 redesigned for a zero-order hold at ``period`` (see the module notes).

    Parameters
    ----------
    continuous : LocalController
        The continuous design whose closed loop is the target (its car, path, laws).
    period : float
        Control period T [s].
    prediction_step : float, default 0.005
        Largest RK4 step [s] of the prediction (the car's model and the reference chain).
        Its RK4 error is what remains at 100 Hz (at 10 ms: 2.8e-9 m on a circle under a
        speed reference sin(t), 4e-11 m at 5 ms; docs/sampled_data.md). With a servo the
        car's model takes steps of at most tau / 50 (its lag resolved).
    latency : float, default 0
        Commands act this long after the sample [s]; the state is predicted over it
        through the pending commands (``pending`` of :meth:`__call__`).
    min_speed : float, default 0.02
        The speed v_r + x5 is kept >= min_speed [m/s] over every period (sampled
        high-order barrier, :func:`speed_floor_bound`).
    tolerance : float, default 1e-12
        Stop when max(|r1|, T |r2|, T^2 |r3|) [m] is below it, r = xi_pred - xi_ref
        after the horizon (position-equivalent units).
    max_iterations : int, default 8
    accept_residual : float, default 1e-6
        An unconverged plan is still held if its residual is at most this [m]. The
        *fallback*, for a plan that is not (or not finite, or past the steering limit),
        is the continuous law's input emulated (far from the path, in a transient, where
        the hold's precision matters least): the design degrades to emulation, never
        to an unbounded steering rate. A held steering rate is clipped so that x4
        reaches at most +-x4_max at the end of the period (the steering stops at the
        limit exactly, not inside a plant step).
    servo : SteeringServo, optional
        The steering is commanded by an angle through this servo (lag, rate limit,
        quantization; ``steer_angle`` interface): the controller returns (u1, steering
        angle command [rad], quantized) instead of (u1, steering rate), plans the
        commanded angles on the servo's model and predicts the latency with it. The
        hold's offset o is then the held angle's (:func:`servo_hold_offset_rows`).
    speed_loop : SpeedLoop, optional
        The speed is commanded through this loop (``speed_interface: speed``): u1 is the
        speed command whose loop jerk at the sample is the speed filter's, and the
        prediction integrates the loop (:meth:`Car.actuated_motion`).
    steer_schedule : {"nearest", "noise_shaping"}, default "nearest"
        How a quantized angle command is chosen: the grid angle nearest to the plan's
        (``__call__``), or with the quantization's error fed back
        (:func:`noise_shaped_command`, :meth:`shaped_step`, whose memory the caller
        keeps: the closed loop holds it in its state). Only with a quantized servo.
        :meth:`evaluate` has no memory: its u2 is the nearest command.

    Examples
    --------
    >>> from pathinvariant.car import Car
    >>> from pathinvariant.paths import Circle
    >>> k0 = LocalController(Car(0.3, 0.6), Circle(1.5), 1.0)
    >>> kappa = SampledLocalController(k0, 0.05)
    >>> u1, u2 = kappa(0.0, [1.5, 0.0, 1.5707963267948966, 0.1993373049, 0.0, 0.0])
    """

    def __init__(self, continuous: LocalController, period: float, *,
                 prediction_step: float = 0.005, latency: float = 0.0,
                 min_speed: float = 0.02, tolerance: float = 1e-12,
                 max_iterations: int = 8, accept_residual: float = 1e-6,
                 servo: SteeringServo | None = None, speed_loop: SpeedLoop | None = None,
                 steer_schedule: str = "nearest"):
        if not isinstance(continuous, LocalController):
            raise TypeError(f"continuous = {continuous!r}: expected a LocalController")
        self.continuous = continuous
        self.period = positive_float("period", period)
        horizon = self.horizon = 3  # N: the transverse relative degree
        if servo is not None and not isinstance(servo, SteeringServo):
            raise TypeError(f"servo = {servo!r}: expected a SteeringServo or None")
        self.servo = servo
        if speed_loop is not None and not isinstance(speed_loop, SpeedLoop):
            raise TypeError(f"speed_loop = {speed_loop!r}: expected a SpeedLoop or None")
        self.speed_loop = speed_loop
        if steer_schedule not in STEER_SCHEDULES:
            raise ValueError(f"steer_schedule = {steer_schedule!r}: expected one of "
                             f"{STEER_SCHEDULES}")
        if steer_schedule != "nearest" and (servo is None or servo.quantum == 0):
            raise ValueError(f"steer_schedule = {steer_schedule!r}: expected 'nearest' "
                             "without a quantized servo")
        self.steer_schedule = steer_schedule
        self.prediction_step = positive_float("prediction_step", prediction_step)
        self.latency = finite_float("latency", latency)
        if self.latency < 0:
            raise ValueError(f"latency = {latency!r}: expected a time >= 0 [s]")
        self.min_speed = finite_float("min_speed", min_speed)
        if not 0 <= self.min_speed < continuous.nominal_speed:
            raise ValueError(f"min_speed = {min_speed!r}: expected a speed in [0, v_r = "
                             f"{continuous.nominal_speed!r}) [m/s]")
        self.tolerance = positive_float("tolerance", tolerance)
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) or (
                max_iterations < 1):
            raise ValueError(f"max_iterations = {max_iterations!r}: expected an integer >= 1")
        self.max_iterations = max_iterations
        self.accept_residual = positive_float("accept_residual", accept_residual)
        # the car's model resolves the servo's lag (6.0e-8 m on the ellipse at 100 Hz at
        # h = tau / 10; 3.3e-9 at tau / 50, docs/sampled_data.md)
        self._model_step = (self.prediction_step if servo is None
                            else servo.model_step(self.prediction_step))
        self.substeps = max(1, math.ceil(self.period / self._model_step - 1e-9))
        # the target needs no model accuracy: RK4 steps of <= 3 prediction steps
        self._reference_steps = max(1, math.ceil(3 * self.period / (3 * self.prediction_step)
                                                 - 1e-9))
        T = self.period
        self._scale = (1.0, T, T * T)
        self._offset_rows = (hold_offset_rows(T) if servo is None else  # o at t_k, t_k + 3T
                             servo_hold_offset_rows(T, servo.time_constant)).tolist()
        chain_zoh = horizon_matrix(T, 3)
        if servo is not None:  # the servo's lag in the Jacobian
            chain_zoh = _servo_horizon_matrix(T, servo.time_constant)
        # Jacobian of (xi_pred - xi_ref) in the plan, divided by D22 (a chord: exact
        # solution, approximate Jacobian); xi_ref = Phi(xi - o(t_k)) + o(t_k + 3T) depends
        # on the plan only through the predicted w*, weakly (docs/sampled_data.md)
        k1, k2, k3 = continuous.transverse_law.gains
        chain = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-k1, -k2, -k3]])
        from scipy.linalg import expm  # here: a run without this controller needs no scipy

        phi = expm(chain * (horizon * T))
        self._phi = phi.tolist()  # d xi_ref / d xi (linear law)
        self._solve = np.linalg.inv(chain_zoh).tolist()
        # constants of the float hot path
        self._car = continuous.car
        self._v_r = continuous.nominal_speed
        self._s_components = continuous.path.s_components
        self._wheelbase = continuous.car.wheelbase
        self._gains = continuous.transverse_law.gains
        self._exponents = continuous.transverse_law.exponents
        self._barrier_rate = continuous.speed_filter.barrier_rates[0]

    def __repr__(self) -> str:
        return (f"SampledLocalController({self.continuous!r}, period={self.period!r}, "
                f"latency={self.latency!r})")

    # the continuous design's parts, as LocalController exposes them
    @property
    def car(self):
        return self.continuous.car

    @property
    def path(self):
        return self.continuous.path

    @property
    def nominal_speed(self) -> float:
        return self.continuous.nominal_speed

    @property
    def linearization(self):
        return self.continuous.linearization

    @property
    def speed_filter(self):
        return self.continuous.speed_filter

    @property
    def transverse_law(self):
        return self.continuous.transverse_law

    @property
    def reference(self):
        return self.continuous.reference

    def __call__(self, t, x, pending=(), foot=None):
        """(u1, u2) to hold from t + latency on; NaN where the step failed. ``foot``: the
        projection of x's position if the caller has it (used unless x is predicted)."""
        return self._held(t, x, pending, foot, True)

    def _held(self, t, x, pending, foot, quantize: bool) -> tuple:
        """(u1, u2) of :meth:`__call__`, the angle command quantized if ``quantize``."""
        x, t = self._start(t, x, pending)
        # kappa_0's own formula (LocalController.__call__'s), with its transverse
        # quantities: their alpha chain at x is the step's first Lie evaluation
        u1, u2, _, _, ts = self.continuous._kappa_0(t, x, None if pending else foot)[:5]
        if not (math.isfinite(u1) and math.isfinite(u2)):  # NaN unless kappa_0 is OK
            return math.nan, math.nan
        step = self._step(x, u1, u2, (ts.xi1, ts.xi2, ts.xi3, ts.lf3_alpha, ts.d21, ts.d22),
                          foot, quantize)
        return step[0], step[1]

    @property
    def carries_memory(self) -> bool:
        """Whether the commands come from :meth:`shaped_step` (a memory to keep)."""
        return self.steer_schedule == "noise_shaping"

    def shaped_step(self, t, x, memory, pending=(), foot=None) -> tuple:
        """(u1, angle command, memory'): :meth:`__call__` with the plan's first angle
        quantized by :func:`noise_shaped_command` from ``memory`` = (n_1, n_2) [rad]
        (the memory at the instant the command starts to act); NaN (memory unchanged)
        where the step failed."""
        u1, angle = self._held(t, x, pending, foot, False)
        if not (math.isfinite(u1) and math.isfinite(angle)):
            return math.nan, math.nan, tuple(memory)
        command, memory = noise_shaped_command(self.servo, angle, self._car.max_steer, memory)
        return u1, command, memory

    def predict(self, x, pending) -> list:
        """The state after the pending commands ``((t_start, t_stop, (u1, u2)), ...)``
        (:meth:`Car.commands_motion` with this controller's servo)."""
        return self._car.commands_motion(x, pending, self._v_r, self.servo,
                                         self._model_step, self.speed_loop)

    def evaluate(self, t, x, pending=()):
        """One step with its diagnostics (see :class:`SampledControlResult`).

        For many states (x of shape (..., 6), t an array), the diagnostics of the
        continuous kappa_0 at those states (a :class:`LocalControlResult`: xi, eta, the
        speed QP, ...): what depends on the state alone. The held inputs depend on the
        sample instants; a simulation records them (``HybridSolution.u``).
        """
        if np.ndim(x) > 1:
            return self.continuous.evaluate(t, x)
        x, t = self._start(t, x, pending)
        continuous = self.continuous.evaluate(t, x)
        if int(continuous.status) != 0:
            nan = math.nan
            return SampledControlResult(nan, nan, SampledControlStatus.CONTINUOUS_FAILED, 0,
                                        nan, (), (), False, continuous)
        u1, u2, status, iterations, residual, plan, target, limited = self._step(
            x, float(continuous.u1), float(continuous.u2))
        return SampledControlResult(u1, u2, SampledControlStatus(status), iterations,
                                    residual, plan, target, limited, continuous)

    def _start(self, t, x, pending):
        """(x, t) where the new command starts to act: predicted over the latency."""
        if pending:
            x = np.array(self.predict(x, pending))
        elif type(x) is not np.ndarray:
            x = np.asarray(x, dtype=float)
        return x, float(t) + self.latency

    def _step(self, x, u1, u2, lie=None, near=None, quantize=True) -> tuple:
        """The plan from the state x (ndarray (6,)) where kappa_0 gives (u1, u2); with a
        servo, u2 the angle command (clipped, and quantized if ``quantize``).
        ``lie``: :meth:`_lie` at x if the caller has it (kappa_0's transverse quantities);
        ``near``: the foot of x's (measured) position, if the caller has it, where the
        predicted samples' s needs a projection (:meth:`Path.s_components`).

        Plain floats, the three components written out (a list or a call per component
        costs more than its arithmetic here); the same formulas as ``sampled_batch``."""
        T = self.period
        x = x.tolist()
        if self.servo is not None:  # plan angles; start from x4 + tau u2 (x4' = u2 at first)
            u2 = x[3] + self.servo.time_constant * u2
        u1, limited = self._speed_floor(self._tangential(u1, x), x)
        if lie is None:
            lie = self._lie(x)
        xi1, xi2, xi3, d22 = lie[0], lie[1], lie[2], lie[5]
        jerk = self._jerk if self.speed_loop is not None else None
        # w* at t_k + jT, j = 0..3
        w0 = -(lie[3] + lie[4] * (u1 if jerk is None else jerk(u1, x[4], x[5]))) / d22
        w1 = w2 = w3 = 0.0
        fallback = u2
        p1 = p2 = p3 = u2  # the plan (w_1, w_2, w_3)
        tol, phi = self.tolerance, self._phi
        scale_2, scale_3 = self._scale[1], self._scale[2]
        (_, (a0, a1, a2, a3), (b0, b1, b2, b3)), (_, (c0, c1, c2, c3), (e0, e1, e2, e3)) = (
            self._offset_rows)
        # d xi_ref / d o(t_k): xi1's column is not needed (o's xi1 is 0)
        (f12, f13), (f22, f23), (f32, f33) = phi[0][1:], phi[1][1:], phi[2][1:]
        reference = self._reference
        speeds = (self._speeds(x[4], x[5], u1)
                  if self.servo is None and self.speed_loop is None else None)
        (s11, s12, s13), (s21, s22, s23), (s31, s32, s33) = self._solve
        inverse = ((s11 / d22, s12 / d22, s13 / d22), (s21 / d22, s22 / d22, s23 / d22),
                   (s31 / d22, s32 / d22, s33 / d22))  # of the Jacobian D22 J
        residual, iterations = math.inf, 0
        target, step, previous = (), None, None
        used_2 = used_3 = math.nan  # o(t_k) of the last reference chain
        reached_1 = reached_2 = reached_3 = math.nan
        while True:
            # w* at the inner samples from the first two predictions only (the later
            # steps are ~1 % of the first; measured: the error changes by < 3 %, with
            # the first prediction alone it grows 2.5x)
            lies, at = self._predict(x, u1, (p1, p2, p3), speeds, iterations < 2, near)
            q1, q2, q = lies
            if q1 is not None:
                w1 = -(q1[3] + q1[4] * (u1 if jerk is None else jerk(u1, *at[0]))) / q1[5]
                w2 = -(q2[3] + q2[4] * (u1 if jerk is None else jerk(u1, *at[1]))) / q2[5]
            w3 = -(q[3] + q[4] * (u1 if jerk is None else jerk(u1, *at[2]))) / q[5]
            start_2 = d22 * (a0 * w0 + a1 * w1 + a2 * w2 + a3 * w3)  # o(t_k) (xi1 = 0)
            start_3 = d22 * (b0 * w0 + b1 * w1 + b2 * w2 + b3 * w3)
            d22_end = q[5]
            end_2 = d22_end * (c0 * w0 + c1 * w1 + c2 * w2 + c3 * w3)  # o(t_k + 3T)
            end_3 = d22_end * (e0 * w0 + e1 * w1 + e2 * w2 + e3 * w3)
            change_2, change_3 = start_2 - used_2, start_3 - used_3
            if not (abs(change_2) * scale_2 <= tol and abs(change_3) * scale_3 <= tol):
                used_2, used_3 = start_2, start_3  # the reference chain again
                reached_1, reached_2, reached_3 = reference((xi1, xi2 - start_2,
                                                             xi3 - start_3))
                moved_1, moved_2, moved_3 = reached_1, reached_2, reached_3
            else:  # a change below the tolerance: the linear law's sensitivity
                moved_1 = reached_1 - (f12 * change_2 + f13 * change_3)
                moved_2 = reached_2 - (f22 * change_2 + f23 * change_3)
                moved_3 = reached_3 - (f32 * change_2 + f33 * change_3)
            target = (moved_1, moved_2 + end_2, moved_3 + end_3)
            r1, r2, r3 = q[0] - target[0], q[1] - target[1], q[2] - target[2]
            residual = max(abs(r1), abs(r2) * scale_2, abs(r3) * scale_3)
            if residual <= tol or not math.isfinite(residual) or (
                    iterations == self.max_iterations):
                break
            if previous is not None:  # Broyden's update of the inverse Jacobian
                inverse = _broyden(inverse, step, (r1 - previous[0], r2 - previous[1],
                                                   r3 - previous[2]))
            (h11, h12, h13), (h21, h22, h23), (h31, h32, h33) = inverse
            step = (-(h11 * r1 + h12 * r2 + h13 * r3), -(h21 * r1 + h22 * r2 + h23 * r3),
                    -(h31 * r1 + h32 * r2 + h33 * r3))
            p1, p2, p3 = p1 + step[0], p2 + step[1], p3 + step[2]
            previous = (r1, r2, r3)
            iterations += 1
        plan = (p1, p2, p3)
        status = int(SampledControlStatus.OK if residual <= tol
                     else SampledControlStatus.NOT_CONVERGED)
        u2 = p1
        if not self._within_steer_limit(x[3], plan):
            status, u2 = int(SampledControlStatus.STEER_LIMIT), fallback
        elif not residual <= self.accept_residual:  # NaN included
            u2 = fallback
        if self.servo is None:  # held over T, the rate brings x4 at most to +-x4_max
            limit = self._car.max_steer
            u2 = min(max(u2, (-limit - x[3]) / T), (limit - x[3]) / T)
        elif quantize:
            u2 = self.servo.command(u2, self._car.max_steer)
        else:
            u2 = min(max(u2, -self._car.max_steer), self._car.max_steer)
        return u1, u2, status, iterations, residual, plan, target, limited

    def _within_steer_limit(self, steer: float, plan) -> bool:
        """Whether the plan keeps |x4| <= x4_max over the horizon: held rates add up,
        angle commands (servo) are the angles themselves."""
        limit = self._car.max_steer * (1.0 + 1e-12)
        if self.servo is not None:
            return all(abs(w) <= limit for w in plan)
        within = True  # a bool, or one per start (arrays)
        for w in plan:
            steer = steer + self.period * w
            within = within & (abs(steer) <= limit)
        return within

    def _lie(self, x, near=None) -> tuple:
        """(xi1, xi2, xi3, L_f^3 alpha, L_g1 L_f^2 alpha, L_g2 L_f^2 alpha) at the state x
        (6 floats, or 6 arrays of one start per entry): alpha = s(y) and its Lie
        derivatives from the jet of s alone (paper eq. (diffeo); docs/mathematics.md
        appendix), without pi's projection (or, where s is the signed distance, warm-started
        from the foot ``near``, floats)."""
        x1, x2, x3, x4, x5, x6 = x
        xp = SCALAR if type(x1) is float else ARRAY
        cos_x4 = xp.cos(x4)
        jet = self._s_components(x1, x2) if near is None else self._s_components(x1, x2, near)
        return lie_derivatives(xp, jet, xp.cos(x3), xp.sin(x3),
                               self._v_r + x5, x6, xp.tan(x4) / self._wheelbase,
                               1.0 / (self._wheelbase * cos_x4 * cos_x4))

    def _speeds(self, x5, x6, u1) -> tuple:
        """(stages, samples): per period of the horizon, the stage speeds of the car's own
        model under the held u1 (:meth:`Car.held_speeds`) and (x5, x6) at its end: the
        same for every steering plan, so one computation serves every iteration of a
        step."""
        car, v_r, h, n = self._car, self._v_r, self.period / self.substeps, self.substeps
        stages, samples = [], []
        for _ in range(self.horizon):
            speeds, x5, x6 = car.held_speeds(x5, x6, u1, v_r, h, n)
            stages.append(speeds)
            samples.append((x5, x6))
        return stages, samples

    def _predict(self, x, u1, plan, speeds, inner, near=None) -> tuple:
        """(lies, speeds at the samples): the Lie quantities (:meth:`_lie`) at the
        predicted samples t_k + jT, j = 1..N, under the held steering ``plan`` (rates;
        with a servo, angle commands), at the inner samples only if ``inner`` (else None
        there), and (x5, x6) at each sample. x: 6 floats, or 6 arrays of one start per
        entry; ``speeds`` from :meth:`_speeds` (used without servo and speed loop);
        ``near`` as in :meth:`_lie`."""
        last = len(plan)
        lies, at = [], []
        if self.servo is not None or self.speed_loop is not None:
            state = x  # the actuators' own model, one period at a time
            for j, w in enumerate(plan, start=1):
                state = self._motion(state, u1, w, self._v_r, self.period, self.substeps)
                lies.append(self._lie(state, near) if inner or j == last else None)
                at.append((state[4], state[5]))
            return lies, at
        stages, at = speeds  # one call for the whole plan: the held rates period by period
        ends = self._car.held_steering_plan(x[0], x[1], x[2], x[3], plan, stages,
                                            self.period / self.substeps)
        lie = self._lie
        for j, ((x1, x2, x3, x4), (x5, x6)) in enumerate(zip(ends, at, strict=True), start=1):
            lies.append(lie((x1, x2, x3, x4, x5, x6), near) if inner or j == last else None)
        return lies, at

    def _motion(self, state, u1, w, v_r, duration, steps):
        """The car's own model over a held (u1, w): w a steering rate, or with a servo the
        angle command; u1 the jerk, or with a speed loop the speed command."""
        if self.speed_loop is not None:
            return self._car.actuated_motion(state, u1, w, v_r, self.servo, self.speed_loop,
                                             duration, steps)
        if self.servo is None:
            return self._car.held_input_motion(state, u1, w, v_r, duration, steps)
        return self._car.servo_motion(state, u1, w, v_r, self.servo, duration, steps)

    def _speed_floor(self, u1: float, x: list) -> tuple:
        """(u1 to hold, raised): the jerk u1 raised to :func:`speed_floor_bound` where it
        is below it (the speed stays >= min_speed over the period); with a speed loop,
        then the speed command whose loop jerk at the sample is that
        (:meth:`SpeedLoop.command_for`; the floor then holds at the sample's jerk, not
        over the whole period)."""
        speed = self._v_r + x[4]
        bound = speed_floor_bound(speed, x[5], self.min_speed, self._barrier_rate,
                                  self.period)
        raised = u1 < bound
        if raised:
            u1 = bound
        if self.speed_loop is not None:
            u1 = self.speed_loop.command_for(speed, x[5], u1)
        return u1, raised

    def _jerk(self, u1: float, x5: float, x6: float) -> float:
        """x6' under the held u1 at speed offset x5 and acceleration x6 (the jerk, or the
        speed loop's)."""
        if self.speed_loop is None:
            return u1
        return self.speed_loop.jerk(self._v_r + x5, x6, u1)

    def _tangential(self, u1: float, x: list) -> float:
        """u1 at the sample: the continuous kappa_eta's (CLF-CBF speed QP)."""
        return u1

    def _reference(self, xi) -> tuple:
        """xi_ref: the continuous chain xi''' = kappa_xi(xi) after N periods (RK4); floats,
        or arrays of one start per entry."""
        (k1, k2, k3), (a1, a2, a3) = self._gains, self._exponents
        if type(xi[0]) is np.ndarray:
            power = ARRAY.signed_power
            z1, z2, z3 = xi

            def v(z1, z2, z3):
                return -(k1 * power(z1, a1) + k2 * power(z2, a2) + k3 * power(z3, a3))
        else:  # the same law with sign(z) |z|^a inlined (a call less per term)
            copysign = math.copysign
            z1, z2, z3 = (float(c) for c in xi)

            def v(z1, z2, z3):
                return -(k1 * copysign(abs(z1) ** a1, z1) + k2 * copysign(abs(z2) ** a2, z2)
                         + k3 * copysign(abs(z3) ** a3, z3))

        steps = self._reference_steps
        h = self.period * self.horizon / steps
        h2, h6 = 0.5 * h, h / 6.0
        for _ in range(steps):
            a = v(z1, z2, z3)
            b_1, b_2, b_3 = z1 + h2 * z2, z2 + h2 * z3, z3 + h2 * a
            b = v(b_1, b_2, b_3)
            c_1, c_2, c_3 = z1 + h2 * b_2, z2 + h2 * b_3, z3 + h2 * b
            c = v(c_1, c_2, c_3)
            d_1, d_2, d_3 = z1 + h * c_2, z2 + h * c_3, z3 + h * c
            d = v(d_1, d_2, d_3)
            z1 += h6 * (z2 + 2.0 * (b_2 + c_2) + d_2)
            z2 += h6 * (z3 + 2.0 * (b_3 + c_3) + d_3)
            z3 += h6 * (a + 2.0 * (b + c) + d)
        return (z1, z2, z3)


def _dot(row, values) -> float:
    return row[0] * values[0] + row[1] * values[1] + row[2] * values[2] + row[3] * values[3]


def _broyden(inverse, dx, dr):
    """Broyden's ("good") update of an inverse Jacobian H from a step dx and the change
    dr of the residual: H + (dx - H dr) (dx^T H) / (dx^T H dr) (3 x 3, floats; or
    arrays of one start per entry, each kept where its update is not defined)."""
    (h11, h12, h13), (h21, h22, h23), (h31, h32, h33) = inverse
    dx1, dx2, dx3 = dx
    dr1, dr2, dr3 = dr
    h_dr1 = h11 * dr1 + h12 * dr2 + h13 * dr3  # H dr
    h_dr2 = h21 * dr1 + h22 * dr2 + h23 * dr3
    h_dr3 = h31 * dr1 + h32 * dr2 + h33 * dr3
    dx_h1 = dx1 * h11 + dx2 * h21 + dx3 * h31  # dx^T H
    dx_h2 = dx1 * h12 + dx2 * h22 + dx3 * h32
    dx_h3 = dx1 * h13 + dx2 * h23 + dx3 * h33
    denominator = dx1 * h_dr1 + dx2 * h_dr2 + dx3 * h_dr3
    if type(denominator) is float:
        if not (denominator != 0.0 and math.isfinite(denominator)):
            return inverse
        usable = True
    else:
        usable = (denominator != 0.0) & ARRAY.isfinite(denominator)
        denominator = ARRAY.where(usable, denominator, 1.0)
    u1, u2, u3 = ((dx1 - h_dr1) / denominator, (dx2 - h_dr2) / denominator,
                  (dx3 - h_dr3) / denominator)
    updated = [[h11 + u1 * dx_h1, h12 + u1 * dx_h2, h13 + u1 * dx_h3],
               [h21 + u2 * dx_h1, h22 + u2 * dx_h2, h23 + u2 * dx_h3],
               [h31 + u3 * dx_h1, h32 + u3 * dx_h2, h33 + u3 * dx_h3]]
    if usable is True:
        return updated
    where = ARRAY.where
    return [[where(usable, new, old) for new, old in zip(rows, old_rows, strict=True)]
            for rows, old_rows in zip(updated, inverse, strict=True)]


def _servo_horizon_matrix(period: float, time_constant: float) -> np.ndarray:
    """M of :func:`horizon_matrix` when the steering angle s follows a held command
    through a first-order lag, s' = (delta - s) / tau, and d^3 xi1 / dt^3 = s' (per unit
    D22): column j is xi after 3 periods for delta = 1 on period j (exact, via expm)."""
    aug = np.zeros((5, 5))  # (xi1, xi2, xi3, s, delta)
    aug[0, 1] = aug[1, 2] = 1.0
    aug[2, 3], aug[2, 4] = -1.0 / time_constant, 1.0 / time_constant
    aug[3, 3], aug[3, 4] = -1.0 / time_constant, 1.0 / time_constant
    from scipy.linalg import expm  # here: a run without this controller needs no scipy

    step = expm(aug * period)
    columns = []
    for j in range(3):
        z = np.zeros(5)
        for k in range(3):
            z[4] = 1.0 if k == j else 0.0
            z = step @ z
        columns.append(z[:3])
    return np.column_stack(columns)


class ServoEmulation:
    """The continuous kappa_0 emulated through a steering servo (``steer_angle``).

    At each sample the steering-rate output u2 of kappa_0 becomes the angle command
    x4 + tau_s u2 (so that the servo starts at x4' = u2), quantized and clipped by the
    servo; u1 is kappa_0's. Returns (u1, angle command [rad]).
    """

    def __init__(self, continuous: LocalController, servo: SteeringServo):
        if not isinstance(servo, SteeringServo):
            raise TypeError(f"servo = {servo!r}: expected a SteeringServo")
        self.continuous = continuous
        self.servo = servo
        self.latency = 0.0

    def __getattr__(self, name):  # car, path, nominal_speed, linearization, evaluate...
        return getattr(self.continuous, name)

    def __repr__(self) -> str:
        return f"ServoEmulation({self.continuous!r}, servo={self.servo!r})"

    def __call__(self, t, x, foot=None):
        u1, u2 = self.continuous(t, x, foot=foot)
        angle = float(x[3]) + self.servo.time_constant * u2
        return u1, self.servo.command(angle, self.continuous.car.max_steer)
