"""Regression tests on the starts of issue 9, by name (each a replayable
``pathinvariant run SCENARIO --start=...``), and seeded random starts per built-in world.

Class A: no first plan, the start faces the unsafe set closer than the turning radius
(or lies inside the planner's clearance margin); with reverse gear (item 1) the car
backs out. Class C: kappa_0 saturated the steering right after taking over, the fixed-step
integrator pushed |x4| past max_steer and every later plan was refused. Class D: the
switch into kappa_0 happened at about three times the nominal speed and the car left U0
again (three jumps). Class B (the end of an open path) is in test_path_end.py.
"""

import numpy as np
import pytest

from pathinvariant.pipeline import run as run_algorithm_1
from pathinvariant.scenarios import load_scenario
from pathinvariant.sweep.outcome import judge_run
from pathinvariant.sweep.sampling import sample_seed, sample_starts

#: name -> (scenario, start (x, y, heading) [m, m, rad]) as issue 9 lists them
STARTS = {
    "C-sinusoid-1": ("paper-sinusoid", (7.8074, 5.0490, 1.0348)),
    "C-sinusoid-2": ("paper-sinusoid", (15.4393, -2.2371, 3.0899)),
    "C-circle-outside": ("paper-circle-outside", (1.5965, -0.4674, 0.8525)),
    "D-circle-center-1": ("paper-circle-center", (-1.3462, 1.0461, 0.1334)),
    "D-circle-center-2": ("paper-circle-center", (-2.7422, 1.7513, -0.2656)),
    "D-circle-outside": ("paper-circle-outside", (2.9149, -0.7917, 2.2175)),
    # class A, from `pathinvariant sweep paper-circle-center --samples 100 --seed 21
    # --clearance 0.05` on main 11e7a18 (samples 9, 27, 37): the left edge 0.1 m ahead,
    # the top edge 0.2 m ahead, and 0.081 m below box 3 (inside the 0.1 m margin)
    "A-circle-center-left-edge": ("paper-circle-center", (-3.4005, -1.2295, 2.6465)),
    "A-circle-center-top-edge": ("paper-circle-center", (2.5548, 1.7770, 1.1640)),
    "A-circle-center-margin": ("paper-circle-center", (2.9155, -0.0809, 0.3713)),
}

CLASS_A = [name for name in STARTS if name.startswith("A-")]

#: the paper-sinusoid "speed" class, name -> (start, seed): ``pathinvariant sweep
#: paper-sinusoid --samples 50 --seed 21 --clearance 0.05 --duration 40`` on main 4f84a93,
#: samples 22, 34, 42, 45 (replay: ``pathinvariant run paper-sinusoid --start=X,Y,H --seed
#: SEED``). kappa_0 took over with a large transverse velocity, its steering sat at the
#: limit for up to 5 s, and kappa_fb's u1 (computed for a u2 the plant did not apply)
#: braked the car to the 0.02 m/s floor: eta2 = 0.0138-0.0193 < delta = 0.02.
SPEED_STARTS = {
    "S-sinusoid-22": ((21.4686, -2.7353, 3.0457), 1437797128),
    "S-sinusoid-34": ((20.7336, 1.3930, 1.0279), 2175256492),
    "S-sinusoid-42": ((23.7456, 1.3179, 0.3713), 3962011469),
    "S-sinusoid-45": ((9.4476, 3.3681, 3.1343), 1801159810),
}


def _barrier_entry_holds(run) -> bool:
    """b <= 0 and psi1 <= 0 at the switch into kappa_0 (eta2 >= delta and eta3 >=
    -c1 (eta2 - delta)): from there the barrier eta2 >= delta holds for the continuous
    kappa_0 (docs/mathematics.md, "The speed barrier at the steering limit")."""
    table, kappa_0 = run.table, run.setup.local_controller
    delta, c1 = kappa_0.speed_filter.barrier_delta, kappa_0.speed_filter.barrier_rates[0]
    k = int(np.argmax((table["t"] >= run.metrics.switches_into_local[0]) & (table["q"] == 0)))
    eta2, eta3 = table["eta2"][k], table["eta3"][k]
    return bool(eta2 >= delta and eta3 >= -c1 * (eta2 - delta))


def _run(name):
    scenario, start = STARTS[name]
    run = run_algorithm_1(scenario, start=start, duration=40.0)
    return run, judge_run(run)


@pytest.mark.parametrize("name", ["C-sinusoid-2", "C-circle-outside", "D-circle-center-1",
                                  "D-circle-center-2", "D-circle-outside"])
def test_named_start_meets_every_claim(name):
    run, outcome = _run(name)
    m = run.metrics
    assert outcome.outcome == "ok", outcome.reason
    assert m.max_abs_steer <= m.steer_limit
    assert m.replans == 0 and m.overdue_replans == 0


@pytest.mark.parametrize("name", ["D-circle-center-1", "D-circle-center-2",
                                  "D-circle-outside"])
