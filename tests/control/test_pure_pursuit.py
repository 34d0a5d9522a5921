"""Pure pursuit kappa_1: the paper's formulas, and tracking with bounded error of a
straight line, a circle and a planned motion (sampled-data loop, RK4 plant)."""

import math

import numpy as np
import pytest

from pathinvariant import Car
from pathinvariant.car import State
from pathinvariant.control.pure_pursuit import PurePursuit

CAR = Car(wheelbase=0.3, max_steer=0.6)


def track(tracker, x0, duration, rate=100.0, substeps=4):
    """Sample-and-hold loop: kappa_1 at ``rate`` Hz, RK4 of Car.kinematic_rhs between
    samples; progress is carried as the loop's state. Returns states and commands."""
    x = np.array(x0, dtype=float)
    progress = None
    h = 1.0 / rate / substeps
    states, commands = [x.copy()], []
    for _ in range(int(round(duration * rate))):
        cmd = tracker.command(x, progress)
        progress = cmd.progress
        for _ in range(substeps):
            k1 = CAR.kinematic_rhs(x, cmd.speed, cmd.steer_rate)
            k2 = CAR.kinematic_rhs(x + 0.5 * h * k1, cmd.speed, cmd.steer_rate)
            k3 = CAR.kinematic_rhs(x + 0.5 * h * k2, cmd.speed, cmd.steer_rate)
            k4 = CAR.kinematic_rhs(x + h * k3, cmd.speed, cmd.steer_rate)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            x[State.STEER] = np.clip(x[State.STEER], -CAR.max_steer, CAR.max_steer)
        states.append(x.copy())
        commands.append(cmd)
    return np.array(states), commands


def test_paper_formulas():
    line = np.column_stack([np.linspace(0, 20, 201), np.zeros(201)])
    tracker = PurePursuit(CAR, line, np.full(201, 1.0), lookahead_gain=0.6, min_lookahead=0.3)
    x = np.array([1.0, 0.1, 0.05, 0.0])
    cmd = tracker.command(x)
    assert cmd.lookahead_distance == pytest.approx(0.6)
    xt, yt = cmd.lookahead_point
    assert math.hypot(xt - 1.0, yt - 0.1) == pytest.approx(0.6, abs=1e-12)
    assert yt == pytest.approx(0.0) and xt > 1.0
    alpha = 0.05 - math.atan2(yt - 0.1, xt - 1.0)
    assert cmd.alpha_p == pytest.approx(alpha)
    assert cmd.steer_target == pytest.approx(-math.atan(2 * 0.3 * math.sin(alpha) / 0.6))
    assert cmd.steer_rate == pytest.approx(max(-3.0, 10.0 * (cmd.steer_target - 0.0)))
    assert cmd.speed == 1.0 and cmd.distance_to_plan == pytest.approx(0.1)


def test_steering_rate_respects_limits():
    line = np.column_stack([np.linspace(0, 20, 201), np.zeros(201)])
    tracker = PurePursuit(CAR, line, np.ones(201), steer_rate_limit=2.0)
    cmd = tracker.command([1.0, 3.0, 0.0, 0.0])  # far to the left: hard right
    assert cmd.steer_target == pytest.approx(-0.6) and cmd.steer_rate == -2.0
    cmd = tracker.command([1.0, 3.0, 0.0, -0.6])  # already at the limit: the actuator stops
    assert cmd.steer_rate == 0.0


def test_tracks_straight_line():
    line = np.column_stack([np.linspace(0, 30, 301), np.zeros(301)])
    tracker = PurePursuit(CAR, line, np.full(301, 1.0))
    states, _ = track(tracker, [0.0, 0.5, 0.0, 0.0], 15.0)
    lateral = np.abs(states[:, 1])
    assert lateral.max() <= 0.5 + 1e-9  # never farther than at the start
    assert lateral[-300:].max() < 1e-3  # converged within 12 s
    assert np.max(np.abs(states[:, 3])) <= CAR.max_steer


