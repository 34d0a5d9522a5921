"""Writing an output folder so that nothing is half-written.

Every command that writes results stages them in a temporary folder beside the target
and moves them in only once everything has been written.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

__all__ = ["atomic_output_dir", "write_json", "write_csv", "to_jsonable"]


@contextlib.contextmanager
def atomic_output_dir(path) -> Iterator[Path]:
    """Stage files for the folder ``path``; publish them only if the block succeeds.

    Yields a temporary folder (a sibling of ``path``, so the final renames stay on one
    file system). On normal exit the staged folder replaces ``path`` as a whole (files
    of an earlier run there are removed, so a folder never mixes two runs); on an
    exception ``path`` is left as it was and the staging folder is removed.
    """
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise NotADirectoryError(f"--out {str(target)!r}: exists and is not a folder")
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    staging.chmod(0o755)  # mkdtemp makes it private; the result is an ordinary folder
    try:
        yield staging
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
            target.replace(old / target.name)
        staging.replace(target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def to_jsonable(obj):
    """numpy scalars/arrays, enums, tuples and paths -> plain JSON values.

    Non-finite floats become ``None`` (JSON has no NaN).
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "value") and hasattr(obj, "name"):  # Enum
        return to_jsonable(obj.value)
    return obj


def write_json(path, obj) -> None:
    """Write ``obj`` as indented JSON (see :func:`to_jsonable`)."""
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(to_jsonable(obj), fh, indent=2, allow_nan=False)
        fh.write("\n")


def write_csv(path, columns: Sequence[str], data) -> None:
    """Write a 2-D array with a header row; floats with full precision (repr)."""
    data = np.asarray(data)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(
            f"data shape {data.shape}: expected (N, {len(columns)}) for columns {list(columns)}"
        )
    with open(path, "w", encoding="utf-8", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        writer.writerows(data.tolist())
