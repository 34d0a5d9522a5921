"""The report of a sweep folder: rates with confidence intervals, figures, replays.

:func:`summarize` reads the rows and returns the summary (a plain dict, written as
``report.json``): for every claim of :data:`~pathinvariant.sweep.outcome.CLAIMS` the
runs where it applies, held and failed, and for every outcome class its count, each
rate with a 95 % Wilson score interval (``scipy.stats.binomtest``); the throughput of
each session; and for every class a few samples with the exact ``pathinvariant run``
command that replays them. :func:`write_report` adds ``report.md``, ``start_map.png``
and ``histograms.png``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["summarize", "write_report", "wilson_interval", "sessions", "render_markdown"]

#: replay commands listed per class
REPLAYS = 3


def wilson_interval(successes: int, trials: int, confidence: float = 0.95):
    """The Wilson score interval of a binomial rate, (low, high); (nan, nan) without
    trials.

    >>> [round(v, 4) for v in wilson_interval(8, 10)]
    [0.4902, 0.9433]
    """
    if trials == 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest

    ci = binomtest(int(successes), int(trials)).proportion_ci(confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def _rate(k: int, n: int) -> dict:
    low, high = wilson_interval(k, n)
    return {"count": int(k), "of": int(n), "rate": k / n if n else math.nan,
            "ci95": [low, high]}


def sessions(folder) -> list[dict]:
    """The sessions of a sweep (``sessions.jsonl``), each with the samples it ran and
    its elapsed time; a killed session (no end line) is measured from its start to its
    last part on disk."""
    from pathinvariant.sweep.store import RESULTS

    folder = Path(folder)
    file = folder / "sessions.jsonl"
    lines = [json.loads(line) for line in file.read_text().splitlines()] if file.is_file() else []
    starts = [e for e in lines if e["event"] == "start"]
    ends = {e["started"]: e for e in lines if e["event"] == "end"}
    parts = [(p.stat().st_mtime, p) for p in (folder / RESULTS).glob("part-*.parquet")]
    out = []
    for i, start in enumerate(starts):
        begin = start["time"]
        until = starts[i + 1]["time"] if i + 1 < len(starts) else math.inf
        end = ends.get(begin)
        if end is not None:
            out.append({"started": begin, "killed": False, "ran": end["ran"],
                        "elapsed": end["elapsed"], "workers": end.get("workers")})
            continue
        import pyarrow.parquet as pq

        mine = [(t, p) for t, p in parts if begin <= t < until]
        ran = sum(pq.read_metadata(p).num_rows for _, p in mine)
        out.append({"started": begin, "killed": True, "ran": ran,
                    "elapsed": (max(t for t, _ in mine) - begin) if mine else 0.0,
                    "workers": None})
    for entry in out:
        entry["runs_per_second"] = (entry["ran"] / entry["elapsed"] if entry["elapsed"] > 0
                                    else None)
    return out


def _sample_of(row: dict):
    from pathinvariant.sweep.sampling import Sample

    settings = tuple(json.loads(row["settings"]).items()) if row["settings"] else ()
    return Sample(int(row["sample"]), (row["x"], row["y"], row["heading"], row["steer"]),
                  int(row["seed"]), settings)


def summarize(folder) -> dict:
    """The summary of a sweep folder (see the module docstring)."""
    from pathinvariant.sweep.outcome import CLAIMS, OUTCOMES
    from pathinvariant.sweep.store import read_manifest, read_results

    folder = Path(folder)
    manifest = read_manifest(folder)
    table = read_results(folder)
    rows = table.num_rows
    outcome = np.asarray(table.column("outcome").to_pylist(), dtype=object)
    claims = {}
    for name, text in CLAIMS.items():
        values = table.column(f"claim_{name}").to_pylist()
        applies = [v for v in values if v is not None]
        held = sum(1 for v in applies if v)
        margins = [m for m, v in zip(table.column(f"margin_{name}").to_pylist(), values,
                                     strict=True) if v is not None and m is not None]
        claims[name] = {"claim": text, "applies": len(applies), "held": held,
                        "failed": len(applies) - held, **_rate(held, len(applies)),
                        "min_margin": min(margins) if margins else None}
    scenario_file = folder / "scenario.yaml"
    outcomes = {}
    for name, (meaning, hypothesis) in OUTCOMES.items():
        where = np.flatnonzero(outcome == name)
        if where.size == 0:
            continue
        examples = table.take(where[:REPLAYS]).to_pylist()
        outcomes[name] = {"meaning": meaning, "hypothesis": hypothesis,
                          **_rate(where.size, rows),
                          "examples": [{"sample": r["sample"], "reason": r["reason"],
                                        "command": _sample_of(r).command(
                                            str(scenario_file), f"replay-{r['sample']}")}
                                       for r in examples]}
    wall = np.asarray(table.column("wall_time").to_pylist(), dtype=float)
    runs = sessions(folder)
    ran = sum(s["ran"] for s in runs)
    elapsed = sum(s["elapsed"] for s in runs)
    return {"folder": str(folder), "scenario": manifest["scenario"],
            "samples": manifest["samples"], "rows": rows,
            "finished": rows == manifest["samples"], "options": manifest.get("options", {}),
            "all_claims_held": _rate(int(np.sum(outcome == "ok")), rows),
            "claims": claims, "outcomes": outcomes,
            "run_wall_time": {"mean": float(wall.mean()), "median": float(np.median(wall)),
                              "p95": float(np.percentile(wall, 95)),
                              "max": float(wall.max()), "total": float(wall.sum())},
            "sessions": runs,
            "throughput": {"runs": ran, "elapsed": elapsed,
                           "runs_per_second": ran / elapsed if elapsed > 0 else None,
                           "engine_efficiency": (float(wall.sum()) / (elapsed * _workers(runs))
                                                 if elapsed > 0 and _workers(runs) else None)}}


def _workers(runs) -> int | None:
    known = [s["workers"] for s in runs if s.get("workers")]
    return max(known) if known else None


def _pct(entry: dict) -> str:
    low, high = entry["ci95"]
    if not math.isfinite(entry["rate"]):
        return "-"
    return f"{100 * entry['rate']:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def render_markdown(summary: dict) -> str:
    """``report.md`` of a summary."""
    lines = [f"# Sweep of {summary['scenario']}: {summary['rows']} of {summary['samples']} "
             "samples" + ("" if summary["finished"] else " (UNFINISHED: run the same sweep "
                                                          "command again to resume)"), ""]
    lines += [f"Every claim of Theorem 1 and Lemma 1 held in "
              f"**{_pct(summary['all_claims_held'])}** of the runs "
              "(rates with 95 % Wilson intervals).", "",
              "![start map](start_map.png)", "",
              "## Claims", "", "| claim | applies | held | failed | rate held | min margin |",
              "| --- | ---: | ---: | ---: | --- | ---: |"]
    for name, c in summary["claims"].items():
        margin = "-" if c["min_margin"] is None else f"{c['min_margin']:.3g}"
        lines.append(f"| `{name}`: {c['claim']} | {c['applies']} | {c['held']} | "
                     f"{c['failed']} | {_pct(c)} | {margin} |")
    lines += ["", "## Outcomes", "", "| class | runs | rate | meaning | violated hypothesis |",
              "| --- | ---: | --- | --- | --- |"]
    for name, o in summary["outcomes"].items():
        lines.append(f"| `{name}` | {o['count']} | {_pct(o)} | {o['meaning']} | "
                     f"{o['hypothesis'] or '-'} |")
    lines += ["", "## Replay", ""]
    for name, o in summary["outcomes"].items():
        lines.append(f"**{name}**")
        lines.append("")
        for example in o["examples"]:
            lines.append(f"- sample {example['sample']}: {example['reason']}")
            lines.append(f"  `{example['command']}`")
        lines.append("")
    w, t = summary["run_wall_time"], summary["throughput"]
    lines += ["## Throughput", "",
              f"Run wall time: mean {w['mean']:.3f} s, median {w['median']:.3f} s, p95 "
              f"{w['p95']:.3f} s, max {w['max']:.3f} s.", ""]
    for i, s in enumerate(summary["sessions"]):
        rate = "-" if s["runs_per_second"] is None else f"{s['runs_per_second']:.2f}"
        lines.append(f"- session {i + 1}{' (killed)' if s['killed'] else ''}: {s['ran']} runs "
                     f"in {s['elapsed']:.1f} s, {rate} runs/s")
    if t["runs_per_second"] is not None:
        lines.append(f"- all sessions: {t['runs']} runs in {t['elapsed']:.1f} s, "
                     f"{t['runs_per_second']:.2f} runs/s")
    lines += ["", "![histograms](histograms.png)", ""]
    return "\n".join(lines)


def write_report(folder, *, figures: bool = True) -> dict:
    """Write report.json, report.md and (with ``figures``) start_map.png and
    histograms.png into a sweep folder; returns the summary."""
    from pathinvariant.analysis.metrics import Metrics
    from pathinvariant.results import write_json
    from pathinvariant.scenarios.overrides import as_scenario
    from pathinvariant.sweep.outcome import OUTCOMES
    from pathinvariant.sweep.store import atomic_write_text, read_results

    folder = Path(folder)
    summary = summarize(folder)
    tmp = folder / ".report.json.tmp"
    write_json(tmp, summary)
    tmp.replace(folder / "report.json")
    atomic_write_text(folder / "report.md", render_markdown(summary))
    if figures:
        from pathinvariant.viz.scene import save_figure
        from pathinvariant.viz.sweep_plots import plot_start_map, plot_sweep_histograms

        scenario = as_scenario(folder / "scenario.yaml")
        table = read_results(folder)
        col = {name: table.column(name).to_pylist()
               for name in ("x", "y", "heading", "outcome", "capture_time", "settle_time",
                            "jumps")}
        counts = {k: v["count"] for k, v in summary["outcomes"].items()}
        ax, _ = plot_start_map(scenario.build_path(), scenario.build_unsafe_set(), col["x"],
                               col["y"], col["heading"], col["outcome"],
                               tube=scenario.local_controller.tube,
                               order=[c for c in OUTCOMES if c in counts], counts=counts,
                               title=f"{summary['scenario']}: {summary['rows']} starts by "
                                     "outcome")
        save_figure(ax.figure, folder / "start_map.png")
        units = {name: unit for name, (unit, _) in Metrics.describe().items()}
        fig, _ = plot_sweep_histograms({k: col[k] for k in ("capture_time", "settle_time",
                                                           "jumps")}, units=units)
        save_figure(fig, folder / "histograms.png")
    return summary
