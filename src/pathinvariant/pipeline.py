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
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["run", "Run", "Timings", "PlanningError", "load_run"]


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
    measure: float = 0.0  #: trajectory table and metrics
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
    table : dict of str -> ndarray
        One column per quantity of :data:`pathinvariant.analysis.metrics.COLUMNS`.
    plans : tuple of PlanRecord
        Every motion plan, with the jump that made it (``jump`` None: the start).
    plan_states : tuple of ndarray
        The states (x1..x4) along each successful plan, in order (for figures).
    metrics : Metrics
    timings : Timings
    solution : HybridSolution or None
        The hybrid arc (None for a run read back from a folder).
    """

    scenario: object
    setup: object
    table: dict
    plans: tuple
    plan_states: tuple
    metrics: object
    timings: Timings
    solution: object = None

    @property
    def success(self) -> bool:
        return bool(self.metrics.success)

    def plot(self, kind: str = "scene", ax=None):
        """Draw one figure of the run: ``scene`` (paper Fig. 4(a)), ``states``
        (Fig. 4(b)) or ``local`` (the four panels of Fig. 3, for runs with kappa_0
        time). Returns the matplotlib handles (see :mod:`pathinvariant.viz.run_plots`)."""
        from pathinvariant.viz.run_plots import plot_run

        return plot_run(self, kind, ax=ax)

    def to_dataframe(self):
        """The trajectory table as a pandas DataFrame (the ``pandas`` extra)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Run.to_dataframe needs pandas: pip install "
                              "'pathinvariant[pandas]'") from None
        frame = pd.DataFrame(self.table)
        for name in ("j", "q"):
            frame[name] = frame[name].astype(int)
        return frame

    def save(self, out, *, figures: bool = True, animate: int = 0, force: bool = False,
             progress=None) -> list[str]:
        """Write the output folder (see :func:`pathinvariant.results.write_run`)."""
        from pathinvariant.results import write_run

        return write_run(out, self, figures=figures, animate=animate, force=force,
                         progress=progress)


def run(scenario, *, start=None, seed: int | None = None, duration: float | None = None,
        settings: dict | None = None, rule=None, progress=None) -> Run:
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

    Raises
    ------
    ScenarioError
        A scenario or override that is invalid, or assumptions that fail.
    PlanningError
        The first plan failed (the start needs kappa_1 and no plan was found).
    """
    from pathinvariant.analysis.metrics import measure, trajectory_table
    from pathinvariant.hybrid import simulate
    from pathinvariant.scenarios.assembly import build_closed_loop
    from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve
    from pathinvariant.supervisor.closed_loop import Memory
    from pathinvariant.supervisor.switching import GLOBAL

    clock = time.perf_counter()
    scenario = apply_overrides(as_scenario(scenario), settings=settings, start=start,
                               seed=seed, duration=duration)
    scenario = resolve(scenario)
    setup = build_closed_loop(scenario, rule=rule)
    built = time.perf_counter()
    system, z0 = setup.system, setup.z0
    if int(z0[Memory.MODE]) == GLOBAL:
        first = system.plans.result_of(z0)
        if not first:
            raise PlanningError(first, setup)
    planned = time.perf_counter()
    sim = scenario.simulation
    solution = simulate(system, z0, (0.0, float(sim.duration)), max_jumps=sim.max_jumps,
                        progress=progress, **sim.simulate_options())
    simulated = time.perf_counter()
    plans = tuple(system.plan_records(solution))
    table = trajectory_table(setup, solution)
    metrics = measure(setup, solution, table, list(plans))
    done = time.perf_counter()
    timings = Timings(build=built - clock, first_plan=planned - built,
                      simulate=simulated - planned, measure=done - simulated,
                      total=done - clock)
    plan_states = tuple(p.result.plan.states for p in plans
                        if p.result and p.result.plan is not None)
    return Run(scenario, setup, table, plans, plan_states, metrics, timings, solution)


def load_run(folder) -> Run:
    """A :class:`Run` read back from an output folder written by :meth:`Run.save`
    (for ``pathinvariant plot DIR``): the scenario, the trajectory, the plans and the
    metrics; no solution."""
    from pathinvariant.results import read_run_files
    from pathinvariant.scenarios.assembly import build_closed_loop
    from pathinvariant.scenarios.overrides import as_scenario

    folder = Path(folder)
    scenario = as_scenario(folder)
    setup = build_closed_loop(scenario)
    table, plan_states, metrics, timings = read_run_files(folder)
    return Run(scenario, setup, table, (), tuple(plan_states), metrics, timings, None)

