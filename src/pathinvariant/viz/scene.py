"""Drawing the scene: path, tube, obstacles, workspace and the car's start pose.

Every function takes ``ax=None`` (a new figure is made) and returns its matplotlib
handles. New figures are plain :class:`matplotlib.figure.Figure` objects with an Agg
canvas: no pyplot, no global state, no display needed; save them with
:func:`save_figure`. Colours follow the paper's Fig. 4: path green dashed, obstacles
red.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import FancyArrow, PathPatch, Rectangle
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.path import Path as MplPath

__all__ = [
    "SceneHandles",
    "new_axes",
    "save_figure",
    "plot_path",
    "plot_tube",
    "plot_obstacles",
    "plot_workspace",
    "plot_occupancy_map",
    "plot_pose",
    "plot_plan_legs",
    "plot_scene",
    "plot_scenario",
    "add_legend",
]

PATH_COLOR = "tab:green"
TUBE_COLOR = "tab:green"
OBSTACLE_COLOR = "tab:red"
START_COLOR = "0.15"  # neutral: blue and purple are the modes
REVERSE_COLOR = "tab:orange"  # a plan's reverse legs


class SceneHandles(NamedTuple):
    """Handles returned by :func:`plot_scene` (None where nothing was drawn)."""

    ax: object
    path: object
    tube: object
    obstacles: list
    workspace: object
    start: object
    map: object = None


def new_axes(figsize: tuple[float, float] = (8.0, 5.0)):
    """Axes on a new figure with an Agg canvas (no pyplot)."""
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig.add_subplot()


def save_figure(fig, file, dpi: int = 150) -> None:
    """Write ``fig`` to ``file`` (format from the suffix, e.g. .png) with the Agg canvas."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.savefig(file, dpi=dpi, bbox_inches="tight", pad_inches=0.1)


def _path_points(path, spacing: float = 2e-3, max_points: int = 20000) -> np.ndarray:
    """Points of the curve at about ``spacing`` [m] apart, closed for periodic curves."""
    lo, hi, _ = path.domain
    n = int(min(max(math.ceil(path.length / spacing), 200), max_points)) + 1
    return path.point(np.linspace(lo, hi, n))


def plot_path(path, ax=None, *, label: str = "path", **style):
    """The curve sigma(lam) over its domain, with an arrow in the direction of travel."""
    ax = new_axes() if ax is None else ax
    pts = _path_points(path)
    kwargs = {"color": PATH_COLOR, "linestyle": "--", "linewidth": 1.8, "label": label}
    kwargs.update(style)
    (line,) = ax.plot(pts[:, 0], pts[:, 1], **kwargs)
    # direction of travel: a small arrow head at 40 % of the domain
    lo, hi, _ = path.domain
    lam = lo + 0.4 * (hi - lo)
    p, t = path.point(lam), path.tangent(lam)
    ax.annotate("", xy=p + 1e-3 * t, xytext=p, zorder=line.get_zorder(),
                arrowprops={"arrowstyle": "-|>", "color": kwargs["color"],
                            "mutation_scale": 18, "linewidth": 0})
    return line


def plot_tube(path, tube: float, ax=None, *, label: str | None = None, **style):
    """The tube {y : distance(y, path) <= tube} as a filled band (shapely buffer)."""
    import shapely

    ax = new_axes() if ax is None else ax
    pts = _path_points(path)
    curve = shapely.LinearRing(pts[:-1]) if path.domain.periodic else shapely.LineString(pts)
    # simplified to 1 % of the width: invisible, and a hundred times fewer vertices
    band = curve.buffer(tube, quad_segs=32).simplify(0.01 * tube)
    kwargs = {"facecolor": TUBE_COLOR, "edgecolor": "none", "alpha": 0.22,
              "label": label or f"tube {tube:.3g} m"}
    kwargs.update(style)
    patch = PathPatch(_shapely_to_path(band), **kwargs)
    ax.add_patch(patch)
    return patch


def _shapely_to_path(geometry) -> MplPath:
    """A matplotlib path of a (multi)polygon, holes included."""
    import shapely

    # exterior counterclockwise, holes clockwise: holes stay empty under any fill rule
    polygons = [shapely.geometry.polygon.orient(p, sign=1.0)
                for p in getattr(geometry, "geoms", [geometry])]
    rings = [ring for poly in polygons for ring in (poly.exterior, *poly.interiors)]
    parts = []
    for ring in rings:
        xy = np.asarray(ring.coords)
        codes = np.full(len(xy), MplPath.LINETO)
        codes[0], codes[-1] = MplPath.MOVETO, MplPath.CLOSEPOLY
        parts.append(MplPath(xy, codes))
    return MplPath.make_compound_path(*parts)


