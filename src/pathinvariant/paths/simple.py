"""The paper's "no self intersections" requirement, checked on a dense sampling (shapely)."""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.base import PathError

__all__ = ["require_simple"]


def require_simple(points, closed: bool, what: str) -> None:
    """Raise PathError if the polyline through ``points`` (n, 2) crosses itself.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Dense samples of the curve, in order [m].
    closed : bool
        The curve closes (last sample joins the first).
    what : str
        How the caller names the curve in the message (e.g. ``"waypoints"``).
    """
    import shapely

    pts = np.asarray(points, dtype=float)
    line = shapely.LinearRing(pts) if closed else shapely.LineString(pts)
    if line.is_simple:
        return
    # locate a crossing: the union of the polyline with itself splits at its nodes
    nodes = shapely.get_coordinates(shapely.node(line))
    values, counts = np.unique(np.round(nodes, 9), axis=0, return_counts=True)
    repeated = values[counts > (1 if closed else 2)] if len(values) else values
    where = f" near ({repeated[0][0]:.6g}, {repeated[0][1]:.6g})" if len(repeated) else ""
    raise PathError(f"{what}: the curve crosses itself{where}; expected a simple curve "
                    f"without self intersections (paper section Class of Curves)")
