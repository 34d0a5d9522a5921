"""The feet of a moving point: one warm-started projection per step, shared by its users."""

from __future__ import annotations

import numpy as np

from pathinvariant.paths.projection import Foot

__all__ = ["FootTracker"]


class FootTracker:
    """``tracker(y)``: the foot of y on a path, warm-started from the previous one.

    Parameters
    ----------
    path : Path
        The path to project onto.

    Notes
    -----
    A simulation loop projects the (measured) position once per step for several
    users: the supervisor's guards need the distance and tangent, kappa_0 the
    projection pi (``controller(t, x, foot=...)``) and the speed reference |sigma'|
    there. The tracker calls ``path.foot(y, near=last)`` with the foot it returned last
    and returns that same foot again when asked for the same point, so each step costs
    one warm-started projection.

    The answer does not depend on the history: :meth:`Path.foot`'s warm start finds
    the same nearest sample, hence the same foot, as a cold projection (its bound
    falls back to a full scan where the warm start could be wrong), so the tracker is
    a memo that changes costs, not results. It holds the last (point, foot) pair,
    replaced as a whole: a loop owns one (threads sharing one lose only warm starts).

    Examples
    --------
    >>> from pathinvariant.paths import Sinusoid
    >>> feet = FootTracker(Sinusoid(1.0, 1.0, x_range=(0.0, 25.0)))
    >>> feet([1.0, 0.9]) is feet([1.0, 0.9])
    True
    """

    def __init__(self, path):
        if not callable(getattr(path, "foot", None)):
            raise TypeError(f"path = {path!r}: expected a pathinvariant Path (with foot)")
        self.path = path
        self._last: tuple[float, float, Foot] | None = None

    def __repr__(self) -> str:
        return f"FootTracker({self.path!r})"

    def __call__(self, y) -> Foot:
        """The foot of the one point y (shape (2,)) [m]."""
        if type(y) is np.ndarray and y.shape == (2,):
            y1, y2 = y.tolist()
        else:
            arr = np.asarray(y, dtype=float)
            if arr.shape != (2,):
                raise ValueError(f"y has shape {arr.shape}: expected one position (2,) [m]")
            y1, y2 = arr.tolist()
        last = self._last
        if last is not None and last[0] == y1 and last[1] == y2:
            return last[2]
        foot = self.path.foot(np.array((y1, y2)), None if last is None else last[2])
        self._last = (y1, y2, foot)
        return foot
