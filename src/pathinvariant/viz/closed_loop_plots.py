"""Figures of a closed-loop run, after the paper's Fig. 4: (a) the scene with the plan
and the trajectory coloured by mode, (b) x3, x4 and the distance to the path against
time with the kappa_0 intervals shaded; and an animation of the car.

Every function takes ``ax=None`` (or a figure) and returns its handles.
"""

from __future__ import annotations

import math

import numpy as np

from pathinvariant.car import State
from pathinvariant.viz.scene import (
    add_legend,
    new_axes,
    plot_scene,
    save_figure,
    scene_figsize,
)

__all__ = ["plot_closed_loop_scene", "plot_closed_loop_states", "save_closed_loop_figures",
           "animate_closed_loop", "MODE_COLORS"]

#: the paper's colours: kappa_1 purple, kappa_0 blue
MODE_COLORS = {0: "tab:blue", 1: "tab:purple"}
MODE_LABELS = {0: r"robot under $\kappa_0$", 1: r"robot under $\kappa_1$"}


def _mode_runs(q: np.ndarray):
    """(start, stop, mode) of each run of equal mode (stop exclusive, shares an end)."""
    edges = np.nonzero(np.diff(q) != 0)[0] + 1
    bounds = np.concatenate([[0], edges, [len(q)]])
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        yield int(a), int(b), int(q[a])


def plot_closed_loop_scene(run, ax=None, *, title: str | None = None,
                           trajectory: bool = True):
    """Fig. 4(a): path, tube, obstacles, workspace, plans (dotted), the trajectory
    coloured by mode and the switches marked (``trajectory=False``: the scene and the
    plans only, e.g. for an animation that draws the trajectory as it goes)."""
    setup = run.setup
    if ax is None:
        ax = new_axes(figsize=scene_figsize(setup.scenario))
    x = run.solution.x
    plot_scene(setup.path, setup.unsafe_set, start=setup.x0[:3], tube=setup.tube, ax=ax,
               legend=False, title=title)
    for k, result in enumerate(run.plans):
        if result and result.plan is not None:
            states = result.plan.states
            ax.plot(states[:, State.PX], states[:, State.PY], ":", color="black", lw=1.4,
                    label="motion plan" if k == 0 else None)
    q = run.diagnostics["q"]
    if not trajectory:
        return ax
    seen = set()
    for a, b, mode in _mode_runs(q):
        ax.plot(x[a:b, State.PX], x[a:b, State.PY], "-", color=MODE_COLORS[mode], lw=2.0,
                label=None if mode in seen else MODE_LABELS[mode])
        seen.add(mode)
    jumps = [i for i in run.solution.jump_indices if q[i] != q[i + 1]]  # mode switches
    if len(jumps):
        ax.plot(x[jumps, State.PX], x[jumps, State.PY], "o", mfc="white", mec="black",
                ms=7, label="switch", zorder=5)
    add_legend(ax)
    return ax


def _shade_local(ax, t, q):
    for a, b, mode in _mode_runs(q):
        if mode == 0:
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color=MODE_COLORS[0], alpha=0.12, lw=0)


def plot_closed_loop_states(run, fig=None):
    """Fig. 4(b): heading x3, steering x4 (with its limit) and the distance to the path
    against time; kappa_0 intervals shaded, switches as vertical lines."""
    from matplotlib.figure import Figure

    if fig is None:
        fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    t = run.solution.t
    x = run.solution.x
    q = run.diagnostics["q"]
    limit = run.setup.car.max_steer
    axes[0].plot(t, x[:, State.HEADING], color="tab:green")
    axes[0].set_ylabel(r"$x_3$ [rad]")
    axes[1].plot(t, x[:, State.STEER], color="tab:orange")
    for sign in (1, -1):
        axes[1].axhline(sign * limit, color="tab:red", ls="--", lw=1,
                        label=r"$\pm x_4^{max}$" if sign > 0 else None)
    axes[1].set_ylabel(r"$x_4$ [rad]")
    axes[1].legend(loc="upper right")
    distance = run.diagnostics["distance"]
    axes[2].semilogy(t, np.maximum(distance, 1e-12), color="black")
    tube = run.setup.tube
    rule = run.setup.rule
    axes[2].axhline(rule.leave_distance, color="tab:red", ls="--", lw=1,
                    label=f"$c_0 n_c$ = {rule.leave_distance:.3g} m")
    axes[2].axhline(rule.enter_distance, color="tab:blue", ls="--", lw=1,
                    label=f"$c_{{10}} n_c$ = {rule.enter_distance:.3g} m")
    axes[2].axhline(1e-6, color="0.5", ls=":", lw=1, label="1e-6 m")
    axes[2].set_ylabel("distance to path [m]")
    axes[2].set_xlabel("t [s]")
    axes[2].set_ylim(1e-12, max(10 * float(np.nanmax(distance)), 10 * tube))
    axes[2].legend(loc="upper right", fontsize=8)
    for ax in axes:
        _shade_local(ax, t, q)
        for tj in run.solution.jump_times:
            ax.axvline(tj, color="0.3", lw=0.8)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(r"states; shaded: $\kappa_0$ active, lines: switches")
    return fig, axes


