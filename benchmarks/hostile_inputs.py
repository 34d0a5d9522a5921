"""How fast hostile scenario files are refused: the four cases of issue 14 as processes
(``pathinvariant check`` / ``run``), and every formula of the hostile corpus
(tests/test_hostile_formulas.py) in-process, after one warm-up that imports sympy.

    python benchmarks/hostile_inputs.py
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from pathinvariant.cli import main  # noqa: E402
from test_hostile_formulas import CORPUS, _scenario  # noqa: E402

ISSUE_CASES = {
    "open('/tmp/x') in sigma": ("check", {
        "path": {"type": "expression", "domain": [0, 20],
                 "sigma": ["lam + 0*len(open('/tmp/x', 'w').name)", "0.5*tanh(lam-5)"]}}),
    "9**9**9**9 in sigma": ("check", {
        "path": {"type": "expression", "sigma": ["lam", "9**9**9**9"], "domain": [0, 20]}}),
    "duration: 1.0e+9 (run)": ("run", {"simulation": {"duration": 1.0e9}}),
    "duration: 1.0e9 (YAML 1.1 string)": ("check", {"simulation": {"duration": "1.0e9"}}),
}


def issue_cases(folder: Path) -> None:
    base = {"path": {"type": "circle", "radius": 1.0},
            "initial_state": {"position": [1.0, 0.0], "heading_deg": 90}}
    print(f"{'issue case (a process)':36s} {'exit':>4s} {'wall [s]':>9s}  line")
    for name, (command, sections) in ISSUE_CASES.items():
        file = folder / "case.yaml"
        text = yaml.safe_dump({**base, **sections})
        file.write_text(text.replace("'1.0e9'", "1.0e9"), encoding="utf-8")
        argv = [sys.executable, "-m", "pathinvariant", command, str(file)]
        if command == "run":
            argv += ["--out", str(folder / "out"), "--no-figures"]
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True, timeout=60)
        wall = time.perf_counter() - start
        line = (done.stderr.strip().splitlines() or [""])[0].replace(str(file), "case.yaml")
        print(f"{name:36s} {done.returncode:4d} {wall:9.2f}  {line[:110]}")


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
        corpus(Path(tmp))
