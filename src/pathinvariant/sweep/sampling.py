"""The samples of a sweep: a start, a seed and the settings varied, one per run.

A sample is everything :func:`pathinvariant.run` needs beyond the scenario, so any
sample replays alone: ``run(scenario, start=s.start, seed=s.seed, settings=s.settings)``
is the same run as ``pathinvariant run SCENARIO --start ... --seed ... --set ...``
(:meth:`Sample.command`).

Starts come from uniform sampling over the free workspace (positions at least
``clearance`` from the unsafe set, uniform heading, optionally uniform steer), a grid,
or a CSV file; :func:`cross` crosses them with ``--vary`` settings. Positions and angles
are rounded to 1e-6 (m, rad), so that the printed command repeats a start exactly.
"""

from __future__ import annotations

import csv
import itertools
import math
import shlex
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pathinvariant.scenarios.base import ScenarioError

__all__ = ["Sample", "sample_starts", "grid_starts", "read_starts_csv", "parse_vary",
           "cross", "sample_seed", "START_DECIMALS"]

#: decimals kept in a sampled start (1e-6 m, 1e-6 rad): short, exact replay commands
START_DECIMALS = 6

#: seed keys that replace the sample's root seed when varied
_SEED_KEYS = ("planner.seed", "noise.seed")


@dataclass(frozen=True)
class Sample:
    """One run of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (0-based); rows of the results carry it.
    start : tuple of float
        (x, y, heading, steer) [m, m, rad, rad].
    seed : int
        Root seed of the planner and the measurement noise (``run --seed``).
    settings : tuple of (str, value)
        ``--set`` overrides varied by the sweep (e.g. ``simulation.control_rate``).
    """

    index: int
    start: tuple
    seed: int
    settings: tuple = field(default=())

    def run_arguments(self) -> dict:
        """Keyword arguments of :func:`pathinvariant.run` for this sample.

        ``seed`` sets both ``planner.seed`` and ``noise.seed`` after the settings, so a
        sample that varies one of them passes both as settings instead (the other one
        keeps the root seed)."""
        settings = dict(self.settings)
        if any(key in settings for key in _SEED_KEYS):
            for key in _SEED_KEYS:
                settings.setdefault(key, self.seed)
            return {"start": self.start, "seed": None, "settings": settings}
        return {"start": self.start, "seed": self.seed, "settings": settings or None}

    def command(self, scenario: str, out: str | None = None) -> str:
        """The ``pathinvariant run`` command that repeats this sample."""
        arguments = self.run_arguments()
        # --start=...: a start beginning with a minus sign is not taken for an option
        words = ["pathinvariant", "run", str(scenario),
                 "--start=" + ",".join(repr(float(v)) for v in self.start)]
        if arguments["seed"] is not None:
            words += ["--seed", str(arguments["seed"])]
        for key, value in (arguments["settings"] or {}).items():
            words += ["--set", f"{key}={_yaml_value(value)}"]
        words += ["--out", out or f"replay-{self.index}"]
        return shlex.join(words)


