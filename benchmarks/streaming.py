"""Peak memory and wall time of a long run held in memory against the same run streamed
to its output folder (``simulation.stream``), each in a fresh process.

    python benchmarks/streaming.py [--scenario paper-circle-center] [--durations 250 2000]

Each run writes its folder without figures (``pathinvariant.run(..., out=DIR)``; the
run held in memory writes the same trajectory.csv from memory at the end). Memory is
the child's peak resident set (``ru_maxrss``) and, beside it, the peak of a 1 s run of
the same scenario (imports, closed loop, first plan), so the difference is what the
trajectory costs. The ratio is streamed / in memory in the same sitting.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = """
import json, resource, sys, time
import pathinvariant as pi
name, duration, stream, out = sys.argv[1], float(sys.argv[2]), sys.argv[3] == "1", sys.argv[4]
start = time.perf_counter()
run = pi.run(name, duration=duration, out=out, figures=False,
             settings={"simulation.stream": "auto" if stream else False})
wall = time.perf_counter() - start
print(json.dumps({"wall": wall, "simulate": run.timings.simulate, "measure": run.timings.measure,
                  "samples": run.metrics.samples,
                  "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def child(name: str, duration: float, stream: bool) -> dict:
    out = os.path.join(tempfile.mkdtemp(), "out")
    done = subprocess.run([sys.executable, "-c", CHILD, name, str(duration),
                           "1" if stream else "0", out],
                          capture_output=True, text=True, check=True)
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["csv_mb"] = os.path.getsize(os.path.join(out, "trajectory.csv")) / 1e6
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-circle-center")
    parser.add_argument("--durations", type=float, nargs="+", default=[250.0, 2000.0])
    args = parser.parse_args()
    base = child(args.scenario, 1.0, True)["maxrss_mb"]
    print(f"{args.scenario}: a 1 s run peaks at {base:.0f} MB (imports, closed loop, plan)")
    print(f"{'duration [s]':>12s} {'samples':>9s} {'mode':>9s} {'wall [s]':>9s} "
          f"{'measure [s]':>11s} {'peak [MB]':>9s} {'- 1 s run':>9s} {'csv [MB]':>8s}")
    for duration in args.durations:
        rows = {}
        for stream in (False, True):
            r = rows[stream] = child(args.scenario, duration, stream)
            print(f"{duration:12g} {r['samples']:9,d} {'streamed' if stream else 'memory':>9s} "
                  f"{r['wall']:9.1f} {r['measure']:11.2f} {r['maxrss_mb']:9.0f} "
                  f"{r['maxrss_mb'] - base:9.1f} {r['csv_mb']:8.1f}")
        print(f"{'':12s} streamed / memory: wall {rows[True]['wall'] / rows[False]['wall']:.3f}, "
              f"peak above the 1 s run {(rows[True]['maxrss_mb'] - base):.1f} MB vs "
              f"{(rows[False]['maxrss_mb'] - base):.1f} MB")


if __name__ == "__main__":
    main()