def test_tracks_circle():
    radius = 1.5
    phi = np.linspace(0, 4 * math.pi, 2001)
    circle = radius * np.column_stack([np.cos(phi), np.sin(phi)])
    tracker = PurePursuit(CAR, circle, np.full(2001, 1.0), search_window=1.0)
    steer = math.atan(CAR.wheelbase / radius)
    states, _ = track(tracker, [radius, 0.0, math.pi / 2, steer], 15.0)
    error = np.abs(np.hypot(states[:, 0], states[:, 1]) - radius)
    # the arc through the car and a look-ahead point on the circle is the circle
    # itself: only the polyline's chords (sagitta (4 pi r / 2000)^2 / (8 r) ~ 1.1e-5 m)
    # and the sampling perturb it
    assert error.max() < 5e-3
    # from 0.3 m outside the circle, the error decays
    states, _ = track(tracker, [radius + 0.3, 0.0, math.pi / 2, 0.0], 15.0)
    error = np.abs(np.hypot(states[:, 0], states[:, 1]) - radius)
    # (at first the car drives straight while the circle bends away: the error may grow
    # a little before the steering angle has built up)
    assert error[-200:].max() < 5e-3 and error.max() < 0.32


def test_tracks_a_planned_motion():
    from pathinvariant.planning.planner import plan_scenario
    from pathinvariant.scenarios import load_scenario

    scenario = load_scenario("paper-sinusoid")
    result = plan_scenario(scenario, seed=0)
    assert result
    plan = result.plan
    tracker = PurePursuit.from_plan(CAR, plan)
    states, commands = track(tracker, plan.states[0], plan.duration)
    off_plan = np.array([c.distance_to_plan for c in commands])
    progress = np.array([c.progress for c in commands])
    # corner cutting of a look-ahead of up to 0.9 m on a plan with turns of radius
    # 0.44 m; past the plan's end the car keeps going along its final heading
    assert off_plan[progress < tracker.length].max() < 0.25
    unsafe = scenario.build_unsafe_set()
    assert unsafe.clearance(states[:, :2]).min() > 0
    assert np.all(np.diff(progress) >= 0)  # carried progress never runs backwards
    assert progress[-1] > 0.9 * tracker.length
    # the end of the tracked motion is close to where the plan ends (near the path)
    path = scenario.build_path()
    assert path.distance(states[-1, :2]) < 0.25


def test_recomputed_progress_matches_carried_on_a_simple_plan():
    line = np.column_stack([np.linspace(0, 10, 101), 0.1 * np.linspace(0, 10, 101)])
    tracker = PurePursuit(CAR, line, np.ones(101))
    x = np.array([3.0, 0.5, 0.2, 0.1])
    assert tracker.command(x).progress == pytest.approx(tracker.command(x, 2.5).progress)
    v, omega = tracker(0.0, x)
    assert v == 1.0 and omega == tracker.command(x).steer_rate


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"positions": np.zeros((1, 2))}, r"positions of shape \(1, 2\): expected \(N, 2\)"),
        ({"speeds": np.zeros(3)}, r"speeds of shape \(3,\): expected 3 finite nonzero speeds"),
        ({"lookahead_gain": 0.0}, r"lookahead_gain = 0\.0: expected a number > 0"),
        ({"steer_rate_limit": -1.0}, r"steer_rate_limit = -1\.0: expected a number > 0"),
        ({"positions": np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 0.0]])},
         r"positions: expected finite numbers"),
        ({"positions": np.zeros((3, 2))}, r"expected at least two distinct points"),
    ],
)
def test_bad_parameters(kwargs, match):
    args = {"positions": np.array([[0, 0], [1, 0], [2, 0]], float), "speeds": np.ones(3),
            **kwargs}
    with pytest.raises(ValueError, match=match):
        PurePursuit(CAR, **args)


def test_bad_types_are_named():
    line = np.column_stack([np.linspace(0, 1, 3), np.zeros(3)])
    with pytest.raises(TypeError, match="car = None: expected a pathinvariant.Car"):
        PurePursuit(None, line, np.ones(3))
    with pytest.raises(TypeError, match="lookahead_gain = '0.5': expected a real number"):
        PurePursuit(CAR, line, np.ones(3), lookahead_gain="0.5")


