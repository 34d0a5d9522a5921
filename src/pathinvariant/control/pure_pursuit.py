"""Pure pursuit kappa_1: track the positions of a motion plan (paper section "Global
Tracking Control and A Pure Pursuit Control Implementation").

With the look-ahead distance l_d = max(k v, l_d_min) and the look-ahead point
(x_t, y_t) on the plan at distance l_d from the car, ahead of the car's progress,

    alpha_p = x3 - atan2(y_t - x2, x_t - x1)
    delta   = -atan(2 l sin(alpha_p) / l_d)

is the steering angle of the arc through the car and the look-ahead point. The car's
input is the steering rate, so omega = sat(k_s (delta - x4)) drives x4 towards delta
within the rate limit and the steering limit; the speed is the plan's at the progress
point. Only the plan's positions (and speeds) are used (the paper's remark).

Progress is the arc length along the plan polyline of the nearest plan point. It is
either carried by the caller (``command(x, progress)`` returns the new value; the search
looks only ``search_window`` ahead, so a plan that crosses itself is followed in order)
or recomputed from scratch (``progress=None``: the globally nearest point). The
controller object itself never changes.

Reverse gear. A plan whose speed changes sign has *legs* of one gear joined at cusps
(Nav2's regulated pure pursuit with ``allow_reversing`` does the same). Within a leg
the nearest point and the look-ahead point are searched on that leg only; past its last
point the leg continues straight along its last segment (so, driving into a cusp, the
look-ahead point never jumps onto the next leg). On a reverse leg the look-ahead point
lies behind the car, and the same formula steers it: the arc through the car tangent to
its heading and through the look-ahead point has curvature 2 sin(-alpha_p) / l_d with
respect to the heading, whichever way the car drives along it, and the car's heading
turns at x3' = v tan(x4) / l, so tan(delta) / l is that curvature in either gear
(Nav2's omega = v kappa with v < 0). The leg is done, and the next one tracked, once
the nearest point (or the carried progress) is within ``cusp_tolerance`` of its end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathinvariant._checks import positive_float
from pathinvariant.car import Car, State

__all__ = ["PurePursuit", "PurePursuitCommand", "plan_then_path"]


@dataclass(frozen=True)
class PurePursuitCommand:
    """One evaluation of :class:`PurePursuit`.

    Attributes
    ----------
    speed : float
        v [m/s], from the plan (< 0 on a reverse leg).
    steer_rate : float
        omega [rad/s], saturated.
    steer_target : float
        delta [rad], the pure-pursuit steering angle (clipped to the steering limit).
    alpha_p : float
        [rad]
    lookahead_distance : float
        l_d [m].
    lookahead_point : ndarray (2,)
        (x_t, y_t) [m].
    progress : float
        Arc length [m] of the nearest plan point; pass it to the next call.
    distance_to_plan : float
        Distance from the car to the plan polyline [m].
    final_leg : bool
        The command tracks the plan's last leg (after its last cusp, driving forward).
    """

    speed: float
    steer_rate: float
    steer_target: float
    alpha_p: float
    lookahead_distance: float
    lookahead_point: np.ndarray
    progress: float
    distance_to_plan: float
    final_leg: bool = True


class PurePursuit:
    """Pure pursuit of a planned path of positions.

    Parameters
    ----------
    car : pathinvariant.Car
    positions : array_like, shape (N, 2)
        Plan positions (x1, x2) [m], N >= 2, in the order of travel.
    speeds : array_like, shape (N,)
        Plan speed at each position [m/s], nonzero: > 0 forward, < 0 reverse (the speed
        of the segment from it to the next position; a sign change is a cusp).
    end_heading : float, optional
        Heading [rad] along which the plan is extended beyond its last point (default:
        the direction of its last segment), so that the car keeps going straight
        after the plan ends.
    lookahead_gain : float
        k [s] in l_d = k v.
    min_lookahead : float
        Smallest l_d [m].
    steer_gain : float
        k_s [1/s].
    steer_rate_limit : float
        |omega| bound [rad/s].
    search_window : float
        Arc length [m] ahead of the carried progress searched for the nearest point.
    cusp_tolerance : float
        A leg is done once the nearest point is within this arc length [m] of its end.
    speed_preview : float
        On a leg that ends in a cusp, the speed commanded is the plan's
        ``speed_preview`` seconds [s] of plan time ahead of the nearest point (>= 0;
        never past the cusp): a speed servo that lags its command (critically damped
        with time constant tau lags by 2 tau) then keeps the plan's timing and brakes
        into the cusp instead of overshooting it, which the car would crawl back over.
        The last leg is tracked at the plan's speed at the nearest point (its end at v_r
        is what kappa_0 takes over).

    Examples
    --------
    >>> from pathinvariant import Car
    >>> line = np.column_stack([np.linspace(0, 10, 101), np.zeros(101)])
    >>> tracker = PurePursuit(Car(0.3, 0.6), line, np.ones(101))
    >>> cmd = tracker.command(np.array([0.0, 0.5, 0.0, 0.0]))
    >>> cmd.steer_target < 0  # the plan is to the right: steer right
    True
    """

    def __init__(self, car, positions, speeds, *, end_heading=None, lookahead_gain=0.6,
                 min_lookahead=0.3, steer_gain=10.0, steer_rate_limit=3.0, search_window=1.0,
                 cusp_tolerance=0.01, speed_preview=0.0):
        if not isinstance(car, Car):
            raise TypeError(f"car = {car!r}: expected a pathinvariant.Car")
        positions = np.asarray(positions, dtype=float)
        speeds = np.asarray(speeds, dtype=float)
        if positions.ndim != 2 or positions.shape[1] != 2 or len(positions) < 2:
            raise ValueError(
                f"positions of shape {positions.shape}: expected (N, 2) with N >= 2 [m]"
            )
        if not np.all(np.isfinite(positions)):
            raise ValueError("positions: expected finite numbers [m], got NaN or inf")
        if (speeds.shape != (len(positions),) or not np.all(np.isfinite(speeds))
                or not np.all(speeds != 0)):
            raise ValueError(f"speeds of shape {speeds.shape}: expected {len(positions)} "
                             "finite nonzero speeds [m/s] (< 0 reverse)")
        (lookahead_gain, min_lookahead, steer_gain, steer_rate_limit, search_window,
         cusp_tolerance) = (
            positive_float(name, value) for name, value in (
                ("lookahead_gain", lookahead_gain), ("min_lookahead", min_lookahead),
                ("steer_gain", steer_gain), ("steer_rate_limit", steer_rate_limit),
                ("search_window", search_window), ("cusp_tolerance", cusp_tolerance)))
        seg = np.diff(positions, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        keep = np.concatenate([[True], length > 0])  # drop repeated points
        positions, speeds = positions[keep], speeds[keep]
        if len(positions) < 2:
            raise ValueError("positions: expected at least two distinct points")
        self.car = car
        self.points = positions
        self.speeds = speeds
        self.seg = np.diff(positions, axis=0)
        self.seg_length = np.hypot(self.seg[:, 0], self.seg[:, 1])
        self.seg_length2 = self.seg_length**2
        self.arc = np.concatenate([[0.0], np.cumsum(self.seg_length)])
        if end_heading is None:
            self.end_direction = self.seg[-1] / self.seg_length[-1]
        else:
            self.end_direction = np.array([math.cos(end_heading), math.sin(end_heading)])
        # legs of one gear: leg k spans the points leg_end[k - 1] .. leg_end[k]
        gear = np.sign(self.speeds[:-1])
        cusps = np.flatnonzero(gear[1:] != gear[:-1]) + 1
        self.leg_end = np.concatenate([cusps, [len(self.points) - 1]]).astype(np.int64)
        self.leg_start = np.concatenate([[0], cusps]).astype(np.int64)
        self.cusp_tolerance = float(cusp_tolerance)
        if not (math.isfinite(speed_preview) and speed_preview >= 0):
            raise ValueError(f"speed_preview = {speed_preview!r}: expected a time >= 0 [s]")
        self.speed_preview = float(speed_preview)
        # the plan's time at each point (constant speed along each segment)
        self.time = np.concatenate([[0.0], np.cumsum(self.seg_length / np.abs(self.speeds[:-1]))])
        self.lookahead_gain = float(lookahead_gain)
        self.min_lookahead = float(min_lookahead)
        self.steer_gain = float(steer_gain)
        self.steer_rate_limit = float(steer_rate_limit)
        self.search_window = float(search_window)

    @classmethod
    def from_plan(cls, car, plan, config=None, *, path=None,
                  idle_speed: float | None = None) -> PurePursuit:
        """Tracker of a :class:`~pathinvariant.planning.result.MotionPlan` of the car.

        ``config`` is anything with the tracker's parameters as attributes (e.g. the
        scenario's ``tracker`` section, a TrackerConfig); None uses the defaults. With
        ``path`` and ``config.path_extension`` > 0 the tracked positions continue along
        the path after the plan's end (see :func:`plan_then_path`). A plan of zero
        duration (its start is already in X_f) has no speed; ``idle_speed`` [m/s] is
        then tracked instead (e.g. the nominal speed v_r).
        """
        names = ("lookahead_gain", "min_lookahead", "steer_gain", "steer_rate_limit",
                 "search_window", "speed_preview")
        options = {} if config is None else {n: getattr(config, n) for n in names
                                             if hasattr(config, n)}
        positions = plan.states[:, [State.PX, State.PY]]
        speeds = plan.inputs[:, 0]
        if plan.duration == 0 and idle_speed is not None:
            speeds = np.full(len(speeds), float(idle_speed))
        extension = float(getattr(config, "path_extension", 0.0) or 0.0)
        if path is not None and extension > 0:
            positions, speeds = plan_then_path(positions, speeds, path, extension)
            return cls(car, positions, speeds, **options)
        return cls(car, positions, speeds,
                   end_heading=float(plan.states[-1, State.HEADING]), **options)

    @property
    def length(self) -> float:
        """Arc length of the plan polyline [m]."""
        return float(self.arc[-1])

    def __call__(self, t, x):
        """(v, omega) at state x, progress recomputed (the globally nearest plan point)."""
        cmd = self.command(x)
        return cmd.speed, cmd.steer_rate

    def command(self, x, progress: float | None = None) -> PurePursuitCommand:
        """Evaluate kappa_1 at the car state ``x`` (>= 4 components).

        Parameters
        ----------
        x : array_like
            (x1, x2, x3, x4, ...).
        progress : float, optional
            The progress [m] returned by the previous call; None to search the whole plan.
        """
        px, py = float(x[State.PX]), float(x[State.PY])
        heading, steer = float(x[State.HEADING]), float(x[State.STEER])
        if progress is None:
            leg = self._leg_of_segment(self._nearest(px, py, 0, len(self.seg))[0])
        else:  # the first leg not yet done at the carried progress
            ends = self.arc[self.leg_end[:-1]] - self.cusp_tolerance
            leg = int(np.searchsorted(ends, float(progress), side="right"))
        while True:
            lo, hi = int(self.leg_start[leg]), int(self.leg_end[leg])  # its segments lo..hi-1
            floor = float(self.arc[lo])
            if progress is not None:
                floor = max(floor, float(progress))
                lo = min(max(int(np.searchsorted(self.arc, floor, side="right")) - 1, lo),
                         hi - 1)
                hi = min(max(int(np.searchsorted(self.arc, floor + self.search_window,
                                                 side="right")), lo + 1), hi)
            i, s_near, dist2 = self._nearest(px, py, lo, hi)
            s_near = max(s_near, floor)
            final = leg == len(self.leg_end) - 1
            if final or s_near < self.arc[self.leg_end[leg]] - self.cusp_tolerance:
                break
            leg, progress = leg + 1, float(self.arc[self.leg_end[leg]])  # past the cusp
        speed = self._speed(i, s_near, leg, final)
        l_d = max(self.lookahead_gain * abs(speed), self.min_lookahead)
        xt, yt = self._lookahead_point(px, py, i, s_near, l_d, int(self.leg_end[leg]),
                                       final)
        # paper section "Global Tracking Control ...": alpha_p and delta (either gear,
        # see the module docstring)
        alpha_p = heading - math.atan2(yt - py, xt - px)
        alpha_p = (alpha_p + math.pi) % (2 * math.pi) - math.pi
        delta = -math.atan(2.0 * self.car.wheelbase * math.sin(alpha_p) / l_d)
        limit = self.car.max_steer
        delta = min(max(delta, -limit), limit)
        omega = self.steer_gain * (delta - steer)
        omega = min(max(omega, -self.steer_rate_limit), self.steer_rate_limit)
        # the actuator slows down at the steering limit (the plant's soft end stop)
        omega = self.car.saturated_steer_rate(steer, omega)
        return PurePursuitCommand(
            speed=speed, steer_rate=omega, steer_target=delta, alpha_p=alpha_p,
            lookahead_distance=l_d, lookahead_point=np.array([xt, yt]), progress=s_near,
            distance_to_plan=math.sqrt(dist2), final_leg=final,
        )

    def _speed(self, i: int, s_near: float, leg: int, final: bool) -> float:
        """The speed commanded at the nearest point (segment i, arc length s_near) of
        ``leg`` (see ``speed_preview``)."""
        speed = float(self.speeds[i])
        if not final and self.speed_preview > 0:  # a servo lag ahead, within the leg
            end = int(self.leg_end[leg])
            now = self.time[i] + (s_near - self.arc[i]) / abs(speed)
            k = int(np.searchsorted(self.time, now + self.speed_preview, side="right")) - 1
            speed = float(self.speeds[min(max(k, i), end - 1)])
        return speed

    def speed_at(self, progress: float, leg: int | None = None) -> tuple[float, int]:
        """(v [m/s], segment) :meth:`command` gives a car whose nearest plan point is
        its carried ``progress`` [m] itself (a car on the plan), on ``leg`` (None: the
        first leg not done at the progress, as :meth:`command` finds it)."""
        progress = float(progress)
        if leg is None:
            ends = self.arc[self.leg_end[:-1]] - self.cusp_tolerance
            leg = int(np.searchsorted(ends, progress, side="right"))
        lo, hi = int(self.leg_start[leg]), int(self.leg_end[leg])
        i = int(np.searchsorted(self.arc, progress, side="right")) - 1
        i = lo if i < lo else (hi - 1 if i > hi - 1 else i)
        return self._speed(i, progress, leg, leg == len(self.leg_end) - 1), i

    @property
    def final_leg_start(self) -> float:
        """Arc length [m] of the plan's last cusp (0 without one): the last leg starts there."""
        return float(self.arc[self.leg_start[-1]])

    def _leg_of_segment(self, i: int) -> int:
        return int(np.searchsorted(self.leg_end, i, side="right"))

    def _nearest(self, px, py, lo, hi):
        """(segment i, arc length, squared distance) of the point of segments lo..hi-1
        nearest to (px, py)."""
        a = self.points[lo:hi]
        d = self.seg[lo:hi]
        rx, ry = px - a[:, 0], py - a[:, 1]
        u = np.clip((rx * d[:, 0] + ry * d[:, 1]) / self.seg_length2[lo:hi], 0.0, 1.0)
        dist2 = (rx - u * d[:, 0]) ** 2 + (ry - u * d[:, 1]) ** 2
        k = int(np.argmin(dist2))
        i = lo + k
        return i, float(self.arc[i] + u[k] * self.seg_length[i]), float(dist2[k])

    def _lookahead_point(self, px, py, i, s_near, l_d, end, final):
        """First point at distance l_d from (px, py) on the leg after segment i's foot
        (up to its last point ``end``), or on the leg's straight extension past it (along
        ``end_direction`` for the ``final`` leg)."""
        # a vertex at distance >= l_d lies within arc length l_d + distance-to-plan of
        # the foot; scan a window of that size first, then the rest of the leg
        window = min(int(np.searchsorted(self.arc, s_near + 2.0 * l_d + self.search_window)),
                     end)
        for lo, hi in ((i + 1, window + 1), (window + 1, end + 1)):
            ahead = self.points[lo:hi]
            if len(ahead) == 0:
                continue
            far = np.flatnonzero((ahead[:, 0] - px) ** 2 + (ahead[:, 1] - py) ** 2 >= l_d * l_d)
            if far.size:
                j = lo + int(far[0])  # first vertex at >= l_d; the circle crosses (j-1, j)
                ax, ay = self.points[j - 1]
                dx, dy = self.seg[j - 1]
                bounded = True
                break
        else:
            ax, ay = self.points[end]
            dx, dy = (self.end_direction if final
                      else self.seg[end - 1] / self.seg_length[end - 1])
            bounded = False
        # |a + s d - p| = l_d for the largest root s (the crossing ahead)
        wx, wy = ax - px, ay - py
        qa = dx * dx + dy * dy
        qb = wx * dx + wy * dy
        qc = wx * wx + wy * wy - l_d * l_d
        s = (-qb + math.sqrt(max(qb * qb - qa * qc, 0.0))) / qa
        s = min(max(s, 0.0), 1.0) if bounded else max(s, 0.0)
        return float(ax + s * dx), float(ay + s * dy)


def plan_then_path(positions, speeds, path, extension: float, spacing: float = 0.02):
    """Positions and speeds for kappa_1: the plan, then the path ahead of its end.

    The paper's Assumption 3 takes the plan x' on [0, inf); a planner returns it on
    [0, T] and ends in X_f, near the path and along it. Continuing along the path for
    ``extension`` metres [m] (at the plan's last speed) gives pure pursuit something
    sensible to track while the car settles into T10, instead of a straight line off
    the path. Open paths stop at their end.
    """
    positions = np.asarray(positions, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    lam0 = float(path.project(positions[-1]))
    lam_speed = max(float(path.speed(lam0)), 1e-9)  # [m per unit of lam]
    n = max(int(math.ceil(extension / spacing)), 2)
    lam = lam0 + np.linspace(0.0, extension / lam_speed, n)[1:]
    domain = path.domain
    if not domain.periodic:
        lam = lam[lam <= domain.lam_max]
    if lam.size == 0:
        return positions, speeds
    ahead = np.asarray(path.point(lam))
    return (np.vstack([positions, ahead]),
            np.concatenate([speeds, np.full(len(ahead), speeds[-1])]))
