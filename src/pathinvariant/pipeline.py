"""One run of Algorithm 1, for the command line, notebooks, sweeps and tests.

>>> import pathinvariant as pi
>>> run = pi.run("paper-local-circle", duration=2.0)
>>> run.metrics.initial_mode, run.metrics.jumps
('kappa_0', 0)

:func:`run` loads (or takes) a scenario, applies overrides, builds the closed loop once
(:func:`pathinvariant.scenarios.assembly.build_closed_loop`), makes the first plan if the
start needs kappa_1, simulates the one hybrid system and measures it. The :class:`Run`
it returns holds the solution, every plan with the jump that made it, the trajectory
table, the typed :class:`~pathinvariant.analysis.metrics.Metrics`, the resolved scenario
and the timings; ``Run.save`` writes an output folder, :func:`load_run` reads one back.

With ``out=DIR`` the run writes its folder itself and, by ``simulation.stream`` (default
``auto``), streams: the samples go to ``DIR/trajectory.csv`` a chunk at a time while the
simulation goes (``simulate(..., sink=)``), the metrics are computed in a
second chunked pass over that file (:func:`~pathinvariant.analysis.metrics.
measure_chunks`, the same code as in memory; a run of one chunk is measured from the
chunk the writer still holds, the numbers the file holds) and the figures read it back,
decimated if long; the :class:`Run` returned then has no table and no solution, only its folder.
Nothing is half-written: the folder appears whole, or (exception, Ctrl-C) not at all.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["run", "run_many", "Run", "Timings", "PlanningError", "load_run"]


class PlanningError(RuntimeError):
    """The first motion plan failed: Algorithm 1 cannot start.

    ``result`` is the PlannerResult, ``setup`` the closed loop that was built.
    """

    def __init__(self, result, setup):
        self.result = result
        self.setup = setup
        super().__init__(result.message)


@dataclass(frozen=True)
class Timings:
    """Wall-clock times of a run [s]."""

    build: float = 0.0  #: scenario -> closed loop
    first_plan: float = 0.0  #: the plan made before the simulation starts
    simulate: float = 0.0  #: the hybrid simulation (replans included)
    measure: float = 0.0  #: trajectory table and metrics (streamed: the table is computed
    #: and written during the simulation, this is the pass over the file)
    total: float = 0.0


@dataclass(frozen=True)
class Run:
    """A finished run of Algorithm 1.

    Attributes
    ----------
    scenario : Scenario
        The resolved scenario (overrides applied, the tube made explicit): running it
        again repeats the run.
    setup : ClosedLoopSetup
        The car, path, unsafe set, kappa_0, switching rule and hybrid system.
    table : dict of str -> ndarray, or None
        One column per quantity of :data:`pathinvariant.analysis.metrics.COLUMNS`; None
        for a streamed run (it is in ``folder``: :meth:`trajectory` reads it).
    plans : tuple of PlanRecord
        Every motion plan, with the jump that made it (``jump`` None: the start).
    plan_states : tuple of ndarray
        The states and speeds (x1..x4, v) along each successful plan, in order (for
        figures; v < 0 reversing).
    metrics : Metrics
    timings : Timings
    solution : HybridSolution or None
        The hybrid arc (None for a run read back from a folder, or streamed).
    folder : Path or None
        The output folder of a streamed run.
    """

    scenario: object
    setup: object
    table: dict
    plans: tuple
    plan_states: tuple
    metrics: object
    timings: Timings
    solution: object = None
    folder: Path | None = None

    @property
    def success(self) -> bool:
        return bool(self.metrics.success)

    def plot(self, kind: str = "scene", ax=None):
        """Draw one figure of the run: ``scene`` (paper Fig. 4(a)), ``states``
        (Fig. 4(b)) or ``local`` (the four panels of Fig. 3, for runs with kappa_0
        time). Returns the matplotlib handles (see :mod:`pathinvariant.viz.run_plots`)."""
        from dataclasses import replace

        from pathinvariant.results import FIGURE_ROWS
        from pathinvariant.viz.run_plots import plot_run

        run = self if self.table is not None else replace(
            self, table=self.trajectory(max_rows=FIGURE_ROWS))
        return plot_run(run, kind, ax=ax)

    def trajectory(self, max_rows: int | None = None) -> dict:
        """The trajectory table, from memory or, for a streamed run, read back from its
        folder (decimated to about ``max_rows`` rows if given and longer)."""
        if self.table is not None:
            return self.table
        from pathinvariant.results import read_table

        return read_table(self.folder / "trajectory.csv", max_rows=max_rows)

    def to_dataframe(self):
        """The trajectory table as a pandas DataFrame (the ``pandas`` extra)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Run.to_dataframe needs pandas: pip install "
                              "'pathinvariant[pandas]'") from None
        frame = pd.DataFrame(self.trajectory())
        for name in ("j", "q"):
            frame[name] = frame[name].astype(int)
        return frame

    def save(self, out, *, figures: bool = True, animate: int = 0, force: bool = False,
             progress=None) -> list[str]:
        """Write the output folder (see :func:`pathinvariant.results.write_run`)."""
        from pathinvariant.results import write_run

        if self.table is None:
            raise ValueError(f"a streamed run is saved already, in {str(self.folder)!r}")
        return write_run(out, self, figures=figures, animate=animate, force=force,
                         progress=progress)


