"""Drawing a motion plan: the search tree, the plan, the obstacles and the target tube."""

from __future__ import annotations

import numpy as np

from pathinvariant.viz.scene import plot_plan_legs

__all__ = ["plot_plan", "plot_tree"]


def plot_tree(vertices, parents, ax, **style):
    """Edges of a search tree as straight segments between vertex positions (the edges
    themselves are arcs of the car; the segments show the tree's structure).

    Parameters
    ----------
    vertices : ndarray (V, >= 2)
    parents : ndarray (V,) of int, -1 at the root
    ax : matplotlib Axes
    """
    from matplotlib.collections import LineCollection

    vertices = np.asarray(vertices)
    parents = np.asarray(parents)
    child = np.flatnonzero(parents >= 0)
    segments = np.stack([vertices[parents[child], :2], vertices[child, :2]], axis=1)
    collection = LineCollection(segments, **{"colors": "0.6", "linewidths": 0.5,
                                             "alpha": 0.7, "label": "search tree", **style})
    ax.add_collection(collection)
    return collection


def plot_plan(result, path, unsafe_set, *, target_distance: float, ax=None,
              title: str | None = None, workspace_view: bool = True):
    """Scene (path, tube X_f, obstacles, workspace), search tree and plan of a
    :class:`~pathinvariant.planning.result.PlannerResult`.

    Parameters
    ----------
    result : PlannerResult
    path : pathinvariant.paths.Path
    unsafe_set : UnsafeSet
    target_distance : float
        Half-width of the target tube [m].
    ax : matplotlib Axes, optional
    title : str, optional
    workspace_view : bool
        Show the whole workspace (else zoom to the tree and the plan).

    Returns
    -------
    dict of handles: ``ax``, ``scene``, ``tree``, ``plan``, ``end``.
    """
    from pathinvariant.viz.scene import add_legend, new_axes, plot_scene

    ax = new_axes((9.0, 5.5)) if ax is None else ax
    start = result.plan.states[0] if result.plan is not None else None
    scene = plot_scene(path, unsafe_set, start=start, tube=target_distance, ax=ax,
                       title=title, legend=False)
    if scene.tube is not None:
        # X_f is narrow next to the path line: a stronger colour with an outline, and a
        # thinner path on top, so that the tube shows at the workspace's scale
        scene.tube.set_label(f"target set X_f (within {target_distance:g} m)")
        scene.tube.set(facecolor="tab:orange", edgecolor="tab:orange", alpha=0.55,
                       linewidth=1.2, zorder=3)
    if scene.path is not None:
        scene.path.set(linewidth=0.9, zorder=4)
    tree = None
    if result.tree is not None and len(result.tree[0]) > 1:
        tree = plot_tree(*result.tree, ax)
    plan_line = end = None
    if result.plan is not None:
        xy = result.plan.states[:, :2]
        plan_line = plot_plan_legs(result.plan.states_with_speed(), ax, linewidth=1.8,
                                   label=f"plan ({result.status.value})",
                                   reverse_label="plan, reversing")[0]
        end, = ax.plot(xy[-1, 0], xy[-1, 1], "o", color="k", markersize=4, label="plan end")
    if not workspace_view and result.tree is not None:
        pts = result.tree[0][:, :2]
        lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    add_legend(ax)
    return {"ax": ax, "scene": scene, "tree": tree, "plan": plan_line, "end": end}
