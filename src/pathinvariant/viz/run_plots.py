"""Figures and animation of a run of Algorithm 1 (:class:`pathinvariant.pipeline.Run`,
in memory or read back from an output folder): one set for every start.

- Fig. 4 of the paper, for any run: (a) ``scene.png``, the scene with the plans and the
  trajectory coloured by mode; (b) ``states.png``, heading x3 (wrapped to (-pi, pi]),
  steering x4 and the distance to the path against time, kappa_0 intervals shaded;
- Fig. 3 of the paper, for any run with kappa_0 time: ``local_*.png``, the x-y panel,
  xi(t), eta2 against its reference and the barrier, and the speed;
- ``animation.gif``: the car driving, the trail coloured by mode.

Every plotting function takes ``ax=None`` (or a figure) and returns its handles; they
read only the run's table, plans, scenario and setup.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pathinvariant.viz.scene import (
    add_legend,
    new_axes,
    plot_path,
    plot_plan_legs,
    plot_scene,
    plot_tube,
    save_figure,
    scene_figsize,
)

__all__ = ["plot_run", "plot_run_scene", "plot_run_states", "plot_local_overview",
           "save_run_figures", "animate_run", "MODE_COLORS"]

#: the paper's colours: kappa_1 purple, kappa_0 blue; the terminal phase green
MODE_COLORS = {0: "tab:blue", 1: "tab:purple", 2: "tab:green"}
MODE_LABELS = {0: r"robot under $\kappa_0$", 1: r"robot under $\kappa_1$",
               2: r"stopping at the end ($\kappa_{end}$)"}
ROBOT_COLOR = "tab:red"


def _mode_runs(q: np.ndarray):
    """(start, stop, mode) of each run of equal mode (stop exclusive)."""
    edges = np.nonzero(np.diff(q) != 0)[0] + 1
    bounds = np.concatenate([[0], edges, [len(q)]])
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        yield int(a), int(b), int(q[a])


def _switch_rows(table) -> np.ndarray:
    """Indices of the pre-jump samples of the mode switches."""
    q = table["q"]
    return np.flatnonzero((np.diff(table["j"]) > 0) & (np.diff(q) != 0))


def _title(run) -> str | None:
    return run.scenario.name or None


def plot_run_scene(run, ax=None, *, title: str | None = None, trajectory: bool = True):
    """Fig. 4(a): path, tube, obstacles, workspace, plans (dotted), the trajectory
    coloured by mode and the switches marked (``trajectory=False``: the scene and the
    plans only, e.g. for an animation that draws the trajectory as it goes)."""
    setup, table = run.setup, run.table
    if ax is None:
        ax = new_axes(figsize=scene_figsize(run.scenario))
    plot_scene(setup.path, setup.unsafe_set, start=setup.x0[:3], tube=setup.tube, ax=ax,
               legend=False, title=title)
    reversed_yet = False  # one legend entry per kind of line
    for k, states in enumerate(run.plan_states):  # reverse legs dashed orange
        plot_plan_legs(states, ax, label="motion plan" if k == 0 else None,
                       reverse_label=None if reversed_yet else "motion plan, reversing")
        reversed_yet = reversed_yet or (states.shape[1] > 4 and bool(np.any(states[:, 4] < 0)))
    if not trajectory:
        return ax
    x1, x2, q = table["x1"], table["x2"], table["q"].astype(int)
    seen = set()
    for a, b in ((a, b) for a, b, _ in _mode_runs(q)):
        mode = int(q[a])
        ax.plot(x1[a:b + 1], x2[a:b + 1], "-", color=MODE_COLORS[mode], lw=2.0,
                label=None if mode in seen else MODE_LABELS[mode])
        seen.add(mode)
    switches = _switch_rows(table)
    if len(switches):
        ax.plot(x1[switches], x2[switches], "o", mfc="white", mec="black", ms=7,
                label="switch", zorder=5)
    m = run.metrics
    if m.distance_at_rest is not None:
        state = "at rest" if m.stopped_at_end else "not yet at rest"
        ax.plot(x1[-1], x2[-1], "s", color=MODE_COLORS[2], mec="black", ms=8, zorder=6,
                label=f"{state} at t_end, {m.distance_at_rest:.2g} m from the end")
    add_legend(ax)
    return ax


def _shade_local(ax, t, q):
    for a, b, mode in _mode_runs(q):
        if mode == 0:
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color=MODE_COLORS[0], alpha=0.12, lw=0)


def _wrapped(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi], with NaN where the wrap jumps (no vertical lines)."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)
    jumps = np.flatnonzero(np.abs(np.diff(wrapped)) > np.pi)
    return np.insert(wrapped, jumps + 1, np.nan), jumps


def _log_floor(values: np.ndarray) -> float:
    """A lower limit for a log axis that shows the smallest positive value."""
    positive = values[np.isfinite(values) & (values > 0)]
    smallest = float(positive.min()) if positive.size else 1e-12
    return 10.0 ** math.floor(math.log10(max(smallest, 1e-300)))


def plot_run_states(run, fig=None):
    """Fig. 4(b): heading x3 (wrapped to (-pi, pi]), steering x4 (with its limit) and
    the distance to the path against time; kappa_0 intervals shaded, jumps as vertical
    lines, the switching levels named in the legend."""
    from matplotlib.figure import Figure

    if fig is None:
        fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    table = run.table
    t, q = table["t"], table["q"].astype(int)
    limit = run.setup.car.max_steer
    heading, jumps = _wrapped(table["x3"])
    axes[0].plot(np.insert(t, jumps + 1, np.nan), heading, color="tab:green")
    axes[0].set_ylabel(r"$x_3$ [rad]")
    axes[0].set_ylim(-math.pi * 1.05, math.pi * 1.05)
    axes[0].set_yticks([-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi],
                       [r"$-\pi$", r"$-\pi/2$", "0", r"$\pi/2$", r"$\pi$"])
    axes[1].plot(t, table["x4"], color="tab:orange")
    for sign in (1, -1):
        axes[1].axhline(sign * limit, color="tab:red", ls="--", lw=1,
                        label=rf"steering limit $\pm${limit:g} rad" if sign > 0 else None)
    axes[1].set_ylabel(r"$x_4$ [rad]")
    axes[1].legend(loc="upper right", fontsize=8)
    distance = table["distance"]
    floor = _log_floor(distance)
    axes[2].semilogy(t, np.maximum(distance, floor), color="black")
    rule = run.setup.rule
    axes[2].axhline(rule.leave_distance, color="tab:red", ls="--", lw=1,
                    label=rf"leave $\kappa_0$ at {rule.leave_distance:.3g} m ($c_0 n_c$)")
    axes[2].axhline(rule.enter_distance, color="tab:blue", ls="--", lw=1,
                    label=rf"enter $\kappa_0$ at {rule.enter_distance:.3g} m ($c_{{10}} n_c$)")
    axes[2].axhline(1e-6, color="0.5", ls=":", lw=1, label="on the path: 1e-6 m")
    axes[2].set_ylabel("distance to path [m]")
    axes[2].set_xlabel("t [s]")
    top = max(float(np.nanmax(distance)), run.setup.tube)
    axes[2].set_ylim(floor / 2, 10 * top)
    axes[2].legend(loc="upper right", fontsize=8)
    jump_times = t[np.flatnonzero(np.diff(table["j"]) > 0)]
    for ax in axes:
        _shade_local(ax, t, q)
        for tj in jump_times:
            ax.axvline(tj, color="0.3", lw=0.8)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(r"states; shaded: $\kappa_0$ active, lines: jumps")
    return fig, axes


# -- Fig. 3: kappa_0 -------------------------------------------------------------------


def _finish(ax, ylabel: str, title: str, *, xlabel: str = "t [s]") -> None:
    """Labels, grid, legend and title of a Fig. 3 panel."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)


