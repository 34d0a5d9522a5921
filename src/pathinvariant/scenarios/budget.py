"""What a scenario asks of the machine: integrator steps, stored samples, memory (or bytes
on disk, for a run that streams its trajectory) and time of a run, and the planner's
worst case, estimated before anything runs.

``pathinvariant check`` prints :meth:`RunBudget.lines`; loading a scenario refuses one
beyond its ``limits`` (:func:`budget_problems`) with a line that names the numbers and
the field that lifts the bound. The costs per step and per sample are measured on the
development machine by ``benchmarks/budget.py`` (which prints them beside these figures):
an estimate of the order of magnitude, not a promise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["RunBudget", "estimate_budget", "budget_problems", "streams", "STEP_SECONDS",
           "SAMPLE_BYTES", "CSV_ROW_BYTES", "PLANNER_SAMPLE_SECONDS", "PLANNER_NODE_BYTES"]

#: wall time of one plant step of a closed-loop run (RK4, with the controllers and guards
#: of the control instants spread over the plant steps) [s]: 24 us measured on
#: paper-sinusoid in process (its sampled kappa_0 at 200 Hz is the costliest built-in),
#: rounded up for the command line's streaming and a shared machine
STEP_SECONDS = 5e-5
#: memory of one stored sample: the hybrid arc, its diagnostics and the CSV rows [B]
SAMPLE_BYTES = 1200.0
#: bytes of one row of trajectory.csv (22 values at full precision)
CSV_ROW_BYTES = 400.0
#: wall time of one propagated state in the planner's worst case [s]
PLANNER_SAMPLE_SECONDS = 2e-6
#: memory of one planner tree node per sample along its edge [B]
PLANNER_NODE_BYTES = 400.0


@dataclass(frozen=True)
class RunBudget:
    """The estimate of one run of a scenario.

    Attributes
    ----------
    steps : float or None
        Integrator steps (duration / dt for the fixed-step integrator; for the adaptive
        one, duration / max_step as a lower bound, None without max_step).
    samples : float or None
        Stored trajectory samples (duration / output_dt, or one per step).
    memory_bytes, seconds : float or None
        Memory of the run held in memory [B] and wall time of the simulation [s].
    disk_bytes : float or None
        Size of trajectory.csv [B] (what a streamed run writes instead of holding it).
    stream : "auto" or bool
        ``simulation.stream``.
    samples_limit, disk_limit : int
        ``limits.samples`` and ``limits.disk_bytes``.
    planner_samples : float
        States one plan may propagate: max_iterations x candidates x samples_per_edge.
    planner_seconds, planner_bytes : float
        The planner's worst case (its whole budget spent) [s], [B].
    """

    duration: float
    step: float | None
    steps: float | None
    samples: float | None
    memory_bytes: float | None
    seconds: float | None
    planner_iterations: int
    planner_samples: float
    planner_seconds: float
    planner_bytes: float
    disk_bytes: float | None = None
    stream: str | bool = "auto"
    samples_limit: int = 0
    disk_limit: int = 0

    def lines(self) -> list[str]:
        """What ``check`` prints, e.g. ``run: 8,000 steps of 5 ms, 4,001 samples ...``."""
        if self.step is not None:
            steps = f"{_count(self.steps)} steps of {self.step * 1e3:.3g} ms"
        elif self.steps is not None:
            steps = f"at least {_count(self.steps)} adaptive steps"
        else:
            steps = "adaptive steps (as many as the tolerances need)"
        samples = ("a sample per step" if self.samples is None
                   else f"{_count(self.samples)} stored samples")
        cost = ""
        if self.memory_bytes is not None:
            cost = (f", ~{_bytes(self.memory_bytes)} in memory or ~{_bytes(self.disk_bytes)} "
                    "streamed to disk")
        if self.seconds is not None:
            cost += f", ~{_duration(self.seconds)}"
        streamed = (f"streamed to trajectory.csv (limits.disk_bytes = {self.disk_limit:,})")
        held = f"held in memory (limits.samples = {self.samples_limit:,})"
        where = {"auto": f"{streamed} when the run writes a folder, else {held}",
                 True: f"{streamed}; a folder is needed", False: held}[self.stream]
        setting = {"auto": "auto", True: "true", False: "false"}[self.stream]
        return [
            f"run budget: {self.duration:g} s simulated in {steps}, {samples}{cost} (estimate)",
            f"trajectory: {where} (simulation.stream = {setting})",
            f"planner budget: at most {self.planner_iterations:,} iterations, "
            f"{_count(self.planner_samples)} propagated states, ~{_bytes(self.planner_bytes)}, "
            f"~{_duration(self.planner_seconds)} a plan if all are spent (estimate)",
        ]


def estimate_budget(scenario) -> RunBudget:
    """The :class:`RunBudget` of ``scenario`` (a validated Scenario)."""
    sim, planner = scenario.simulation, scenario.planner
    duration = float(sim.duration)
    step = sim.plant_step  # the plant's RK4 step (the controllers run every sim.step)
    if step is not None:
        steps = math.ceil(duration / step - 1e-9)
    elif sim.max_step is not None:
        steps = math.ceil(duration / float(sim.max_step) - 1e-9)
    else:
        steps = None
    samples = (steps if sim.output_dt is None
               else math.floor(duration / float(sim.output_dt) + 1e-9) + 1)
    planner_samples = (float(planner.max_iterations) * planner.candidates
                       * planner.samples_per_edge)
    return RunBudget(
        duration=duration, step=step, steps=steps, samples=samples,
        memory_bytes=None if samples is None else samples * SAMPLE_BYTES,
        seconds=None if step is None else steps * STEP_SECONDS,
        planner_iterations=planner.max_iterations, planner_samples=planner_samples,
        planner_seconds=planner_samples * PLANNER_SAMPLE_SECONDS,
        planner_bytes=float(planner.max_iterations) * planner.samples_per_edge
        * PLANNER_NODE_BYTES,
        disk_bytes=None if samples is None else samples * CSV_ROW_BYTES,
        stream=sim.stream, samples_limit=scenario.limits.samples,
        disk_limit=scenario.limits.disk_bytes,
    )


def streams(scenario, *, folder: bool) -> bool:
    """Whether a run of ``scenario`` streams its trajectory: ``simulation.stream`` true,
    or ``auto`` and the run writes an output folder (``folder``)."""
    stream = scenario.simulation.stream
    return stream is True or (stream == "auto" and folder)


def budget_problems(scenario, budget: RunBudget | None = None, *,
                    streamed: bool | None = None) -> list[tuple[str, object, str]]:
    """(field, value, expected) for each bound of ``scenario.limits`` the budget exceeds.

    The field is the scenario field to change, the message names the numbers and the
    field of ``limits`` that lifts the bound. ``streamed``: whether the run streams its
    trajectory (then ``limits.disk_bytes`` bounds it, else ``limits.samples``); None
    (loading a file, before anyone knows whether the run will write a folder): it does
    unless ``simulation.stream`` is false (:func:`pathinvariant.run` checks a run it
    holds in memory again).
    """
    budget = estimate_budget(scenario) if budget is None else budget
    limits = scenario.limits
    sim = scenario.simulation
    problems = []
    if budget.steps is not None and budget.steps > limits.steps:
        how = (f"duration / dt = {budget.duration:g} s / {budget.step:g} s" if budget.step
               else f"duration / max_step = {budget.duration:g} s / {sim.max_step:g} s")
        time = f", ~{_duration(budget.seconds)}" if budget.seconds is not None else ""
        problems.append((
            "simulation.duration", budget.duration,
            f"{_count(budget.steps)} steps ({how}{time}) exceed limits.steps = "
            f"{limits.steps:,}; shorten the run or raise limits.steps"))
    if budget.samples is None and sim.integrator == "adaptive":
        pass  # one sample per adaptive step: not known before the run
    elif budget.samples is not None:
        streamed = sim.stream is not False if streamed is None else streamed
        spacing = (f"output_dt = {sim.output_dt:g} s" if sim.output_dt is not None
                   else f"every step of {budget.step:g} s")
        if streamed and budget.disk_bytes > limits.disk_bytes:
            problems.append((
                "simulation.duration", budget.duration,
                f"{_count(budget.samples)} samples ({spacing}) streamed to ~"
                f"{_bytes(budget.disk_bytes)} of trajectory.csv exceed limits.disk_bytes = "
                f"{limits.disk_bytes:,}; raise simulation.output_dt or limits.disk_bytes"))
        elif not streamed and budget.samples > limits.samples:
            lift = ("stream it to a folder (run --out DIR, pathinvariant.run(..., out=DIR))"
                    if sim.stream == "auto" else "set simulation.stream: auto and write a "
                    "folder (run --out DIR)")
            problems.append((
                "simulation.duration", budget.duration,
                f"{_count(budget.samples)} samples held in memory ({spacing}, ~"
                f"{_bytes(budget.memory_bytes)}) exceed limits.samples = {limits.samples:,}; "
                f"raise simulation.output_dt or limits.samples, or {lift}"))
    planner = scenario.planner
    if planner.max_iterations > limits.planner_iterations:
        problems.append((
            "planner.max_iterations", planner.max_iterations,
            f"expected at most limits.planner_iterations = {limits.planner_iterations:,} "
            "(raise it to allow more)"))
    if budget.planner_samples > limits.planner_samples:
        problems.append((
            "planner.max_iterations", planner.max_iterations,
            f"{planner.max_iterations:,} iterations x {planner.candidates} candidates x "
            f"{planner.samples_per_edge} samples_per_edge = {_count(budget.planner_samples)} "
            f"propagated states (~{_duration(budget.planner_seconds)}) exceed "
            f"limits.planner_samples = {limits.planner_samples:,}; raise it to allow more"))
    return problems


def _count(value: float) -> str:
    return f"{value:,.0f}" if value < 1e9 else f"{value:.3g}"


def _bytes(value: float) -> str:
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if value >= size:
            return f"{value / size:.3g} {unit}"
    return f"{value:.0f} B"


def _duration(seconds: float) -> str:
    for unit, size in (("years", 3.15e7), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"