def test_tracks_a_straight_line_in_reverse():
    """Reverse gear (issue 9): the car heads along +x and backs along the line y = 0
    towards -x; the look-ahead point lies behind it, the same steering law converges
    (Nav2's omega = v kappa with v < 0) and the heading never flips."""
    line = np.column_stack([np.linspace(1, -20, 211), np.zeros(211)])
    tracker = PurePursuit(CAR, line, np.full(211, -0.5))
    cmd = tracker.command(np.array([0.0, 0.05, 0.0, 0.0]))  # (unsaturated)
    assert cmd.speed == -0.5 and cmd.lookahead_point[0] < 0  # behind the car
    # backing towards the line on the car's right, the wheels turn right (as a driver
    # does), and the arc's curvature is 2 sin(bearing - x3) / l_d in either gear
    bearing = math.atan2(cmd.lookahead_point[1] - 0.05, cmd.lookahead_point[0])
    assert cmd.steer_target < 0
    assert math.tan(cmd.steer_target) / CAR.wheelbase == pytest.approx(
        2 * math.sin(bearing) / cmd.lookahead_distance)
    states, _ = track(tracker, [0.0, 0.3, 0.0, 0.0], 25.0)
    lateral = np.abs(states[:, 1])
    assert lateral.max() <= 0.3 + 1e-9
    assert lateral[-500:].max() < 1e-3  # converged
    assert np.max(np.abs(states[:, State.HEADING])) < math.pi / 2  # never turned round
    assert abs(states[-1, State.HEADING]) < 1e-3  # and back along the line
    assert states[-1, 0] < -8.0


def test_a_cusp_switches_the_leg_and_the_gear():
    """Forward along y = 0 to x = 2 (slowing to 0.05 m/s), then backing along a line
    that leaves at 30 degrees: the look-ahead stays on the first leg's straight
    extension until the car is within cusp_tolerance of the cusp, then lies on the
    reverse leg, and the speed changes sign there."""
    s = np.linspace(0.0, 2.0, 41)
    back = np.linspace(0.0, 2.0, 41)[1:]
    heading = math.radians(30)
    points = np.vstack([np.column_stack([s, np.zeros_like(s)]),
                        np.column_stack([2.0 - back * math.cos(heading),
                                         back * math.sin(heading)])])
    speeds = np.concatenate([np.maximum(0.05, 2.0 - s[:-1]), [-0.05], np.full(40, -0.5)])
    tracker = PurePursuit(CAR, points, speeds, cusp_tolerance=0.01)
    np.testing.assert_array_equal(tracker.leg_end, [40, 80])
    assert tracker.final_leg_start == pytest.approx(2.0)
    before = tracker.command(np.array([1.9, 0.0, 0.0, 0.0]), 1.9)
    assert before.speed > 0 and not before.final_leg
    assert before.lookahead_point[0] == pytest.approx(1.9 + 0.3)  # on the extension
    assert before.lookahead_point[1] == pytest.approx(0.0)
    at = tracker.command(np.array([1.995, 0.0, 0.0, 0.0]), 1.99)
    assert at.speed < 0 and at.final_leg and at.progress >= 2.0
    assert at.lookahead_point[1] > 0 and at.lookahead_point[0] < 2.0  # behind, on leg 2
    # carried on from there, the progress stays on the reverse leg
    again = tracker.command(np.array([1.995, 0.0, 0.0, 0.0]), at.progress)
    assert again.speed < 0 and again.progress == at.progress


def test_speed_preview_brakes_into_a_cusp_in_time():
    s = np.linspace(0.0, 2.0, 41)
    points = np.vstack([np.column_stack([s, np.zeros_like(s)]),
                        np.column_stack([2.0 - s[1:], 0.1 * s[1:]])])
    speeds = np.concatenate([np.minimum(1.0, 2.0 - s[:-1]), [-0.2], np.full(40, -0.5)])
    plain = PurePursuit(CAR, points, speeds)
    preview = PurePursuit(CAR, points, speeds, speed_preview=0.4)
    x = np.array([1.01, 0.0, 0.0, 0.0])
    assert plain.command(x, 1.01).speed == pytest.approx(speeds[20])
    # the segment the plan drives 0.4 s after passing s = 1.01 (segments of 0.05 m)
    t_seg = np.concatenate([[0.0], np.cumsum(0.05 / np.abs(speeds[:40]))])
    t_now = t_seg[20] + 0.01 / speeds[20]
    ahead = int(np.flatnonzero(t_seg <= t_now + 0.4)[-1])
    assert ahead == 26 and preview.command(x, 1.01).speed == pytest.approx(speeds[26])
    # never past the cusp: near it, the leg's last speed
    assert preview.command(np.array([1.97, 0.0, 0.0, 0.0]), 1.97).speed == speeds[39]
    with pytest.raises(ValueError, match=r"speed_preview = -1\.0: expected a time >= 0"):
        PurePursuit(CAR, points, speeds, speed_preview=-1.0)
