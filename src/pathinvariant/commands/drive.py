"""``pathinvariant drive SCENARIO --pose SRC [--command udp://HOST:PORT] --out DIR``:
Algorithm 1 in a fixed-rate loop against a real (or simulated) car.

Poses come from ``udp://HOST:PORT`` (bound here) or a CSV log replayed on the clock;
one command per tick goes to ``--command`` (without it commands are only logged).
DIR receives what ``pathinvariant run`` writes (metrics.json, trajectory.csv, plan_K.csv,
scenario.yaml, figures) plus timing.csv; metrics.json has a ``realtime`` record (loop
jitter, pose-to-command latency, dropped packets, watchdog stops). The formats are in
docs/realtime.md.

Exit codes: 0 the run ended on the path, 1 it did not (one line each says why), 2 a
bad scenario or option, or a refusal to start (no pose, a start in the unsafe set).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pathinvariant.commands._common import (
    Console,
    add_scenario_arguments,
    add_verbosity,
    scenario_from_args,
)

__all__ = ["add_parser", "execute"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "drive", help="run the controller in real time: poses in, commands out (UDP)",
        description="Run Algorithm 1 at a fixed rate on poses from UDP (or a CSV log) and "
                    "send one command per tick over UDP; write the outputs of `run` plus "
                    "timing.csv to --out. Ctrl-C or SIGTERM sends a stop command and ends.")
    add_scenario_arguments(parser)
    parser.add_argument("--pose", required=True, metavar="udp://HOST:PORT|FILE.csv",
                        help="where poses arrive (bound here), or a pose log to replay")
    parser.add_argument("--pose-format", choices=("binary", "json"), default="binary")
    parser.add_argument("--command", metavar="udp://HOST:PORT",
                        help="where commands go (default: nowhere, only logged)")
    parser.add_argument("--command-format", choices=("binary", "json", "osoyoo"),
                        default="binary")
    parser.add_argument("--pwm-gain", type=float, default=1000.0, metavar="PWM_PER_MPS",
                        help="osoyoo: PWM = gain * speed + offset (default 1000 per m/s)")
    parser.add_argument("--pwm-offset", type=float, default=0.0, metavar="PWM",
                        help="osoyoo: PWM at zero speed (default 0)")
    parser.add_argument("--rate", type=float, metavar="HZ",
                        help="control rate (default: the scenario's, 1/simulation.dt)")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="stop after S seconds (default: until Ctrl-C / SIGTERM)")
    parser.add_argument("--watchdog", type=float, default=0.2, metavar="S",
                        help="stop the car after S seconds without a pose (default 0.2)")
    parser.add_argument("--max-pose-age", type=float, default=0.1, metavar="S",
                        help="drop poses older than S seconds (default 0.1)")
    parser.add_argument("--first-pose-timeout", type=float, default=5.0, metavar="S",
                        help="refuse to start without a pose within S seconds (default 5)")
    parser.add_argument("--priority", type=int, metavar="N",
                        help="run the loop under SCHED_FIFO priority N (Linux; root or "
                             "CAP_SYS_NICE)")
    parser.add_argument("--no-predict", action="store_true",
                        help="use poses as measured (default: advanced over their age)")
    parser.add_argument("--no-rehearse", action="store_true",
                        help="do not rehearse each tick just before its deadline (default: "
                             "rehearse, so the tick runs with warm CPU caches)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--force", action="store_true",
                        help="replace DIR if it exists and is not empty")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_verbosity(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.commands.run import summary_line
    from pathinvariant.pipeline import PlanningError
    from pathinvariant.realtime import DriveSettings, OsoyooFormat, StartRefused, drive
    from pathinvariant.realtime.transport import (
        CsvPoseSource,
        UdpPoseSource,
        UdpSender,
        parse_udp_address,
        read_pose_csv,
    )
    from pathinvariant.results import OutputExistsError, check_output_folder
    from pathinvariant.scenarios import ScenarioError

    console = Console("drive", args)
    source = sender = None
    try:
        check_output_folder(args.out, force=args.force)
        scenario = scenario_from_args(args)
        step = scenario.simulation.step
        rate = args.rate if args.rate is not None else (1.0 / step if step else 100.0)
        try:
            settings = DriveSettings(
                rate=rate, duration=args.duration, watchdog=args.watchdog,
                max_pose_age=args.max_pose_age, first_pose_timeout=args.first_pose_timeout,
                predict=not args.no_predict, rehearse=not args.no_rehearse,
                priority=args.priority,
                command_format=args.command_format,
                osoyoo=OsoyooFormat(args.pwm_gain, args.pwm_offset))
        except ValueError as exc:  # the settings' names are the options' (rate -> --rate)
            name, sep, rest = str(exc).partition(" = ")
            raise ValueError(f"--{name.replace('_', '-')} = {rest}" if sep and
                             name.isidentifier() else str(exc)) from None
        if args.pose.startswith("udp:"):
            source = UdpPoseSource(*parse_udp_address(args.pose, "--pose"), args.pose_format)
            host, port = source.address
            where = f"udp://{host}:{port}"
        elif Path(args.pose).suffix == ".csv":
            source = CsvPoseSource(read_pose_csv(args.pose))
            where = args.pose
        else:
            raise ValueError(f"--pose = {args.pose!r}: expected udp://HOST:PORT or a .csv "
                             "file of poses")
        if args.command is not None:
            sender = UdpSender(*parse_udp_address(args.command, "--command"))
            send, to = sender.send, args.command
        else:
            send, to = (lambda data: True), "nowhere (logged only)"
        console.say(f"poses from {where} ({args.pose_format}), commands to {to} "
                    f"({args.command_format}) at {rate:g} Hz")
        result = drive(scenario, source, send, settings, say=console.detail)
    except (ScenarioError, OutputExistsError, StartRefused, OSError, ValueError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    except PlanningError as exc:
        console.error(f"no first plan: {exc.result.message}")
        return 1
    finally:
        for end in (source, sender):
            if end is not None:
                end.close()
    result.save(args.out, figures=not args.no_figures, force=args.force)
    m, rt = result.run.metrics, result.realtime
    console.say(summary_line(scenario.name or args.scenario, m, result.run.timings,
                             result.run.timings.total, args.out))
    console.say(_timing_line(rt))
    for line in drive_why_not(m, result.run.setup):
        console.warn(line)
    return 0 if result.run.success else 1


def drive_why_not(m, setup) -> list[str]:
    """:func:`~pathinvariant.commands.run.why_not`, with the remedy for a run that ended
    on the path but too soon for the verdict (a loop is not a simulation: no
    integrator to change)."""
    from pathinvariant.commands.run import why_not

    lines = [line for line in why_not(m, setup) if not line.startswith("not converged")]
    if not m.converged and m.final_mode == "kappa_0" and not m.path_end_reached:
        lines.append(
            f"not converged: the verdict needs the distance below {m.capture_tolerance:g} m "
            f"in kappa_0 over the whole final window from t = {m.final_window_start:.3g} s "
            f"(largest {m.max_distance_final_window:.3g} m; settled "
            + ("never" if m.settle_time is None else f"at {m.settle_time:.3g} s")
            + "): drive longer (--duration) or closer to the path")
    return lines


def _timing_line(rt) -> str:
    def ms(d):
        return "/".join("-" if d[k] is None else f"{d[k] * 1e3:.2f}" for k in ("p50", "p99",
                                                                               "max"))
    return (f"{rt.ticks} ticks at {rt.rate:g} Hz ({rt.stop_reason}): jitter {ms(rt.jitter)} "
            f"ms, pose-to-command {ms(rt.latency)} ms, pose age {ms(rt.pose_age)} ms "
            f"(p50/p99/max); {rt.deadline_misses} deadline misses, {rt.dropped_packets} "
            f"dropped packets, {rt.watchdog_stops} watchdog stops")