def plot_obstacles(obstacles, ax=None, *, labels: bool = True, **style) -> list:
    """Boxes, discs and polygons as filled patches, labelled with their index."""
    from pathinvariant.planning.obstacles import Box, CircleObstacle

    ax = new_axes() if ax is None else ax
    kwargs = {"facecolor": OBSTACLE_COLOR, "edgecolor": "darkred", "alpha": 0.85,
              "linewidth": 1.0}
    kwargs.update(style)
    patches = []
    for i, obstacle in enumerate(obstacles):
        if isinstance(obstacle, Box):
            patch = Rectangle((obstacle.x, obstacle.y), obstacle.width, obstacle.height,
                              **kwargs)
            anchor = obstacle.upper
        elif isinstance(obstacle, CircleObstacle):
            patch = CirclePatch(obstacle.center, obstacle.radius, **kwargs)
            anchor = np.add(obstacle.center, obstacle.radius / math.sqrt(2))
        else:
            patch = PolygonPatch(np.asarray(obstacle.points), closed=True, **kwargs)
            anchor = np.max(np.asarray(obstacle.points), axis=0)
        if i == 0:
            patch.set_label("obstacles")
        ax.add_patch(patch)
        patches.append(patch)
        if labels:
            ax.annotate(f"[{i}]", anchor, xytext=(2, 2), textcoords="offset points",
                        fontsize=8, color="darkred")
    return patches


def plot_occupancy_map(grid_map, ax=None, *, label: str = "map (occupied / unknown)",
                       **style):
    """An occupancy map as an image under the scene: occupied cells dark, unknown cells
    light grey, free cells white (the map_server look); cell edges on the map's grid."""
    from matplotlib.colors import ListedColormap

    ax = new_axes() if ax is None else ax
    # values: unknown -1 -> 1, free 0 -> 0, occupied 1 -> 2
    shade = np.where(grid_map.cells < 0, 1, 2 * grid_map.cells)
    (x0, y0), (x1, y1) = grid_map.lower, grid_map.upper
    kwargs = {"cmap": ListedColormap(["white", "0.82", "0.25"]), "vmin": -0.5, "vmax": 2.5,
              "interpolation": "nearest", "origin": "lower", "extent": (x0, x1, y0, y1),
              "zorder": 0}
    kwargs.update(style)
    image = ax.imshow(shade, **kwargs)
    # a zero-size patch stands for the image in the legend
    ax.add_patch(Rectangle((x0, y0), 0.0, 0.0, facecolor="0.25", edgecolor="0.82", label=label))
    ax.set_aspect("equal")
    return image


def plot_workspace(workspace, ax=None, **style):
    """The workspace boundary as a rectangle outline."""
    ax = new_axes() if ax is None else ax
    kwargs = {"fill": False, "edgecolor": "0.25", "linewidth": 1.5, "linestyle": "-",
              "label": "workspace"}
    kwargs.update(style)
    (x0, x1), (y0, y1) = workspace.x, workspace.y
    patch = Rectangle((x0, y0), x1 - x0, y1 - y0, **kwargs)
    ax.add_patch(patch)
    return patch


def plot_plan_legs(states, ax=None, *, label: str | None = "motion plan",
                   reverse_label: str | None = "motion plan, reversing", **style) -> list:
    """A motion plan's positions, its reverse legs apart: the forward legs in ``style``
    (default a black dotted line), the reverse ones dashed in orange.

    ``states`` (N, >= 2): x1, x2 [m] and, as a 5th column, the speed v [m/s] of the
    edge from each sample on (v < 0 reversing; without it every leg is forward).
    Each label is given to the first line of its kind only. Returns the lines drawn.
    """
    ax = new_axes() if ax is None else ax
    states = np.asarray(states, dtype=float)
    style = {"linestyle": ":", "color": "black", "linewidth": 1.4, **style}
    # drawn over the trajectory (which covers the dotted forward legs where it tracks them)
    reverse_style = {**style, "linestyle": "--", "color": REVERSE_COLOR, "zorder": 4}
    back = states[:-1, 4] < 0 if states.shape[1] > 4 else np.zeros(len(states) - 1, bool)
    lines = []
    start = 0
    for stop in [*(np.flatnonzero(back[1:] != back[:-1]) + 1), len(back)]:
        reverse = bool(back[start]) if len(back) else False
        name = reverse_label if reverse else label
        line, = ax.plot(states[start:stop + 1, 0], states[start:stop + 1, 1],
                        **(reverse_style if reverse else style), label=name)
        if reverse:
            reverse_label = None
        else:
            label = None
        lines.append(line)
        start = stop
    return lines


def plot_pose(position, heading: float, ax=None, *, length: float = 0.3,
              label: str | None = "start", **style):
    """The car's position (a dot) and heading (an arrow of ``length`` [m])."""
    ax = new_axes() if ax is None else ax
    color = style.pop("color", START_COLOR)
    x, y = float(position[0]), float(position[1])
    ax.plot([x], [y], "o", color=color, markersize=5, zorder=5)
    arrow = FancyArrow(x, y, length * math.cos(heading), length * math.sin(heading),
                       width=0.12 * length, head_width=0.4 * length,
                       head_length=0.35 * length, length_includes_head=True,
                       color=color, zorder=5, label=label, **style)
    ax.add_patch(arrow)
    return arrow


