"""The closed loop's hybrid data (C, F, D, G) and Algorithm 1, tested directly."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from pathinvariant.car import Car, State
from pathinvariant.control import LocalController
from pathinvariant.hybrid import simulate
from pathinvariant.paths import Circle
from pathinvariant.supervisor import (
    GLOBAL,
    HYBRID_STATE_DIM,
    LOCAL,
    ClosedLoop,
    Memory,
    PlanBook,
    SwitchingRule,
)

CAR = Car(0.3, 0.6)
PATH = Circle(1.5)
V_R = 0.5


class Recorder:
    """A planner stub: a straight-line 'plan' of the given duration; records its calls."""

    def __init__(self, duration=2.0, succeed=True):
        self.calls = []
        self.duration = duration
        self.succeed = succeed

    def __call__(self, start, index, speed):
        self.calls.append((tuple(start), index))
        plan = SimpleNamespace(duration=self.duration)
        return SimpleNamespace(plan=plan) if self.succeed else _Failed()


class _Failed:
    plan = None

    def __bool__(self):
        return False


class _ConstantTracker:
    """A tracker stub: always (v, omega) = (0.4, 0.1), progress kept."""

    def command(self, x, progress=None):
        return SimpleNamespace(speed=0.4, steer_rate=0.1, progress=progress or 0.0,
                               final_leg=True)


def _system(planner, tracker=lambda plan: _ConstantTracker(), **kw):
    kappa_0 = LocalController(CAR, PATH, V_R)
    rule = SwitchingRule(tube=0.2, c0=0.9, c10=0.5)
    return ClosedLoop(CAR, PATH, kappa_0, PlanBook(planner, tracker), rule, V_R, **kw)


def _z(x, q, origin=(0.0, 0.0, 0.0, 0.0), t_p=0.0, r=0):
    z = np.zeros(HYBRID_STATE_DIM)
    z[:6] = x
    z[Memory.MODE] = q
    z[Memory.PLAN_X1:Memory.PLAN_X1 + 4] = origin
    z[Memory.PLAN_TIME] = t_p
    z[Memory.PLAN_COUNT] = r
    return z


ON_PATH = np.array([1.5, 0.0, math.pi / 2, math.atan(0.3 / 1.5), 0.1, 0.2])
FAR = np.array([2.5, 0.0, math.pi / 2, 0.0, 0.1, 0.2])


def test_leaving_u0_switches_to_kappa_1_with_a_new_plan_from_here():
    system = _system(Recorder())
    z = _z(FAR, LOCAL, r=-1)
    assert system.in_jump_set(3.0, z)
    z_next = system.jump_map(3.0, z)
    np.testing.assert_array_equal(z_next[:6], FAR)  # x+ = x: speed, accel carry over
    assert z_next[Memory.MODE] == GLOBAL
    np.testing.assert_array_equal(z_next[Memory.PLAN_X1:Memory.PLAN_X1 + 4], FAR[:4])
    assert z_next[Memory.PLAN_TIME] == 3.0 and z_next[Memory.PLAN_COUNT] == 0


def test_entering_t10_switches_to_kappa_0_and_keeps_the_plan_memory():
    system = _system(Recorder())
    z = _z(ON_PATH, GLOBAL, origin=FAR[:4], t_p=1.0, r=2)
    assert system.in_jump_set(2.0, z)
    z_next = system.jump_map(2.0, z)
    assert z_next[Memory.MODE] == LOCAL
    np.testing.assert_array_equal(np.delete(z_next, Memory.MODE), np.delete(z, Memory.MODE))


def test_an_overdue_plan_is_replaced_without_a_mode_switch():
    planner = Recorder(duration=2.0)
    system = _system(planner, replan_after=0.5)
    z = _z(FAR, GLOBAL, origin=(3.0, 0.0, 0.0, 0.0), t_p=1.0, r=0)
    assert system.jump_guards(3.4, z)[1] < 0  # before t_p + T + replan_after = 3.5
    assert system.jump_guards(3.6, z)[1] > 0
    z_next = system.jump_map(3.6, z)
    assert z_next[Memory.MODE] == GLOBAL and z_next[Memory.PLAN_COUNT] == 1
    np.testing.assert_array_equal(z_next[Memory.PLAN_X1:Memory.PLAN_X1 + 4], FAR[:4])


def test_a_failed_plan_brakes_to_a_stop():
    system = _system(Recorder(succeed=False), speed_time_constant=0.5)
    z = _z(FAR, GLOBAL, origin=FAR[:4])
    u1, omega = system.feedback(0.0, z)[:2]
    speed, accel = V_R + FAR[State.SPEED_OFFSET], FAR[State.ACCEL]
    assert omega == 0.0
    assert u1 == pytest.approx(-speed / 0.25 - 2 * accel / 0.5)


def test_speed_servo_under_kappa_1_follows_the_plan_speed_continuously():
    system = _system(Recorder(duration=100.0))
    z0 = _z(FAR, GLOBAL, origin=FAR[:4])
    sol = simulate(system, z0, (0.0, 3.0), integrator="fixed", dt=0.01)
    speed = V_R + sol.x[:, State.SPEED_OFFSET]
    assert abs(speed[-1] - 0.4) < 1e-3  # critically damped, tau = 0.2 s
    assert np.max(np.abs(np.diff(speed))) < 0.01  # no jump in the speed


def test_a_disturbed_start_in_d0_replans_once_and_returns_to_the_path():
    from pathinvariant.control.pure_pursuit import PurePursuit
    from pathinvariant.planning.obstacles import UnsafeSet, Workspace
    from pathinvariant.planning.planner import plan_motion

    world = UnsafeSet((), Workspace((-3.5, 3.5), (-3.0, 3.0)))
    planner = Recorder()
    speeds = []

    def plan(start, index, speed):
        planner(start, index, speed)
        speeds.append(speed)
        return plan_motion(CAR, world, PATH, start, seed=index, start_speed=speed)

    kappa_0 = LocalController(CAR, PATH, V_R)
    rule = SwitchingRule(tube=0.2, c0=0.9, c10=0.5)
    system = ClosedLoop(CAR, PATH, kappa_0,
                        PlanBook(plan, lambda p: PurePursuit.from_plan(CAR, p)), rule, V_R)
    z0 = _z(np.array([2.2, 0.0, math.pi / 2, 0.0, 0.0, 0.0]), LOCAL, r=-1)  # q = 0 in D_0
    sol = simulate(system, z0, (0.0, 20.0), integrator="fixed", dt=0.01, max_jumps=5)
    q = sol.x[:, Memory.MODE]
    assert sol.jump_count == 2 and q[-1] == LOCAL  # 0 -> 1 (replan) -> 0
    assert [index for _, index in planner.calls] == [0]
    assert planner.calls[0][0][:2] == (2.2, 0.0)  # planned from where the car was
    assert speeds == [V_R]  # and at its speed then (x5 = 0)
    assert PATH.distance(sol.x[-1, :2]) < 1e-6
