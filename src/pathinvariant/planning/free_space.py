"""Free-space connectivity between a start and a path, on a grid of cells.

The free space of a planner that keeps ``margin`` from X_u is F = {y : clearance(y) >
margin}. A cell of size r with centre c can meet F only if clearance(c) + r / sqrt(2) >
margin (the clearance is 1-Lipschitz). Any curve inside F runs through a chain of such
cells, consecutive ones sharing an edge or a corner. So if no cell of the path lies in
the 8-connected component of these cells that holds the start, no motion of the car
(nor of any point robot) can reach the path: the answer "cut off" is a proof. The
answer "connected" is only a necessary condition (the car must also be able to turn).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["Connectivity", "free_space_connectivity", "path_connectivity"]


class Connectivity(NamedTuple):
    """Result of :func:`free_space_connectivity`.

    ``connected``: some cell of the path is in the start's component. When not,
    ``cut_point`` is the point of the start's component nearest to the path,
    ``path_point`` the path point nearest to it and ``gap`` their distance [m].
    ``cell`` [m] and ``shape`` (nx, ny) describe the grid, ``reachable_area`` [m^2]
    the area of the start's component.
    """

    connected: bool
    cut_point: tuple[float, float] | None
    path_point: tuple[float, float] | None
    gap: float
    cell: float
    shape: tuple[int, int]
    reachable_area: float


def free_space_connectivity(unsafe_set, start, path_points, *, margin: float = 0.0,
                            cell: float = 0.05, max_cells: int = 1 << 20) -> Connectivity | None:
    """Whether the path can be reached from ``start`` through the free space.

    Parameters
    ----------
    unsafe_set : UnsafeSet
        Its :meth:`~UnsafeSet.extent` bounds the grid (None: not checked, returns None).
    start : (float, float)
        Start position [m].
    path_points : ndarray (N, 2)
        Points of the path, at most ``cell`` apart [m].
    margin : float
        Clearance the planner keeps from X_u [m].
    cell : float
        Grid cell [m]; enlarged if the grid would exceed ``max_cells`` cells.

    Returns
    -------
    Connectivity or None
        None without a bounded extent, or when the start's own cell cannot meet F.
    """
    extent = unsafe_set.extent()
    if extent is None:
        return None
    from scipy import ndimage  # here: a world without bounds needs no scipy
    lo, hi = (np.asarray(v, dtype=float) for v in extent)
    size = hi - lo
    cell = max(float(cell), math.sqrt(size[0] * size[1] / max_cells))
    shape = np.maximum(np.ceil(size / cell).astype(int), 1)
    x = lo[0] + (np.arange(shape[0]) + 0.5) * cell
    y = lo[1] + (np.arange(shape[1]) + 0.5) * cell
    centres = np.stack(np.meshgrid(x, y, indexing="ij"), axis=-1)
    may_be_free = np.asarray(unsafe_set.clearance(centres)) + cell * math.sqrt(0.5) > margin
    labels, _ = ndimage.label(may_be_free, structure=np.ones((3, 3), dtype=int))

    def cell_of(points):
        idx = np.floor((np.asarray(points, dtype=float) - lo) / cell).astype(np.int64)
        return np.clip(idx, 0, shape - 1)

    sx, sy = cell_of(np.asarray(start, dtype=float)[:2])
    own = labels[sx, sy]
    if own == 0:
        return None
    path_points = np.asarray(path_points, dtype=float).reshape(-1, 2)
    inside = ((path_points >= lo) & (path_points <= hi)).all(axis=1)
    pc = cell_of(path_points[inside])
    component = labels == own
    area = float(component.sum()) * cell * cell
    grid = (float(cell), (int(shape[0]), int(shape[1])))
    if len(pc) and np.any(component[pc[:, 0], pc[:, 1]]):
        return Connectivity(True, None, None, 0.0, *grid, area)
    import shapely

    reach = centres[component]
    line = shapely.LineString(path_points) if len(path_points) > 1 else \
        shapely.Point(path_points[0])
    distances = shapely.distance(line, shapely.points(reach))
    k = int(np.argmin(distances))
    nearest = shapely.shortest_line(shapely.Point(reach[k]), line)
    to = np.asarray(nearest.coords)[-1]
    return Connectivity(False, (float(reach[k, 0]), float(reach[k, 1])),
                        (float(to[0]), float(to[1])), float(distances[k]), *grid, area)


def path_connectivity(unsafe_set, start, path, *, margin: float = 0.0) -> Connectivity | None:
    """:func:`free_space_connectivity` of a start and a whole path, on the map's cells
    (10 cm cells without a map), the path sampled at half a cell."""
    from pathinvariant.planning.target_set import sample_path

    grid = unsafe_set.occupancy_map
    cell = grid.resolution if grid is not None else 0.1
    _, points = sample_path(path, 0.5 * cell)
    return free_space_connectivity(unsafe_set, np.asarray(start, dtype=float)[:2], points,
                                   margin=margin, cell=cell)