def run(scenario, *, start=None, seed: int | None = None, duration: float | None = None,
        settings: dict | None = None, rule=None, progress=None, out=None,
        force: bool = False, figures: bool = True, animate: int = 0,
        figure_progress=None, chunk_rows: int = 4096) -> Run:
    """Run Algorithm 1 on a scenario and measure it.

    Parameters
    ----------
    scenario : Scenario, str or path
        A scenario, a built-in name, a YAML file or an output folder (its scenario.yaml).
    start : sequence, optional
        (x, y, heading[, steer]) [m, m, rad, rad] replacing ``initial_state``.
    seed : int, optional
        Root seed of the planner and of the measurement noise.
    duration : float, optional
        ``simulation.duration`` [s].
    settings : dict, optional
        ``{"section.key": value}`` overrides, validated exactly like the file.
    rule : SwitchingRule, optional
        Replaces the rule of the ``supervisor`` section (experiments).
    progress : callable, optional
        ``progress(t)`` during the simulation.
    out : path, optional
        Write the run's output folder there (:func:`pathinvariant.results.write_run`),
        streaming the trajectory unless ``simulation.stream`` is false; ``force``
        replaces a non-empty folder; ``figures``, ``animate`` (frames) and
        ``figure_progress(what)`` as in :meth:`Run.save`.
    chunk_rows : int, default 4096
        Samples a streamed run holds before it writes them (its memory: ~2 kB each).

    Raises
    ------
    ScenarioError
        A scenario or override that is invalid, or assumptions that fail; a run held
        in memory beyond ``limits.samples``; ``simulation.stream: true`` without ``out``.
    PlanningError
        The first plan failed (the start needs kappa_1 and no plan was found).
    """
    scenario, setup, times, streamed = _prepare(scenario, start=start, seed=seed,
                                                duration=duration, settings=settings,
                                                rule=rule, out=out)
    if streamed:
        return _streamed(scenario, setup, times, out, force=force, figures=figures,
                         animate=animate, progress=progress, figure_progress=figure_progress,
                         chunk_rows=chunk_rows)
    result = _in_memory(scenario, setup, times, progress)
    if out is not None:
        result.save(out, figures=figures, animate=animate, force=force,
                    progress=figure_progress)
    return result



