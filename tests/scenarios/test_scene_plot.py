"""viz.scene: handles returned, the drawn geometry matches the scenario."""

import numpy as np
import pytest

from pathinvariant.scenarios import load_scenario

pytest.importorskip("matplotlib")


def test_plot_scenario_returns_handles_with_the_scene():
    from pathinvariant.viz.scene import new_axes, plot_scenario

    scenario = load_scenario("paper-circle-center")
    ax = new_axes()
    handles = plot_scenario(scenario, ax=ax, tube=0.2)
    assert handles.ax is ax
    assert len(handles.obstacles) == 4
    np.testing.assert_allclose(handles.obstacles[0].get_xy(), (1.0, 0.0))
    assert (handles.obstacles[0].get_width(), handles.obstacles[0].get_height()) == (0.2, 0.2)
    xy = handles.path.get_xydata()
    np.testing.assert_allclose(np.hypot(xy[:, 0], xy[:, 1]), 1.5, atol=1e-12)
    # the tube band: an outer ring at radius 1.5 + 0.2 and a hole at 1.5 - 0.2
    band = handles.tube.get_path()
    starts = list(np.flatnonzero(band.codes == band.MOVETO)) + [len(band.codes)]
    rings = [band.vertices[a:b] for a, b in zip(starts[:-1], starts[1:], strict=True)]
    assert len(rings) == 2
    radii = sorted(np.hypot(r[:, 0], r[:, 1]).mean() for r in rings)
    assert radii == pytest.approx([1.3, 1.7], abs=2e-3)
    for ring in rings:
        radius = np.hypot(ring[:, 0], ring[:, 1])
        assert np.ptp(radius) < 5e-3
    assert handles.workspace.get_width() == 7.0 and handles.workspace.get_height() == 4.0
    assert handles.start is not None
    assert ax.get_xlim()[0] < -3.5 and ax.get_xlim()[1] > 3.5


def test_plot_scene_without_ax_makes_an_agg_figure(tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from pathinvariant.viz.scene import plot_scene, save_figure

    scenario = load_scenario("paper-sinusoid")
    handles = plot_scene(scenario.build_path(), scenario.build_unsafe_set(),
                         start=scenario.initial_state_vector())
    assert isinstance(handles.ax.figure.canvas, FigureCanvasAgg)
    assert handles.tube is None
    save_figure(handles.ax.figure, tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 10_000