def _local_rows(run) -> np.ndarray:
    return run.table["q"].astype(int) == 0


def plot_local_xy(run, ax=None):
    """(a) The path, the tube, the start and the robot's output y(t) under kappa_0."""
    ax = new_axes((6.0, 5.0)) if ax is None else ax
    table, setup = run.table, run.setup
    local = _local_rows(run)
    plot_tube(setup.path, setup.tube, ax=ax)
    plot_path(setup.path, ax=ax, label=r"desired path $\gamma$")
    x1 = np.where(local, table["x1"], np.nan)
    x2 = np.where(local, table["x2"], np.nan)
    (line,) = ax.plot(x1, x2, color=ROBOT_COLOR, linewidth=1.6, label=r"robot under $\kappa_0$")
    first = int(np.argmax(local))
    ax.plot(x1[first], x2[first], "o", color=ROBOT_COLOR, label=r"$\kappa_0$ takes over")
    ax.set_aspect("equal", adjustable="datalim")
    _finish(ax, r"$x_2$ [m]", r"$\kappa_\xi$: finite-time convergence to the path",
            xlabel=r"$x_1$ [m]")
    return line


def plot_local_xi(run, ax=None, *, log: bool = False):
    """(b) xi1, xi2, xi3 under kappa_0 against t (``log``: |xi| on a log scale)."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    table = run.table
    local = _local_rows(run)
    lines = []
    for i in range(3):
        xi = np.where(local, table[f"xi{i + 1}"], np.nan)
        y = np.abs(xi) if log else xi
        lines += ax.plot(table["t"], y, linewidth=1.4,
                         label=rf"$|\xi_{i + 1}|$" if log else rf"$\xi_{i + 1}$")
    if log:
        ax.set_yscale("log")
        magnitudes = np.abs(np.column_stack([table[f"xi{i + 1}"][local] for i in range(3)]))
        ax.set_ylim(bottom=_log_floor(magnitudes.ravel()) / 2)
    _finish(ax, r"$\xi$", r"$\kappa_\xi$: the path is forward invariant")
    return lines


def plot_local_eta(run, ax=None):
    """(c) eta2 against its reference eta2_ref, and the barrier level delta."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    table = run.table
    local = _local_rows(run)
    t = table["t"]
    delta = run.setup.local_controller.speed_filter.barrier_delta
    lines = ax.plot(t, table["eta2_ref"], "--", color="tab:green", linewidth=1.4,
                    label=r"$\eta_2^{\mathrm{ref}}$")
    lines += ax.plot(t, np.where(local, table["eta2"], np.nan), color="tab:blue",
                     linewidth=1.6, label=r"$\eta_2$")
    lines.append(ax.axhline(delta, color="tab:red", linestyle=":", linewidth=1.2,
                            label=rf"barrier $\delta = {delta:g}$"))
    _finish(ax, r"$\eta_2$ [path units / s]", r"the barrier keeps $\eta_2 \geq \delta > 0$")
    return lines


