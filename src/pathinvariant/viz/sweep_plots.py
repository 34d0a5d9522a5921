"""Figures of a sweep: the start map over the scene and histograms of the outcomes.

Plain data in (arrays, class names), matplotlib handles out; the sweep package calls
these with its results (viz knows nothing of sweeps or Parquet).
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pathinvariant.viz.scene import new_axes, plot_scene

__all__ = ["outcome_colors", "plot_start_map", "plot_sweep_histograms"]

#: the class where every claim held
OK_COLOR = "0.55"  # grey: the failures stand out in colour, the path stays green


def outcome_colors(classes) -> dict:
    """class -> colour: ``ok`` grey, the others from tab10 without its green, in the
    order given (cycling after nine)."""
    from matplotlib import colormaps

    others = [c for c in classes if c != "ok"]
    tab10 = colormaps["tab10"].colors
    palette = tab10[:2] + tab10[3:]
    colors = {name: palette[i % len(palette)] for i, name in enumerate(others)}
    if "ok" in classes:
        colors["ok"] = OK_COLOR
    return colors


def plot_start_map(path, unsafe_set, x, y, heading, outcome, *, tube=None, order=None,
                   counts=None, ax=None, title=None, arrow: float | None = None):
    """Every start as a heading arrow coloured by its outcome, over the scene.

    Parameters
    ----------
    path, unsafe_set : the scene (see :func:`pathinvariant.viz.scene.plot_scene`)
    x, y, heading : array_like, shape (N,)
        Start positions [m] and headings [rad].
    outcome : sequence of str, length N
        The class of each start.
    tube : float, optional
        n_c [m], drawn around the path.
    order : sequence of str, optional
        Classes in legend order (default: by count).
    counts : dict, optional
        class -> count shown in the legend (default: counted from ``outcome``).
    arrow : float, optional
        Arrow length [m] (default: 2.5 % of the scene's larger side).

    Returns
    -------
    (ax, dict of class -> Quiver)
    """
    x, y, heading = (np.asarray(v, dtype=float) for v in (x, y, heading))
    outcome = np.asarray(outcome, dtype=object)
    if ax is None:
        ax = new_axes((9.0, 6.0))
    plot_scene(path, unsafe_set, tube=tube, ax=ax, title=title, legend=False)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    length = arrow if arrow is not None else 0.025 * max(x1 - x0, y1 - y0)
    names, found = np.unique(outcome, return_counts=True)
    counts = counts or dict(zip(names.tolist(), found.tolist(), strict=True))
    order = list(order) if order is not None else sorted(counts, key=lambda c: -counts[c])
    colors = outcome_colors(order)
    handles = {}
    width = 0.0025 if len(x) > 2000 else 0.004
    for name in order:
        keep = outcome == name
        if not keep.any():
            continue
        handles[name] = ax.quiver(x[keep], y[keep], np.cos(heading[keep]) * length,
                                  np.sin(heading[keep]) * length, color=colors[name],
                                  angles="xy", scale_units="xy", scale=1.0, width=width,
                                  alpha=0.85, zorder=4,
                                  label=f"{name} ({counts.get(name, int(keep.sum()))})")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=min(len(handles), 4),
              fontsize=8, frameon=False)
    return ax, handles


def plot_sweep_histograms(columns: dict, *, units: dict | None = None, figsize=(11.0, 3.4)):
    """One histogram per named column (NaN and None left out), side by side.

    ``columns``: name -> array of values (e.g. capture_time, settle_time, jumps);
    integer-valued columns get one bin per integer. Returns (figure, list of axes).
    """
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(columns), squeeze=False)[0]
    for ax, (name, values) in zip(axes, columns.items(), strict=True):
        data = np.asarray([v for v in values if v is not None], dtype=float)
        data = data[np.isfinite(data)]
        unit = (units or {}).get(name, "")
        if data.size == 0:
            ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
        elif np.all(data == np.round(data)) and data.max() - data.min() <= 50:
            edges = np.arange(data.min() - 0.5, data.max() + 1.5)
            ax.hist(data, bins=edges, color="tab:blue", rwidth=0.85)
        else:
            ax.hist(data, bins=min(40, max(5, int(np.sqrt(data.size)))), color="tab:blue")
        ax.set_xlabel(f"{name} [{unit}]" if unit and unit != "-" else name)
        ax.set_ylabel("runs")
        ax.set_title(f"{name}: {data.size} runs" + (f", median {np.median(data):.3g}"
                                                    if data.size else ""), fontsize=9)
        ax.grid(True, linewidth=0.4, alpha=0.5)
    return fig, list(axes)
