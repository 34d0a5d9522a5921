"""The realtime controller runs the simulated run's closed loop: the same replan cap,
terminal stop and parts; its commands name the supervisor's mode."""

import numpy as np
import pytest
from realtime_fakes import SyncPlanning

from pathinvariant.realtime.controller import RealtimeController
from pathinvariant.realtime.messages import CommandMode, Pose, decode_command, encode_command
from pathinvariant.scenarios.assembly import build_closed_loop
from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve
from pathinvariant.supervisor.closed_loop import Memory
from pathinvariant.supervisor.switching import TERMINAL


def _setup(name="paper-sinusoid"):
    return build_closed_loop(resolve(as_scenario(name)))


def test_the_robot_loop_keeps_the_replan_cap_and_the_terminal_stop():
    setup = _setup()
    controller = RealtimeController(setup, SyncPlanning(setup))
    base, system = setup.system, controller.system
    assert system.terminal is base.terminal is not None
    assert system.max_replans == base.max_replans
    assert system.plans is controller.plans and system.noise is None
    point, tangent = setup.path.point(10.0), setup.path.tangent(10.0)
    z = base.initial_state([point[0], point[1], np.arctan2(tangent[1], tangent[0]), 0.0,
                            0.0, 0.0])  # on the path: q = 0, no plan needed
    np.testing.assert_array_equal(system.jump_guards(0.0, z), base.jump_guards(0.0, z))


def test_a_command_in_the_terminal_phase_says_kappa_end_on_the_wire():
    setup = _setup()
    controller = RealtimeController(setup, SyncPlanning(setup))
    lam = 24.9  # on the path, near its end, at v_r
    point, tangent = setup.path.point(lam), setup.path.tangent(lam)
    controller.start(0.0, Pose(0, 0.0, float(point[0]), float(point[1]),
                               float(np.arctan2(tangent[1], tangent[0]))))
    controller.z[Memory.MODE] = TERMINAL
    controller.z[Memory.STOP_RATE] = 1.0
    command = controller.step(0.01, Pose(1, 0.01, float(point[0]), float(point[1]),
                                         float(np.arctan2(tangent[1], tangent[0]))), 1, 0.01)
    assert command.mode is CommandMode.KAPPA_END
    assert decode_command(encode_command(command)).mode is CommandMode.KAPPA_END


def test_rebuilt_names_an_unknown_part():
    setup = _setup("paper-circle-center")
    with pytest.raises(TypeError, match=r"unknown part\(s\) \['nosie'\]"):
        setup.system.rebuilt(nosie=None)


def test_with_a_speed_loop_the_command_carries_the_speed_command():
    """actuators.speed_interface: speed: the wire's speed is u1, the command the car's
    speed loop follows (as the model's), and its jerk is that loop's; without a loop the
    speed is the model's speed state."""
    for loop in (False, True):
        settings = {"simulation.control_rate": 20,
                    **({"actuators.speed_interface": "speed"} if loop else {})}
        scenario = resolve(apply_overrides(as_scenario("paper-sinusoid"), settings=settings))
        setup = build_closed_loop(scenario)
        controller = RealtimeController(setup, SyncPlanning(setup))
        lam = 10.0
        point, tangent = setup.path.point(lam), setup.path.tangent(lam)
        pose = Pose(0, 0.0, float(point[0]), float(point[1]),
                    float(np.arctan2(tangent[1], tangent[0])))
        controller.start(0.0, pose)
        command = controller.step(0.05, Pose(1, 0.05, *[getattr(pose, n) for n in
                                                        ("x", "y", "heading")]), 1, 0.05)
        z, u = controller.z, controller.u
        speed = setup.system.nominal_speed + z[4]
        if loop:
            assert command.speed == pytest.approx(u[0], abs=0) and u[0] != speed
            assert command.jerk == pytest.approx(
                setup.system.speed_loop.jerk(speed, z[5], u[0]), rel=1e-12)
        else:
            assert command.speed == speed and command.jerk == u[0]
