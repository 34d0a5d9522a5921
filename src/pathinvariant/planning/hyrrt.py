"""HyRRT: rapidly-exploring random trees for hybrid systems.

N. Wang and R. G. Sanfelice, "Rapidly-exploring random trees for hybrid systems",
IEEE CDC 2022. The tree's vertices are states, its edges are solution pieces of the
hybrid system: flows (with an input held constant for a duration) or jumps. One
iteration:

1. choose the regime: flow with probability p_n, jump otherwise (only when the system
   has jumps);
2. sample x_rand (a state for that regime);
3. pick the vertex nearest to x_rand among the vertices in the flow set C (flow) or in
   the jump set D (jump), with the problem's metric (angles wrapped);
4. flow: propagate from it with random inputs for random durations up to T_m;
   jump: apply the jump map with a random jump input;
5. keep an edge only up to its last sample before it would touch the unsafe set X_u (or
   leave C while flowing) -- the same solution piece with a shorter duration, as
   OMPL's ``propagateWhileValid``; discard it if nothing is left;
6. prune the new vertex if its reached-set cell is already taken;
7. stop as soon as an edge reaches the target set X_f (checked at every sample of the
   edge, and the edge is cut there; only edges whose input the problem lets end a plan,
   ``ends_allowed``), then check the plan independently.

Additions to the CDC 2022 algorithm, for speed and for not giving up early (each can
be switched off):

- goal bias: with probability ``goal_bias`` x_rand is drawn from (a neighbourhood of)
  X_f instead of the whole state space (``PlanningProblem.sample_target_state``);
- best of k inputs: each flow extension draws ``candidates`` random inputs, propagates
  them all at once (vectorized), and keeps the one whose safe part ends nearest to
  x_rand -- OMPL's SimpleDirectedControlSampler; any candidate that enters X_f wins.
  With ``candidates=1`` this is the CDC 2022 random-input extension;
- retiring: a vertex from which ``retire_after`` flow extensions added nothing leaves
  the flow regime's nearest-vertex search (``retire_after=None`` switches it off);
- dynamic domain (A. Yershova, L. Jaillet, T. Simeon, S. M. LaValle, "Dynamic-domain
  RRTs", ICRA 2005): once a flow extension from a vertex added nothing, the vertex
  accepts only flow samples x_rand within the problem's ``domain_radius`` (in the
  metric's units); a sample nearest to it but farther away is drawn again, up to
  ``max_draws`` draws an iteration. A vertex facing a wall with the goal behind it
  (a bug trap) then no longer spends the extensions of every far sample;
- restarts: when every vertex is retired while budget remains, the search starts a
  new tree from the start (the random stream continues, so a seed still gives one
  result), up to ``max_restarts`` times: retiring and pruning can close off a narrow
  way out that another draw of the random numbers takes.

The iteration budget counts the iterations of all trees; draws that the dynamic domain
rejects are not iterations.

The algorithm is generic: it talks to a :class:`PlanningProblem`, which supplies the
hybrid system's data (flow and jump sets, jump map) together with vectorized
propagation and safety checks. :class:`pathinvariant.planning.car_problem.CarPlanningProblem`
is a flow-only instance, :class:`pathinvariant.planning.bouncing_ball.BouncingBallProblem`
one with jumps.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pathinvariant.planning.result import (
    MotionPlan,
    PlannerReason,
    PlannerResult,
    PlannerStatus,
    TreeStatistics,
)

__all__ = ["PlanningProblem", "HyRRTOptions", "hyrrt"]


class PlanningProblem(Protocol):
    """What HyRRT needs from a planning problem (all methods vectorized over states).

    Shapes: a state is (n,), an input (m,), ``states`` (..., n).
    """

    state_dim: int
    input_dim: int
    has_jumps: bool
    domain_radius: float | None  # dynamic-domain radius, in the units of ``metric``

    def in_flow_set(self, states) -> np.ndarray:
        """Membership of C, bool (...)."""

    def in_jump_set(self, states) -> np.ndarray:
        """Membership of D, bool (...)."""

    def jump_map(self, x, u) -> np.ndarray:
        """G(x, u): the state after a jump with jump input u."""

    def sample_flow_state(self, rng) -> np.ndarray:
        """x_rand for the flow regime."""

    def sample_jump_state(self, rng) -> np.ndarray:
        """x_rand for the jump regime."""

    def sample_target_state(self, rng) -> np.ndarray:
        """x_rand in (a neighbourhood of) X_f, for goal bias."""

    def sample_flow_inputs(self, rng, count: int):
        """``count`` random flow inputs (count, m) and durations (count,) in (0, T_m]."""

    def sample_jump_input(self, rng):
        """A random jump input (or an empty array)."""

    def propagate(self, x, inputs, durations):
        """Flow from x with each input held for its duration.

        Returns times (K, S + 1) relative to the start and states (K, S + 1, n); a
        problem may end a piece early (e.g. where it would leave C) by repeating
        the last sample.
        """

    def safe_prefix(self, times, states, inputs, last) -> np.ndarray:
        """For each of K pieces (flown with ``inputs`` (K, m)), the last sample index
        m <= last[k] such that samples 0..m and everything between them avoid X_u and
        stay in C, int (K,); 0 when no part of the piece can be kept."""

    def state_safe(self, x) -> bool:
        """Whether a single state avoids X_u."""

    def in_target(self, states) -> np.ndarray:
        """Membership of X_f, bool (...)."""

    def ends_allowed(self, inputs) -> np.ndarray:
        """Whether a flow piece with each input (K, m) may end the plan in X_f, bool (K,)
        (e.g. the car's last edge drives forward)."""

    def target_gap(self, states) -> np.ndarray:
        """A nonnegative measure of how far states are from X_f (0 inside), (...)."""

    def metric(self, vertices, x) -> np.ndarray:
        """Distance from each vertex (N, n) to x, (N,)."""

    def cells(self, states) -> list:
        """Hashable reached-set cell of each state (K, n) -> list of K keys."""

    def validate(self, plan: MotionPlan):
        """Independent check of a plan; returns an object with ``valid``, ``safe``,
        ``message``."""


@dataclass(frozen=True)
class HyRRTOptions:
    """Parameters of the search.

    Parameters
    ----------
    max_iterations : int
        Iteration budget (> 0).
    time_limit : float or None
        Wall-clock budget [s]; None for none. Reaching it makes the result depend on
        the machine, the iteration budget never does.
    flow_probability : float
        p_n, probability of a flow iteration when the system has jumps, in [0, 1].
    goal_bias : float
        Probability of drawing x_rand near X_f, in [0, 1).
    candidates : int
        Random inputs tried per flow extension (>= 1).
    prune : bool
        Discard new vertices whose reached-set cell is already taken.
    retire_after : int or None
        Leave a vertex out of the flow regime's nearest-vertex search after this many
        flow extensions from it added nothing (every candidate collided or was
        pruned): a vertex facing a wall would otherwise be picked again and again.
        None keeps every vertex.
    dynamic_domain : bool
        Whether a vertex whose flow extension added nothing accepts only flow samples
        within ``problem.domain_radius`` (when the problem sets one).
    max_draws : int
        Most draws of x_rand in one flow iteration under the dynamic domain (>= 1); the
        last draw is extended whatever its distance.
    max_restarts : int
        New trees from the start when every vertex of the tree is retired (>= 0).
    """

    max_iterations: int = 20000
    time_limit: float | None = None
    flow_probability: float = 0.5
    goal_bias: float = 0.3
    candidates: int = 8
    prune: bool = True
    retire_after: int | None = 3
    dynamic_domain: bool = True
    max_draws: int = 10
    max_restarts: int = 3

    def __post_init__(self) -> None:
        if not isinstance(self.max_iterations, (int, np.integer)) or self.max_iterations < 1:
            raise ValueError(
                f"max_iterations = {self.max_iterations!r}: expected an integer >= 1"
            )
        if self.time_limit is not None and not (
            isinstance(self.time_limit, (int, float)) and self.time_limit > 0
        ):
            raise ValueError(f"time_limit = {self.time_limit!r}: expected a time > 0 [s] or None")
        if not 0.0 <= self.flow_probability <= 1.0:
            raise ValueError(
                f"flow_probability = {self.flow_probability!r}: expected a probability in [0, 1]"
            )
        if not 0.0 <= self.goal_bias < 1.0:
            raise ValueError(f"goal_bias = {self.goal_bias!r}: expected a probability in [0, 1)")
        if not isinstance(self.candidates, (int, np.integer)) or self.candidates < 1:
            raise ValueError(f"candidates = {self.candidates!r}: expected an integer >= 1")
        if self.retire_after is not None and (
            not isinstance(self.retire_after, (int, np.integer)) or self.retire_after < 1
        ):
            raise ValueError(
                f"retire_after = {self.retire_after!r}: expected an integer >= 1 or None"
            )
        if not isinstance(self.max_draws, (int, np.integer)) or self.max_draws < 1:
            raise ValueError(f"max_draws = {self.max_draws!r}: expected an integer >= 1")
        if not isinstance(self.max_restarts, (int, np.integer)) or self.max_restarts < 0:
            raise ValueError(f"max_restarts = {self.max_restarts!r}: expected an integer >= 0")


class _Tree:
    """Preallocated vertex storage (grows by doubling) and the edges into each vertex."""

    def __init__(self, state_dim: int, capacity: int = 1024):
        self.states = np.empty((capacity, state_dim))
        self.parent = np.empty(capacity, dtype=np.int64)
        self.t = np.empty(capacity)
        self.j = np.empty(capacity, dtype=np.int64)
        self.flow_ok = np.empty(capacity, dtype=bool)
        self.jump_ok = np.empty(capacity, dtype=bool)
        self.failures = np.empty(capacity, dtype=np.int64)  # failed flow extensions
        self.edges: list = []  # per vertex: None (root) or (kind, times, states, input)
        self.size = 0

    def add(self, x, parent, t, j, flow_ok, jump_ok, edge) -> int:
        if self.size == len(self.parent):
            grow = len(self.parent)
            self.states = np.concatenate([self.states, np.empty_like(self.states[:grow])])
            for name in ("parent", "t", "j", "flow_ok", "jump_ok", "failures"):
                arr = getattr(self, name)
                setattr(self, name, np.concatenate([arr, np.empty_like(arr[:grow])]))
        k = self.size
        self.states[k] = x
        self.parent[k] = parent
        self.t[k] = t
        self.j[k] = j
        self.flow_ok[k] = flow_ok
        self.jump_ok[k] = jump_ok
        self.failures[k] = 0
        self.edges.append(edge)
        self.size += 1
        return k

    def nearest(self, problem, x, mask):
        """The vertex nearest to x among those in ``mask`` (-1 for none) and its metric."""
        d = problem.metric(self.states[: self.size], x)
        if mask is not None:
            d = np.where(mask[: self.size], d, np.inf)
        k = int(np.argmin(d))
        return (k if math.isfinite(d[k]) else -1), float(d[k])

    def plan_to(self, vertex: int, input_dim: int) -> MotionPlan:
        chain = []
        k = vertex
        while k >= 0:
            chain.append(k)
            k = int(self.parent[k])
        chain.reverse()
        root = chain[0]
        t = [self.t[root]]
        j = [self.j[root]]
        states = [self.states[root]]
        inputs: list = [None]
        knots = [0]
        jump_inputs = []
        for k in chain[1:]:
            kind, times, piece, u = self.edges[k]
            if kind == "flow":
                inputs[-1] = u
                t.extend(self.t[self.parent[k]] + times[1:])
                j.extend([self.j[k]] * (len(times) - 1))
                states.extend(piece[1:])
                inputs.extend([u] * (len(times) - 1))
            else:  # jump: post-jump state at the same time, next jump index
                t.append(self.t[k])
                j.append(self.j[k])
                states.append(piece[-1])
                inputs.append(None)
                jump_inputs.append(np.atleast_1d(u))
            knots.append(len(t) - 1)
        filled = _forward_fill(inputs, input_dim)
        return MotionPlan(
            t=np.asarray(t, dtype=float),
            j=np.asarray(j, dtype=np.int64),
            states=np.asarray(states, dtype=float),
            inputs=filled,
            knots=np.asarray(knots, dtype=np.int64),
            jump_inputs=np.array(jump_inputs, dtype=float).reshape(len(jump_inputs), -1)
            if jump_inputs else np.zeros((0, 0)),
        )


def _forward_fill(rows: list, input_dim: int) -> np.ndarray:
    out = np.zeros((len(rows), input_dim))
    last = next((r for r in rows if r is not None), None)
    if last is None:
        return out
    for i, r in enumerate(rows):
        if r is not None:
            last = r
        out[i] = last
    return out


def hyrrt(problem: PlanningProblem, start, options: HyRRTOptions | None = None,
          seed: int | None = None) -> PlannerResult:
    """Plan from ``start`` into the problem's target set with HyRRT.

    Parameters
    ----------
    problem : PlanningProblem
    start : array_like, shape (n,)
    options : HyRRTOptions, optional
    seed : int, optional
        Root seed; the search is a deterministic function of (problem, start, options,
        seed) unless ``options.time_limit`` cuts it short.

    Returns
    -------
    PlannerResult
        EXACT with a validated plan that ends in X_f; APPROXIMATE with the validated
        motion to the vertex nearest to X_f when the budget runs out; FAILED otherwise.
    """
    options = options or HyRRTOptions()
    clock = time.perf_counter()
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    start = np.asarray(start, dtype=float)
    if start.shape != (problem.state_dim,) or not np.all(np.isfinite(start)):
        return _early(PlannerReason.INVALID_START,
                      f"start = {start.tolist()}: expected {problem.state_dim} finite numbers",
                      seed, clock)
    in_c = bool(problem.in_flow_set(start))
    in_d = bool(problem.in_jump_set(start)) if problem.has_jumps else False
    if not (in_c or in_d):
        return _early(PlannerReason.INVALID_START,
                      "start lies in neither the flow set nor the jump set", seed, clock)
    if not problem.state_safe(start):
        return _early(PlannerReason.START_UNSAFE, "start lies in the unsafe set X_u", seed, clock)

    tree = _Tree(problem.state_dim)
    tree.add(start, -1, 0.0, 0, in_c, in_d, None)
    if bool(problem.in_target(start)):
        plan = tree.plan_to(0, problem.input_dim)
        return _finish(problem, tree, plan, PlannerStatus.EXACT, PlannerReason.START_IN_TARGET,
                       seed, clock, 0, {})

    visited = set(problem.cells(start[None, :])) if options.prune else set()
    counts = {"pruned": 0, "collisions": 0, "flow": 0, "jump": 0, "invalid": 0,
              "restarts": 0, "rejected": 0}
    all_flow = not problem.has_jumps
    radius = problem.domain_radius if options.dynamic_domain else None
    k_cand = options.candidates
    retired_trees = []
    reason = PlannerReason.ITERATION_BUDGET
    iteration = 0
    for iteration in range(1, options.max_iterations + 1):
        if options.time_limit is not None and time.perf_counter() - clock > options.time_limit:
            reason = PlannerReason.TIME_BUDGET
            iteration -= 1
            break
        flow = all_flow or rng.random() < options.flow_probability
        if flow:
            x_rand, near = _flow_sample(problem, tree, rng, options, radius, counts)
            if near < 0:
                if tree.jump_ok[: tree.size].any():
                    continue
                if len(retired_trees) == options.max_restarts:
                    reason = PlannerReason.TREE_EXHAUSTED
                    break
                # every vertex retired: a new tree, with the random numbers drawn so far
                retired_trees.append(tree)
                counts["restarts"] += 1
                tree = _Tree(problem.state_dim)
                tree.add(start, -1, 0.0, 0, in_c, in_d, None)
                visited = set(problem.cells(start[None, :])) if options.prune else set()
                continue
            counts["flow"] += 1
            inputs, durations = problem.sample_flow_inputs(rng, k_cand)
            times, pieces = problem.propagate(tree.states[near], inputs, durations)
            hit = problem.in_target(pieces[:, 1:]) & problem.ends_allowed(inputs)[:, None]
            first_hit = np.where(hit.any(axis=1), np.argmax(hit, axis=1) + 1, hit.shape[1])
            # a piece that would touch X_u is kept up to its last safe sample
            last = problem.safe_prefix(times, pieces, inputs, first_hit)
            reached = hit.any(axis=1) & (last == first_hit)
            counts["collisions"] += int(np.count_nonzero(last < first_hit))
            c, pruned = _choose(problem, times, pieces, last, reached, x_rand,
                                visited if options.prune else None)
            counts["pruned"] += int(np.count_nonzero(pruned))
            if c < 0:
                _retire(tree, near, options.retire_after)
                continue
            done = bool(reached[c])
            m = int(last[c]) + 1
            x_new = pieces[c, m - 1]
            if options.prune:
                visited.update(problem.cells(x_new[None, :]))
            new = tree.add(
                x_new, near, tree.t[near] + times[c, m - 1], tree.j[near],
                True if all_flow else bool(problem.in_flow_set(x_new)),
                False if all_flow else bool(problem.in_jump_set(x_new)),
                ("flow", times[c, :m].copy(), pieces[c, :m].copy(), inputs[c].copy()),
            )
        else:
            goal = rng.random() < options.goal_bias
            x_rand = problem.sample_target_state(rng) if goal else problem.sample_jump_state(rng)
            near, _ = tree.nearest(problem, x_rand, tree.jump_ok)
            if near < 0:
                continue
            counts["jump"] += 1
            u = np.asarray(problem.sample_jump_input(rng), dtype=float)
            x_new = np.asarray(problem.jump_map(tree.states[near], u), dtype=float)
            if not problem.state_safe(x_new):
                counts["collisions"] += 1
                continue
            if options.prune:
                key = problem.cells(x_new[None, :])[0]
                if key in visited:
                    counts["pruned"] += 1
                    continue
                visited.add(key)
            in_c_new = bool(problem.in_flow_set(x_new))
            in_d_new = bool(problem.in_jump_set(x_new))
            new = tree.add(
                x_new, near, tree.t[near], tree.j[near] + 1, in_c_new, in_d_new,
                ("jump", np.zeros(2), np.stack([tree.states[near], x_new]), u),
            )
            done = bool(problem.in_target(x_new))
        if done:
            plan = tree.plan_to(new, problem.input_dim)
            validating = time.perf_counter()
            check = problem.validate(plan)
            counts["validation_s"] = counts.get("validation_s", 0.0) + (
                time.perf_counter() - validating)
            if check.valid:
                counts["search_s"] = time.perf_counter() - clock - counts["validation_s"]
                return _finish(problem, tree, plan, PlannerStatus.EXACT,
                               PlannerReason.REACHED_TARGET, seed, clock, iteration, counts,
                               check)
            counts["invalid"] += 1  # never returned as a success; keep searching

    # budget spent: the motion to the vertex nearest to X_f (over every tree grown), if
    # it is itself valid
    counts["search_s"] = time.perf_counter() - clock - counts.get("validation_s", 0.0)
    nearest = [(float(np.min(gaps)), int(np.argmin(gaps)), k) for k, gaps in enumerate(
        problem.target_gap(t.states[: t.size]) for t in retired_trees + [tree])]
    gap, best, k = min(nearest)
    tree = (retired_trees + [tree])[k]
    plan = tree.plan_to(best, problem.input_dim)
    check = problem.validate(plan)
    if check.safe and best != 0:
        return _finish(problem, tree, plan, PlannerStatus.APPROXIMATE, reason, seed, clock,
                       iteration, counts, check, extra=f"; nearest vertex is {gap:.3g} from X_f")
    return _finish(problem, tree, None, PlannerStatus.FAILED, reason, seed, clock, iteration,
                   counts, check if best != 0 else None)


def _flow_sample(problem, tree, rng, options, radius, counts):
    """x_rand for a flow iteration and its nearest flow vertex (-1 for none).

    Under the dynamic domain a sample farther than ``radius`` from its nearest vertex,
    when a flow extension from that vertex has added nothing before, is drawn again (up
    to ``options.max_draws`` draws; the last one is kept whatever its distance).
    """
    for _ in range(options.max_draws):
        goal = rng.random() < options.goal_bias
        x_rand = problem.sample_target_state(rng) if goal else problem.sample_flow_state(rng)
        near, distance = tree.nearest(problem, x_rand, tree.flow_ok)
        if near < 0 or radius is None or tree.failures[near] == 0 or distance <= radius:
            break
        counts["rejected"] += 1
    return x_rand, near


def _choose(problem, times, pieces, last, reached, x_rand, visited):
    """The candidate a flow extension keeps (-1 for none), and which candidates are pruned.

    A candidate that reaches X_f wins, the quickest first; otherwise the one whose end
    is nearest to x_rand (the best-of-k choice) among those with a safe part
    (``last > 0``) whose end cell is free; ties go to the lower index. ``pruned``:
    candidates with a safe part whose end cell was taken.
    """
    k = len(last)
    rows = np.arange(k)
    if reached.any():
        return int(np.argmin(np.where(reached, times[rows, last], np.inf))), np.zeros(k, bool)
    ends = pieces[rows, last]
    kept = last > 0
    if visited is None:
        pruned = np.zeros(k, dtype=bool)
    else:
        pruned = kept & np.fromiter((key in visited for key in problem.cells(ends)), bool, k)
    value = np.where(kept & ~pruned, problem.metric(ends, x_rand), np.inf)
    c = int(np.argmin(value))
    return (c if math.isfinite(value[c]) else -1), pruned


def _retire(tree, vertex: int, retire_after: int | None) -> None:
    """Count a flow extension from ``vertex`` that added nothing; after ``retire_after``
    of them the vertex no longer takes part in the flow regime's nearest-vertex search."""
    if retire_after is None:
        return
    tree.failures[vertex] += 1
    if tree.failures[vertex] >= retire_after:
        tree.flow_ok[vertex] = False


def _stats(tree, iteration, counts, clock) -> TreeStatistics:
    return TreeStatistics(
        iterations=iteration,
        vertices=tree.size,
        pruned=counts.get("pruned", 0),
        collisions=counts.get("collisions", 0),
        flow_extensions=counts.get("flow", 0),
        jump_extensions=counts.get("jump", 0),
        time_s=time.perf_counter() - clock,
        search_time_s=counts.get("search_s", 0.0),
        rejected_plans=counts.get("invalid", 0),
        restarts=counts.get("restarts", 0),
        redrawn_samples=counts.get("rejected", 0),
    )


def _finish(problem, tree, plan, status, reason, seed, clock, iteration, counts,
            check=None, extra: str = "") -> PlannerResult:
    if plan is not None and check is None:
        check = problem.validate(plan)
    stats = _stats(tree, iteration, counts, clock)
    message = f"{reason.value} after {iteration} iterations, {tree.size} vertices"
    if counts.get("restarts"):
        message += f" (in the last of {counts['restarts'] + 1} trees)"
    if counts.get("invalid"):
        message += f"; {counts['invalid']} candidate plans failed validation"
    return PlannerResult(
        status=status,
        reason=reason,
        message=message + extra,
        plan=plan,
        statistics=stats,
        validation=check,
        algorithm="hyrrt",
        seed=seed,
        tree=(tree.states[: tree.size].copy(), tree.parent[: tree.size].copy()),
    )


def _early(reason, message, seed, clock) -> PlannerResult:
    return PlannerResult(
        status=PlannerStatus.FAILED,
        reason=reason,
        message=message,
        plan=None,
        statistics=TreeStatistics(iterations=0, vertices=0, time_s=time.perf_counter() - clock),
        algorithm="hyrrt",
        seed=seed,
    )
