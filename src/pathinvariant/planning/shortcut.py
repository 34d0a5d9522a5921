"""Plans pure pursuit can follow: shorten, smooth and retime a valid car plan (issue 9).

HyRRT's plans keep the wiggles of its random inputs, long ones loop, and their speed is
whatever the search drew. This pass turns a valid plan into one that the tracker
(:class:`~pathinvariant.control.pure_pursuit.PurePursuit`) follows closely and that ends
at the speed kappa_0 takes over at:

1. **Shortcut the reference.** The plan's positions, continued along the path past the
   plan's end (X_f lies along it), resampled every ``spacing`` metres, form a polyline.
   Chords between two of its points replace the piece between them when the whole
   chord keeps ``corridor`` from X_u: first greedily (from each point, the farthest
   chord found by halving the span), then ``attempts`` random ones (seeded). The clearance
   is 1-Lipschitz, so a chord sampled every h metres with clearances c_k >= corridor +
   h / 2 keeps ``corridor`` everywhere. No chord ends past the plan's end: one onto
   the path farther ahead would enter X_f later than the plan does.
2. **Roll the tracker out along it** (the closed-loop RRT idea, Kuwata et al., IEEE TCST
   2009): from the start, pure pursuit of the reference gives its steering angle delta
   every ``spacing`` metres, and one edge of the plan steers x4 linearly towards delta,
   within the planner's steering-rate limit and the steering limit, at a constant
   speed. Each edge is
   propagated by the planner's closed form (:meth:`CarPlanningProblem.propagate`) and
   checked against X_u by the planner's edge test (:meth:`CarPlanningProblem.safe_prefix`).
   The rollout ends on the first sample in X_f whose steering matches the path's (within
   ``end_steer_tolerance``, so that pure pursuit does not overshoot the path after the
   plan; else on its first sample in X_f). The new plan is thus a motion of the car
   under the tracker itself: curvature within tan(x4_max) / l, steering rate within the
   limit, no wiggle shorter than the look-ahead. The rollout's look-ahead is at least
   2 R_min = 2 l / tan(x4_max): the arc to the look-ahead point then never needs more
   than the steering limit (its curvature 2 sin(alpha_p) / l_d <= 1 / R_min), so pure
   pursuit does not saturate and, slowed by the rate limit, cycle round the reference
   (at l_d = 0.3 m the paper circles' car weaves 0.3 m about it); if that fails, R_min
   is tried (never less than the tracker's own look-ahead). A chord turns at most
   ``max_turn`` from the reference next to it (a U-turn corner is one no car drives
   round near the reference). Where an edge touches X_u, the tracker cut a corner of a chord: the
   point of the input plan nearest to the contact, inside each chord within two
   look-ahead distances of the tracker's progress, becomes an anchor that no chord may
   skip, and the pass starts again from step 1 (the input plan is safe there),
   ``repairs`` times at most.
3. **Check it independently.** The rolled-out plan is kept only if
   :func:`~pathinvariant.planning.validation.validate_car_plan` accepts it (the same
   check as every plan) and it is not longer than the input; otherwise the input plan
   is kept, and the report says why.

The planner then retimes the plan (:func:`retime_plan`: the same positions) to
:func:`speed_profile`: a cruise speed, braking to v_end, held for the plan's last
second, so that the plan ends at the speed kappa_0 takes over at.

Deterministic: the chords come from ``numpy.random.default_rng(SeedSequence(seed))``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from pathinvariant.car import State
from pathinvariant.control.pure_pursuit import PurePursuit, plan_then_path
from pathinvariant.planning.result import MotionPlan

__all__ = ["ShortcutOptions", "ShortcutReport", "shortcut_plan", "retime_plan",
           "speed_profile"]


@dataclass(frozen=True)
class ShortcutOptions:
    """Parameters of :func:`shortcut_plan`.

    Attributes
    ----------
    attempts : int
        Random chords tried per round (>= 0; 0: only the rollout smooths).
    repairs : int
        Rollouts per look-ahead at most (>= 1): one that touches X_u anchors the reference
        there and retries.
    corridor : float
        Clearance [m] every chord keeps from X_u (the planner's X_u, margin included),
        room for the corner the tracker cuts.
    max_turn : float
        Largest angle [rad] between a chord and the reference before and after it (the
        start's heading before a chord from the start): a sharper corner is one the
        car cannot drive round near the reference.
    spacing : float
        Arc length [m] of one edge of the new plan, and of the reference's resampling.
    extension : float
        The reference continues this far [m] along the path after the plan's end.
    end_steer_tolerance : float
        The plan ends at the first sample in X_f whose x4 is within this [rad] of the
        path's steering atan(l K) (so pure pursuit does not overshoot the path after the
        plan), if that comes no later than the input plan's length; else at its first
        sample in X_f.
    lookahead_gain, min_lookahead, search_window : float
        The tracker's look-ahead l_d = max(k v, l_d_min) [s, m] and progress window [m]
        (the closed loop's tracker settings); the rollout uses at least 2 R_min.
    check_block : int
        Edges the rollout drives before it checks them together (>= 1): fewer calls
        for the same result (see :func:`_rollout`).
    """

    attempts: int = 150
    repairs: int = 8
    corridor: float = 0.05
    max_turn: float = math.pi / 3
    spacing: float = 0.05
    extension: float = 3.0
    end_steer_tolerance: float = 0.1
    lookahead_gain: float = 0.6
    min_lookahead: float = 0.3
    search_window: float = 1.0
    check_block: int = 16

    def __post_init__(self) -> None:
        for name, low in (("attempts", 0), ("repairs", 1), ("check_block", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"{name} = {value!r}: expected an integer >= {low}")
        for name in ("spacing", "lookahead_gain", "min_lookahead", "search_window",
                     "max_turn", "end_steer_tolerance"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a number > 0")
        for name in ("corridor", "extension"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r}: expected a distance >= 0 [m]")


@dataclass(frozen=True)
class ShortcutReport:
    """What :func:`shortcut_plan` did.

    Attributes
    ----------
    applied : bool
        The returned plan is the rolled-out one (False: the input plan, retimed).
    length_before, length_after : float
        Position length of the input and of the returned plan [m].
    duration_before, duration_after : float
        [s].
    end_speed : float
        Speed of the returned plan's last edge [m/s] (before the planner's retiming).
    chords : int
        Chords in the accepted reference.
    rollouts : int
        Rollouts made.
    time_s : float
        Wall time of the pass [s].
    message : str
        "ok" or why the input plan was kept (per look-ahead tried).
    """

    applied: bool
    length_before: float
    length_after: float
    duration_before: float
    duration_after: float
    end_speed: float
    chords: int
    rollouts: int
    time_s: float
    message: str


def retime_plan(plan: MotionPlan, speed, steer_rate_limit: float) -> MotionPlan:
    """The same positions driven at ``speed`` [m/s] (one value, or one per edge; its
    magnitude: each edge keeps its gear) where the steering-rate limit allows.

    A car edge (v, omega, T) and (v', omega v'/v, T v/v') trace the same curve: x4 as a
    function of arc length s = v t is x4_0 + (omega / v) s either way, and eq.
    (car_robot) in s depends on x4 alone. Where |omega| v'/v would exceed
    ``steer_rate_limit`` [rad/s], v' = v steer_rate_limit / |omega| (faster than v when
    v' > v, never slower). The samples keep their states; their times scale.
    """
    knots = np.asarray(plan.knots)
    t = np.array(plan.t, dtype=float)
    inputs = np.array(plan.inputs, dtype=float)
    targets = np.broadcast_to(np.asarray(speed, dtype=float), (max(len(knots) - 1, 0),))
    new_t = t.copy()
    for a, b, target in zip(knots[:-1], knots[1:], targets, strict=True):
        v, omega = inputs[a]
        v_new = math.copysign(abs(float(target)), v)  # the edge keeps its gear
        if abs(omega * v_new) > steer_rate_limit * abs(v):
            v_new = v * steer_rate_limit / abs(omega)
        scale = v / v_new
        new_t[a + 1:b + 1] = new_t[a] + (t[a + 1:b + 1] - t[a]) * scale
        inputs[a:b] = (v_new, omega / scale)
    if len(knots) > 1:
        inputs[-1] = inputs[knots[-2]]
    return MotionPlan(t=new_t, j=np.asarray(plan.j), states=np.asarray(plan.states),
                      inputs=inputs, knots=knots, jump_inputs=plan.jump_inputs)


def speed_profile(plan: MotionPlan, cruise: float, end: float, deceleration: float,
                  hold: float, *, reverse_cruise: float | None = None,
                  cusp_speed: float | None = None) -> np.ndarray:
    """A signed speed per edge [m/s]: ``cruise``, braking at ``deceleration`` [m/s^2] to
    ``end``, which it holds for the last ``hold`` seconds (``end * hold`` metres) of the
    plan:

        v(s_rem) = min(cruise, sqrt(end^2 + 2 a max(s_rem - end hold, 0)))

    with s_rem the arc length from the edge's end to the plan's end (the speed is the one
    the edge ends at, so it never exceeds the braking curve). The hold lets kappa_1's
    speed servo settle on v_r before the switch into kappa_0.

    A plan with cusps (:meth:`MotionPlan.cusps`) reverses at ``reverse_cruise`` and
    passes each cusp through a stop: the speed brakes to ``cusp_speed`` v_c at the cusp
    and accelerates from it, at ``deceleration`` either way,

        |v| <= sqrt(v_c^2 + 2 a d)

    with d the arc length from the edge's middle to the nearest cusp (an edge next to a
    cusp of length L thus runs at sqrt(v_c^2 + a L): not the whole edge at v_c); the
    sign is the edge's gear. The edges of the final hold keep
    ``end`` (the plan ends at the speed kappa_0 takes over at). Call it on a plan with a
    knot at every sample (:meth:`MotionPlan.with_sample_knots`) for a fine profile.
    """
    knots = np.asarray(plan.knots)
    xy = plan.states[:, [State.PX, State.PY]]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    remaining = arc[-1] - arc[knots[1:]]
    braking = np.sqrt(end**2 + 2.0 * deceleration * np.maximum(remaining - end * hold, 0.0))
    speed = np.minimum(cruise, braking)
    cusps = plan.cusps()
    if not len(cusps):
        return speed
    gear = np.sign(np.asarray(plan.inputs)[knots[:-1], 0])
    if reverse_cruise is None or cusp_speed is None:
        raise ValueError("a plan with cusps needs reverse_cruise and cusp_speed [m/s]")
    speed = np.where(gear < 0, np.minimum(reverse_cruise, braking), speed)
    s_cusp = arc[cusps]
    middle = 0.5 * (arc[knots[:-1]] + arc[knots[1:]])
    ahead = np.searchsorted(s_cusp, middle)  # the next cusp after the edge's middle
    to_next = np.where(ahead < len(s_cusp),
                       s_cusp[np.minimum(ahead, len(s_cusp) - 1)] - middle, np.inf)
    behind = ahead - 1  # the last cusp before it
    from_last = np.where(behind >= 0, middle - s_cusp[np.maximum(behind, 0)], np.inf)
    near = np.minimum(to_next, from_last)
    cusp_curve = np.sqrt(cusp_speed**2 + 2.0 * deceleration * near)
    held = remaining < end * hold - 1e-12  # the final hold at the end speed
    speed = np.where(held, speed, np.minimum(speed, cusp_curve))
    return gear * speed


def shortcut_plan(plan: MotionPlan, problem, path, *, speed: float,
                  options: ShortcutOptions | None = None, seed: int | None = None):
    """Shorten and smooth a valid car plan (see the module docstring).

    Parameters
    ----------
    plan : MotionPlan
        A plan of the car that ``problem.validate`` accepts.
    problem : CarPlanningProblem
        Its planning problem (car, X_u with the planner's margin, X_f, input bounds).
    path : pathinvariant.paths.Path
        The path X_f lies along (the reference continues along it).
    speed : float
        Speed of the rollout [m/s], within ``problem.speed_bounds`` (the caller retimes
        the result, e.g. to :func:`speed_profile`).
    options : ShortcutOptions, optional
    seed : int, optional
        Root seed of the chords.

    Returns
    -------
    plan : MotionPlan
        The rolled-out plan, valid by ``problem.validate``; or the input plan.
    report : ShortcutReport
    """
    clock = time.perf_counter()
    options = options or ShortcutOptions()
    v_min, v_max = problem.speed_bounds
    speed = float(speed)
    if not (v_min - 1e-12 <= speed <= v_max + 1e-12):
        raise ValueError(f"speed = {speed!r}: expected within the planner's speed bounds "
                         f"[{v_min:g}, {v_max:g}] m/s")
    length_before = plan.position_length()
    result, chords, rollouts, messages = None, 0, 0, []
    if plan.duration > 0:
        base, free = _reference(plan, path, speed, options)
        tracked = max(options.lookahead_gain * speed, options.min_lookahead)
        # the rollout's l_d >= 2 R_min first (module docstring, step 2); then R_min,
        # more agile
        r_min = 1.0 / problem.car.max_path_curvature
        for lookahead in dict.fromkeys((max(tracked, 2.0 * r_min), max(tracked, r_min))):
            result, chords, used, why = _repaired_rollout(
                plan, problem, base, free, speed, lookahead, options, seed)
            rollouts += used
            messages.append(f"l_d {lookahead:.3g} m: {why}")
            if result is not None:
                break
    else:
        messages.append("the plan has no duration")
    message = "ok" if result is not None else "; ".join(messages)
    out = result if result is not None else plan
    report = ShortcutReport(
        applied=result is not None, length_before=length_before,
        length_after=out.position_length(), duration_before=plan.duration,
        duration_after=out.duration,
        end_speed=float(out.inputs[out.knots[-2], 0]) if len(out.knots) > 1 else speed,
        chords=chords, rollouts=rollouts, time_s=time.perf_counter() - clock,
        message=message,
    )
    return out, report


def _repaired_rollout(plan, problem, base, free, speed, lookahead, options, seed):
    """Steps 1-3 of the module docstring at one look-ahead ``lookahead`` [m]: (plan or
    None, its chords, rollouts made, why it failed or "ok")."""
    start = np.asarray(plan.states[0], dtype=float)
    length_before = plan.position_length()
    anchors: set[int] = set()
    for rollout in range(1, options.repairs + 1):
        kept = _shortcut(base, float(start[State.HEADING]), problem.unsafe_set, anchors,
                         free, options, seed)
        edges, contact = _rollout(problem, start, base[kept], speed, lookahead, options,
                                  max_length=2.0 * length_before + options.extension,
                                  budget=length_before)
        if edges is not None:
            candidate = _plan_from_edges(start, edges)
            check = problem.validate(candidate)
            if not check.valid:
                return None, 0, rollout, f"failed the validation: {check.message}"
            if candidate.position_length() > length_before:
                return None, 0, rollout, (f"{candidate.position_length():.3f} m, longer than "
                                          f"the planner's {length_before:.3f} m")
            return candidate, int(np.count_nonzero(np.diff(kept) > 1)), rollout, "ok"
        if contact is None:
            return None, 0, rollout, "did not reach X_f"
        new = _anchors_near(base, kept, *contact, 2.0 * lookahead) - anchors
        if not new:
            return None, 0, rollout, (f"touches X_u at ({contact[1][0]:.3f}, "
                                      f"{contact[1][1]:.3f}), away from every chord")
        anchors |= new
    return None, 0, options.repairs, f"touches X_u after {options.repairs} rollouts"


def _reference(plan, path, speed, options):
    """The plan's positions, then the path for ``options.extension`` metres, resampled
    every ``options.spacing`` metres of arc length, (M, 2); and the last index a chord
    may end at: the plan's end (a chord onto the path farther ahead would enter X_f
    later than the plan does)."""
    positions = plan.states[:, [State.PX, State.PY]]
    speeds = np.full(len(positions), speed)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(positions, axis=0).T))])
    plan_length = float(arc[-1])
    if options.extension > 0:
        positions, _ = plan_then_path(positions, speeds, path, options.extension)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(positions, axis=0).T))])
    n = max(int(math.ceil(arc[-1] / options.spacing)), 1)
    s = np.linspace(0.0, arc[-1], n + 1)
    base = np.column_stack([np.interp(s, arc, positions[:, 0]),
                            np.interp(s, arc, positions[:, 1])])
    return base, int(np.searchsorted(s, plan_length, side="right")) - 1


def _shortcut(base, heading, unsafe_set, anchors, free, options, seed) -> np.ndarray:
    """Indices of ``base`` kept after the chords (consecutive kept indices more than one
    apart are chords). A chord may not skip an index in ``anchors`` nor end after index
    ``free``, nor turn more than ``options.max_turn`` from the reference next to it
    (over four kept points, which smooths the resampling; from the start: from its
    ``heading`` [rad]). First a greedy pass (from each kept point the farthest chord
    found by halving the span), then ``options.attempts`` random chords."""
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    kept = list(range(len(base)))
    heading = np.array([math.cos(heading), math.sin(heading)])  # the start's, [rad]
    cos_turn = math.cos(options.max_turn)

    def direction(i, k):
        d = base[k] - base[i]
        return d / max(float(np.hypot(*d)), 1e-12)

    def clear(a, b):
        """Whether the chord from kept[a] to kept[b] keeps the corridor and turns at
        most ``max_turn`` from the reference before it and after it."""
        i, k = kept[a], kept[b]
        chord = direction(i, k)
        before = heading if a == 0 else direction(kept[max(a - 4, 0)], i)
        if float(np.dot(before, chord)) < cos_turn:
            return False
        after = kept[min(b + 4, len(kept) - 1)]
        if after > k and float(np.dot(chord, direction(k, after))) < cos_turn:
            return False
        p, q = base[i], base[k]
        n = max(int(math.ceil(float(np.hypot(*(q - p))) / options.spacing)), 1)
        points = p + np.linspace(0.0, 1.0, n + 1)[:, None] * (q - p)
        # the clearance is 1-Lipschitz: within h/2 of a sample it is >= the sample's - h/2
        h = float(np.hypot(*(q - p))) / n
        return float(np.min(unsafe_set.clearance(points))) - 0.5 * h >= options.corridor

    def farthest(i):
        """Largest index a chord from base index i may end at."""
        return min([free] + [m for m in anchors if m > i])

    a = 0
    while a < len(kept) - 2:
        limit = farthest(kept[a])
        b = int(np.searchsorted(kept, limit, side="right")) - 1
        while b - a >= 2 and not clear(a, b):
            b = a + (b - a) // 2
        if b - a >= 2:
            kept = kept[:a + 1] + kept[b:]
        a += 1
    for _ in range(options.attempts):
        if len(kept) < 3:
            break
        a, b = sorted(int(v) for v in rng.integers(0, len(kept), 2))
        if b - a < 2 or kept[b] > farthest(kept[a]):
            continue
        if clear(a, b):
            kept = kept[:a + 1] + kept[b:]
    return np.asarray(kept)


def _rollout(problem, start, reference, speed, lookahead, options, max_length, budget):
    """Pure pursuit of ``reference`` from ``start`` at ``speed`` (module docstring,
    step 2). Returns (edges, None) when it reaches X_f; (None, (s, p)) when an edge
    from position p touches X_u with the tracker's progress at s [m] along the
    reference; (None, None) when it drives ``max_length`` metres without reaching X_f.

    The edges end at the first sample in X_f whose steering is within
    ``options.end_steer_tolerance`` of the path's (atan(l K) at the foot), if the
    rollout gets there within ``budget`` metres; else at its first sample in X_f.

    The edges are driven ``options.check_block`` at a time and then checked together
    (X_f and X_u, one call each), in order: the next edge starts at the end of the last
    one unless the rollout stops there, so the edges and decisions are those of checking
    each edge as it is driven (the block only saves calls; edges past a stop are
    dropped)."""
    car = problem.car
    tracker = PurePursuit(car, reference, np.full(len(reference), speed),
                          lookahead_gain=options.lookahead_gain, min_lookahead=lookahead,
                          search_window=options.search_window)
    path = problem.target.path
    h = options.spacing / speed  # [s] per edge
    x = np.array(start, dtype=float)
    progress = 0.0
    edges, first = [], None  # first: the edges up to the first sample in X_f
    travelled = 0.0
    while travelled <= max_length:
        block = _drive(problem, tracker, x, progress, speed, h, travelled, max_length,
                       options.check_block)
        times, pieces, inputs = (np.concatenate([b[i] for b in block]) for i in (1, 2, 3))
        hits = np.asarray(problem.in_target(pieces[:, 1:]), dtype=bool)
        ends = np.full(len(block), pieces.shape[1] - 1)  # each edge's last sample kept
        settles = [None] * len(block)
        for k in np.flatnonzero(hits.any(axis=1)):
            lam = np.asarray(path.project(pieces[k, 1:, :2]))
            steer_path = np.arctan(car.wheelbase * np.asarray(path.curvature(lam)))
            settled = hits[k] & (np.abs(pieces[k, 1:, State.STEER] - steer_path)
                                 <= options.end_steer_tolerance)
            if settled.any():
                settles[k] = int(np.argmax(settled)) + 1
                ends[k] = settles[k]
        # safe when no sample up to the last one is cut off (the planner's edge test)
        safe = problem.safe_prefix(times, pieces, inputs, ends) == ends
        for k, (progress, *_) in enumerate(block):
            hit, end, last = hits[k], settles[k], int(ends[k])
            if first is None and hit.any():
                stop = int(np.argmax(hit)) + 1
                first = [*edges, (times[k, :stop + 1], pieces[k, :stop + 1], inputs[k])]
            length = speed * float(times[k, last])
            if first is not None and (not safe[k] or travelled + length > budget):
                return first, None
            if not safe[k]:
                return None, (progress, x[[State.PX, State.PY]])
            edges.append((times[k, :last + 1], pieces[k, :last + 1], inputs[k]))
            if end is not None:
                return edges, None
            x = pieces[k, last]
            travelled += length
    return (first, None) if first is not None else (None, None)


def _drive(problem, tracker, x, progress, speed, h, travelled, max_length, count):
    """Up to ``count`` consecutive edges of the rollout from ``x`` (the tracker's
    ``progress`` [m] and the ``travelled`` arc length [m] before it), each driven to its
    end, the last one starting within ``max_length``: per edge (the tracker's progress
    at its start, times (1, S + 1), states (1, S + 1, 4), input (1, 2))."""
    car = problem.car
    rate = problem.steer_rate_limit
    duration = np.array([h])
    block = []
    while len(block) < count and travelled <= max_length:
        cmd = tracker.command(x, progress)
        progress = cmd.progress
        steer = float(x[State.STEER])
        omega = min(max((cmd.steer_target - steer) / h, -rate), rate)
        # end the edge inside the steering limit (the planner's propagation would cut it)
        omega = min(max(omega, (-car.max_steer - steer) / h), (car.max_steer - steer) / h)
        inputs = np.array([[speed, omega]])
        times, pieces = problem.propagate(x, inputs, duration)
        block.append((progress, times, pieces, inputs))
        x = pieces[0, -1]
        travelled += speed * float(times[0, -1])
    return block


def _anchors_near(base, kept, s, position, reach) -> set[int]:
    """For each chord of the reference ``base[kept]`` within ``reach`` [m] of arc length
    ``s`` along it: the index of the input plan's point inside the chord nearest to
    ``position``."""
    ref = base[kept]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(ref, axis=0).T))])
    out = set()
    for m in np.flatnonzero(np.diff(kept) > 1):
        if arc[m] <= s + reach and arc[m + 1] >= s - reach:
            inner = np.arange(kept[m] + 1, kept[m + 1])
            gap = np.hypot(*(base[inner] - position).T)
            out.add(int(inner[int(np.argmin(gap))]))
    return out


def _plan_from_edges(start, edges) -> MotionPlan:
    """A :class:`MotionPlan` of consecutive flow edges (times from 0, states, input)."""
    t, states, inputs, knots = [0.0], [np.asarray(start, dtype=float)], [], [0]
    for times, piece, u in edges:
        t.extend(t[knots[-1]] + times[1:])
        states.extend(piece[1:])
        inputs.extend([u] * (len(times) - 1))
        knots.append(len(t) - 1)
    inputs.append(inputs[-1])
    return MotionPlan(t=np.asarray(t), j=np.zeros(len(t), dtype=np.int64),
                      states=np.asarray(states), inputs=np.asarray(inputs),
                      knots=np.asarray(knots, dtype=np.int64))
