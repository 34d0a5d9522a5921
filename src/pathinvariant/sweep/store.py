"""The results of a sweep on disk: a Parquet dataset written in chunks, resumable.

Layout of a sweep folder::

    DIR/sweep.json          what the sweep is (scenario, samples, batch size, fingerprint)
    DIR/scenario.yaml       the resolved scenario (``pathinvariant run DIR/scenario.yaml``)
    DIR/samples.parquet     every sample (index, start, seed, settings), written first
    DIR/results/part-K.parquet   the rows of batch K, one row per sample
    DIR/sessions.jsonl      one line per session of the sweep (start, end, runs done)

Each part is written to a temporary file and renamed (atomic on POSIX): a sweep killed
at any moment, SIGKILL included, leaves whole parts only; started again it runs the
batches that have no part. Batch K always holds samples ``K*B .. K*B + B - 1``, so an
interrupted and an uninterrupted sweep write the same parts with the same rows (only
the wall-clock columns :data:`WALL_CLOCK_COLUMNS` differ).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
from pathlib import Path

__all__ = ["result_schema", "write_part", "done_batches", "read_results",
           "part_name", "atomic_write_text", "read_manifest",
           "WALL_CLOCK_COLUMNS"]

RESULTS = "results"

#: columns that measure wall-clock time: the only ones two runs of a sample may differ in
WALL_CLOCK_COLUMNS = ("wall_time", "planner_time", "shortcut_time")


def _metric_type(annotation: str):
    import pyarrow as pa

    base = annotation.replace(" | None", "").strip()
    return {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(),
            "str": pa.string(), "tuple": pa.list_(pa.float64())}[base]


@functools.cache
def result_schema():
    """The Arrow schema of a result row: the sample, its outcome, each claim and margin,
    Lemma 1 at the start, the wall time, then every field of
    :class:`~pathinvariant.analysis.metrics.Metrics` (null where the run did not happen)."""
    import pyarrow as pa

    from pathinvariant.analysis.metrics import Metrics
    from pathinvariant.sweep.outcome import CLAIMS

    fields = [("sample", pa.int64()), ("seed", pa.int64()), ("x", pa.float64()),
              ("y", pa.float64()), ("heading", pa.float64()), ("steer", pa.float64()),
              ("settings", pa.string()), ("outcome", pa.string()), ("reason", pa.string()),
              ("claims_met", pa.list_(pa.string())),
              ("claims_failed", pa.list_(pa.string()))]
    fields += [(f"claim_{name}", pa.bool_()) for name in CLAIMS]
    fields += [(f"margin_{name}", pa.float64()) for name in CLAIMS]
    fields += [("lemma1_at_start", pa.bool_()), ("lemma1_failed", pa.list_(pa.string())),
               ("wall_time", pa.float64())]
    fields += [(f.name, _metric_type(f.type)) for f in dataclasses.fields(Metrics)]
    return pa.schema(fields)


def part_name(batch: int) -> str:
    return f"part-{batch:06d}.parquet"


def atomic_write_text(file: Path, text: str) -> None:
    """Write ``text`` to ``file`` through a temporary file and a rename."""
    tmp = file.with_name(f".{file.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, file)


def write_part(folder, batch: int, rows: list[dict]) -> Path:
    """Write the rows of one batch as ``results/part-K.parquet``, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    directory = Path(folder) / RESULTS
    directory.mkdir(parents=True, exist_ok=True)
    table = pa.Table.from_pylist(rows, schema=result_schema())
    final = directory / part_name(batch)
    tmp = directory / f".{final.name}.tmp-{os.getpid()}"
    pq.write_table(table, tmp)
    with open(tmp, "rb") as fh:  # on disk before the rename makes it visible
        os.fsync(fh.fileno())
    os.replace(tmp, final)
    return final


def done_batches(folder) -> set[int]:
    """The batches that have a part (temporary files of a killed sweep are removed)."""
    directory = Path(folder) / RESULTS
    if not directory.is_dir():
        return set()
    for tmp in directory.glob(".part-*.tmp-*"):
        tmp.unlink(missing_ok=True)
    return {int(p.stem.split("-")[1]) for p in directory.glob("part-*.parquet")}


def read_results(folder):
    """Every row of a sweep folder as one Arrow table, sorted by sample index."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    directory = Path(folder) / RESULTS
    parts = sorted(directory.glob("part-*.parquet")) if directory.is_dir() else []
    if not parts:
        raise ValueError(f"{folder}: no results (expected {RESULTS}/part-*.parquet of a "
                         "sweep)")
    table = pa.concat_tables([pq.read_table(p, schema=result_schema()) for p in parts])
    return table.sort_by("sample")


def read_manifest(folder) -> dict:
    file = Path(folder) / "sweep.json"
    if not file.is_file():
        raise ValueError(f"{folder}: not a sweep folder (no sweep.json)")
    return json.loads(file.read_text(encoding="utf-8"))