def test_class_d_switches_once_near_the_nominal_speed_and_stays_in_u0(name):
    run, _ = _run(name)
    m, rule = run.metrics, run.setup.rule
    assert m.mode_switches == 1 and len(m.switches_into_local) == 1
    table = run.table
    after = table["t"] >= m.switches_into_local[0]
    assert table["v"][after][0] <= rule.speed_enter_max
    assert table["distance"][after].max() < rule.leave_distance
    assert _barrier_entry_holds(run)


@pytest.mark.parametrize("name", sorted(SPEED_STARTS))
def test_speed_class_keeps_the_barrier_with_the_steering_at_its_limit(name):
    """kappa_0's u1 uses the steering rate the plant applies (control/local.py), so the
    tangential chain stays exact while the steering is at its limit: the barrier
    eta2 >= delta holds, the car stays in U0 after its one switch, every claim holds."""
    start, seed = SPEED_STARTS[name]
    run = run_algorithm_1("paper-sinusoid", start=start, seed=seed, duration=40.0)
    outcome, m, rule = judge_run(run), run.metrics, run.setup.rule
    assert outcome.outcome == "ok", outcome.reason
    assert m.mode_switches == 1 and m.min_eta2_local >= m.barrier_delta
    assert _barrier_entry_holds(run)
    after = run.table["t"] >= m.switches_into_local[0]
    assert run.table["distance"][after].max() < rule.leave_distance
    assert m.max_abs_steer <= m.steer_limit


@pytest.mark.parametrize("name", CLASS_A)
def test_class_a_backs_out_and_meets_every_claim(name):
    """Reverse gear: the first plan reverses (a cusp, through a stop) and ends forward;
    the car meets every claim with one switch, its speed state passing through zero
    without a jump in speed or acceleration."""
    run, outcome = _run(name)
    m = run.metrics
    assert outcome.outcome == "ok", outcome.reason
    assert m.jumps <= 2 and m.overdue_replans == 0
    plan = run.plans[0].result.plan
    assert len(plan.cusps()) >= 1 and plan.inputs[-1, 0] > 0
    assert m.min_speed < 0 < m.min_speed_local  # reversed under kappa_1 only
    table = run.table
    dt, dv, accel = np.diff(table["t"]), np.diff(table["v"]), table["x6"]
    # the speed is the integral of the acceleration x6 (trapezoid rule to O(jerk dt^2)),
    # so it has no jump; x6 is the integral of the jerk u1, held over each sample, which
    # the servo bounds: |u1| <= |v - v_cmd| / tau_b^2 + 2 |x6| / tau_b (braking lag tau_b)
    np.testing.assert_allclose(dv, 0.5 * (accel[1:] + accel[:-1]) * dt, atol=2e-3)
    np.testing.assert_allclose(np.diff(accel), table["u1"][:-1] * dt, atol=1e-9)
    tau_b = run.setup.system.speed_servo.braking
    spread = np.max(np.abs(table["v"])) + run.scenario.planner.reverse_speed
    assert np.max(np.abs(table["u1"])) <= spread / tau_b**2 + 2 * np.max(np.abs(accel)) / tau_b


def test_class_c_sinusoid_1_meets_every_claim_with_a_plan_at_the_nominal_speed():
    """It failed while plans drove at up to 3 v_r (kappa_0 saturated the steering during
    its transient and the speed chain collapsed). With the shortcut plan at v_r (issue 9,
    item 2) kappa_0 takes over once, later (the plan is slower), and settles at ~38.5 s:
    every claim holds in 60 s; 40 s end before the final window."""
    scenario, start = STARTS["C-sinusoid-1"]
    run = run_algorithm_1(scenario, start=start, duration=60.0)
    outcome, m = judge_run(run), run.metrics
    assert outcome.outcome == "ok", outcome.reason
    assert m.mode_switches == 1 and m.non_finite_inputs == 0
    assert m.max_abs_steer <= m.steer_limit


#: world -> the outcome of each seeded random start (``pathinvariant sweep WORLD
#: --samples 3 --seed 9 --clearance 0.05``; sample k has seed sample_seed(9, k)). The
#: circle world serves paper-circle-center and paper-circle-outside (they differ only in
#: their start); local-sinusoid and paper-local-circle have no workspace to draw from, and
#: paper-sinusoid's seeded starts are slow (its named starts are above and in
#: test_path_end.py). Sample 1 faces the unsafe set closer than the turning radius: no
#: forward plan exists (issue 9, class A); with reverse gear it meets every claim.
RANDOM_OUTCOMES = {"paper-circle-center": ("ok", "ok", "ok")}


