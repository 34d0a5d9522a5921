"""``pathinvariant simcar SCENARIO --listen udp://HOST:PORT --send udp://HOST:PORT``: a
simulated car to drive over the network (see :mod:`pathinvariant.realtime.simcar`).

It starts at the scenario's initial state, at rest, takes commands on ``--listen``
and sends poses to ``--send`` until ``--duration`` or Ctrl-C / SIGTERM; with
``--out FILE`` its true trajectory is written as CSV. Exit 0, or 2 for a bad option.
"""

from __future__ import annotations

import argparse
import math

from pathinvariant.commands._common import (
    Console,
    add_scenario_arguments,
    add_verbosity,
    scenario_from_args,
)

__all__ = ["add_parser", "execute"]

#: (option, SimCarSettings field, type, help)
_KNOBS = (
    ("--plant-rate", "plant_rate", float, "plant integration rate [Hz] (default 1000)"),
    ("--pose-rate", "pose_rate", float, "poses sent per second [Hz] (default 120)"),
    ("--latency", "latency", float, "pose delivery delay [s] (default 0)"),
    ("--jitter", "jitter", float, "extra uniform random pose delay in [0, S] [s]"),
    ("--loss", "loss", float, "probability that a pose is lost (default 0)"),
    ("--position-noise", "position_noise", float, "pose position noise std [m]"),
    ("--heading-noise", "heading_noise", float, "pose heading noise std [rad]"),
    ("--steer-lag", "steer_lag", float, "steering servo time constant [s] (0: ideal)"),
    ("--steer-rate-limit", "steer_rate_limit", float, "steering rate limit [rad/s]"),
    ("--speed-lag", "speed_lag", float, "speed loop time constant [s] (the model's; 0: ideal)"),
    ("--duration", "duration", float, "stop after S seconds (default: until stopped)"),
)


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "simcar", help="a simulated car on UDP: commands in, poses out",
        description="Simulate the scenario's car at 1 kHz, take commands on --listen and "
                    "send poses to --send, with knobs for latency, jitter, loss, noise and "
                    "actuator lag; --out writes its true trajectory (CSV).")
    add_scenario_arguments(parser)
    parser.add_argument("--listen", required=True, metavar="udp://HOST:PORT",
                        help="where commands arrive (port 0: any free port, printed)")
    parser.add_argument("--send", required=True, metavar="udp://HOST:PORT",
                        help="where poses go")
    parser.add_argument("--command-format", choices=("binary", "json", "osoyoo"),
                        default="binary")
    parser.add_argument("--pose-format", choices=("binary", "json"), default="binary")
    parser.add_argument("--pwm-gain", type=float, default=1000.0, metavar="PWM_PER_MPS",
                        help="osoyoo: speed = (PWM - offset) / gain")
    parser.add_argument("--pwm-offset", type=float, default=0.0, metavar="PWM")
    for option, _, kind, text in _KNOBS:
        parser.add_argument(option, type=kind, metavar="X", help=text)
    parser.add_argument("--steer-step-deg", type=float, metavar="DEG",
                        help="quantization of the steering command [deg] (osoyoo: 1)")
    parser.add_argument("--priority", type=int, metavar="N",
                        help="run the loop under SCHED_FIFO priority N (Linux; root or "
                             "CAP_SYS_NICE)")
    parser.add_argument("--noise-seed", type=int, default=0, metavar="N",
                        help="seed of the pose noise, jitter and loss")
    parser.add_argument("--out", metavar="FILE.csv", help="write the true trajectory here")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    import socket

    import numpy as np

    from pathinvariant.realtime import OsoyooFormat, SimCarSettings, run_simcar
    from pathinvariant.realtime.simcar import TRUTH_COLUMNS
    from pathinvariant.realtime.transport import UdpSender, parse_udp_address
    from pathinvariant.results import write_csv
    from pathinvariant.scenarios import ScenarioError

    console = Console("simcar", args)
    sock = sender = None
    try:
        scenario = scenario_from_args(args)
        knobs = {field: getattr(args, option[2:].replace("-", "_"))
                 for option, field, _, _ in _KNOBS}
        knobs = {k: v for k, v in knobs.items() if v is not None}
        if args.steer_step_deg is not None:
            knobs["steer_step"] = math.radians(args.steer_step_deg)
        settings = SimCarSettings(command_format=args.command_format,
                                  pose_format=args.pose_format,
                                  osoyoo=OsoyooFormat(args.pwm_gain, args.pwm_offset),
                                  seed=args.noise_seed, priority=args.priority, **knobs)
        host, port = parse_udp_address(args.listen, "--listen")
        target = parse_udp_address(args.send, "--send")
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((host, port))
        except OSError as exc:
            raise OSError(f"--listen {args.listen}: cannot bind ({exc.strerror or exc})"
                          ) from None
        sender = UdpSender(*target)
        bound = sock.getsockname()
        console.say(f"listening on udp://{bound[0]}:{bound[1]}, poses to {args.send} at "
                    f"{settings.pose_rate:g} Hz")
        car = scenario.build_car()
        result = run_simcar(car, scenario.initial_state_vector(), sock, sender.send,
                            settings)
    except (ScenarioError, OSError, ValueError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    finally:
        for end in (sock, sender):
            if end is not None:
                end.close()
    truth = result["truth"]
    if args.out:
        write_csv(args.out, TRUTH_COLUMNS, np.column_stack([truth[c] for c in TRUTH_COLUMNS]))
    counts = ", ".join(f"{k} {v}" for k, v in result.items() if k != "truth")
    console.say(f"{len(truth['t'])} plant steps: {counts}"
                + (f" -> {args.out}" if args.out else ""))
    return 0