def _prepare(scenario, *, start=None, seed=None, duration=None, settings=None, rule=None,
             out=None, parts=None):
    """(scenario, setup, times, streamed) of a run up to its first plan (see :func:`run`).

    ``parts``: a dict (the caller's, for the runs of one call) of the
    :class:`~pathinvariant.scenarios.assembly.ScenarioParts` of each scenario but the
    start and seeds (:func:`_group_key`), built at its first run and used by the others;
    None: built for this run."""
    from pathinvariant.scenarios import ScenarioError
    from pathinvariant.scenarios.assembly import build_closed_loop, build_parts
    from pathinvariant.scenarios.budget import budget_problems, streams
    from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve
    from pathinvariant.supervisor.closed_loop import Memory
    from pathinvariant.supervisor.switching import GLOBAL

    clock = time.perf_counter()
    scenario = apply_overrides(as_scenario(scenario, settings), settings=settings, start=start,
                               seed=seed, duration=duration)
    scenario = resolve(scenario)
    streamed = streams(scenario, folder=out is not None)
    if out is None and scenario.simulation.stream is True:
        raise ScenarioError(["simulation.stream = true: a streamed run needs an output folder "
                             "(run --out DIR, or pathinvariant.run(..., out=DIR))"])
    problems = budget_problems(scenario, streamed=streamed)
    if problems:
        raise ScenarioError([f"{name} = {value!r}: {expected}"
                             for name, value, expected in problems])
    shared = None
    if parts is not None:
        key = _group_key(scenario)
        if key not in parts:
            try:
                parts[key] = build_parts(scenario)
            except Exception:  # noqa: BLE001 - each run meets it where build_closed_loop does
                parts[key] = None
        shared = parts[key]
    setup = build_closed_loop(scenario, rule=rule, parts=shared)
    built = time.perf_counter()
    system, z0 = setup.system, setup.z0
    if int(z0[Memory.MODE]) == GLOBAL:
        first = system.plans.result_of(z0)
        if not first:
            raise PlanningError(first, setup)
    planned = time.perf_counter()
    times = (clock, built, planned)
    return scenario, setup, times, streamed


def run_many(scenario, runs, *, batch: bool = True) -> list:
    """Runs of one scenario from many starts, simulated together where they can be.

    Each start is prepared and planned as :func:`run` does; then the starts whose
    closed loops the batch covers (:func:`pathinvariant.supervisor.batch.
    batch_supported`) are simulated in lockstep (:func:`~pathinvariant.supervisor.
    batch.simulate_batch`), and the others, and any start the batch detaches, alone.
    Either way each start's :class:`Run` is the one :func:`run` gives it (its
    solution, plans and metrics; the timings split the batch's simulation time evenly).

    Parameters
    ----------
    scenario : Scenario, str or path
    runs : sequence of dict
        Keyword arguments of :func:`run` per start (``start``, ``seed``, ``settings``,
        ``duration``).
    batch : bool, default True
        False: every start alone (the reference the batch is compared with).

    Returns
    -------
    list
        Per start, its Run, or the exception :func:`run` raised for it
        (PlanningError, ScenarioError, ...): a sweep judges those rows too.
    """
    from dataclasses import replace

    from pathinvariant.supervisor.batch import batch_supported, simulate_batch

    results: list = [None] * len(runs)
    groups: dict = {}
    parts: dict = {}  # the scenario's parts but the start, built once (see _prepare)
    for index, arguments in enumerate(runs):
        try:
            prepared = _prepare(scenario, **arguments, parts=parts)
        except Exception as exc:  # noqa: BLE001 - the start's row reports it
            results[index] = exc
            continue
        resolved, setup = prepared[0], prepared[1]
        sim = resolved.simulation
        options = dict(sim.simulate_options(resolved.actuators.delay(sim.step)),
                       max_jumps=sim.max_jumps)
        if not batch or prepared[3] or batch_supported(setup.system, options) is not None:
            groups.setdefault(("alone", index), []).append((index, prepared, options))
            continue
        # one kappa_0, car, path and rule serve a group: the scenario but the start
        groups.setdefault(_group_key(resolved), []).append((index, prepared, options))
    for key, members in groups.items():
        solutions = [None] * len(members)
        share = 0.0
        if key[0] != "alone":
            clock = time.perf_counter()
            first = members[0][1][0]
            options = dict(members[0][2])
            solutions = simulate_batch([m[1][1].system for m in members],
                                       [m[1][1].z0 for m in members],
                                       (0.0, float(first.simulation.duration)), **options)
            share = (time.perf_counter() - clock) / len(members)
        for (index, (resolved, setup, times, _), _), solution in zip(members, solutions,
                                                                    strict=True):
            try:
                if solution is None:  # alone, or detached from the batch
                    waited = time.perf_counter() - times[2]  # for the others' planning
                    results[index] = _in_memory(resolved, setup,
                                                tuple(v + waited for v in times), None)
                    continue
                clock = time.perf_counter()
                done = _measured(resolved, setup, times, solution, clock)
                spent = time.perf_counter() - clock
                timings = replace(done.timings, simulate=share, measure=spent,
                                  total=times[2] - times[0] + share + spent)
                results[index] = replace(done, timings=timings)
            except Exception as exc:  # noqa: BLE001 - as run() would raise it
                results[index] = exc
    return results


