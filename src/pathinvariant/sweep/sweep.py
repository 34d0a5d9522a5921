"""A whole sweep: samples -> batches on the engine -> parts on disk, resumable.

:func:`run_sweep` writes the folder described in :mod:`pathinvariant.sweep.store`. Given
a folder that holds the same sweep (same scenario, samples and batch size: the
fingerprint in ``sweep.json``), it runs only the batches that have no part yet; a
folder holding another sweep is refused unless ``force``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

__all__ = ["run_sweep", "SweepResult", "fingerprint", "batches_of", "prepare_folder"]

FORMAT = 1


@dataclass(frozen=True)
class SweepResult:
    """What a call of :func:`run_sweep` did."""

    folder: Path
    samples: int  #: samples of the sweep
    batches: int  #: batches of the sweep
    resumed_batches: int  #: batches found done on disk
    ran: int  #: samples run in this call
    elapsed: float  #: wall time of this call [s]
    counts: dict  #: outcome -> samples (whole sweep)

    @property
    def runs_per_second(self) -> float:
        return self.ran / self.elapsed if self.elapsed > 0 else 0.0


def fingerprint(scenario_data: dict, samples, batch_size: int) -> str:
    """SHA-256 of what defines a sweep's rows: the scenario, every sample, the batching."""
    text = json.dumps({"scenario": scenario_data, "batch_size": batch_size,
                       "samples": [[s.index, list(s.start), s.seed, list(map(list, s.settings))]
                                   for s in samples]}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def batches_of(samples, batch_size: int) -> dict[int, list]:
    """Batch K -> samples K*B .. K*B + B - 1 (fixed by the index alone)."""
    return {k: list(samples[k * batch_size:(k + 1) * batch_size])
            for k in range(-(-len(samples) // batch_size))}


def _write_samples(folder: Path, samples) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({"sample": [s.index for s in samples], "seed": [s.seed for s in samples],
                      "x": [s.start[0] for s in samples], "y": [s.start[1] for s in samples],
                      "heading": [s.start[2] for s in samples],
                      "steer": [s.start[3] for s in samples],
                      "settings": [json.dumps(dict(s.settings)) if s.settings else ""
                                   for s in samples]})
    tmp = folder / ".samples.parquet.tmp"
    pq.write_table(table, tmp)
    tmp.replace(folder / "samples.parquet")


def prepare_folder(folder, scenario, samples, batch_size: int, force: bool = False,
                   options: dict | None = None) -> None:
    """Create the folder of a new sweep, or check that it holds this one (ValueError if
    it holds something else and not ``force``). Idempotent: :func:`run_sweep` calls it,
    a command may call it first to refuse a folder before starting a cluster."""
    from pathinvariant import __version__
    from pathinvariant.sweep.store import atomic_write_text

    folder = Path(folder)
    data = scenario.resolved_dict()
    print_ = fingerprint(data, samples, batch_size)
    manifest_file = folder / "sweep.json"
    if manifest_file.is_file():
        old = json.loads(manifest_file.read_text(encoding="utf-8"))
        if old.get("fingerprint") == print_:
            return
        if not force:
            raise ValueError(f"--out {folder}: holds another sweep (scenario "
                             f"{old.get('scenario')!r}, {old.get('samples')} samples); "
                             "give another folder, the same arguments to resume it, or "
                             "--force to replace it")
        shutil.rmtree(folder)
    elif folder.exists() and any(folder.iterdir()):
        if not force:
            raise ValueError(f"--out {folder}: exists, is not empty and is not a sweep "
                             "folder (use --force to replace it)")
        shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / "scenario.yaml", scenario.to_yaml(
        header=f"resolved scenario of the sweep in {folder}"))
    _write_samples(folder, samples)
    manifest = {"format": FORMAT, "version": __version__,
                "scenario": scenario.name or "scenario.yaml", "samples": len(samples),
                "batch_size": batch_size, "fingerprint": print_,
                "options": options or {}}
    atomic_write_text(manifest_file, json.dumps(manifest, indent=2) + "\n")  # last


def _counts(folder: Path) -> Counter:
    import pyarrow.parquet as pq

    from pathinvariant.sweep.store import RESULTS

    counts: Counter = Counter()
    for part in sorted((folder / RESULTS).glob("part-*.parquet")):
        counts.update(pq.read_table(part, columns=["outcome"]).column(0).to_pylist())
    return counts


def _log_session(folder: Path, entry: dict) -> None:
    """One line of ``sessions.jsonl`` (a killed session leaves its start line only)."""
    with open(folder / "sessions.jsonl", "a", encoding="utf-8") as fh:
        fh.write(json.dumps(entry) + "\n")


def run_sweep(scenario, samples, out, *, engine, batch_size: int, force: bool = False,
              progress=None, options: dict | None = None,
              lockstep: bool = False) -> SweepResult:
    """Run every sample of a sweep on ``engine`` and write its folder.

    Parameters
    ----------
    scenario : Scenario
        The resolved scenario every sample runs.
    samples : list of Sample
    out : path
        The sweep folder (created, or resumed if it holds the same sweep).
    engine : Engine
        An entered :class:`~pathinvariant.sweep.engine.Engine`.
    batch_size : int
        Samples per task (and per part on disk).
    force : bool
        Replace a folder that holds something else.
    progress : callable, optional
        ``progress(done, counts)``: samples with a row on disk and outcome -> samples,
        once at the start (what a resumed folder holds) and after every batch.
    options : dict, optional
        The sweep's arguments, kept in ``sweep.json`` for the report.
    lockstep : bool
        Simulate each batch's runs together (:func:`pathinvariant.pipeline.run_many`;
        the same rows, see :func:`~pathinvariant.sweep.worker.run_batch_lockstep`).
    """
    from pathinvariant.sweep.store import done_batches, write_part
    from pathinvariant.sweep.worker import run_batch, run_batch_lockstep

    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size = {batch_size!r}: expected an integer >= 1")
    if not samples:
        raise ValueError("samples: the sweep has no samples")
    folder = Path(out)
    clock = time.perf_counter()
    started = time.time()
    prepare_folder(folder, scenario, samples, batch_size, force, options)
    batches = batches_of(samples, batch_size)
    done = done_batches(folder) & set(batches)
    counts = _counts(folder)
    on_disk = sum(len(batches[k]) for k in done)
    if progress is not None:
        progress(on_disk, dict(counts))
    todo = {k: v for k, v in batches.items() if k not in done}
    ran = 0
    data = scenario.resolved_dict()
    _log_session(folder, {"event": "start", "time": started, "resumed_batches": len(done),
                          "todo_samples": len(samples) - on_disk})
    try:
        for key, rows in engine.map(run_batch_lockstep if lockstep else run_batch, todo, data):
            write_part(folder, key, rows)
            ran += len(rows)
            counts.update(row["outcome"] for row in rows)
            if progress is not None:
                progress(on_disk + ran, dict(counts))
    finally:
        _log_session(folder, {"event": "end", "time": time.time(), "started": started,
                              "ran": ran, "elapsed": time.perf_counter() - clock,
                              "workers": engine.worker_count})
    return SweepResult(folder, len(samples), len(batches), len(done), ran,
                       time.perf_counter() - clock, dict(counts))
