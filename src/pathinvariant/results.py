"""Output folders: written whole or not at all, and read back.

Every command that writes results stages them in a temporary folder beside the target
and moves them in only once everything has been written. :func:`write_run` writes the
one layout of a run (metrics.json, trajectory.csv, plan_K.csv, scenario.yaml, figures,
animation.gif); :func:`read_run_files` reads it back (``pathinvariant plot DIR``);
:func:`write_plan_folder` writes a planner's result (``pathinvariant plan``, and a run
whose first plan failed).

A long run streams: :class:`TrajectoryWriter` appends trajectory.csv a chunk at a time
while the simulation goes (inside :func:`run_folder`, whose staging folder holds a file
``INCOMPLETE`` until the run is whole), :func:`read_trajectory` reads it back a chunk
at a time and :func:`read_table` whole or decimated for figures.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import io
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from itertools import islice
from pathlib import Path

import numpy as np

__all__ = ["atomic_output_dir", "write_json", "write_csv", "to_jsonable", "write_run",
           "read_run_files", "write_plan_folder", "planner_summary", "OutputExistsError",
           "check_output_folder", "redraw_figures", "run_folder", "INCOMPLETE",
           "TrajectoryWriter", "read_trajectory", "read_table", "write_run_files",
           "FIGURE_ROWS"]


class OutputExistsError(FileExistsError):
    """The output folder exists, is not empty and ``force`` was not given."""


def check_output_folder(path, *, force: bool = False) -> None:
    """Refuse, before any work, an output ``path`` that cannot be written: a file, or a
    non-empty folder without ``force`` (:class:`OutputExistsError`)."""
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise NotADirectoryError(f"--out {str(target)!r}: exists and is not a folder")
    if not force and target.is_dir() and any(target.iterdir()):
        raise OutputExistsError(f"--out {str(target)!r}: the folder exists and is not empty "
                                "(give --force to replace it)")
    parent = target.resolve().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        raise PermissionError(f"--out {str(target)!r}: cannot create it in {str(parent)!r} "
                              "(not a writable folder)")


@contextlib.contextmanager
def atomic_output_dir(path, *, force: bool = True) -> Iterator[Path]:
    """Stage files for the folder ``path``; publish them only if the block succeeds.

    Yields a temporary folder (a sibling of ``path``, so the final renames stay on one
    file system). On normal exit the staged folder replaces ``path`` as a whole (files
    of an earlier run there are removed, so a folder never mixes two runs); on an
    exception ``path`` is left as it was and the staging folder is removed. Without
    ``force`` an existing non-empty folder is refused (:class:`OutputExistsError`).
    """
    target = Path(path)
    check_output_folder(target, force=force)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(f"--out {str(target)!r}: cannot create its parent folder "
                      f"({exc.strerror or exc})") from None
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


#: the file that marks a run's staging folder as unfinished (left only by a killed run)
INCOMPLETE = "INCOMPLETE"


@contextlib.contextmanager
def run_folder(out, *, force: bool = False) -> Iterator[Path]:
    """:func:`atomic_output_dir` for a run that writes while it goes: the staging
    folder (``.NAME.xxxx`` beside ``out``) holds a file ``INCOMPLETE`` until the block
    ends. An exception or Ctrl-C removes the staging folder and leaves ``out`` as it
    was; only a killed process leaves the staging folder, marked."""
    with atomic_output_dir(out, force=force) as staging:
        marker = staging / INCOMPLETE
        marker.write_text(f"an unfinished run for {str(out)!r}: the process stopped before "
                          "it was complete; delete this folder\n", encoding="utf-8")
        yield staging
        marker.unlink()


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
    with open(path, "w", encoding="utf-8", newline="") as fh:
        csv.writer(fh).writerow(columns)
        _write_rows(fh, columns, data)


def _write_rows(fh, columns: Sequence[str], data) -> None:
    """The rows of a 2-D array, as ``csv.writer(fh).writerows`` writes them."""
    data = np.asarray(data)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(
            f"data shape {data.shape}: expected (N, {len(columns)}) for columns {list(columns)}"
        )
    rows = data.tolist()
    if data.dtype.kind != "f":
        csv.writer(fh).writerows(rows)
        return
    # floats: csv writes each as its repr, and no repr needs quotes (no comma, quote or
    # line break), so the same bytes come without csv's per-field quoting checks (2x)
    fh.write("".join([",".join(map(repr, row)) + "\r\n" for row in rows]))


class TrajectoryWriter:
    """The sink of a streamed run (``simulate(..., sink=)``): each chunk
    of samples becomes rows of trajectory.csv (:func:`~pathinvariant.analysis.metrics.
    table_rows`, the same bytes as :func:`write_run` writes from memory), and the
    samples of the arc's skeleton (first, pre- and post-jump, last) are kept.

    Parameters
    ----------
    file : path
        trajectory.csv, created with its header.
    setup : ClosedLoopSetup
    inputs : callable ``inputs(t, z) -> u`` or None, optional
        For an integrator that does not record the inputs (adaptive): the inputs of a
        chunk, as the simulator computes them after an in-memory run.
    chunk_rows : int, default 4096
        Rows of a chunk of :meth:`chunks`; a run of at most that many samples is also
        held in memory (the metrics' pass then needs not read the file back).
    """

    def __init__(self, file, setup, inputs=None, *, chunk_rows: int = 4096):
        from pathinvariant.analysis.metrics import COLUMNS

        self.file = Path(file)
        self.setup = setup
        self.inputs = inputs
        self.samples = 0
        self._rows: dict[int, tuple] = {}  # index -> (t, j, z) of the skeleton's samples
        self._last: tuple | None = None
        self._fh = open(self.file, "w", encoding="utf-8", newline="")  # noqa: SIM115
        csv.writer(self._fh).writerow(COLUMNS)
        self._columns = COLUMNS
        self.chunk_rows = int(chunk_rows)
        self._held: list | None = []

    def write(self, t, j, x, u) -> None:
        from pathinvariant.analysis.metrics import table_rows

        if u is None and self.inputs is not None:
            u = self.inputs(t, x)
        table = table_rows(self.setup, t, j, x, u)
        data = np.column_stack([table[c] for c in self._columns])
        _write_rows(self._fh, self._columns, data)
        start = self.samples
        if self._held is not None:  # the whole run while it fits in one chunk
            if start + len(data) <= self.chunk_rows:
                self._held.append(data)
            else:
                self._held = None
        if start == 0:
            self._rows[0] = (float(t[0]), int(j[0]), x[0].copy())
        before = self._last[1] if self._last is not None else int(j[0])
        jumps = np.flatnonzero(np.diff(np.concatenate(([before], j))) != 0)
        for k in jumps:  # sample start + k is a post-jump sample
            pre = (self._last if k == 0 else (float(t[k - 1]), int(j[k - 1]), x[k - 1].copy()))
            self._rows[start + k - 1] = pre
            self._rows[start + k] = (float(t[k]), int(j[k]), x[k].copy())
        self._last = (float(t[-1]), int(j[-1]), x[-1].copy())
        self.samples += len(t)

    def close(self) -> None:
        self._fh.close()

    def chunks(self) -> Iterator[dict]:
        """The samples written, as :func:`read_trajectory` reads them back from the file
        (call after :meth:`close`), ``chunk_rows`` at a time: a run of one chunk from
        memory (the numbers the file holds: floats round-trip through their repr, and
        NaN is the parser's), a longer one from the file."""
        if not self._held:
            yield from read_trajectory(self.file, chunk_rows=self.chunk_rows)
            return
        data = np.concatenate(self._held)
        data[np.isnan(data)] = math.nan
        _check_chunk(self.file, 0, data)
        yield {name: data[:, i] for i, name in enumerate(self._columns)}

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def skeleton(self, solution):
        """The :func:`~pathinvariant.analysis.metrics.arc_skeleton` of the streamed
        arc, from its samples and the simulator's (last-sample) ``solution``."""
        rows = {**self._rows, self.samples - 1: self._last}
        index = np.array(sorted(rows), dtype=np.int64)
        pre = np.array([i for i in index[:-1] if rows[i][1] != rows.get(i + 1, rows[i])[1]],
                       dtype=np.int64)
        if not np.array_equal(pre, solution.jump_indices):
            raise RuntimeError(f"streamed jumps at samples {pre.tolist()} but the simulator "
                               f"reports {solution.jump_indices.tolist()}")
        return dataclasses.replace(
            solution, t=np.array([rows[i][0] for i in index]),
            j=np.array([rows[i][1] for i in index], dtype=np.int64),
            x=np.array([rows[i][2] for i in index]), u=None,
            jump_indices=np.searchsorted(index, solution.jump_indices).astype(np.int64))


# -- a run's folder ----------------------------------------------------------------------

_PLAN_COLUMNS = ("t", "j", "x1", "x2", "x3", "x4", "v", "omega")
#: rows of a trajectory that figures read back (~9 MB); a longer one is decimated
FIGURE_ROWS = 50_000


def write_run(out, run, *, figures: bool = True, animate: int = 0, force: bool = False,
              progress=None, extra: dict | None = None, tables: dict | None = None
              ) -> list[str]:
    """Write a run's folder atomically; returns the file names.

    metrics.json (the Metrics, the timings, the version), trajectory.csv (the columns
    of :data:`pathinvariant.analysis.metrics.COLUMNS`), plan_K.csv for every plan,
    scenario.yaml (the resolved scenario: ``pathinvariant run DIR`` repeats the run),
    the figures (:func:`pathinvariant.viz.run_plots.save_run_figures`) and, with
    ``animate`` > 0 frames, animation.gif. ``progress(what)`` reports each figure.
    ``extra`` adds top-level keys to metrics.json and ``tables`` more CSV files,
    ``{name: (columns, data)}`` (``pathinvariant drive``: its ``realtime`` figures and
    timing.csv).
    """
    with atomic_output_dir(out, force=force) as staging:
        return write_run_files(staging, run, figures=figures, animate=animate,
                               progress=progress, extra=extra, tables=tables)


def write_run_files(folder, run, *, figures: bool = True, animate: int = 0, progress=None,
                    extra: dict | None = None, tables: dict | None = None,
                    figure_rows: int = FIGURE_ROWS) -> list[str]:
    """The files of :func:`write_run` into ``folder`` (a staging folder); a streamed
    run (``run.table`` None) has written its trajectory.csv there already, and its
    figures read it back (decimated beyond ``figure_rows`` rows, ~9 MB)."""
    from pathinvariant import __version__
    from pathinvariant.analysis.metrics import COLUMNS

    folder = Path(folder)
    names = []
    metrics = {**run.metrics.to_dict(), "scenario": run.scenario.name,
               "version": __version__,
               "timings_s": dataclasses.asdict(run.timings), **(extra or {})}
    write_json(folder / "metrics.json", metrics)
    for name, (columns, data) in (tables or {}).items():
        write_csv(folder / name, columns, data)
        names.append(name)
    if run.table is not None:
        write_csv(folder / "trajectory.csv", COLUMNS,
                  np.column_stack([run.table[c] for c in COLUMNS]))
    names += ["metrics.json", "trajectory.csv"]
    for k, record in enumerate(run.plans):
        result = record.result
        if result and result.plan is not None:
            plan = result.plan
            write_csv(folder / f"plan_{k}.csv", _PLAN_COLUMNS,
                      np.column_stack([plan.t, plan.j, plan.states, plan.inputs]))
            names.append(f"plan_{k}.csv")
    (folder / "scenario.yaml").write_text(
        run.scenario.to_yaml(header=f"pathinvariant {__version__}: resolved scenario"),
        encoding="utf-8")
    names.append("scenario.yaml")
    if run.table is None and (figures or animate):
        run = dataclasses.replace(run, table=read_table(folder / "trajectory.csv",
                                                        max_rows=figure_rows))
    names += _write_figures(folder, run, figures=figures, animate=animate, progress=progress)
    return names


def _write_figures(folder, run, *, figures: bool, animate: int, progress=None) -> list[str]:
    names = []
    if figures:
        from pathinvariant.viz.run_plots import save_run_figures

        names += save_run_figures(run, folder, progress=progress)
    if animate:
        from pathinvariant.viz.run_plots import animate_run

        step = (lambda k, n: progress(f"animation frame {k}/{n}")) if progress else None
        animate_run(run, folder / "animation.gif", max_frames=animate, progress=step)
        names.append("animation.gif")
    return names


def redraw_figures(folder, run, *, animate: int = 0, progress=None) -> list[str]:
    """Replace the figures (and with ``animate`` the GIF) of an existing run folder."""
    folder = Path(folder)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.figures.", dir=folder.parent))
    try:
        names = _write_figures(staging, run, figures=True, animate=animate,
                               progress=progress)
        for name in names:
            (staging / name).replace(folder / name)
        return names
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _read_csv(file) -> tuple[list[str], np.ndarray]:
    with open(file, encoding="utf-8", newline="") as fh:
        header = next(csv.reader(fh), None)
    if not header:
        raise ValueError(f"{file}: an empty CSV file (expected a header row)")
    data = np.loadtxt(file, delimiter=",", skiprows=1, ndmin=2, dtype=float)
    if data.size and data.shape[1] != len(header):
        raise ValueError(f"{file}: {data.shape[1]} values a row for {len(header)} columns")
    return header, data.reshape(-1, len(header))


def read_trajectory(file, *, chunk_rows: int = 4096) -> Iterator[dict]:
    """trajectory.csv a chunk of at most ``chunk_rows`` rows at a time, each a dict of
    the :data:`~pathinvariant.analysis.metrics.COLUMNS`; a ValueError names the file,
    the row and what is wrong (columns, a time or state that is not a finite number)."""
    from pathinvariant.analysis.metrics import COLUMNS

    file = Path(file)
    with open(file, encoding="utf-8", newline="") as fh:
        header = next(csv.reader([fh.readline()]), None)
        if not header:
            raise ValueError(f"{file}: an empty CSV file (expected a header row)")
        if tuple(header) != COLUMNS:
            raise ValueError(f"{file}: columns {header}, expected {list(COLUMNS)} "
                             "(written by another version?)")
        row = 0
        while lines := list(islice(fh, chunk_rows)):
            try:
                data = np.loadtxt(io.StringIO("".join(lines)), delimiter=",", ndmin=2,
                                  dtype=float)  # (one block parses faster than a list)
            except ValueError as exc:
                raise ValueError(f"{file}: rows {row + 1}-{row + len(lines)}: {exc}") from None
            _check_chunk(file, row, data)
            row += len(data)
            yield {name: data[:, i] for i, name in enumerate(COLUMNS)}
        if row == 0:
            raise ValueError(f"{file}: no samples")


def _check_chunk(file, row: int, data) -> None:
    """A ValueError unless the rows of trajectory.csv from ``row`` on have every column,
    and a finite time and state."""
    from pathinvariant.analysis.metrics import COLUMNS

    if data.shape[1] != len(COLUMNS):
        raise ValueError(f"{file}: {data.shape[1]} values a row for {len(COLUMNS)} columns")
    bad = ~np.isfinite(data[:, :11]).all(axis=1)
    if bad.any():
        raise ValueError(f"{file}: row {row + int(np.argmax(bad)) + 1}: a time or state "
                         "that is not a finite number")


def read_table(file, *, max_rows: int | None = None) -> dict:
    """trajectory.csv as one table; with ``max_rows``, a longer file is decimated to
    about that many rows (every k-th row, the last row and both samples of every jump
    kept), for figures of a run too long to hold."""
    from pathinvariant.analysis.metrics import COLUMNS

    stride = 1
    if max_rows is not None:
        with open(file, "rb") as fh:
            rows = sum(1 for _ in fh) - 1
        stride = max(1, math.ceil(rows / max_rows))
    parts, start, before = [], 0, None
    for chunk in read_trajectory(file):
        n = len(chunk["t"])
        keep = (np.arange(start, start + n) % stride) == 0
        j = chunk["j"]
        change = np.diff(np.concatenate(([j[0] if before is None else before], j))) != 0
        keep |= change  # post-jump samples
        keep[:-1] |= change[1:]  # pre-jump samples
        if change[0] and parts:
            parts[-1][1][-1] = True
        parts.append((chunk, keep))
        start, before = start + n, j[-1]
    parts[-1][1][-1] = True
    return {c: np.concatenate([chunk[c][keep] for chunk, keep in parts]) for c in COLUMNS}


def read_run_files(folder, *, max_rows: int | None = None):
    """(table, plan_states, metrics, timings) of a run folder written by
    :func:`write_run`; a ValueError names the file and what is wrong with it.
    ``max_rows``: decimate a longer trajectory (:func:`read_table`)."""
    from pathinvariant.analysis.metrics import Metrics
    from pathinvariant.pipeline import Timings

    folder = Path(folder)
    try:
        table = read_table(folder / "trajectory.csv", max_rows=max_rows)
        plan_files = sorted(folder.glob("plan_*.csv"),
                            key=lambda p: int(p.stem.split("_")[1]))
        plan_states = []
        for file in plan_files:
            header, plan = _read_csv(file)
            if tuple(header) != _PLAN_COLUMNS:
                raise ValueError(f"{file}: columns {header}, expected {list(_PLAN_COLUMNS)}")
            plan_states.append(plan[:, 2:7])  # x1..x4, v
        with open(folder / "metrics.json", encoding="utf-8") as fh:
            stored = json.load(fh)
        if not isinstance(stored, dict):
            raise ValueError(f"{folder / 'metrics.json'}: expected a JSON object")
        metrics = Metrics.from_dict(stored)
        timings = Timings(**{k: float(v) for k, v in (stored.get("timings_s") or {}).items()
                             if k in Timings.__dataclass_fields__})
    except FileNotFoundError as exc:
        raise ValueError(f"{folder}: {Path(exc.filename).name} is missing (expected the "
                         "output folder of `pathinvariant run`)") from None
    except (TypeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{folder}: metrics.json cannot be read ({exc})") from None
    return table, plan_states, metrics, timings


# -- a planner's folder ------------------------------------------------------------------


def planner_summary(result, scenario) -> dict:
    """The fields of planner.json for a PlannerResult."""
    check = result.validation
    plan = result.plan
    stats = result.statistics
    return {
        "status": result.status.value,
        "success": bool(result),
        "reason": result.reason.value,
        "message": result.message,
        "algorithm": result.algorithm,
        "seed": result.seed,
        "iterations": stats.iterations,
        "nodes": stats.vertices,
        "pruned": stats.pruned,
        "collisions": stats.collisions,
        "time_s": stats.time_s,
        "duration_s": plan.duration if plan is not None else None,
        "length_m": plan.position_length() if plan is not None else None,
        # against the real obstacles; the planner kept planner.clearance_margin from them
        "min_clearance_m": (float(np.min(scenario.build_unsafe_set().clearance(
            plan.states[:, :2]))) if plan is not None else None),
        "min_clearance_planning_m": getattr(check, "min_clearance", None),
        "end_distance_m": getattr(check, "end_distance", None),
        "end_heading_error_rad": getattr(check, "end_heading_error", None),
        "max_abs_steer_rad": getattr(check, "max_abs_steer", None),
        "validation": getattr(check, "message", None),
        "target_distance_m": scenario.planner.target_distance,
        "target_heading_rad": scenario.planner.target_heading,
        "speed_bounds_m_s": list(scenario.planner.resolved_speed_bounds(
            scenario.local_controller.nominal_speed)),
        **_postprocess_summary(getattr(result, "postprocess", None)),
        "steer_rate_limit_rad_s": scenario.planner.steer_rate_limit,
        "scenario": scenario.name,
    }


def plan_folder_written(out, figure: bool = True) -> str:
    """The line that tells what :func:`write_plan_folder` wrote to ``out``."""
    names = ["plan.csv", "planner.json"] + (["plan.png"] if figure else []) + ["scenario.yaml"]
    return f"{', '.join(names[:-1])} and {names[-1]} written to {out}"


def write_plan_folder(out, result, scenario, *, figure: bool = True,
                      force: bool = False) -> None:
    """plan.csv, planner.json, scenario.yaml and plan.png (tree, plan, target tube) of a
    PlannerResult, atomically; a failed plan writes them too (plan.csv empty)."""
    from pathinvariant import __version__

    summary = {**planner_summary(result, scenario), "version": __version__}
    with atomic_output_dir(out, force=force) as staging:
        plan = result.plan if result else None
        data = (np.column_stack([plan.t, plan.j, plan.states, plan.inputs])
                if plan is not None else np.zeros((0, len(_PLAN_COLUMNS))))
        write_csv(staging / "plan.csv", _PLAN_COLUMNS, data)
        write_json(staging / "planner.json", summary)
        (staging / "scenario.yaml").write_text(
            scenario.to_yaml(header=f"pathinvariant {__version__} plan, seed {result.seed}"),
            encoding="utf-8")
        if figure:
            from pathinvariant.viz.plan_plot import plot_plan
            from pathinvariant.viz.scene import save_figure

            handles = plot_plan(result, scenario.build_path(), scenario.build_unsafe_set(),
                                target_distance=scenario.planner.target_distance,
                                title=f"{scenario.name}: {result.algorithm}, "
                                      f"seed {result.seed}")
            save_figure(handles["ax"].figure, staging / "plan.png")
    return summary


def _postprocess_summary(report) -> dict:
    """planner.json's figures of the shortcut pass (empty when none ran)."""
    if report is None:
        return {}
    return {"shortcut_applied": report.applied, "shortcut_message": report.message,
            "length_before_m": report.length_before, "duration_before_s":
            report.duration_before, "shortcut_time_s": report.time_s,
            "end_speed_m_s": report.end_speed}
