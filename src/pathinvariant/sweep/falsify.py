"""Falsification: search the starts that come closest to breaking a claim.

The robustness of a run is the smallest of its claims' margins
(:mod:`pathinvariant.sweep.outcome`), each divided by a scale of the scene
(:func:`margin_scales`), so that a negative robustness is a run where some claim
failed. :func:`falsify` minimizes it over the start (x, y, heading) and, with
``vary_seed``, the root seed (an integer variable), with scipy's
:func:`~scipy.optimize.differential_evolution`; every generation is evaluated through
the Dask engine (``workers=`` is given a map that runs the candidates as samples).
Candidates closer than ``clearance`` to the unsafe set are not run: they get the
penalty ``+clearance shortfall + 1`` (Theorem 1 says nothing about them).

For comparison the same number of runs is spent on uniform starts
(:func:`~pathinvariant.sweep.sampling.sample_starts`): the summary gives, per outcome
class, the first run at which each method found it. Every failing run found is written
as a scenario YAML (its start and seed in it) that ``pathinvariant run FILE`` replays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["falsify", "FalsifyResult", "margin_scales", "robustness", "SEED_RANGE"]

#: the root seeds searched with ``vary_seed``: 0 .. SEED_RANGE - 1
SEED_RANGE = 1 << 16


def margin_scales(scenario) -> dict:
    """claim -> the scale its margin is divided by in the robustness (its unit)."""
    tube = float(scenario.local_controller.tube)
    return {"complete": float(scenario.simulation.duration), "at_most_two_jumps": 1.0,
            "converged": 1.0, "invariant": 1.0,  # decades of the distance [log10 m]
            "no_collision": tube, "inside_workspace": tube,
            "steer_within_limit": float(scenario.car.max_steer),
            "speed_positive_local": float(scenario.local_controller.nominal_speed),
            "barrier_local": 1.0}


def robustness(row: dict, scales: dict, claims) -> float:
    """min over ``claims`` of margin / scale (claims that do not apply are left out);
    +inf when none applies."""
    values = [row[f"margin_{name}"] / scales[name] for name in claims
              if row.get(f"margin_{name}") is not None]
    return float(min(values)) if values else math.inf


@dataclass(frozen=True)
class FalsifyResult:
    """What :func:`falsify` found."""

    summary: dict  #: written as falsify.json
    rows: dict  #: method ("optimizer", "uniform") -> list of result rows
    counterexamples: list  #: the YAML files written


def _evaluate(engine, scenario_data, samples, batch_size: int) -> list[dict]:
    from pathinvariant.sweep.sweep import batches_of
    from pathinvariant.sweep.worker import run_batch

    out = {}
    for key, rows in engine.map(run_batch, batches_of(samples, batch_size), scenario_data):
        out[key] = rows
    return [row for key in sorted(out) for row in out[key]]


class _EngineMap:
    """The ``workers`` map of differential_evolution: runs a generation on the engine.

    It evaluates the same function as the objective passed to the optimizer (the
    robustness of the run of a start), as samples through the engine, and keeps every
    row in ``rows`` (the history of the search, owned by one call of :func:`falsify`).
    """

    def __init__(self, engine, scenario, *, seed: int, vary_seed: bool, claims, scales,
                 clearance: float, batch_size: int):
        self.engine, self.scenario = engine, scenario
        self.data = scenario.resolved_dict()
        self.unsafe = scenario.build_unsafe_set()
        self.seed, self.vary_seed, self.claims, self.scales = seed, vary_seed, claims, scales
        self.clearance, self.batch_size = clearance, batch_size
        self.rows: list[dict] = []
        self.candidates = 0

    def sample(self, index: int, x: np.ndarray):
        from pathinvariant.sweep.sampling import START_DECIMALS, Sample

        start = tuple(round(float(v), START_DECIMALS) + 0.0 for v in x[:3]) + (0.0,)
        seed = int(round(x[3])) if self.vary_seed else self.seed
        return Sample(index, start, seed)

    def __call__(self, function, population):
        population = [np.asarray(x, dtype=float) for x in population]
        self.candidates += len(population)
        values: list[float | None] = [None] * len(population)
        samples = []
        for i, x in enumerate(population):
            shortfall = self.clearance - float(self.unsafe.clearance(x[:2]))
            if shortfall > 0:
                values[i] = 1.0 + shortfall
            else:
                samples.append((i, self.sample(len(self.rows) + len(samples), x)))
        rows = _evaluate(self.engine, self.data, [s for _, s in samples], self.batch_size)
        for (i, _), row in zip(samples, rows, strict=True):
            values[i] = robustness(row, self.scales, self.claims)
        self.rows.extend(rows)
        return values


def _objective_unused(x):  # the optimizer's func: every evaluation goes through the map
    raise RuntimeError("falsify evaluates through the engine map, never in-process")


def _first_found(rows: list[dict]) -> dict:
    """class -> (1-based) run at which it first appeared."""
    found = {}
    for number, row in enumerate(rows, start=1):
        found.setdefault(row["outcome"], number)
    return found


def _closest(rows: list[dict], claims) -> dict:
    out = {}
    for name in claims:
        scored = [r for r in rows if r.get(f"margin_{name}") is not None]
        if scored:
            best = min(scored, key=lambda r: r[f"margin_{name}"])
            out[name] = {"margin": best[f"margin_{name}"], "sample": best["sample"],
                         "outcome": best["outcome"],
                         "start": [best["x"], best["y"], best["heading"], best["steer"]],
                         "seed": best["seed"]}
    return out


def _write_counterexample(folder: Path, scenario, row: dict, method: str) -> Path:
    from pathinvariant.scenarios.overrides import apply_overrides

    start = (row["x"], row["y"], row["heading"], row["steer"])
    replay = apply_overrides(scenario, start=start, seed=int(row["seed"]))
    file = folder / f"{method}-{row['outcome']}-{row['sample']}.yaml"
    file.write_text(replay.to_yaml(header=f"falsify counterexample ({method}, run "
                                          f"{row['sample']}): {row['outcome']}\n"
                                          f"{row['reason']}\nreplay: pathinvariant run "
                                          f"{file.name} --out replay"), encoding="utf-8")
    return file


def falsify(scenario, *, engine, budget: int, out, claims=None, seed: int = 0,
            vary_seed: bool = False, clearance: float = 0.1, compare: bool = True,
            batch_size: int | None = None, progress=None) -> FalsifyResult:
    """Minimize the robustness over starts with differential evolution (see the
    module docstring) and compare with uniform sampling at the same number of runs.

    Parameters
    ----------
    scenario : Scenario
        Resolved (the tube explicit).
    engine : Engine
        An entered :class:`~pathinvariant.sweep.engine.Engine`.
    budget : int
        Candidates the optimizer may evaluate (runs <= budget: candidates in X_u or
        closer than ``clearance`` to it are not run).
    out : path
        Folder for falsify.json, falsify.md, the rows and counterexamples/.
    claims : sequence of str, optional
        Claims whose margins enter the robustness (default: all).
    seed : int
        Seed of the optimizer and the uniform starts; the runs' root seed unless
        ``vary_seed``.
    progress : callable, optional
        ``progress(method, runs, best)`` after every generation / batch.
    """
    from scipy.optimize import differential_evolution

    from pathinvariant.results import write_json
    from pathinvariant.sweep.engine import default_batch_size
    from pathinvariant.sweep.outcome import CLAIMS
    from pathinvariant.sweep.sampling import cross, sample_starts

    claims = list(CLAIMS) if claims is None else list(claims)
    unknown = [c for c in claims if c not in CLAIMS]
    if unknown:
        raise ValueError(f"--claim {unknown[0]!r}: expected one of {', '.join(CLAIMS)}")
    workspace = scenario.build_workspace()
    if workspace is None:
        raise ValueError("falsify searches starts over the workspace: the scenario has none")
    dims = 4 if vary_seed else 3
    popsize = 5  # members per dimension: 15 (20 with the seed) candidates a generation
    generation = popsize * dims
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 2 * generation:
        raise ValueError(f"budget = {budget!r}: expected at least {2 * generation} (two "
                         f"generations of {generation} candidates)")
    maxiter = budget // generation - 1
    bounds = [workspace.x, workspace.y, (-math.pi, math.pi)]
    if vary_seed:
        bounds.append((0, SEED_RANGE - 1))
    scales = margin_scales(scenario)
    batch = batch_size or max(1, -(-generation // (2 * max(engine.worker_count, 1))))
    mapper = _EngineMap(engine, scenario, seed=seed, vary_seed=vary_seed, claims=claims,
                        scales=scales, clearance=clearance, batch_size=batch)

    def report(intermediate_result):  # scipy passes an OptimizeResult by this name
        if progress is not None:
            progress("optimizer", len(mapper.rows), float(intermediate_result.fun))

    result = differential_evolution(
        _objective_unused, bounds, maxiter=maxiter, popsize=popsize, tol=0.0, atol=0.0,
        rng=np.random.default_rng(seed), polish=False, init="latinhypercube",
        updating="deferred", workers=mapper, callback=report,
        integrality=[False, False, False, True] if vary_seed else None)
    rows = {"optimizer": mapper.rows}
    runs = len(mapper.rows)
    if compare:
        starts = sample_starts(scenario, max(runs, 1), seed=seed, clearance=clearance)
        samples = cross(starts, seed=seed)
        if not vary_seed:  # the same root seed for every run, as the optimizer's
            samples = [type(s)(s.index, s.start, seed, s.settings) for s in samples]
        rows["uniform"] = _evaluate(engine, scenario.resolved_dict(), samples,
                                    default_batch_size(len(samples), engine.worker_count))
        if progress is not None:
            progress("uniform", len(rows["uniform"]),
                     min(robustness(r, scales, claims) for r in rows["uniform"]))
    folder = Path(out)
    (folder / "counterexamples").mkdir(parents=True, exist_ok=True)
    written = []
    methods = {}
    for method, found in rows.items():
        best_by_class = {}
        for row in found:
            if row["outcome"] in ("ok", "invalid_start"):
                continue
            score = robustness(row, scales, claims)
            if row["outcome"] not in best_by_class or score < best_by_class[row["outcome"]][0]:
                best_by_class[row["outcome"]] = (score, row)
        for _, row in best_by_class.values():
            written.append(_write_counterexample(folder / "counterexamples", scenario, row,
                                                 method))
        scores = [robustness(r, scales, claims) for r in found]
        failing = sum(1 for r in found if r["claims_failed"])
        methods[method] = {
            "runs": len(found), "failing_runs": failing,
            "first_found": _first_found(found),
            "classes": sorted({r["outcome"] for r in found}),
            "best_robustness": min(scores) if scores else None,
            "closest": _closest(found, claims),
        }
    best = mapper.sample(-1, result.x)
    summary = {"scenario": scenario.name, "budget": budget, "claims": claims,
               "scales": scales, "vary_seed": vary_seed, "seed": seed,
               "optimizer": {"method": "scipy.optimize.differential_evolution",
                             "candidates": mapper.candidates, "generations": result.nit + 1,
                             "message": result.message, "best_robustness": float(result.fun),
                             "best_start": list(best.start), "best_seed": best.seed},
               "methods": methods,
               "counterexamples": [str(p.relative_to(folder)) for p in written]}
    write_json(folder / "falsify.json", summary)
    _write_rows(folder, rows)
    (folder / "falsify.md").write_text(render_markdown(summary), encoding="utf-8")
    return FalsifyResult(summary, rows, written)


def _write_rows(folder: Path, rows: dict) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from pathinvariant.sweep.store import result_schema

    for method, found in rows.items():
        pq.write_table(pa.Table.from_pylist(found, schema=result_schema()),
                       folder / f"{method}.parquet")


def render_markdown(summary: dict) -> str:
    """falsify.md: per method the classes found and when, the closest approach per claim."""
    methods = summary["methods"]
    classes = sorted({c for m in methods.values() for c in m["first_found"]})
    lines = [f"# Falsification of {summary['scenario']}: budget {summary['budget']}", "",
             f"Robustness = min over claims of margin / scale ({', '.join(summary['claims'])})"
             f"; optimizer: {summary['optimizer']['method']}, "
             f"{summary['optimizer']['candidates']} candidates, best robustness "
             f"{summary['optimizer']['best_robustness']:.4g}.", "",
             "## First run at which each class was found", "",
             "| class | " + " | ".join(methods) + " |",
             "| --- |" + " ---: |" * len(methods)]
    for name in classes:
        cells = [str(m["first_found"].get(name, "-")) for m in methods.values()]
        lines.append(f"| `{name}` | " + " | ".join(cells) + " |")
    lines.append("| runs | " + " | ".join(str(m["runs"]) for m in methods.values()) + " |")
    lines.append("| failing runs | " + " | ".join(str(m["failing_runs"])
                                                 for m in methods.values()) + " |")
    lines += ["", "## Closest approach per claim (smallest margin)", "",
              "| claim | " + " | ".join(methods) + " |", "| --- |" + " ---: |" * len(methods)]
    for claim in summary["claims"]:
        cells = []
        for m in methods.values():
            c = m["closest"].get(claim)
            cells.append("-" if c is None else f"{c['margin']:.4g} ({c['outcome']})")
        lines.append(f"| `{claim}` | " + " | ".join(cells) + " |")
    lines += ["", "## Counterexamples (replay: `pathinvariant run FILE --out DIR`)", ""]
    lines += [f"- `{name}`" for name in summary["counterexamples"]] or ["- none found"]
    return "\n".join(lines) + "\n"