def plot_local_speed(run, ax=None):
    """(d) the robot's speed v_r + x5 and eta2 |sigma'(eta1)| (equal on the path)."""
    ax = new_axes((6.0, 4.0)) if ax is None else ax
    table = run.table
    local = _local_rows(run)
    t = table["t"]
    path = run.setup.path
    with np.errstate(all="ignore"):
        along = table["eta2"] * np.asarray(path.speed(np.nan_to_num(table["eta1"])))
    lines = ax.plot(t, table["v"], color="tab:red", linewidth=1.6, label=r"$v_r + x_5$ [m/s]")
    lines += ax.plot(t, np.where(local, along, np.nan), "--", color="tab:blue", linewidth=1.2,
                     label=r"$\eta_2 |\sigma'(\eta_1)|$ [m/s]")
    ax.axhline(0.0, color="black", linewidth=0.6)
    _shade_local(ax, t, table["q"].astype(int))
    _finish(ax, "speed [m/s]", r"on the path the speed is $\eta_2 |\sigma'|$, never 0")
    return lines


def plot_local_overview(run, fig=None):
    """The four panels of Fig. 3 in one figure; returns the figure."""
    from matplotlib.figure import Figure

    if fig is None:
        fig = Figure(figsize=(12.0, 9.0), layout="constrained")
    axes = fig.subplots(2, 2)
    plot_local_xy(run, axes[0, 0])
    plot_local_xi(run, axes[0, 1])
    plot_local_eta(run, axes[1, 0])
    plot_local_speed(run, axes[1, 1])
    return fig


# -- one entry point -----------------------------------------------------------------


def plot_run(run, kind: str = "scene", ax=None):
    """``scene`` (Fig. 4(a)), ``states`` (Fig. 4(b)) or ``local`` (Fig. 3)."""
    if kind == "scene":
        return plot_run_scene(run, ax, title=_title(run))
    if kind == "states":
        return plot_run_states(run, ax)
    if kind == "local":
        if not _local_rows(run).any():
            raise ValueError("kind = 'local': this run never used kappa_0")
        return plot_local_overview(run, ax)
    raise ValueError(f"kind = {kind!r}: expected 'scene', 'states' or 'local'")