def _group_key(resolved) -> str:
    """A resolved scenario but its start and seeds, as text: runs with the same key
    share their car, path, unsafe set, kappa_0 and rule."""
    import json

    data = resolved.resolved_dict()
    data.pop("initial_state", None)
    data["planner"].pop("seed", None)
    data["noise"].pop("seed", None)
    return json.dumps(data, sort_keys=True, default=str)


def _simulate(scenario, setup, progress, **streamed):
    from pathinvariant.hybrid import simulate

    sim = scenario.simulation
    return simulate(setup.system, setup.z0, (0.0, float(sim.duration)),
                    max_jumps=sim.max_jumps, progress=progress, **streamed,
                    **sim.simulate_options(scenario.actuators.delay(sim.step)))


def _finish(scenario, setup, times, simulated, table, solution, plans, metrics, folder=None):
    clock, built, planned = times
    done = time.perf_counter()
    timings = Timings(build=built - clock, first_plan=planned - built,
                      simulate=simulated - planned, measure=done - simulated,
                      total=done - clock)
    plan_states = tuple(p.result.plan.states_with_speed() for p in plans
                        if p.result and p.result.plan is not None)
    return Run(scenario, setup, table, plans, plan_states, metrics, timings, solution, folder)


def _in_memory(scenario, setup, times, progress) -> Run:
    solution = _simulate(scenario, setup, progress)
    return _measured(scenario, setup, times, solution, time.perf_counter())


def _measured(scenario, setup, times, solution, simulated) -> Run:
    """The Run of a simulated solution: its plans, trajectory table and metrics."""
    from pathinvariant.analysis.metrics import measure, trajectory_table

    plans = tuple(setup.system.plan_records(solution))
    table = trajectory_table(setup, solution)
    metrics = measure(setup, solution, table, list(plans))
    return _finish(scenario, setup, times, simulated, table, solution, plans, metrics)


def _streamed(scenario, setup, times, out, *, force, figures, animate, progress,
              figure_progress, chunk_rows) -> Run:
    """The run with its samples streamed to ``out``/trajectory.csv (see the module)."""
    from functools import partial

    from pathinvariant.analysis.metrics import measure_chunks
    from pathinvariant.hybrid.simulator import _inputs
    from pathinvariant.results import TrajectoryWriter, run_folder, write_run_files

    system = setup.system
    # the adaptive integrator does not record the inputs: computed a chunk at a time, as
    # simulate() computes them for a run in memory
    inputs = (partial(_inputs, system) if scenario.simulation.integrator != "fixed"
              and system.feedback is not None else None)
    with run_folder(out, force=force) as staging:
        file = staging / "trajectory.csv"
        with TrajectoryWriter(file, setup, inputs, chunk_rows=chunk_rows) as writer:
            last = _simulate(scenario, setup, progress, sink=writer, chunk_rows=chunk_rows)
        simulated = time.perf_counter()
        skeleton = writer.skeleton(last)
        plans = tuple(system.plan_records(skeleton))
        metrics = measure_chunks(setup, skeleton, writer.chunks(), list(plans))
        result = _finish(scenario, setup, times, simulated, None, None, plans, metrics,
                         Path(out))
        write_run_files(staging, result, figures=figures, animate=animate,
                        progress=figure_progress)
    return result


def load_run(folder, *, max_rows: int | None = None) -> Run:
    """A :class:`Run` read back from an output folder written by :meth:`Run.save`
    (for ``pathinvariant plot DIR``): the scenario, the trajectory (decimated beyond
    ``max_rows`` rows if given), the plans and the metrics; no solution."""
    from pathinvariant.results import read_run_files
    from pathinvariant.scenarios.assembly import build_closed_loop
    from pathinvariant.scenarios.overrides import as_scenario

    folder = Path(folder)
    scenario = as_scenario(folder)
    setup = build_closed_loop(scenario)
    table, plan_states, metrics, timings = read_run_files(folder, max_rows=max_rows)
    return Run(scenario, setup, table, (), tuple(plan_states), metrics, timings, None)