@pytest.mark.parametrize("world", sorted(RANDOM_OUTCOMES))
def test_seeded_random_starts_have_their_recorded_outcomes(world):
    from pathinvariant.pipeline import PlanningError
    from pathinvariant.sweep.outcome import judge_failure

    expected = RANDOM_OUTCOMES[world]
    starts = sample_starts(load_scenario(world), len(expected), seed=9, clearance=0.05)
    for k, start in enumerate(starts):
        try:
            run = run_algorithm_1(world, start=start, seed=sample_seed(9, k), duration=25.0)
        except PlanningError as exc:
            outcome = judge_failure(exc, 25.0)
        else:
            outcome = judge_run(run)
            assert run.metrics.max_abs_steer <= run.metrics.steer_limit
        assert outcome.outcome == expected[k], f"{world} sample {k} {start}: {outcome.reason}"


#: ``pathinvariant sweep paper-circle-center --samples 200 --clearance 0.05 --duration 40
#: --seed 61`` on main 50d604f, name -> (start, seed) (replay: ``pathinvariant run
#: paper-circle-center --start=X,Y,H --seed SEED``). Samples 65 and 160 (``assumption3``):
#: one overdue replan while the car tracked its plan (3 and 1 cusps, a reverse start
#: rolled back); pure pursuit follows by arc length and the plan's own clock left out the
#: roll, the cusps' stops and v_r inside U0 (4.3 s and 3.6 s behind it). Sample 169
#: (``cannot_stop``): 0.052 m from the bottom edge heading into it at 0.5 m/s, a roll of
#: 0.095 m with the servo's tracking lag 0.2 s as its braking lag. And sample 85 of seed
#: 41 (s4 note, ``cannot_stop``): 0.07 m from the right edge, heading into it.
SEED61_STARTS = {
    "assumption3-65": ((2.790947, 1.867706, 2.013793), 1188736304),
    "assumption3-160": ((3.085918, -1.196527, -0.707202), 494157113),
    "cannot-stop-169": ((1.866618, -1.948108, -1.966929), 3326546624),
    "cannot-stop-seed41-85": ((3.432065, -1.292306, 0.446453), 1085937177),
}


def _seed61(name):
    start, seed = SEED61_STARTS[name]
    run = run_algorithm_1("paper-circle-center", start=start, seed=seed, duration=40.0)
    return run, judge_run(run)


@pytest.mark.parametrize("name", sorted(SEED61_STARTS))
def test_seed61_start_meets_every_claim_without_an_overdue_plan(name):
    run, outcome = _seed61(name)
    m = run.metrics
    assert outcome.outcome == "ok", outcome.reason
    assert m.jumps <= 2 and m.overdue_replans == 0 and m.replans == 0
    assert not m.collision and not m.left_workspace and m.max_abs_steer <= m.steer_limit


def test_the_overdue_deadline_counts_from_the_driven_duration():
    """Sample 160: T_drive (the plan driven by pure pursuit's speed law and the servo,
    supervisor/driven.py) is when the closed loop's tracker reaches the plan's end (to
    0.2 s); the switch into kappa_0 comes after the plan's own T_plan + replan_after,
    which would have counted the plan as overdue, and before T_drive + replan_after."""
    from pathinvariant.supervisor import Memory

    run, _ = _seed61("assumption3-160")
    system, z, t = run.setup.system, run.solution.x, run.solution.t
    plan = run.plans[0].result.plan
    drive = system.plan_deadline(z[0]) - system.replan_after
    tracked = (z[:, Memory.PLAN_COUNT] == 0) & (z[:, Memory.MODE] == 1)
    at_end = t[tracked][z[tracked, Memory.PROGRESS] >= plan.position_length() - 0.01]
    assert at_end.size and drive == pytest.approx(at_end[0], abs=0.2)
    switch = run.metrics.switches_into_local[0]
    assert plan.duration + system.replan_after < switch < drive + system.replan_after


def test_a_start_that_cannot_stop_with_the_tracking_lag_is_planned_with_braking():
    """Sample 169 braking with the servo's tracking lag (0.2 s) keeps its class and
    reason; with the default braking lag (0.1 s) its roll keeps clear."""
    from dataclasses import replace

    from pathinvariant.planning.planner import plan_motion
    from pathinvariant.planning.result import PlannerReason

    scenario = load_scenario("paper-circle-center")
    start = [*SEED61_STARTS["cannot-stop-169"][0], 0.0]
    options = scenario.planner_options()
    assert options.braking_time_constant == 0.1 and options.start_speed == 0.5
    world = (scenario.build_car(), scenario.build_unsafe_set(), scenario.build_path())
    soft = plan_motion(*world, start, replace(options, braking_time_constant=0.2),
                       seed=SEED61_STARTS["cannot-stop-169"][1], tracker=scenario.tracker)
    assert not soft and soft.reason is PlannerReason.CANNOT_STOP
    assert "cannot stop before it" in soft.message
    hard = plan_motion(*world, start, options, seed=SEED61_STARTS["cannot-stop-169"][1],
                       tracker=scenario.tracker)
    assert hard and hard.plan.inputs[0, 0] < 0
