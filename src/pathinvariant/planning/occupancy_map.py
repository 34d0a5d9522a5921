"""Occupancy-grid maps in the ROS ``map_server`` format, as part of the unsafe set X_u.

A map is a YAML file naming an image (PGM, PNG, ...: anything pillow reads) and its
geometry::

    image: warehouse.pgm      # relative to the YAML file
    resolution: 0.05          # [m / cell]
    origin: [-10.0, -10.0, 0.0]   # (x, y, yaw) of the lower-left pixel [m, m, rad]
    negate: 0
    occupied_thresh: 0.65
    free_thresh: 0.196
    mode: trinary             # optional: trinary (default) | scale | raw

Pixel values follow map_server: with x the pixel's value in [0, 255] (colour channels
averaged), p = (255 - x) / 255 (or x / 255 with ``negate``); p > occupied_thresh is
occupied, p < free_thresh free, anything else unknown (so is a fully transparent pixel).
In ``raw`` mode x itself is the occupancy in percent (0..100; other values unknown) and
p = x / 100. Only yaw = 0 is supported (map_server's own tools mostly ignore it).

Each occupied cell is the closed square it covers; unknown cells count as occupied
unless ``unknown="free"``, and so does everything outside the map (which the map does
not know either). For exact queries the occupied cells are merged into rectangles
(:meth:`OccupancyMap.rectangles`); the free-space distance transform
(:meth:`OccupancyMap.clearance_bounds`, scipy.ndimage) gives fast lower bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["OccupancyMap", "MapError", "load_map"]

#: the map_server YAML keys this loader reads, and whether each is required
_KEYS = {"image": True, "resolution": True, "origin": True, "negate": False,
         "occupied_thresh": False, "free_thresh": False, "mode": False}

FREE, OCCUPIED, UNKNOWN = 0, 1, -1


class MapError(ValueError):
    """A map file that cannot be read or does not follow the map_server format."""


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """An occupancy grid: cell states, cell size and the position of the lower-left cell.

    Parameters
    ----------
    cells : ndarray of int8, shape (ny, nx)
        FREE (0), OCCUPIED (1) or UNKNOWN (-1); row 0 is the *bottom* row (y = origin y).
    resolution : float
        Cell size [m], > 0.
    origin : (float, float)
        Position of the lower-left corner of cell (0, 0) [m].
    unknown : {"occupied", "free"}
        How unknown cells (and the outside of the map) count.
    source : str
        Where the map came from (for messages).
    """

    cells: np.ndarray
    resolution: float
    origin: tuple[float, float]
    unknown: str = "occupied"
    source: str = ""

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells)
        if cells.ndim != 2 or cells.size == 0:
            raise MapError(f"cells of shape {cells.shape}: expected a non-empty 2-d grid")
        if not np.isin(cells, (FREE, OCCUPIED, UNKNOWN)).all():
            raise MapError("cells: expected values 0 (free), 1 (occupied), -1 (unknown)")
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise MapError(f"resolution = {self.resolution!r}: expected a cell size > 0 [m]")
        if self.unknown not in ("occupied", "free"):
            raise MapError(f"unknown = {self.unknown!r}: expected 'occupied' or 'free'")
        cells = cells.astype(np.int8)
        cells.setflags(write=False)
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    def __eq__(self, other) -> bool:
        if not isinstance(other, OccupancyMap):
            return NotImplemented
        return (self.resolution == other.resolution and self.origin == other.origin
                and self.unknown == other.unknown and np.array_equal(self.cells, other.cells))

    __hash__ = None

    # -- geometry -----------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx): rows and columns."""
        return self.cells.shape

    @property
    def lower(self) -> np.ndarray:
        """Lower-left corner of the map [m]."""
        return np.array(self.origin)

    @property
    def upper(self) -> np.ndarray:
        """Upper-right corner of the map [m]."""
        ny, nx = self.shape
        return self.lower + self.resolution * np.array([nx, ny])

    @property
    def unknown_occupied(self) -> bool:
        return self.unknown == "occupied"

    @property
    def occupied(self) -> np.ndarray:
        """Boolean (ny, nx): the cells that belong to X_u."""
        if self.unknown_occupied:
            return self.cells != FREE
        return self.cells == OCCUPIED

    def counts(self) -> dict:
        """Number of free, occupied and unknown cells."""
        return {"free": int(np.sum(self.cells == FREE)),
                "occupied": int(np.sum(self.cells == OCCUPIED)),
                "unknown": int(np.sum(self.cells == UNKNOWN))}

    def cell_of(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) of the cell holding each point (..., 2); may lie off the map."""
        p = np.asarray(points, dtype=float)
        col = np.floor((p[..., 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((p[..., 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return row, col

    def cell_centres(self) -> np.ndarray:
        """Centres of all cells, shape (ny, nx, 2) [m]."""
        ny, nx = self.shape
        x = self.origin[0] + (np.arange(nx) + 0.5) * self.resolution
        y = self.origin[1] + (np.arange(ny) + 0.5) * self.resolution
        return np.stack(np.meshgrid(x, y), axis=-1)

    def rectangles(self) -> tuple[np.ndarray, np.ndarray]:
        """The occupied cells as closed axis-aligned rectangles whose union is exactly
        the set of occupied squares: (lower, upper) corners, each (R, 2) [m].

        Runs of occupied cells along each row, merged with identical runs in the rows
        above (a cover by disjoint rectangles; exact, not minimal).
        """
        occupied = self.occupied
        ny, nx = occupied.shape
        padded = np.zeros((ny, nx + 2), dtype=np.int8)
        padded[:, 1:-1] = occupied
        edges = np.diff(padded, axis=1)
        rows, starts = np.nonzero(edges == 1)
        _, ends = np.nonzero(edges == -1)  # each run is columns [start, end) of one row
        closed = []  # (col0, col1, row0, row1), half-open cell ranges
        runs: dict = {}  # (col0, col1) -> first row, for the runs of row `previous`
        previous = -2
        bounds = np.flatnonzero(np.diff(rows)) + 1
        for group in np.split(np.arange(len(rows)), bounds) if len(rows) else []:
            row = int(rows[group[0]])
            earlier = runs if row == previous + 1 else {}
            closed += [(*key, r0, previous + 1) for key, r0 in runs.items()
                       if key not in earlier]
            runs = {}
            for c0, c1 in zip(starts[group].tolist(), ends[group].tolist(), strict=True):
                runs[(c0, c1)] = earlier.pop((c0, c1), row)
            closed += [(*key, r0, previous + 1) for key, r0 in earlier.items()]
            previous = row
        closed += [(*key, r0, previous + 1) for key, r0 in runs.items()]
        r = self.resolution
        cells = np.array(closed, dtype=float).reshape(-1, 4)
        lower = self.lower + r * cells[:, [0, 2]]
        upper = self.lower + r * cells[:, [1, 3]]
        return lower, upper

    # -- distance transform -------------------------------------------------------------

    def clearance_bounds(self) -> np.ndarray:
        """A lower bound of the signed distance to the occupied squares (and the outside
        of the map when unknown counts as occupied) at every cell centre, (ny, nx) [m].

        From scipy.ndimage's Euclidean distance transform between cell centres: a free
        centre c whose nearest occupied centre is d away is at least d - r / sqrt(2)
        from every occupied square (each lies within r / sqrt(2) of its centre); an
        occupied centre whose nearest free centre is d away is at most d deep.
        """
        from scipy import ndimage

        occupied = self.occupied
        pad = 1 if self.unknown_occupied else 0  # the outside as a ring of occupied cells
        grid = np.pad(occupied, pad, constant_values=True) if pad else occupied
        r = self.resolution
        out = np.empty(grid.shape)
        free = ~grid
        if grid.any():
            out[free] = r * (ndimage.distance_transform_edt(free)[free] - math.sqrt(0.5))
        else:
            out[free] = np.inf
        if free.any():
            out[grid] = -r * ndimage.distance_transform_edt(grid)[grid]
        else:
            out[grid] = -np.inf
        return out[pad:grid.shape[0] - pad, pad:grid.shape[1] - pad] if pad else out

    def describe(self) -> str:
        ny, nx = self.shape
        size = self.upper - self.lower
        return (f"map {self.source or '(array)'}: {nx} x {ny} cells at {self.resolution:g} m "
                f"({size[0]:g} m x {size[1]:g} m) from ({self.origin[0]:g}, {self.origin[1]:g})")


def load_map(file, unknown: str = "occupied") -> OccupancyMap:
    """Read a map_server YAML file and its image.

    Parameters
    ----------
    file : str or pathlib.Path
        The map's YAML file.
    unknown : {"occupied", "free"}
        How unknown cells count.

    Raises
    ------
    MapError
        One line naming the file, the field, the value and what was expected.
    """
    import yaml
    from PIL import Image, UnidentifiedImageError

    file = Path(file)
    try:
        data = yaml.safe_load(file.read_text(encoding="utf-8"))
    except OSError as exc:
        raise MapError(f"{file}: cannot read the map file ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise MapError(f"{file}: YAML syntax error in the map file: {exc}") from None
    if not isinstance(data, dict):
        raise MapError(f"{file}: expected a mapping with image, resolution, origin, ...")
    for key, required in _KEYS.items():
        if required and key not in data:
            raise MapError(f"{file}: {key}: missing; the map_server format requires it")
    extra = sorted(set(data) - set(_KEYS))
    if extra:
        raise MapError(f"{file}: {extra[0]}: unknown key (known: {', '.join(_KEYS)})")
    resolution = _number(file, "resolution", data["resolution"])
    if resolution <= 0:
        raise MapError(f"{file}: resolution = {resolution!r}: expected a cell size > 0 [m]")
    origin = data["origin"]
    if not (isinstance(origin, list | tuple) and len(origin) in (2, 3)):
        raise MapError(f"{file}: origin = {origin!r}: expected [x, y, yaw]")
    origin = [_number(file, f"origin[{i}]", v) for i, v in enumerate(origin)]
    if len(origin) == 3 and origin[2] != 0:
        raise MapError(f"{file}: origin yaw = {origin[2]!r}: expected 0 (rotated maps are "
                       "not supported)")
    negate = data.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapError(f"{file}: negate = {negate!r}: expected 0 or 1")
    occupied_thresh = _number(file, "occupied_thresh", data.get("occupied_thresh", 0.65))
    free_thresh = _number(file, "free_thresh", data.get("free_thresh", 0.196))
    if not 0 <= free_thresh <= occupied_thresh <= 1:
        raise MapError(f"{file}: free_thresh = {free_thresh!r}, occupied_thresh = "
                       f"{occupied_thresh!r}: expected 0 <= free_thresh <= occupied_thresh <= 1")
    mode = data.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{file}: mode = {mode!r}: expected trinary, scale or raw")
    image_file = Path(str(data["image"]))
    if not image_file.is_absolute():
        image_file = file.parent / image_file
    try:
        with Image.open(image_file) as image:
            image.load()
            pixels = np.asarray(image.convert("RGBA" if "A" in image.getbands() else "L"))
    except OSError as exc:
        message = "not an image pillow can read" if isinstance(exc, UnidentifiedImageError) \
            else (exc.strerror or str(exc))
        raise MapError(f"{file}: image = {str(data['image'])!r}: cannot read "
                       f"{image_file} ({message})") from None
    if pixels.ndim == 3:  # colour: average the channels (map_server), alpha 0 is unknown
        transparent = pixels[..., 3] == 0
        value = pixels[..., :3].astype(float).mean(axis=-1)
    else:
        transparent = np.zeros(pixels.shape, dtype=bool)
        value = pixels.astype(float)
    cells = classify(value, negate=bool(negate), occupied_thresh=occupied_thresh,
                     free_thresh=free_thresh, mode=mode)
    cells[transparent] = UNKNOWN
    return OccupancyMap(np.flipud(cells), resolution, (origin[0], origin[1]), unknown,
                        source=str(file))


def classify(value: np.ndarray, *, negate: bool, occupied_thresh: float, free_thresh: float,
             mode: str = "trinary") -> np.ndarray:
    """Cell states (int8) of pixel values in [0, 255] by the map_server rules."""
    if mode == "raw":
        p = value / 100.0
        cells = np.where(p > occupied_thresh, OCCUPIED,
                         np.where(p < free_thresh, FREE, UNKNOWN)).astype(np.int8)
        cells[value > 100] = UNKNOWN
        return cells
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    return np.where(p > occupied_thresh, OCCUPIED,
                    np.where(p < free_thresh, FREE, UNKNOWN)).astype(np.int8)


def _number(file, name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise MapError(f"{file}: {name} = {value!r}: expected a finite number")
    return float(value)
