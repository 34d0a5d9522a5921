"""``pathinvariant sweep SCENARIO --samples N --out DIR``: Theorem 1 measured over starts.

Starts uniform over the free workspace (``--clearance``, ``--steer``), on a grid
(``--grid NX,NY,NH``) or from a CSV (``--starts FILE``), optionally crossed with
``--vary section.key=A..B|v1,v2``; each sample is one ``pathinvariant run`` with its own
start and seed, run on Dask (a LocalCluster of ``--workers`` processes, or the cluster
of ``--scheduler``). Rows go to DIR/results/*.parquet as batches finish; the same
command on the same DIR resumes a killed sweep. The report (report.md, report.json,
start_map.png, histograms.png) is written at the end.

Exit codes: 0 the sweep finished (whatever its outcomes), 2 bad arguments or folder.
"""

from __future__ import annotations

import argparse
import sys

from pathinvariant.commands._common import Console, add_verbosity

__all__ = ["add_parser", "execute", "add_engine_arguments", "sweep_scenario"]


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=2, metavar="K",
                       help="worker processes of the local Dask cluster (default 2)")
    group.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://host:8786 (start one "
                            "with `dask scheduler` and `dask worker ADDRESS`)")


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "sweep", help="run many starts on Dask and classify each against Theorem 1",
        description=__doc__.split("\n\n")[1].replace("\n", " "))
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    parser.add_argument("--out", required=True, metavar="DIR", help="sweep folder")
    starts = parser.add_mutually_exclusive_group()
    starts.add_argument("--samples", type=int, metavar="N",
                        help="N starts uniform over the free workspace")
    starts.add_argument("--grid", metavar="NX,NY,NH",
                        help="starts on a grid: NX x NY positions times NH headings")
    starts.add_argument("--starts", metavar="CSV", help="starts from a CSV file "
                        "with the header x,y,heading[,steer] [m, m, rad, rad]")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="root seed of the starts and of every sample's seed (default 0)")
    parser.add_argument("--clearance", type=float, default=0.1, metavar="M",
                        help="smallest distance of a start to the unsafe set [m] "
                             "(default 0.1)")
    parser.add_argument("--steer", action="store_true",
                        help="uniform start steer in [-max_steer, max_steer] (default 0)")
    parser.add_argument("--vary", action="append", default=[], metavar="KEY=A..B|V1,V2",
                        help="cross every start with these values of a field (repeatable), "
                             "e.g. --vary noise.seed=1..10 --vary simulation.control_rate=20,50")
    parser.add_argument("--set", dest="settings", action="append", default=[],
                        metavar="SECTION.KEY=VALUE", help="override a field for every run")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="override simulation.duration [s]")
    add_engine_arguments(parser)
    parser.add_argument("--batch-size", type=int, metavar="B",
                        help="samples per Dask task and per Parquet part (default: about 8 "
                             "tasks per worker, at most 50)")
    parser.add_argument("--lockstep", action="store_true",
                        help="simulate each task's runs together on numpy (the same rows, "
                             "faster for large batches; default batch: the samples split "
                             "over the workers, at most 500)")
    parser.add_argument("--force", action="store_true",
                        help="replace DIR if it holds something else than this sweep")
    parser.add_argument("--no-report", action="store_true", help="skip the report")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: when stderr is a terminal)")
    add_verbosity(parser)
    return parser


def sweep_scenario(args):
    """The scenario every run of the sweep shares: --set and --duration applied, the
    tube made explicit."""
    from pathinvariant.scenarios.overrides import (
        apply_overrides,
        as_scenario,
        parse_setting,
        resolve,
    )

    settings = dict(parse_setting(text) for text in args.settings)
    scenario = apply_overrides(as_scenario(args.scenario, settings), settings=settings,
                               duration=args.duration)
    return resolve(scenario)


