"""How hostile inputs are refused: every example of issue 14 as a process (exit code, wall
and CPU time, peak memory, the first line on stderr), then every formula of the hostile
corpus (tests/test_hostile_formulas.py) in-process, after one warm-up that imports sympy.

    python benchmarks/hostile_inputs.py

Peak memory is the child's maximum resident set (``os.wait4``); wall time depends on the
load of the machine, CPU time (user + system) much less.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from pathinvariant.cli import main  # noqa: E402
from test_hostile_formulas import CORPUS, _scenario  # noqa: E402

BASE = ("path: {type: circle, radius: 10}\n"
        "initial_state: {position: [10, 0], heading: 1.5707963}\n")
EXPRESSION = "path: {{type: expression, sigma: [{}, {}], domain: [0, 20]}}\n" \
             "initial_state: {{position: [0, 0], heading: 0}}\n"


def _cases(folder: Path) -> dict:
    """name -> (YAML text or None, argv after ``pathinvariant``; FILE is the text's file)."""
    marker = folder / "x"
    run = ["run", "FILE", "--out", str(folder / "out"), "--no-figures"]
    many = ", ".join(f"{{type: circle, center: [{i}, 50], radius: 0.1}}"
                     for i in range(10_001))
    laughs = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True))
    return {
        # the four cases of the issue's "Why"
        "open() in sigma": (EXPRESSION.format(
            f"\"lam + 0*len(open('{marker}', 'w').name)\"", '"0.5*tanh(lam-5)"'),
            ["check", "FILE"]),
        "9**9**9**9 in sigma": (EXPRESSION.format("lam", '"9**9**9**9"'), ["check", "FILE"]),
        "duration: 1.0e+9 (run)": (BASE + "simulation: {duration: 1.0e+9}\n", run),
        "duration: 1.0e9 (check)": (BASE + "simulation: {duration: 1.0e9}\n",
                                    ["check", "FILE"]),
        "duration: 1.0e1 (is a number)": (BASE + "simulation: {duration: 1.0e1}\n",
                                          ["check", "FILE"]),
        # "What" 2: bounds
        "formula of 1,201 chars": (EXPRESSION.format("lam", "lam" + "+lam" * 300),
                                   ["check", "FILE"]),
        "formula nested 40 deep": (EXPRESSION.format("lam", "sin(" * 40 + "lam" + ")" * 40),
                                   ["check", "FILE"]),
        "10,001 waypoints": ("path: {type: spline, waypoints: [" + ", ".join(
            f"[{i}, 0]" for i in range(10_001)) + "]}\ninitial_state: {position: [0, 0]}\n",
            ["check", "FILE"]),
        "10,001 obstacles": (BASE + f"obstacles: [{many}]\n", ["check", "FILE"]),
        "polygon of 10,001 vertices": (BASE + "obstacles: [{type: polygon, points: [" + ", ".join(
            f"[{i}, {i % 2 + 40}]" for i in range(10_001)) + "]}]\n", ["check", "FILE"]),
        "1e7 steps": (BASE + "simulation: {duration: 1.0e5, dt: 0.01, output_dt: 1}\n", run),
        "1e6 samples": (BASE + "simulation: {duration: 1000, dt: 0.001, output_dt: 0.001}\n",
                        run),
        "planner.max_iterations 1e6": (BASE + "planner: {max_iterations: 1000000}\n",
                                       ["check", "FILE"]),
        "path 1e7 m long": ("path: {type: sinusoid, x_range: [0, 1.0e7]}\n"
                            "initial_state: {position: [0, 5]}\n", ["check", "FILE"]),
        "alias bomb (1e10 values)": (laughs + BASE, ["check", "FILE"]),
        "nested 40 levels": (BASE + "car: " + "[" * 40 + "]" * 40 + "\n", ["check", "FILE"]),
        "17 MB file": (BASE + "#" * (17 * 2**20) + "\n", ["check", "FILE"]),
        # "What" 3: numbers as written; non-finite refused
        "duration: .inf": (BASE + "simulation: {duration: .inf}\n", ["check", "FILE"]),
        "radius: .nan": ("path: {type: circle, radius: .nan}\n"
                         "initial_state: {position: [10, 0]}\n", ["check", "FILE"]),
        "--set simulation.duration=1e9": (None, ["check", "paper-sinusoid", "--set",
                                                 "simulation.duration=1e9"]),
        "--set simulation.duration=.5": (None, ["check", "paper-sinusoid", "--set",
                                                "simulation.duration=.5"]),
        "--set supervisor.c0=.nan": (None, ["check", "paper-sinusoid", "--set",
                                            "supervisor.c0=.nan"]),
        "--duration inf (run)": (None, ["run", "paper-sinusoid", "--out",
                                        str(folder / "out"), "--duration", "inf"]),
        "--start 1,2,.nan": (None, ["check", "paper-sinusoid", "--start", "1,2,.nan"]),
        "--tube -0": (None, ["check", "paper-sinusoid", "--tube", "-0"]),
        "--set limits.steps lifts 1e7": (BASE + "simulation: {duration: 1.0e5, dt: 0.01, "
                                         "output_dt: 1}\n", ["check", "FILE", "--set",
                                                             "limits.steps=10000000"]),
    }


def _measure(argv) -> tuple[int, float, float, float, str]:
    """(exit code, wall [s], CPU [s], peak RSS [MB], first stderr line) of one process."""
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        line = (err.read().strip().splitlines() or [""])[0]
    return (child.returncode, wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024,
            line)


def issue_cases(folder: Path) -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'input (a process)':32s} {'exit':>4s} {'wall':>6s} {'cpu':>6s} {'peak':>7s}  "
          "first line on stderr")
    file = folder / "case.yaml"
    for name, (text, args) in _cases(folder).items():
        if text is not None:
            file.write_text(text, encoding="utf-8")
        argv = [sys.executable, "-m", "pathinvariant",
                *(str(file) if a == "FILE" else a for a in args)]
        code, wall, cpu, peak, line = _measure(argv)
        line = line.replace(str(file), "case.yaml").replace(str(folder), "TMP")
        print(f"{name:32s} {code:4d} {wall:5.2f}s {cpu:5.2f}s {peak:5.0f}MB  {line[:150]}")
        if (folder / "x").exists():
            print("  !! the marker file was created")
        if (folder / "out").exists():
            print("  !! an output folder was written")


def corpus(folder: Path) -> None:
    print(f"\n{'hostile formula (in-process check)':36s} {'path [ms]':>9s} {'speed [ms]':>10s}")
    slowest = 0.0
    for i, name in enumerate(["warm-up", *CORPUS]):
        formula = CORPUS.get(name, ("sin(lam)", ""))[0]
        times = []
        for where in ("path", "speed"):
            case = folder / f"{i}-{where}"
            case.mkdir()
            file = _scenario(case, formula, where)
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()), \
                    contextlib.redirect_stderr(io.StringIO()):
                main(["check", str(file)])
            times.append(time.perf_counter() - start)
        if name != "warm-up":
            slowest = max(slowest, *times)
            print(f"{name:36s} {times[0] * 1e3:9.1f} {times[1] * 1e3:10.1f}")
    print(f"slowest refusal: {slowest * 1e3:.1f} ms")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        issue_cases(Path(tmp))
        if "--cases-only" not in sys.argv:
            corpus(Path(tmp))