def save_closed_loop_figures(run, folder) -> list[str]:
    """Write ``scene.png`` and ``states.png`` to ``folder``; returns the file names."""
    from pathlib import Path

    folder = Path(folder)
    ax = plot_closed_loop_scene(run, title=run.setup.scenario.name or None)
    save_figure(ax.figure, folder / "scene.png")
    fig, _ = plot_closed_loop_states(run)
    save_figure(fig, folder / "states.png")
    return ["scene.png", "states.png"]


def _car_outline(x1, x2, heading, steer, wheelbase):
    """Body rectangle and front wheel segment of the car at a pose [m]."""
    length, width = 1.3 * wheelbase, 0.6 * wheelbase
    c, s = math.cos(heading), math.sin(heading)
    rear = -0.15 * wheelbase
    corners = np.array([[rear, -width / 2], [rear + length, -width / 2],
                        [rear + length, width / 2], [rear, width / 2], [rear, -width / 2]])
    rot = np.array([[c, -s], [s, c]])
    body = corners @ rot.T + (x1, x2)
    front = np.array([x1 + wheelbase * c, x2 + wheelbase * s])
    wheel = 0.25 * wheelbase * np.array([math.cos(heading + steer), math.sin(heading + steer)])
    return body, np.array([front - wheel, front + wheel])


def animate_closed_loop(run, file, *, fps: int = 15, max_frames: int = 150) -> int:
    """Write an animated GIF of the run: the scene and plans, the trajectory drawn as it
    goes (coloured by mode), the car's outline and the active controller; returns the
    number of frames."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    ax = plot_closed_loop_scene(run, title=run.setup.scenario.name or None, trajectory=False)
    for mode, label in MODE_LABELS.items():  # legend entries for the trail colours
        ax.plot([], [], "-", color=MODE_COLORS[mode], lw=2.0, label=label)
    add_legend(ax)
    fig = ax.figure
    fig.set_dpi(80)  # a GIF of a few MB at most
    t = run.solution.t
    x = run.solution.x
    q = run.diagnostics["q"]
    frames = np.unique(np.linspace(0, len(t) - 1, min(max_frames, len(t))).astype(int))
    wheelbase = run.setup.car.wheelbase
    trails = {mode: ax.plot([], [], "-", color=MODE_COLORS[mode], lw=2.0, zorder=4)[0]
              for mode in MODE_COLORS}
    (body,) = ax.plot([], [], "-", color="black", lw=1.5, zorder=6)
    (wheel,) = ax.plot([], [], "-", color="tab:red", lw=2.5, zorder=7)
    label = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=10,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})

    def draw(i):
        for mode, line in trails.items():  # NaN breaks the line where the mode differs
            keep = q[: i + 1] == mode
            line.set_data(np.where(keep, x[: i + 1, State.PX], np.nan),
                          np.where(keep, x[: i + 1, State.PY], np.nan))
        b, w = _car_outline(x[i, State.PX], x[i, State.PY], x[i, State.HEADING],
                            x[i, State.STEER], wheelbase)
        body.set_data(b[:, 0], b[:, 1])
        body.set_color(MODE_COLORS[int(q[i])])
        wheel.set_data(w[:, 0], w[:, 1])
        name = r"$\kappa_0$ (local)" if q[i] == 0 else r"$\kappa_1$ (plan + pure pursuit)"
        label.set_text(f"t = {t[i]:5.2f} s   {name}")
        return (*trails.values(), body, wheel, label)

    animation = FuncAnimation(fig, draw, frames=frames, blit=False)
    animation.save(str(file), writer=PillowWriter(fps=fps))
    return len(frames)