def _samples(args, scenario):
    from pathinvariant.scenarios.overrides import apply_overrides
    from pathinvariant.sweep.sampling import (
        cross,
        grid_starts,
        parse_vary,
        read_starts_csv,
        sample_starts,
    )

    vary = [parse_vary(text) for text in args.vary]
    for key, values in vary:  # every varied value validated once, like --set
        for value in values:
            apply_overrides(scenario, settings={key: value})
    if args.grid is not None:
        try:
            shape = tuple(int(v) for v in args.grid.split(","))
        except ValueError:
            shape = ()
        if len(shape) != 3:
            raise ValueError(f"--grid {args.grid!r}: expected NX,NY,NH (three integers)")
        starts = grid_starts(scenario, shape, clearance=args.clearance)
    elif args.starts is not None:
        starts = read_starts_csv(args.starts)
    else:
        if args.samples is None:
            raise ValueError("give the starts: --samples N, --grid NX,NY,NH or --starts CSV")
        if args.samples < 1:
            raise ValueError(f"--samples {args.samples}: expected at least 1")
        starts = sample_starts(scenario, args.samples, seed=args.seed,
                               clearance=args.clearance, steer=args.steer)
    return cross(starts, seed=args.seed, vary=vary)


class _Bar:
    """A tqdm bar over samples with runs/s and the count per class."""

    def __init__(self, total: int):
        self.total = total
        self.bar = None

    def __call__(self, done: int, counts: dict) -> None:
        from tqdm import tqdm

        if self.bar is None:
            self.bar = tqdm(total=self.total, initial=done, unit="run", file=sys.stderr,
                            desc="sweep", smoothing=0.1)
        else:
            self.bar.update(done - self.bar.n)
        top = sorted(counts.items(), key=lambda kv: -kv[1])[:4]
        self.bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in top), refresh=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.scenarios import ScenarioError
    from pathinvariant.sweep.engine import Engine, default_batch_size
    from pathinvariant.sweep.report import write_report
    from pathinvariant.sweep.sweep import prepare_folder, run_sweep

    console = Console("sweep", args)
    try:
        scenario = sweep_scenario(args)
        samples = _samples(args, scenario)
    except (ScenarioError, ValueError) as exc:
        console.errors(getattr(exc, "problems", None) or [str(exc)])
        return 2
    if args.batch_size is not None and args.batch_size < 1:
        console.error(f"--batch-size {args.batch_size}: expected at least 1")
        return 2
    if args.scheduler is None and args.workers < 1:
        console.error(f"--workers {args.workers}: expected at least 1")
        return 2
    batch = args.batch_size or default_batch_size(len(samples), args.workers,
                                                  lockstep=args.lockstep)
    show = sys.stderr.isatty() if args.progress is None else args.progress
    bar = _Bar(len(samples)) if show else None
    options = {"samples": args.samples, "grid": args.grid, "starts": args.starts,
               "seed": args.seed, "clearance": args.clearance, "steer": args.steer,
               "vary": args.vary, "set": args.settings, "duration": args.duration,
               "lockstep": args.lockstep}
    try:
        prepare_folder(args.out, scenario, samples, batch, args.force, options)
    except (ValueError, OSError) as exc:
        console.error(str(exc))
        return 2
    try:
        with Engine(workers=args.workers, scheduler=args.scheduler) as engine:
            console.detail(f"engine: {engine.worker_count} worker(s), {batch} samples per "
                           "task")
            result = run_sweep(scenario, samples, args.out, engine=engine, batch_size=batch,
                               progress=bar, options=options, lockstep=args.lockstep)
    except ValueError as exc:
        console.error(str(exc))
        return 2
    finally:
        if bar is not None:
            bar.close()
    counts = ", ".join(f"{k} {v}" for k, v in sorted(result.counts.items(),
                                                     key=lambda kv: -kv[1]))
    resumed = (f" (resumed: {result.resumed_batches} of {result.batches} batches were done)"
               if result.resumed_batches else "")
    console.say(f"{scenario.name or args.scenario}: {result.samples} samples{resumed}; "
                f"{result.ran} run now in {result.elapsed:.1f} s "
                f"({result.runs_per_second:.2f} runs/s); {counts} -> {args.out}")
    if not args.no_report:
        write_report(args.out)
        console.say(f"report: {args.out}/report.md")
    return 0
