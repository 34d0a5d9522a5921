"""The car's motion planning problem (paper Problem 2) as a flow-only HyRRT instance.

State x = (x1, x2, x3, x4) of the kinematic car, paper eq. (car_robot); flow input
u = (v, omega): speed v in [v_min, v_max] (forward) or, with reverse gear, in
[-r_max, -r_min] (reverse), and steering rate |omega| <= omega_max, held constant along
an edge. Flow set C = {|x4| <= x4_max}, empty jump set. A plan may change gear between
edges (a cusp: the speed changes sign; the retimed plan passes it through a stop), but
its last edge drives forward: kappa_0 takes over a car moving forward (Lemma 1 needs
v_r + x5 > delta), so only forward edges may end in X_f (:meth:`ends_allowed`).

Propagation is in closed form for the heading: with x4(t) = x4_0 + omega t,

    x3(t) = x3_0 + (v / l) * integral_0^t tan(x4_0 + omega s) ds
          = x3_0 - (v / (l omega)) * log(cos(x4_0 + omega t) / cos(x4_0)),

evaluated as ``-log1p(cos(omega t) - 1 - tan(x4_0) sin(omega t)) / omega``, which stays
accurate as omega -> 0 (where it tends to tan(x4_0) t). The position is its quadrature
x1' = v cos x3, x2' = v sin x3 by Simpson's rule on each sub-interval (4th order). All
candidate inputs of an extension are propagated at once. The steering angle never
saturates inside an edge: an edge's duration is cut where |x4| reaches x4_max.

Collision checks are conservative and exact in the limit (see
:meth:`CarPlanningProblem.safe_prefix`): nothing between two samples of an edge is left
unchecked.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import State
from pathinvariant.planning.target_set import TargetSet, sample_path, wrap_angle
from pathinvariant.planning.validation import validate_car_plan

__all__ = ["CarPlanningProblem", "ClearanceGrid"]


class CarPlanningProblem:
    """Problem 2 for the kinematic car, in the form :func:`~pathinvariant.planning.hyrrt.hyrrt`
    expects.

    Parameters
    ----------
    car : pathinvariant.Car
    unsafe_set : pathinvariant.planning.obstacles.UnsafeSet
        X_u (obstacles and workspace).
    target : TargetSet
        X_f.
    speed_bounds : (float, float)
        (v_min, v_max) [m/s], 0 < v_min <= v_max: the forward speeds the search draws.
        A plan is valid at any forward speed in (0, v_max] (retiming slows it down).
    reverse_speed_bounds : (float, float), optional
        (r_min, r_max) [m/s], 0 < r_min <= r_max: the reverse speeds |v| the search draws
        (a valid plan reverses at |v| <= r_max); None: forward only (the paper's car).
    reverse_fraction : float
        Share of the candidate inputs of an extension that reverse, in (0, 1) (with
        ``reverse_speed_bounds``).
    steer_rate_limit : float
        omega_max [rad/s], > 0.
    max_duration : float
        T_m, longest flow edge [s], > 0.
    samples_per_edge : int
        S, samples along an edge (>= 2).
    region : ((float, float), (float, float))
        Box ((x_min, x_max), (y_min, y_max)) [m] where positions are sampled.
    goal_states : ndarray, shape (G, 4)
        States of X_f used for goal-biased sampling (see :meth:`from_path`).
    heading_weight, steer_weight : float
        Weights [m/rad] of the wrapped heading and steering differences in the metric.
    cell_size : (float, float)
        Reached-set cell: position size [m] and heading size [rad].
    target_margin : float
        Margin [m and rad] by which the planner's X_f test is shrunk so that the
        independent re-simulation of a plan also ends inside X_f.
    grid_cell : float
        Cell size [m] of the :class:`ClearanceGrid` that speeds up collision checks.
    domain_length : float, optional
        Radius [m] of HyRRT's dynamic domain around a vertex whose extension added
        nothing, as a weighted distance of :meth:`metric`; default half the longest
        edge, v_max T_m / 2 (``domain_radius`` holds its square, the metric's units).
    """

    state_dim = 4
    input_dim = 2
    has_jumps = False

    def __init__(self, car, unsafe_set, target: TargetSet, *, speed_bounds, steer_rate_limit,
                 max_duration, samples_per_edge, region, goal_states, heading_weight=0.5,
                 steer_weight=0.1, cell_size=(0.05, 0.15), target_margin=1e-4,
                 grid_cell=0.1, domain_length=None, reverse_speed_bounds=None,
                 reverse_fraction=0.5):
        v_min, v_max = (float(v) for v in speed_bounds)
        if not (0 < v_min <= v_max and math.isfinite(v_max)):
            raise ValueError(
                f"speed_bounds = {tuple(speed_bounds)!r}: expected 0 < v_min <= v_max [m/s]"
            )
        if reverse_speed_bounds is not None:
            r_min, r_max = (float(v) for v in reverse_speed_bounds)
            if not (0 < r_min <= r_max and math.isfinite(r_max)):
                raise ValueError(f"reverse_speed_bounds = {tuple(reverse_speed_bounds)!r}: "
                                 "expected 0 < r_min <= r_max [m/s] (reverse speeds |v|)")
            reverse_speed_bounds = (r_min, r_max)
        if not 0 < reverse_fraction < 1:
            raise ValueError(f"reverse_fraction = {reverse_fraction!r}: expected a share "
                             "in (0, 1)")
        if not (steer_rate_limit > 0 and math.isfinite(steer_rate_limit)):
            raise ValueError(f"steer_rate_limit = {steer_rate_limit!r}: expected > 0 [rad/s]")
        if not (max_duration > 0 and math.isfinite(max_duration)):
            raise ValueError(f"max_duration = {max_duration!r}: expected > 0 [s]")
        if int(samples_per_edge) != samples_per_edge or samples_per_edge < 2:
            raise ValueError(f"samples_per_edge = {samples_per_edge!r}: expected an integer >= 2")
        self.car = car
        self.unsafe_set = unsafe_set
        self.target = target
        self.speed_bounds = (v_min, v_max)
        self.reverse_speed_bounds = reverse_speed_bounds
        self.reverse_fraction = float(reverse_fraction)
        self.steer_rate_limit = float(steer_rate_limit)
        self.max_duration = float(max_duration)
        self.samples_per_edge = int(samples_per_edge)
        self.region = np.asarray(region, dtype=float).reshape(2, 2)
        self.goal_states = np.asarray(goal_states, dtype=float).reshape(-1, 4)
        self.heading_weight = float(heading_weight)
        self.steer_weight = float(steer_weight)
        self.cell_size = (float(cell_size[0]), float(cell_size[1]))
        self.target_margin = float(target_margin)
        # the grid reaches as far from the obstacles as one edge: most edges near them
        # then lie inside it
        self.clearance_grid = ClearanceGrid(unsafe_set, grid_cell,
                                            margin=max(1.0, v_max * self.max_duration))
        if domain_length is None:
            domain_length = 0.5 * v_max * self.max_duration
        if not (domain_length > 0 and math.isfinite(domain_length)):
            raise ValueError(f"domain_length = {domain_length!r}: expected > 0 [m]")
        self.domain_radius = float(domain_length) ** 2  # metric() is a squared distance
        # Simpson nodes: even indices are samples, odd indices midpoints; column j of
        # _simpson holds the weights (1, 4, 1 per interval) of the intervals before sample j
        self._unit = np.linspace(0.0, 1.0, 2 * self.samples_per_edge + 1)
        weights = np.zeros((2 * self.samples_per_edge + 1, self.samples_per_edge))
        for i in range(self.samples_per_edge):
            weights[2 * i: 2 * i + 3, i] = (1.0, 4.0, 1.0)
        self._simpson = np.concatenate(
            [np.zeros((len(weights), 1)), np.cumsum(weights, axis=1)], axis=1)

    # -- construction helper ------------------------------------------------------------

    @staticmethod
    def goal_states_along(path, car, unsafe_set, start, lookahead, spacing=0.02,
                          lam_limit=math.inf):
        """States on the path ahead of the start's projection, heading along it.

        Positions sampled every ``spacing`` metres of arc length over ``lookahead``
        metres (the whole path when None) starting at the projection of the start
        position; headings along the direction of travel; steering atan(l K) that
        follows the path's curvature; points with clearance <= 0 dropped, and points
        past ``lam_limit`` (the end room of an open path, :class:`TargetSet`); the
        window then ends at ``lam_limit`` at the latest.
        Returns shape (G, 4) (G = 0 when no point of the path is in the free space).
        """
        dom = path.domain
        lam, points = sample_path(path, spacing)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
        if lookahead is not None:
            lam0 = float(path.project(np.asarray(start, dtype=float)[:2]))
            arc0 = float(np.interp(lam0, lam, arc))
            if math.isfinite(lam_limit) and not dom.periodic:
                # a start near the end: the window ends where the end room begins
                arc0 = max(min(arc0, float(np.interp(lam_limit, lam, arc)) - lookahead), 0.0)
            ahead = arc - arc0
            if dom.periodic:
                ahead = np.mod(ahead, arc[-1])
            keep = (ahead >= 0) & (ahead <= lookahead)
            lam, points = lam[keep], points[keep]
        keep = lam <= lam_limit
        lam, points = lam[keep], points[keep]
        tangent = np.asarray(path.tangent(lam), dtype=float).reshape(-1, 2)
        heading = np.arctan2(tangent[:, 1], tangent[:, 0])
        steer = np.clip(np.arctan(car.wheelbase * np.asarray(path.curvature(lam))),
                        -car.max_steer, car.max_steer)
        states = np.column_stack([points.reshape(-1, 2), heading, steer.reshape(-1)])
        free = np.asarray(unsafe_set.clearance(states[:, :2])) > 0
        return states[free]

    # -- hybrid data ----------------------------------------------------------------------

    def in_flow_set(self, states):
        states = np.asarray(states, dtype=float)
        return np.abs(states[..., State.STEER]) <= self.car.max_steer

    def in_jump_set(self, states):
        return np.zeros(np.shape(states)[:-1], dtype=bool)

    def jump_map(self, x, u):
        raise NotImplementedError("the car has no jumps")

    def sample_jump_state(self, rng):
        raise NotImplementedError("the car has no jumps")

    def sample_jump_input(self, rng):
        raise NotImplementedError("the car has no jumps")

    # -- sampling -----------------------------------------------------------------------

    def sample_flow_state(self, rng):
        r = rng.random(4)
        lo, hi = self.region[:, 0], self.region[:, 1]
        return np.array([
            lo[0] + r[0] * (hi[0] - lo[0]),
            lo[1] + r[1] * (hi[1] - lo[1]),
            math.pi * (2.0 * r[2] - 1.0),
            self.car.max_steer * (2.0 * r[3] - 1.0),
        ])

    def sample_target_state(self, rng):
        return self.goal_states[rng.integers(len(self.goal_states))]

    def sample_flow_inputs(self, rng, count: int):
        r = rng.random((3, count))
        v_min, v_max = self.speed_bounds
        inputs = np.empty((count, 2))
        inputs[:, 0] = v_min + r[0] * (v_max - v_min)
        inputs[:, 1] = self.steer_rate_limit * (2.0 * r[1] - 1.0)
        durations = self.max_duration * (1.0 - r[2])  # in (0, T_m]
        if self.reverse_speed_bounds is not None:
            # a share of the candidates reverses (one more draw: forward-only problems
            # keep their random stream)
            r_min, r_max = self.reverse_speed_bounds
            back = rng.random(count) < self.reverse_fraction
            inputs[back, 0] = -(r_min + r[0, back] * (r_max - r_min))
        return inputs, durations

    def ends_allowed(self, inputs):
        """Whether an edge flown with each input (K, 2) may end the plan in X_f: only
        forward ones (kappa_0 takes over a car moving forward)."""
        return np.asarray(inputs)[:, 0] > 0

    # -- propagation ----------------------------------------------------------------------

    def propagate(self, x, inputs, durations):
        """Closed-form heading, Simpson position; see the module docstring.

        Returns times (K, S + 1) and states (K, S + 1, 4).
        """
        px, py, heading0, steer0 = (float(c) for c in np.asarray(x, dtype=float)[:4])
        v = inputs[:, 0:1]
        omega = inputs[:, 1:2]
        max_steer = self.car.max_steer
        # cut each edge where the steering angle would reach its limit
        limit = np.where(omega > 0, max_steer - steer0, -max_steer - steer0)
        t_limit = np.divide(limit, omega, out=np.full(limit.shape, np.inf), where=omega != 0)
        duration = np.minimum(durations[:, None], np.maximum(t_limit, 0.0))
        tau = duration * self._unit  # (K, 2S + 1)
        # equal to x4_0 + omega tau on the (cut) edge; the clip only removes rounding
        steer = np.minimum(np.maximum(steer0 + omega * tau[:, ::2], -max_steer), max_steer)
        omega_safe = np.where(np.abs(omega) < 1e-9, 1e-9, omega)
        # integral_0^tau tan(x4_0 + omega s) ds = -log1p(z) / omega, stable for small omega:
        # z = cos(w tau) - 1 - tan(x4_0) sin(w tau) = -2 t (t + tan x4_0) / (1 + t^2) with
        # t = tan(w tau / 2), |w tau / 2| <= x4_max < pi / 2 on a cut edge
        t = np.tan(0.5 * omega_safe * tau)
        z = -2.0 * t * (t + math.tan(steer0)) / (1.0 + t * t)
        heading = heading0 + (v / self.car.wheelbase) * (-np.log1p(z) / omega_safe)
        # Simpson's rule on each sub-interval, summed up to every sample: one product
        # with the accumulated weights; v h / 6 per candidate (h the interval length)
        scale = v * duration / (6.0 * self.samples_per_edge)
        k, s1 = len(inputs), self.samples_per_edge + 1
        states = np.empty((k, s1, 4))
        states[:, :, State.PX] = px + scale * (np.cos(heading) @ self._simpson)
        states[:, :, State.PY] = py + scale * (np.sin(heading) @ self._simpson)
        states[:, :, State.HEADING] = heading[:, ::2]
        states[:, :, State.STEER] = steer
        return tau[:, ::2], states

    # -- checks -----------------------------------------------------------------------------

    def safe_prefix(self, times, states, inputs, last):
        """For each edge, the last sample m <= last[k] such that samples 0..m and the
        motion between them avoid X_u (conservative, exact in the limit); 0 when even
        the first interval may touch X_u, or for an empty edge.

        Obstacles: with clearances c_i, c_{i+1} at consecutive samples an arc length
        L apart, every point between them is closer than c_i to p_i or closer than
        c_{i+1} to p_{i+1} when c_i + c_{i+1} > L, hence outside every obstacle. Any
        lower bounds of the clearances serve: the :class:`ClearanceGrid` bounds first,
        and the exact obstacle clearance only at the samples of the intervals these
        cannot decide before the first interval that surely fails (a sample whose
        upper bound is <= 0, or the workspace test below).

        Workspace (a box, closed): along arc length s, |x1''|, |x2''| <= K_car =
        tan(x4_max) / l, so x1(s) <= x1_i + s cos x3_i + K_car s^2 / 2 on [0, L] (a
        convex bound, largest at s = 0 or L), and likewise for each face; a reversing
        edge (v < 0) moves along -(cos x3, sin x3).
        """
        n_int = states.shape[1] - 1
        # arc length between samples; a reversing car moves against its heading
        step = np.abs(inputs[:, 0]) * (times[:, 1] - times[:, 0])
        gear = np.sign(inputs[:, 0])
        lower, upper = self.clearance_grid.bounds(states[..., :2])
        passable = upper[:, 1:] > 0.0  # interval i fails surely if sample i + 1 is inside
        bounds = self.unsafe_set.workspace_bounds
        if bounds is not None:
            lo, hi = bounds
            sag = 0.5 * self.car.max_path_curvature * step ** 2
            # every sample at least step + sag from each face passes the test below (1e-9
            # m more: that test rounds), so only edges with a sample nearer take it
            # each edge's least distance of a sample to a face, one axis at a time (a
            # trailing axis of 2 is slow in numpy); min(x) - lo and hi - max(x) are the
            # least of x - lo and hi - x, as rounding is monotone
            room = np.full(len(step), np.inf)
            for axis in (State.PX, State.PY):
                here = states[:, :-1, axis]
                room = np.minimum(room, np.minimum(here.min(axis=1) - lo[axis],
                                                   hi[axis] - here.max(axis=1)))
            near = np.flatnonzero(room < step + sag + 1e-9)
            if near.size:
                sag_n = sag[near, None]
                heading = states[near, :-1, State.HEADING]
                gear_n = gear[near, None]
                for axis, direction in ((State.PX, gear_n * np.cos(heading)),
                                        (State.PY, gear_n * np.sin(heading))):
                    here = states[near, :-1, axis]
                    ahead = here + step[near, None] * direction
                    passable[near] &= ((np.maximum(here, ahead + sag_n) <= hi[axis])
                                       & (np.minimum(here, ahead - sag_n) >= lo[axis]))
        intervals = np.arange(n_int)
        # the prefix can reach no further than the first interval that surely fails
        reach = np.minimum(_first_false(passable), last)
        clear = lower[:, :-1] + lower[:, 1:] > step[:, None]
        unsure = ~clear & (intervals < reach[:, None])
        if unsure.any():
            need = np.zeros(lower.shape, dtype=bool)
            need[:, :-1] |= unsure
            need[:, 1:] |= unsure
            lower = lower.copy()  # exact values where needed; still lower bounds elsewhere
            lower[need] = np.asarray(self.unsafe_set.obstacle_clearance(states[..., :2][need]))
            clear = lower[:, :-1] + lower[:, 1:] > step[:, None]
        prefix = np.minimum(_first_false(clear), reach)
        return np.where(times[:, 1] > 0, prefix, 0)

    def state_safe(self, x) -> bool:
        return not bool(self.unsafe_set.contains(np.asarray(x, dtype=float)[:2]))

    def in_target(self, states):
        states = np.asarray(states, dtype=float)
        maybe = self.target.maybe_contains(states, self.target_margin)
        if maybe.ndim == 0:
            return bool(maybe) and bool(self.target.contains(states, self.target_margin))
        out = np.zeros(maybe.shape, dtype=bool)
        if maybe.any():
            out[maybe] = self.target.contains_approx(states[maybe], self.target_margin)
        return out

    def target_gap(self, states):
        distance, heading_error = self.target.errors(states)
        return np.maximum(distance - self.target.distance, 0.0) + self.heading_weight * np.maximum(
            heading_error - self.target.heading, 0.0
        )

    def metric(self, vertices, x):
        """Squared weighted distance with the heading difference wrapped (monotone in the
        distance; only the ordering matters)."""
        d = vertices - x
        dh = (d[:, State.HEADING] + math.pi) % (2.0 * math.pi) - math.pi
        return (d[:, State.PX] ** 2 + d[:, State.PY] ** 2
                + (self.heading_weight * dh) ** 2 + (self.steer_weight * d[:, State.STEER]) ** 2)

    def cells(self, states):
        states = np.asarray(states, dtype=float)
        cp, ch = self.cell_size
        ix = np.floor(states[:, State.PX] / cp).astype(np.int64)
        iy = np.floor(states[:, State.PY] / cp).astype(np.int64)
        ih = np.floor(wrap_angle(states[:, State.HEADING]) / ch).astype(np.int64)
        return list(zip(ix.tolist(), iy.tolist(), ih.tolist(), strict=True))

    def validate(self, plan):
        return validate_car_plan(
            plan, self.car, self.unsafe_set, self.target,
            speed_bounds=self.speed_bounds, steer_rate_limit=self.steer_rate_limit,
            reverse_speed_bounds=self.reverse_speed_bounds,
        )


def _first_false(ok):
    """Index of the first False in each row of ``ok`` (K, n); n where there is none."""
    return np.where(ok.all(axis=1), ok.shape[1], np.argmin(ok, axis=1))


class ClearanceGrid:
    """Lower bounds of the clearance to the obstacles on a grid of cells, for fast
    collision checks.

    The clearance f (a signed distance, a minimum of 1-Lipschitz functions) is
    1-Lipschitz, so at a point p of a cell with centre c, f(c) - |p - c| <= f(p) <=
    f(c) + |p - c| (and |p - c| <= g / sqrt(2)): the grid stores the exact f(c). The
    grid covers the obstacles (shapes and map
    cells) widened by ``margin``, cut to the unsafe set's extent (the workspace, or the
    map when its outside counts as occupied); outside the grid every obstacle is
    farther than ``margin``, which is then the bound, except outside the extent, where
    the bound is -inf (no position there is safe; the exact query decides). Without
    obstacles the bound is +inf. Upper bounds are +inf outside the grid.

    Parameters
    ----------
    unsafe_set : UnsafeSet
    cell : float
        Cell size g [m], > 0.
    margin : float
        Widening of the obstacles' bounding box [m], > 0.
    """

    def __init__(self, unsafe_set, cell: float, margin: float = 1.0):
        if not (cell > 0 and math.isfinite(cell)):
            raise ValueError(f"grid_cell = {cell!r}: expected a size > 0 [m]")
        self.cell = float(cell)
        self.margin = float(margin)
        boxes = unsafe_set.index.bounds
        grid_map = unsafe_set.occupancy_map
        if grid_map is not None:
            boxes = np.vstack([boxes, np.concatenate([grid_map.lower, grid_map.upper])])
        if not len(boxes):
            self.origin = np.zeros(2)
            self.values = np.zeros((0, 0))
            self.outside = np.inf
            self.extent = None
            self._flat_values = self.values.ravel()
            return
        lo = boxes[:, :2].min(axis=0) - margin
        hi = boxes[:, 2:].max(axis=0) + margin
        extent = unsafe_set.extent()
        if extent is not None:  # no position outside it is safe: no bounds needed there
            lo, hi = np.maximum(lo, extent[0]), np.minimum(hi, extent[1])
        self.origin = lo
        # outside the grid but inside the extent: farther than `margin` from every
        # obstacle; outside the extent: -inf (no position there is safe; the exact
        # query decides)
        self.outside = self.margin - unsafe_set.margin
        self.extent = extent
        # at most ~2**20 cells (obstacles far apart would ask for gigabytes); coarser
        # cells only loosen the lower bound, which stays valid
        cell = max(cell, math.sqrt(float(np.prod(hi - lo)) / 2**20))
        self.cell = cell
        shape = np.maximum(np.ceil((hi - lo) / cell).astype(int), 1)
        cx = lo[0] + (np.arange(shape[0]) + 0.5) * cell
        cy = lo[1] + (np.arange(shape[1]) + 0.5) * cell
        centres = np.stack(np.meshgrid(cx, cy, indexing="ij"), axis=-1)
        self.values = np.asarray(unsafe_set.obstacle_clearance(centres), dtype=float)
        self._flat_values = self.values.ravel()  # a view, for one index per point

    def lower_bound_at(self, x: float, y: float) -> float:
        """:meth:`lower_bound` of one point (x, y) [m], without array overhead."""
        fx = (x - self.origin[0]) / self.cell
        fy = (y - self.origin[1]) / self.cell
        ix, iy = math.floor(fx), math.floor(fy)
        nx, ny = self.values.shape
        if 0 <= ix < nx and 0 <= iy < ny:
            offset = self.cell * math.hypot(fx - ix - 0.5, fy - iy - 0.5)
            return float(self.values[ix, iy]) - offset
        if self.extent is not None and not (
                self.extent[0][0] <= x <= self.extent[1][0]
                and self.extent[0][1] <= y <= self.extent[1][1]):
            return -math.inf
        return float(self.outside)

    def bounds(self, points):
        """Lower and upper bounds of the obstacle clearance at ``points`` (..., 2) [m]."""
        points = np.asarray(points, dtype=float)
        fx = (points[..., 0] - self.origin[0]) / self.cell
        fy = (points[..., 1] - self.origin[1]) / self.cell
        cx, cy = np.floor(fx), np.floor(fy)  # the cell, in floats (exact integers)
        nx, ny = self.values.shape
        if cx.size and cx.min() >= 0 and cx.max() < nx and cy.min() >= 0 and cy.max() < ny:
            # the common case, every point in the grid: no masks, one flat index
            value = self._flat_values[cx.astype(np.int64) * ny + cy.astype(np.int64)]
            offset = self.cell * np.hypot(fx - cx - 0.5, fy - cy - 0.5)
            return value - offset, value + offset
        ix = cx.astype(np.int64)
        iy = cy.astype(np.int64)
        inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        lower = np.full(ix.shape, self.outside)
        upper = np.full(ix.shape, np.inf)
        if self.extent is not None:
            within = ((points >= self.extent[0]) & (points <= self.extent[1])).all(axis=-1)
            lower[~within] = -np.inf
        value = self.values[ix[inside], iy[inside]]
        offset = self.cell * np.hypot(fx[inside] - ix[inside] - 0.5, fy[inside] - iy[inside] - 0.5)
        lower[inside] = value - offset
        upper[inside] = value + offset
        return lower, upper

    def lower_bound(self, points):
        """Lower bound of the obstacle clearance at ``points`` (..., 2) [m]."""
        return self.bounds(points)[0]
