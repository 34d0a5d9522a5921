"""Lemma 1's claims on local runs, the run command, and the local_controller section."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pathinvariant.analysis.local_run import check_lemma1, extended_start, run_local
from pathinvariant.car import Car, State
from pathinvariant.cli import main
from pathinvariant.control import FiniteTimeTransverseLaw, LocalController
from pathinvariant.paths import Circle, Sinusoid
from pathinvariant.scenarios.base import ScenarioError
from pathinvariant.scenarios.scenario import Scenario, load_scenario

CAR = Car(0.3, 0.6)


def _controller(path=None, alpha=0.9, reference="sin(t)"):
    law = FiniteTimeTransverseLaw((27.0, 27.0, 9.0), alpha)
    return LocalController(CAR, path or Circle(1.0), 1.0, reference=reference,
                           transverse_law=law)


def test_invariance_barrier_and_speed_for_60_s_from_the_path():
    """Lemma 1: started on the path, it stays (<= 1e-9 m) for 60 s under eta2_ref = sin(t);
    eta2 >= delta and v_r + x5 > 0 throughout (sampled-data kappa_0 at 100 Hz, RK4)."""
    k = _controller()
    x0 = np.array([1.0, 0.0, math.pi / 2, math.atan(CAR.wheelbase / 1.0), 0.0, 0.0])
    assert all(h.holds for h in check_lemma1(k, x0, 0.4))
    run = run_local(k, x0, 60.0, tube=0.4, integrator="fixed", dt=0.01, output_dt=0.01)
    assert run.metrics["termination_cause"] == "t_end" and run.solution.t[-1] == 60.0
    assert run.distance.max() <= 1e-9
    eta2 = np.asarray(run.diagnostics.eta[1])
    assert eta2.min() >= 0.02 - 1e-9
    assert eta2.min() <= 0.021  # the barrier is what holds eta2 up (sin(t) < 0)
    speed = k.nominal_speed + run.solution.x[:, State.SPEED_OFFSET]
    assert speed.min() > 0
    assert np.isfinite(run.solution.x).all() and np.isfinite(run.diagnostics.u1).all()
    assert run.metrics["qp_infeasible_steps"] == 0 and run.metrics["singular_steps"] == 0


def test_finite_time_settling_versus_linear_decay_with_an_adaptive_integrator():
    """From inside the tube xi reaches <= 1e-9 in finite time and stays; the linear law
    (alpha = 1) is still far from 0 then. The adaptive integrator copes with the
    non-Lipschitz powers: it finishes, no NaN, and no step below 1e-9 s."""
    x0 = np.array([1.2, 0.0, math.pi / 2, 0.0, 0.0, 0.0])
    runs = {}
    for alpha in (0.9, 1.0):
        runs[alpha] = run_local(_controller(alpha=alpha), x0, 6.5, tube=0.4, rtol=1e-10,
                                atol=1e-12, output_dt=None)
    ft, lin = runs[0.9], runs[1.0]
    assert ft.metrics["termination_cause"] == "t_end"
    assert np.isfinite(ft.solution.x).all()
    steps = np.diff(ft.solution.t)
    assert steps.min() >= 1e-9 and ft.solution.t.size < 20000
    t = ft.solution.t
    xi_ft = np.abs(np.asarray(ft.diagnostics.xi)).max(axis=0)
    settled = np.flatnonzero(xi_ft > 1e-9)
    settle_time = t[settled[-1] + 1]
    assert settle_time < 5.5  # settles, and stays settled to the end
    late = lin.solution.t >= settle_time
    assert np.abs(np.asarray(lin.diagnostics.xi[0])[late]).min() >= 1e-7


def test_sinusoid_with_a_speed_reference_in_metres_per_second():
    path = Sinusoid(1.0, 1.0, x_range=(0.0, 25.0))
    k = LocalController(CAR, path, 0.5, reference=None,
                        transverse_law=FiniteTimeTransverseLaw((27.0, 27.0, 9.0), 0.9))
    x0 = np.array([1.0, math.sin(1.0) + 0.1, 0.5, 0.0, 0.0, 0.0])
    run = run_local(k, x0, 12.0, tube=0.35, integrator="fixed", dt=0.01)
    assert run.success, run.metrics  # settled within capture_tolerance = 1e-6 m
    # kappa_0 sampled at 100 Hz on a path of varying curvature: a floor near 1e-7 m
    assert run.metrics["final_distance"] <= 1e-6
    speed = k.nominal_speed + run.solution.x[:, State.SPEED_OFFSET]
    assert np.abs(speed[run.solution.t > 6] - 0.5).max() <= 0.05  # tracks 0.5 m/s


def test_lemma1_hypotheses_are_named_when_they_fail():
    k = _controller()
    outside = extended_start([1.5, 0.0, math.pi / 2, 0.0], 1.0)
    backwards = extended_start([1.1, 0.0, -math.pi / 2, 0.0], 1.0)
    failed = {h.name for h in check_lemma1(k, outside, 0.4) if not h.holds}
    assert failed == {"tube"}
    failed = {h.name for h in check_lemma1(k, backwards, 0.4) if not h.holds}
    assert failed == {"heading", "speed", "barrier"}  # eta2 < 0: b > 0 and psi1 > 0


def _write(tmp_path, text):
    file = tmp_path / "s.yaml"
    file.write_text(text)
    return str(file)


BASE = """
car: {wheelbase: 0.3, max_steer: 0.6}
path: {type: circle, radius: 1.0}
initial_state: {position: [%s, 0.0], heading: %s}
local_controller: {nominal_speed: 1.0, eta2_reference: "sin(t)", tube: 0.4}
simulation: {duration: 3.0, integrator: fixed, dt: 0.01}
"""


def test_run_command_writes_metrics_trajectory_and_figures(tmp_path):
    out = tmp_path / "out"
    code = main(["run", _write(tmp_path, BASE % (1.1, math.pi / 2)), "--out", str(out)])
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("success", "final_distance", "capture_time", "max_distance_after_capture",
                "min_eta2", "min_speed", "max_abs_steer", "steer_limit",
                "qp_infeasible_steps", "wall_time_s"):
        assert key in metrics
    assert code == (0 if metrics["success"] else 1)
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header == "t,x1,x2,x3,x4,x5,x6,distance,xi1,xi2,xi3,eta1,eta2,eta3,u1,u2"
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert rows.shape[1] == 16 and rows[-1, 0] == pytest.approx(3.0)
    assert metrics["min_eta2"] == pytest.approx(rows[:, 12].min())
    for name in ("local_xy.png", "local_xi.png", "local_eta2.png", "local_speed.png",
                 "scenario.yaml"):
        assert (out / name).stat().st_size > 0
    assert Scenario.from_dict(__import__("yaml").safe_load((out / "scenario.yaml").read_text()))


def test_starts_outside_lemma1_go_to_the_closed_loop(tmp_path, capsys):
    # outside the tube, and on the path heading the wrong way: Algorithm 1 starts in
    # kappa_1 (plan + pure pursuit), so run writes the closed-loop outputs
    for x1, heading in ((1.6, math.pi / 2), (1.0, -math.pi / 2)):
        out = tmp_path / f"out_{x1}"
        main(["run", _write(tmp_path, BASE % (x1, heading)), "--out", str(out)])
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["initial_mode"] == "kappa_1"
        header = (out / "trajectory.csv").read_text().splitlines()[0]
        assert header.startswith("t,j,q,x1")
    capsys.readouterr()


def test_builtins_load_and_meet_lemma1():
    for name in ("paper-local-circle", "local-sinusoid"):
        scenario = load_scenario(name)
        car, path = scenario.build_car(), scenario.build_path()
        k = scenario.local_controller.build(car, path)
        x0 = extended_start(scenario.initial_state_vector(), k.nominal_speed)
        tube = scenario.local_controller.resolved_tube(car, path)
        assert all(h.holds for h in check_lemma1(k, x0, tube)), name
    paper = load_scenario("paper-local-circle").local_controller
    assert paper.eta2_reference == "sin(t)" and paper.barrier_delta == 0.02


@pytest.mark.parametrize("section, message", [
    ({"eta2_reference": 1.0, "speed_reference": 1.0},
     "give speed_reference .m/s. or eta2_reference, not both"),
    ({"eta2_reference": "sin(q)"}, r"eta2_reference = 'sin\(q\)': unknown name\(s\) q"),
    ({"speed_reference": "__import__('os')"}, "speed_reference = .*expected a formula in t"),
    ({"gains": {"transverse": [1, 1, 1]}}, r"transverse = \[1, 1, 1\]: expected k1, k2, k3 > 0"),
    ({"alpha": 1.5}, "alpha = 1.5"),
    ({"nominal_speed": 0}, "nominal_speed = 0"),
    ({"barrier_delta": -1}, "barrier_delta = -1"),
])
def test_local_controller_section_errors(section, message):
    data = {"path": {"type": "circle", "radius": 1.0},
            "initial_state": {"position": [1.0, 0.0]}, "local_controller": section}
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict(data)


@pytest.mark.parametrize("simulation, message", [
    ({"integrator": "adaptive", "dt": 0.01}, r"dt = 0.01: only used with integrator: fixed"),
    ({"integrator": "adaptive", "control_rate": 50},
     r"control_rate = 50: only used with integrator: fixed"),
    ({"dt": 0.05, "control_rate": 50}, r"dt = 0.05: at most the control period "
                                        r"1/control_rate = 0.02 s"),
    ({"dt": 0.02}, r"dt = 0.02: at most the control period 1/control_rate = 0.01 s"),
])
def test_simulation_section_errors(simulation, message):
    data = {"path": {"type": "circle", "radius": 1.0},
            "initial_state": {"position": [1.0, 0.0]}, "simulation": simulation}
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict(data)


def test_control_rate_sets_the_sampling_period():
    from pathinvariant.scenarios.simulation_config import SimulationConfig

    assert SimulationConfig().step == 0.01  # fixed-step sampled data at 100 Hz by default
    assert SimulationConfig(control_rate=50).step == pytest.approx(0.02)
    assert SimulationConfig(integrator="adaptive").step is None


def test_simulation_section_maps_onto_simulate_with_two_clocks():
    """simulate_options() is the one mapping; control_rate: 20 alone works (issue 10)."""
    from pathinvariant.scenarios.simulation_config import SimulationConfig

    options = SimulationConfig(control_rate=20).simulate_options()
    assert options == {"integrator": "fixed", "dt": 0.001, "control_period": 0.05,
                       "output_dt": 0.01}
    assert SimulationConfig(control_rate=30, dt=0.002).simulate_options(0.01) == {
        "integrator": "fixed", "dt": 0.002, "control_period": pytest.approx(1 / 30),
        "output_dt": 0.01, "control_delay": 0.01}
    assert SimulationConfig(control_rate=2000).plant_step == pytest.approx(0.0005)
    assert SimulationConfig(integrator="adaptive").simulate_options()["integrator"] == "adaptive"


@pytest.mark.parametrize("rate", [20, 30, 47])
def test_any_control_rate_runs_with_the_default_output_spacing(tmp_path, rate):
    text = BASE.replace("integrator: fixed, dt: 0.01", f"control_rate: {rate}") % (
        1.1, math.pi / 2)
    out = tmp_path / "out"
    main(["run", _write(tmp_path, text), "--out", str(out), "--no-figures"])  # 3 s: not settled
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["termination_cause"] == "t_end"
    assert metrics["samples"] == 301  # 3 s at output_dt = 0.01


def test_closed_loop_flow_equals_the_car_model_with_saturation():
    """LocalClosedLoop's float flow map is Car.extended_rhs (paper eq. (dynamic_car_robot))
    exactly, also at the steering limit where u2 is blocked; flow_map is the continuous
    feedback flow_map_with_input(t, x, feedback(t, x))."""
    from pathinvariant.analysis.local_run import LocalClosedLoop

    k = _controller()
    system = LocalClosedLoop(k, 0.4)
    rng = np.random.default_rng(7)
    states = rng.uniform(-1.0, 1.0, (200, 6))
    states[:, State.STEER] *= CAR.max_steer
    states[::4, State.STEER] = CAR.max_steer  # at the limits: half push outwards
    states[1::4, State.STEER] = -CAR.max_steer
    inputs = rng.uniform(-2.0, 2.0, (200, 2))
    blocked = 0
    for x, u in zip(states, inputs, strict=True):
        got = system.flow_map_with_input(0.0, x, u)
        want = CAR.extended_rhs(x, u[0], u[1], k.nominal_speed)
        assert got.shape == (6,) and got.dtype == float
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)  # libm vs numpy cos: ulps
        assert (got[State.STEER] == 0.0) == (want[State.STEER] == 0.0)
        blocked += got[State.STEER] == 0.0
    assert blocked >= 40
    x = np.array([1.1, 0.05, 1.6, 0.2, 0.1, 0.0])
    np.testing.assert_array_equal(system.flow_map(0.3, x),
                                  system.flow_map_with_input(0.3, x, system.feedback(0.3, x)))


def test_a_start_outside_the_barriers_second_set_is_named():
    # the reviewer's example: eta2 = 0.03 > delta but falling fast (psi1 > 0); from there
    # the high-order barrier cannot keep eta2 >= delta
    car = Car(0.3, 0.6)
    k = LocalController(car, Circle(1.0), 1.0, reference="sin(t)")
    x0 = extended_start([1.3, 0.0, math.asin(0.039), -0.5], 1.0)
    failed = {h.name: h for h in check_lemma1(k, x0, 0.4) if not h.holds}
    assert list(failed) == ["barrier"]
    assert "psi1 = -eta3 + c1 (delta - eta2) = 1.39583 must be <= 0" in failed["barrier"].message