def plot_scene(path=None, unsafe_set=None, *, start=None, tube: float | None = None,
               ax=None, title: str | None = None, legend: bool = True) -> SceneHandles:
    """Path (with its tube), obstacles, occupancy map (underneath), workspace and start
    pose on one axes.

    Parameters
    ----------
    path : pathinvariant.paths.Path, optional
    unsafe_set : pathinvariant.planning.obstacles.UnsafeSet, optional
    start : (x1, x2, x3) or longer, optional
        Start position [m] and heading [rad].
    tube : float, optional
        Tube width [m] drawn around the path.
    ax : matplotlib Axes, optional
    title : str, optional
    legend : bool
    """
    ax = new_axes() if ax is None else ax
    tube_patch = path_line = ws_patch = start_arrow = map_image = None
    obstacle_patches = []
    if unsafe_set is not None and unsafe_set.occupancy_map is not None:
        map_image = plot_occupancy_map(unsafe_set.occupancy_map, ax)
    if path is not None and tube is not None and tube > 0:
        tube_patch = plot_tube(path, tube, ax)
    if path is not None:
        path_line = plot_path(path, ax)
    if unsafe_set is not None:
        obstacle_patches = plot_obstacles(unsafe_set.obstacles, ax)
        if unsafe_set.workspace is not None:
            ws_patch = plot_workspace(unsafe_set.workspace, ax)
    ax.set_aspect("equal")
    ax.autoscale_view()
    if map_image is not None and ws_patch is None:
        (x0, y0), (x1, y1) = unsafe_set.occupancy_map.lower, unsafe_set.occupancy_map.upper
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    if ws_patch is not None:
        (x0, x1), (y0, y1) = unsafe_set.workspace.x, unsafe_set.workspace.y
        margin = 0.03 * max(x1 - x0, y1 - y0)
        ax.set_xlim(x0 - margin, x1 + margin)
        ax.set_ylim(y0 - margin, y1 + margin)
    if start is not None:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        size = 0.035 * min(max(x1 - x0, y1 - y0), 4 * min(x1 - x0, y1 - y0))
        start_arrow = plot_pose(start[:2], float(start[2]), ax, length=size, alpha=0.8)
    ax.set_xlabel("$x_1$ [m]")
    ax.set_ylabel("$x_2$ [m]")
    ax.grid(True, linewidth=0.4, alpha=0.5)
    if title:
        ax.set_title(title)
    if legend:
        add_legend(ax)
    return SceneHandles(ax, path_line, tube_patch, obstacle_patches, ws_patch, start_arrow,
                        map_image)


def _legend_arrow(legend, orig_handle, xdescent, ydescent, width, height, fontsize):
    """The legend entry of a pose arrow: a small arrow like the one drawn."""
    return FancyArrow(0.1 * width - xdescent, 0.5 * height - ydescent, 0.75 * width, 0.0,
                      width=0.18 * height, head_width=0.7 * height,
                      head_length=0.3 * width, length_includes_head=True)


def add_legend(ax, max_columns: int = 5):
    """A legend below the axes (never hides the scene), at most ``max_columns`` wide.

    It hangs a fixed 0.5 in below the axes' bottom edge, clear of the tick labels and
    the x label whatever the axes' height (a fraction of the height put it on the x
    label of a long, flat workspace such as lane-change's)."""
    from matplotlib.legend_handler import HandlerPatch
    from matplotlib.transforms import ScaledTranslation

    handles, _ = ax.get_legend_handles_labels()
    below = ax.transAxes + ScaledTranslation(0.0, -0.5, ax.figure.dpi_scale_trans)
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below,
                     ncols=max(min(len(handles), max_columns), 1), fontsize=8, frameon=False,
                     handler_map={FancyArrow: HandlerPatch(patch_func=_legend_arrow)})


def plot_scenario(scenario, ax=None, *, tube: float | None = None,
                  title: str | None = None) -> SceneHandles:
    """:func:`plot_scene` of a :class:`pathinvariant.scenarios.Scenario`."""
    if ax is None:
        ax = new_axes(scene_figsize(scenario))
    return plot_scene(scenario.build_path(), scenario.build_unsafe_set(),
                      start=scenario.initial_state_vector(), tube=tube, ax=ax,
                      title=title if title is not None else scenario.name)


def scene_figsize(scenario, width: float = 9.0) -> tuple[float, float]:
    """A figure size matching the workspace's aspect ratio (height in [3, 7] in)."""
    grid_map = scenario.build_map()
    if scenario.workspace is not None:
        (x0, x1), (y0, y1) = scenario.workspace.x, scenario.workspace.y
    elif grid_map is not None:
        (x0, y0), (x1, y1) = grid_map.lower, grid_map.upper
    else:
        return (width, 0.65 * width)
    return (width, min(max(0.92 * width * (y1 - y0) / (x1 - x0) + 1.8, 3.0), 8.0))