def save_run_figures(run, folder, progress=None) -> list[str]:
    """Write the figures of the run to ``folder``: scene.png and states.png, and for a
    run with kappa_0 time the Fig. 3 panels local_*.png. ``progress(name)`` is called
    before each figure. Returns the file names."""
    folder = Path(folder)
    figures = {
        "scene.png": lambda: plot_run_scene(run, title=_title(run)).figure,
        "states.png": lambda: plot_run_states(run)[0],
    }
    if _local_rows(run).any():
        figures.update({
            "local_xy.png": lambda: plot_local_xy(run).axes.figure,
            "local_xi.png": lambda: plot_local_xi(run)[0].axes.figure,
            "local_xi_log.png": lambda: plot_local_xi(run, log=True)[0].axes.figure,
            "local_eta2.png": lambda: plot_local_eta(run)[0].axes.figure,
            "local_speed.png": lambda: plot_local_speed(run)[0].axes.figure,
            "local_overview.png": lambda: plot_local_overview(run),
        })
    for name, make in figures.items():
        if progress is not None:
            progress(name)
        save_figure(make(), folder / name)
    return list(figures)


# -- animation -------------------------------------------------------------------------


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


def animate_run(run, file, *, fps: int = 15, max_frames: int = 150, progress=None) -> int:
    """Write an animated GIF of the run: the scene and plans, the trajectory drawn as it
    goes (coloured by mode), the car's outline and the active controller.

    The static scene is rendered once; each frame restores it and draws only the
    moving artists (blitting), so a frame costs a few milliseconds. ``progress(k, n)``
    is called after each frame. Returns the number of frames.
    """
    from PIL import Image

    table = run.table
    ax = plot_run_scene(run, title=_title(run), trajectory=False)
    present = set(table["q"].astype(int).tolist())
    for mode, label in MODE_LABELS.items():  # legend entries for the trail colours
        if mode in present:
            ax.plot([], [], "-", color=MODE_COLORS[mode], lw=2.0, label=label)
    add_legend(ax)
    fig = ax.figure
    fig.set_dpi(80)  # a GIF of a few MB at most
    t, q = table["t"], table["q"].astype(int)
    x1, x2, x3, x4 = (table[f"x{i}"] for i in range(1, 5))
    frames = np.unique(np.linspace(0, len(t) - 1, min(max_frames, len(t))).astype(int))
    wheelbase = run.setup.car.wheelbase
    trails = {mode: ax.plot([], [], "-", color=MODE_COLORS[mode], lw=2.0, zorder=4,
                            animated=True)[0] for mode in MODE_COLORS}
    (body,) = ax.plot([], [], "-", color="black", lw=1.5, zorder=6, animated=True)
    (wheel,) = ax.plot([], [], "-", color="tab:red", lw=2.5, zorder=7, animated=True)
    label = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=10,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0}, animated=True)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k, i in enumerate(frames):
        canvas.restore_region(background)
        for mode, line in trails.items():  # NaN breaks the line where the mode differs
            keep = q[: i + 1] == mode
            line.set_data(np.where(keep, x1[: i + 1], np.nan),
                          np.where(keep, x2[: i + 1], np.nan))
        b, w = _car_outline(x1[i], x2[i], x3[i], x4[i], wheelbase)
        body.set_data(b[:, 0], b[:, 1])
        body.set_color(MODE_COLORS[int(q[i])])
        wheel.set_data(w[:, 0], w[:, 1])
        name = r"$\kappa_0$ (local)" if q[i] == 0 else r"$\kappa_1$ (plan + pure pursuit)"
        label.set_text(f"t = {t[i]:5.2f} s   {name}")
        for artist in (*trails.values(), body, wheel, label):
            ax.draw_artist(artist)
        rgba = np.asarray(canvas.buffer_rgba())
        images.append(Image.fromarray(rgba[..., :3].copy()).quantize(
            colors=64, method=Image.Quantize.MEDIANCUT))
        if progress is not None:
            progress(k + 1, len(frames))
    images[0].save(file, save_all=True, append_images=images[1:],
                   duration=int(round(1000 / fps)), loop=0, optimize=False)
    return len(frames)
