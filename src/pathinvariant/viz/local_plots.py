"""Figures of a local run, after the paper's Fig. 3.

(a) x-y: the path and the robot's output converging to it; (b) xi(t): the transverse
coordinates reaching 0 and staying there (invariance); (c) eta2 against its reference
with the barrier level delta; (d) the speed v_r + x5 with eta2 (equal on the path when
|sigma'| = 1). Every function takes ``ax=None`` and returns its handles.
"""

from __future__ import annotations

import numpy as np

from pathinvariant.car import State
from pathinvariant.viz.scene import new_axes, plot_path, plot_tube, save_figure

__all__ = [
    "plot_local_xy",
    "plot_local_xi",
    "plot_local_eta",
    "plot_local_speed",
    "plot_local_overview",
    "save_local_figures",
]

ROBOT_COLOR = "tab:red"


def plot_local_xy(run, controller, ax=None, *, tube: float | None = None):
    """(a) The path (green dashed), the tube, the start and the robot's output y(t)."""
    ax = new_axes((6.0, 5.0)) if ax is None else ax
    x = run.solution.x
    if tube is not None:
        plot_tube(controller.path, tube, ax=ax)
    plot_path(controller.path, ax=ax, label=r"desired path $\gamma$")
    (line,) = ax.plot(x[:, State.PX], x[:, State.PY], color=ROBOT_COLOR, linewidth=1.6,
                      label="robot's path")
    ax.plot(x[0, State.PX], x[0, State.PY], "o", color=ROBOT_COLOR, label="start")
    ax.set_xlabel(r"$x_1$ [m]")
    ax.set_ylabel(r"$x_2$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(r"$\kappa_\xi$: finite-time convergence to the path")
    return line


def plot_local_xi(run, ax=None, *, log: bool = False):
    """(b) xi1, xi2, xi3 against t (``log``: |xi| on a log scale, shows settling)."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    t = run.solution.t
    lines = []
    for i, xi in enumerate(run.diagnostics.xi):
        y = np.abs(xi) if log else xi
        lines += ax.plot(t, y, linewidth=1.4, label=rf"$\xi_{i + 1}$" if not log
                         else rf"$|\xi_{i + 1}|$")
    if log:
        ax.set_yscale("log")
        ax.set_ylim(bottom=1e-16)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\xi$")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(r"$\kappa_\xi$: the path is forward invariant")
    return lines


def plot_local_eta(run, controller, ax=None):
    """(c) eta2 against its reference eta2_ref, and the barrier level delta."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    t = run.solution.t
    delta = controller.speed_filter.barrier_delta
    ref = np.broadcast_to(run.diagnostics.reference[0], t.shape)
    lines = ax.plot(t, ref, "--", color="tab:green", linewidth=1.4,
                    label=r"$\eta_2^{\mathrm{ref}}$")
    lines += ax.plot(t, run.diagnostics.eta[1], color="tab:blue", linewidth=1.6,
                     label=r"$\eta_2$")
    lines.append(ax.axhline(delta, color="tab:red", linestyle=":", linewidth=1.2,
                            label=rf"barrier $\delta = {delta:g}$"))
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\eta_2$ [path units / s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(r"the barrier keeps $\eta_2 \geq \delta > 0$")
    return lines


def plot_local_speed(run, controller, ax=None):
    """(d) the robot's speed v_r + x5 and eta2 |sigma'| (equal on the path)."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    t, x = run.solution.t, run.solution.x
    speed = controller.nominal_speed + x[:, State.SPEED_OFFSET]
    eta1, eta2, _ = run.diagnostics.eta
    along = np.asarray(eta2) * np.asarray(controller.path.speed(eta1))
    lines = ax.plot(t, speed, color="tab:red", linewidth=1.6, label=r"$v_r + x_5$ [m/s]")
    lines += ax.plot(t, along, "--", color="tab:blue", linewidth=1.2,
                     label=r"$\eta_2 |\sigma'(\eta_1)|$ [m/s]")
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("speed [m/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(r"on the path the speed is $\eta_2 |\sigma'|$, never 0")
    return lines


def plot_local_overview(run, controller, *, tube: float | None = None):
    """The four panels of Fig. 3 in one figure; returns the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 2)
    plot_local_xy(run, controller, axes[0, 0], tube=tube)
    plot_local_xi(run, axes[0, 1])
    plot_local_eta(run, controller, axes[1, 0])
    plot_local_speed(run, controller, axes[1, 1])
    return fig


def save_local_figures(run, controller, folder, *, tube: float | None = None) -> list[str]:
    """Write local_xy.png, local_xi.png, local_xi_log.png, local_eta2.png,
    local_speed.png and local_overview.png into ``folder``; returns the file names."""
    from pathlib import Path

    folder = Path(folder)
    figures = {
        "local_xy.png": lambda: plot_local_xy(run, controller, tube=tube).axes.figure,
        "local_xi.png": lambda: plot_local_xi(run)[0].axes.figure,
        "local_xi_log.png": lambda: plot_local_xi(run, log=True)[0].axes.figure,
        "local_eta2.png": lambda: plot_local_eta(run, controller)[0].axes.figure,
        "local_speed.png": lambda: plot_local_speed(run, controller)[0].axes.figure,
        "local_overview.png": lambda: plot_local_overview(run, controller, tube=tube),
    }
    for name, make in figures.items():
        save_figure(make(), folder / name)
    return list(figures)