def _yaml_value(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def sample_seed(root: int, index: int) -> int:
    """The seed of sample ``index``, split from the sweep's root seed (SeedSequence)."""
    return int(np.random.SeedSequence([int(root), int(index)]).generate_state(1)[0])


def _round(values) -> tuple:
    return tuple(round(float(v), START_DECIMALS) + 0.0 for v in values)


def _free(unsafe_set, points: np.ndarray, clearance: float) -> np.ndarray:
    return np.asarray(unsafe_set.clearance(points), dtype=float) >= clearance


def sample_starts(scenario, n: int, *, seed: int = 0, clearance: float = 0.1,
                  steer: bool = False, max_tries: int = 1000) -> list[tuple]:
    """``n`` starts uniform over the free workspace.

    Positions are uniform over the workspace rectangle, kept where the clearance to the
    unsafe set (obstacles and workspace edge) is at least ``clearance`` [m] (rejection
    sampling); headings uniform in [-pi, pi); steer 0, or uniform in
    [-max_steer, max_steer] with ``steer=True``. The same ``seed`` gives the same
    starts, and the first ``n`` starts of a longer draw.

    Returns
    -------
    list of (x, y, heading, steer) [m, m, rad, rad], rounded to 1e-6.

    Examples
    --------
    >>> from pathinvariant.scenarios import load_scenario
    >>> starts = sample_starts(load_scenario("paper-circle-center"), 3, seed=1)
    >>> len(starts), all(-3.5 <= s[0] <= 3.5 and s[3] == 0.0 for s in starts)
    (3, True)
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"samples = {n!r}: expected an integer >= 1")
    if not (math.isfinite(clearance) and clearance >= 0):
        raise ValueError(f"clearance = {clearance!r}: expected a distance >= 0 [m]")
    workspace = scenario.build_workspace()
    if workspace is None:
        raise ValueError(f"scenario {scenario.name or ''!s}: has no workspace; uniform starts "
                         "need one (give a workspace section, or --grid / --starts CSV)")
    unsafe = scenario.build_unsafe_set()
    max_steer = float(scenario.car.max_steer)
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    starts: list[tuple] = []
    tries = 0
    while len(starts) < n:
        tries += 1
        if tries > max_tries:
            raise ValueError(f"clearance = {clearance:g} m: no free start found in "
                             f"{max_tries} rounds (is the free workspace empty?)")
        # one draw of every coordinate per candidate, in a fixed order: reproducible
        draw = rng.random((max(n, 64), 4))
        xy = workspace.lower + draw[:, :2] * (workspace.upper - workspace.lower)
        heading = -math.pi + 2 * math.pi * draw[:, 2]
        steers = (-max_steer + 2 * max_steer * draw[:, 3]) if steer else np.zeros(len(draw))
        keep = _free(unsafe, xy, clearance)
        for point, h, s in zip(xy[keep], heading[keep], steers[keep], strict=True):
            start = _round((point[0], point[1], h, s))
            if abs(start[3]) > max_steer:  # rounding must not leave the steering range
                start = (*start[:3], math.copysign(math.floor(max_steer * 1e6) / 1e6, s))
            starts.append(start)
            if len(starts) == n:
                break
    return starts


def grid_starts(scenario, shape: tuple[int, int, int], *, clearance: float = 0.1) -> list:
    """Starts on a grid: ``shape = (nx, ny, nh)`` positions over the workspace (cell
    centres) times ``nh`` headings in [-pi, pi); positions closer than ``clearance`` to
    the unsafe set are left out; steer 0."""
    nx, ny, nh = (int(v) for v in shape)
    if min(nx, ny, nh) < 1:
        raise ValueError(f"grid = {shape!r}: expected three integers >= 1 (NX,NY,NHEADINGS)")
    workspace = scenario.build_workspace()
    if workspace is None:
        raise ValueError("a grid of starts needs a workspace section in the scenario")
    unsafe = scenario.build_unsafe_set()
    xs = workspace.x[0] + (np.arange(nx) + 0.5) * (workspace.x[1] - workspace.x[0]) / nx
    ys = workspace.y[0] + (np.arange(ny) + 0.5) * (workspace.y[1] - workspace.y[0]) / ny
    headings = -math.pi + 2 * math.pi * np.arange(nh) / nh
    starts = []
    for x, y in itertools.product(xs, ys):
        if _free(unsafe, np.array([x, y]), clearance):
            starts.extend(_round((x, y, h, 0.0)) for h in headings)
    if not starts:
        raise ValueError(f"grid = {shape!r}: no grid point is {clearance:g} m from the "
                         "unsafe set")
    return starts


def read_starts_csv(file, *, max_bytes: int = 64 * 2**20, max_rows: int = 1_000_000
                    ) -> list[tuple]:
    """Starts from a CSV file with a header ``x,y,heading[,steer]`` [m, m, rad, rad].

    Read like a scenario's numbers: each cell by the YAML 1.2 number grammar
    (``1e-3``, ``.5``; no ``inf``, ``nan``, ``1_000`` or words), the file at most
    ``max_bytes`` and ``max_rows`` rows; a problem is one line naming the file, the line
    and the column.
    """
    from pathinvariant.scenarios.yaml_loader import read_real

    file = Path(file)
    try:
        with file.open("rb") as handle:
            raw = handle.read(max_bytes + 1)
    except OSError as exc:
        raise ValueError(f"--starts {file}: cannot read it ({exc.strerror})") from None
    if len(raw) > max_bytes:
        raise ValueError(f"--starts {file}: larger than {max_bytes:,} bytes; expected a CSV "
                         "of starts")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"--starts {file}: not UTF-8 text (byte {exc.start})") from None
    rows = list(csv.DictReader(text.splitlines()))
    if len(rows) > max_rows:
        raise ValueError(f"--starts {file}: {len(rows):,} rows; expected at most "
                         f"{max_rows:,}")
    columns = set(rows[0]) if rows else set()
    if not {"x", "y", "heading"} <= columns:
        raise ValueError(f"--starts {file}: expected a header x,y,heading[,steer], got "
                         f"{sorted(c for c in columns if c is not None)}")
    starts = []
    for number, row in enumerate(rows, start=2):
        cells = [(k, row.get(k)) for k in ("x", "y", "heading")]
        if row.get("steer") not in (None, ""):
            cells.append(("steer", row["steer"]))
        values = []
        for key, cell in cells:
            if not isinstance(cell, str):
                raise ValueError(f"--starts {file} line {number}: {key} missing; expected "
                                 "finite numbers x,y,heading[,steer]")
            try:
                values.append(read_real(cell, key))
            except ValueError as exc:
                raise ValueError(f"--starts {file} line {number}: {exc}") from None
        starts.append(tuple(values) + ((0.0,) if len(values) == 3 else ()))
    return starts


def parse_vary(text: str) -> tuple[str, list]:
    """``section.key=A..B`` (integers A to B) or ``section.key=v1,v2,...`` (YAML values)
    -> (key, values).

    >>> parse_vary("noise.seed=1..3"), parse_vary("simulation.control_rate=20,50")
    (('noise.seed', [1, 2, 3]), ('simulation.control_rate', [20, 50]))
    """
    from pathinvariant.scenarios.scenario import read_yaml

    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key or "." not in key or not spec.strip():
        raise ScenarioError([f"--vary {text!r}: expected section.key=A..B or "
                             "section.key=v1,v2,... (e.g. noise.seed=1..10)"])
    low, dots, high = spec.partition("..")
    if dots:
        try:
            a, b = int(low), int(high)
        except ValueError:
            raise ScenarioError([f"--vary {text!r}: A..B needs two integers"]) from None
        if b < a:
            raise ScenarioError([f"--vary {text!r}: expected A <= B in A..B"])
        return key, list(range(a, b + 1))
    return key, [read_yaml(part, f"--vary {key}") for part in spec.split(",")]


def cross(starts, *, seed: int = 0, vary=()) -> list[Sample]:
    """Every start crossed with every combination of the varied settings, as Samples;
    sample ``i`` gets the seed :func:`sample_seed` ``(seed, i)``."""
    keys = [key for key, _ in vary]
    combinations = list(itertools.product(*(values for _, values in vary))) or [()]
    samples = []
    for start in starts:
        for combination in combinations:
            index = len(samples)
            samples.append(Sample(index, tuple(float(v) for v in start),
                                  sample_seed(seed, index),
                                  tuple(zip(keys, combination, strict=True))))
    return samples
