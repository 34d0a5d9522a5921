"""One pipeline for every start: `pathinvariant.run(scenario) -> Run`, Lemma 1's claims
through it, the typed metrics and the whole-run verdict."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import pathinvariant as pi
from pathinvariant.analysis.metrics import COLUMNS, Metrics, final_window_start
from pathinvariant.car import Car, State
from pathinvariant.control import LocalController
from pathinvariant.control.lemma1 import check_lemma1, extended_start
from pathinvariant.paths import Circle
from pathinvariant.scenarios import Scenario, ScenarioError, load_scenario
from pathinvariant.supervisor import ClosedLoop

CAR = Car(0.3, 0.6)
EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


def _circle(x1, heading, **sections):
    """A unit circle with eta2_ref = sin(t) (the paper's Fig. 3 set-up)."""
    data = {"car": {"wheelbase": 0.3, "max_steer": 0.6},
            "path": {"type": "circle", "radius": 1.0},
            "workspace": {"x": [-2.5, 2.5], "y": [-2.5, 2.5]},
            "initial_state": {"position": [x1, 0.0], "heading": heading},
            "local_controller": {"nominal_speed": 1.0, "eta2_reference": "sin(t)",
                                 "tube": 0.4},
            "supervisor": {"c0": 0.9, "c10": 0.5},
            "planner": {"target_distance": 0.05},
            "simulation": {"duration": 3.0}}
    for key, value in sections.items():
        data[key] = {**data.get(key, {}), **value}
    return Scenario.from_dict(data)


def test_a_lemma1_start_and_a_far_start_run_through_the_same_system():
    near = pi.run(_circle(1.0, math.pi / 2, initial_state={"steer": math.atan(0.3)}))
    far = pi.run(_circle(2.2, math.pi / 2, simulation={"duration": 25.0}))
    assert type(near.setup.system) is type(far.setup.system) is ClosedLoop
    assert type(near) is type(far) is pi.Run
    assert list(near.table) == list(far.table) == list(COLUMNS)
    # Theorem 1: a start that meets Lemma 1 begins in kappa_0 and never jumps
    assert near.metrics.initial_mode == "kappa_0" and near.metrics.jumps == 0
    assert near.metrics.capture_time == 0.0 and near.plans == ()
    assert far.metrics.initial_mode == "kappa_1" and far.metrics.mode_switches == 1
    assert far.plans[0].jump is None and far.plans[0].index == 0
    assert far.metrics.capture_time == far.metrics.switches_into_local[0] > 0
    assert far.success and far.metrics.converged


def test_invariance_barrier_and_speed_for_60_s_from_the_path():
    """Lemma 1: started on the path it stays (<= 1e-9 m) for 60 s under eta2_ref = sin(t);
    eta2 >= delta and v_r + x5 > 0 throughout (kappa_0 held at 100 Hz)."""
    run = pi.run(_circle(1.0, math.pi / 2, initial_state={"steer": math.atan(0.3)},
                         simulation={"duration": 60.0}))
    m, table = run.metrics, run.table
    assert m.termination_cause == "t_end" and table["t"][-1] == 60.0 and m.jumps == 0
    assert table["distance"].max() <= 1e-9
    assert table["eta2"].min() >= 0.02 - 1e-9
    assert table["eta2"].min() <= 0.021  # the barrier is what holds eta2 up (sin(t) < 0)
    assert m.min_eta2_local == pytest.approx(table["eta2"].min())
    assert table["v"].min() > 0 and m.min_speed_local > 0
    assert m.qp_infeasible_samples == 0 and m.singular_samples == 0
    assert m.non_finite_inputs == 0 and m.converged and run.success


def test_finite_time_settling_versus_linear_decay_with_an_adaptive_integrator():
    """From inside the tube xi reaches <= 1e-9 in finite time and stays; the linear law
    (alpha = 1) is still far from 0 then. The adaptive integrator copes with the
    non-Lipschitz powers: no NaN, no step below 1e-9 s."""
    runs = {}
    for alpha in (0.9, 1.0):
        runs[alpha] = pi.run(_circle(1.2, math.pi / 2,
                                     local_controller={"alpha": alpha},
                                     simulation={"duration": 6.5, "integrator": "adaptive",
                                                 "rtol": 1e-10, "atol": 1e-12,
                                                 "output_dt": None}))
    ft, lin = runs[0.9], runs[1.0]
    assert ft.metrics.initial_mode == "kappa_0" and ft.metrics.jumps == 0
    assert np.isfinite(ft.solution.x).all()
    assert np.diff(ft.solution.t).min() >= 1e-9 and ft.solution.t.size < 20000
    xi = np.abs(np.column_stack([ft.table[f"xi{i}"] for i in (1, 2, 3)])).max(axis=1)
    settle = ft.table["t"][np.flatnonzero(xi > 1e-9)[-1] + 1]
    assert settle < 5.5
    late = lin.table["t"] >= settle
    assert np.abs(lin.table["xi1"][late]).min() >= 1e-7


def test_lemma1_hypotheses_are_named_when_they_fail():
    k = LocalController(CAR, Circle(1.0), 1.0, reference="sin(t)")
    outside = extended_start([1.5, 0.0, math.pi / 2, 0.0])
    backwards = extended_start([1.1, 0.0, -math.pi / 2, 0.0])
    assert {h.name for h in check_lemma1(k, outside, 0.4) if not h.holds} == {"tube"}
    failed = {h.name for h in check_lemma1(k, backwards, 0.4) if not h.holds}
    assert failed == {"heading", "speed", "barrier"}  # eta2 < 0: b > 0 and psi1 > 0
    # eta2 = 0.03 > delta but falling fast (psi1 > 0): outside the barrier's set S2
    falling = extended_start([1.3, 0.0, math.asin(0.039), -0.5])
    failed = {h.name: h for h in check_lemma1(k, falling, 0.4) if not h.holds}
    assert list(failed) == ["barrier"]
    assert "psi1 = -eta3 + c1 (delta - eta2) = 1.39583 must be <= 0" in failed["barrier"].message


def test_a_start_outside_lemma1_begins_in_kappa_1():
    # on the path heading the wrong way: the same system starts with a plan
    run = pi.run(_circle(1.0, -math.pi / 2, simulation={"duration": 15.0}))
    assert run.metrics.initial_mode == "kappa_1" and run.plans[0].result
    assert not all(h.holds for h in run.setup.lemma1)


@pytest.mark.parametrize("name", ["paper-local-circle", "local-sinusoid"])
def test_local_builtins_start_in_kappa_0(name):
    run = pi.run(name, duration=2.0)
    assert all(h.holds for h in run.setup.lemma1)
    assert run.metrics.initial_mode == "kappa_0" and run.metrics.jumps == 0


def test_metrics_are_typed_with_units_and_definitions_and_survive_json(tmp_path):
    run = pi.run("paper-circle-outside", duration=12.0)
    described = Metrics.describe()
    assert set(described) == {f.name for f in dataclasses.fields(Metrics)}
    assert all(unit and doc for unit, doc in described.values())
    with pytest.raises(dataclasses.FrozenInstanceError):
        run.metrics.success = False
    run.save(tmp_path / "out", figures=False)
    stored = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert Metrics.from_dict(stored) == run.metrics
    assert stored["timings_s"]["total"] == pytest.approx(run.timings.total)


def test_the_verdict_reads_the_whole_final_window():
    assert final_window_start(0.0, 60.0) == 54.0  # the last 10 %
    assert final_window_start(0.0, 20.0) == 15.0  # at least 5 s
    assert final_window_start(0.0, 3.0) == 0.0  # the whole run when shorter
    # settled at ~8.4 s in a 10 s run: the final window (5..10 s) is not all on the path
    short = pi.run("paper-circle-outside", duration=10.0)
    assert short.metrics.settle_time is not None
    assert short.metrics.settle_time > short.metrics.final_window_start
    assert not short.metrics.converged and not short.success
    assert short.metrics.final_distance <= 1e-6  # the last sample alone would pass


def test_a_residual_around_the_tolerance_fails_at_every_horizon():
    """The issue's ellipse: at 100 Hz the emulated kappa_0's distance oscillates around
    1e-6 m; the verdict no longer depends on where the run stops. The sampled-data
    design (the default) converges there (issue 10)."""
    verdicts = set()
    for duration in (50.0, 55.0, 58.0, 60.0):
        run = pi.run(EXAMPLES / "ellipse-track.yaml", duration=duration,
                     settings={"simulation.integrator": "fixed",
                               "local_controller.sampled": "emulation"})
        verdicts.add(run.metrics.converged)
        assert run.metrics.returns_above_tolerance > 0
        assert run.metrics.max_distance_final_window > 1e-6
    assert verdicts == {False}
    designed = pi.run(EXAMPLES / "ellipse-track.yaml", duration=50.0,
                      settings={"simulation.integrator": "fixed"}).metrics
    assert designed.converged and designed.max_distance_final_window < 1e-7


def test_overrides_are_validated_like_the_file():
    with pytest.raises(ScenarioError, match=r"simulation.duration = -5: expected > 0"):
        pi.run("paper-circle-center", duration=-5.0)
    with pytest.raises(ScenarioError, match=r"supervisor.c0 = 'high'"):
        pi.run("paper-circle-center", settings={"supervisor.c0": "high"})
    with pytest.raises(ScenarioError, match=r"car.max_ster: unknown key; did you mean"):
        pi.run("paper-circle-center", settings={"car.max_ster": 0.5})
    run = pi.run("paper-circle-center", start=(0.5, 0.5, 1.0), seed=7, duration=1.0)
    assert run.scenario.initial_state.position == (0.5, 0.5)
    assert run.scenario.planner.seed == 7 and run.scenario.noise.seed == 7


def test_a_run_folder_reads_back_and_reruns_identically(tmp_path):
    run = pi.run("paper-circle-center", duration=5.0)
    run.save(tmp_path / "a", figures=False)
    back = pi.load_run(tmp_path / "a")
    for name in COLUMNS:
        np.testing.assert_array_equal(back.table[name], run.table[name])
    assert back.metrics == run.metrics and len(back.plan_states) == len(run.plans)
    again = pi.run(tmp_path / "a")
    for name in COLUMNS:
        np.testing.assert_array_equal(again.table[name], run.table[name])


def test_to_dataframe_has_the_trajectory_columns():
    pd = pytest.importorskip("pandas")
    frame = pi.run("paper-local-circle", duration=1.0).to_dataframe()
    assert isinstance(frame, pd.DataFrame) and list(frame.columns) == list(COLUMNS)
    assert frame["q"].dtype.kind == "i"


def test_run_plot_delegates_to_the_figures():
    run = pi.run("paper-circle-outside", duration=12.0)
    ax = run.plot("scene")
    labels = ax.get_legend_handles_labels()[1]
    assert r"robot under $\kappa_0$" in labels and "switch" in labels
    fig, axes = run.plot("states")
    heading = axes[0].get_lines()[0].get_ydata()
    assert np.nanmax(np.abs(heading)) <= math.pi + 1e-12  # wrapped to (-pi, pi]
    legend = [t.get_text() for t in axes[2].get_legend().get_texts()]
    assert any(text.startswith(r"leave $\kappa_0$ at 0.18 m") for text in legend), legend
    assert any(text.startswith(r"enter $\kappa_0$ at 0.1 m") for text in legend), legend
    low = axes[2].get_ylim()[0]
    distance = run.table["distance"]
    assert low <= distance[distance > 0].min() < 1e-12  # the axis follows the data
    run.plot("local")
    with pytest.raises(ValueError, match="kind = 'maps'"):
        run.plot("maps")


def _loop_plan():
    """A plan that comes back to where it was: east to (2, 0), a full loop of radius
    1 m back through (2, 0), then on east to (6, 0)."""
    entry = np.column_stack([np.linspace(0, 2, 100, endpoint=False), np.zeros(100)])
    theta = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    loop = np.column_stack([2 + np.sin(theta), 1 - np.cos(theta)])
    exit_ = np.column_stack([np.linspace(2, 6, 200), np.zeros(200)])
    return np.vstack([entry, loop, exit_])


def test_the_tracker_progress_is_a_state_of_the_closed_loop():
    """s_p flows in the hybrid state: kappa_1 gets it with every call, it never runs back
    along the plan, and on a plan that passes the same point twice it ends at the plan's
    end (the car left the loop instead of circling it)."""
    from types import SimpleNamespace

    from pathinvariant.control.pure_pursuit import PurePursuit
    from pathinvariant.hybrid import simulate
    from pathinvariant.supervisor import GLOBAL, HYBRID_STATE_DIM, Memory, PlanBook, SwitchingRule

    seen = []

    class Recording(PurePursuit):
        def command(self, x, progress=None):
            seen.append(progress)
            return super().command(x, progress)

    points = _loop_plan()
    book = PlanBook(lambda start, index, speed:
                    SimpleNamespace(plan=SimpleNamespace(duration=60.0)),
                    lambda p: Recording(CAR, points, np.full(len(points), 1.0)))
    far_path = Circle(0.5, center=(50.0, 50.0))  # never reached: kappa_1 throughout
    system = ClosedLoop(CAR, far_path, LocalController(CAR, far_path, 1.0), book,
                        SwitchingRule(tube=0.1), 1.0)
    z0 = np.zeros(HYBRID_STATE_DIM)
    z0[Memory.MODE] = GLOBAL
    solution = simulate(system, z0, (0.0, 14.0), integrator="fixed", dt=0.01, max_jumps=0)
    progress = solution.x[:, Memory.PROGRESS]
    assert all(p is not None for p in seen)  # the carried progress, never a global search
    np.testing.assert_allclose(seen[:len(progress) - 1], progress[:-1], atol=1e-12)
    assert np.all(np.diff(progress) >= -1e-12)
    length = book.tracker(z0).length
    assert progress[-1] == pytest.approx(length, abs=0.05)
    assert solution.x[-1, State.PX] > 6.0  # through the loop once, then on east


def test_examples_are_valid_scenarios():
    for name in ("warehouse-loop", "lane-change", "ellipse-track"):
        scenario = load_scenario(EXAMPLES / f"{name}.yaml")
        assert scenario.name == name
