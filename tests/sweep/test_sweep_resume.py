"""The sweep end to end on Dask: killed with SIGKILL and resumed, the dataset equals a
plain loop over the same samples; a row equals ``pathinvariant run --start --seed``
bit for bit; the report's rates and replays."""

from __future__ import annotations

import io
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from pathinvariant.analysis.metrics import Metrics
from pathinvariant.cli import main
from pathinvariant.scenarios import load_scenario
from pathinvariant.scenarios.overrides import apply_overrides, resolve
from pathinvariant.sweep.report import summarize, wilson_interval, write_report
from pathinvariant.sweep.sampling import Sample, cross, sample_starts
from pathinvariant.sweep.store import WALL_CLOCK_COLUMNS, read_results
from pathinvariant.sweep.sweep import batches_of
from pathinvariant.sweep.worker import run_batch

SRC = Path(__file__).resolve().parents[2] / "src"
SAMPLES, DURATION = 8, 2.0
COMMAND = ["sweep", "paper-circle-outside", "--samples", str(SAMPLES), "--seed", "7",
           "--duration", str(DURATION), "--workers", "1", "--batch-size", "1",
           "--no-progress"]


def _sweep_process(out: Path, *extra) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.Popen([sys.executable, "-m", "pathinvariant", *COMMAND, "--out",
                             str(out), *extra], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


@pytest.fixture(scope="module")
def resumed(tmp_path_factory):
    """A sweep killed (SIGKILL to its process group: the client, scheduler and workers)
    after its second part, then the same command again to the end (in this process)."""
    out = tmp_path_factory.mktemp("sweep") / "out"
    first = _sweep_process(out, "--no-report")
    parts = out / "results"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and first.poll() is None:
        if len(list(parts.glob("part-*.parquet"))) >= 2:
            break
        time.sleep(0.02)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait(timeout=10)
    on_disk = len(list(parts.glob("part-*.parquet")))
    stdout, stderr = io.StringIO(), io.StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):  # the same command, in-process
        code = main([*COMMAND, "--out", str(out)])
    stdout, stderr = stdout.getvalue(), stderr.getvalue()
    return out, on_disk, first.returncode, code, stdout, stderr


def test_a_killed_sweep_resumes_to_the_dataset_of_a_plain_loop(resumed):
    out, on_disk, killed, code, stdout, stderr = resumed
    assert killed == -signal.SIGKILL
    assert 2 <= on_disk < SAMPLES, "the kill must land mid-sweep"
    assert code == 0, stderr
    assert f"resumed: {on_disk} of {SAMPLES} batches were done" in stdout
    table = read_results(out)
    assert table.column("sample").to_pylist() == list(range(SAMPLES))  # none lost or twice
    assert sorted(p.name for p in (out / "results").iterdir()) == [
        f"part-{k:06d}.parquet" for k in range(SAMPLES)]
    # the uninterrupted reference: the same samples, one plain loop, no Dask
    scenario = resolve(apply_overrides(load_scenario("paper-circle-outside"),
                                       duration=DURATION))
    samples = cross(sample_starts(scenario, SAMPLES, seed=7), seed=7)
    reference = [row for batch in batches_of(samples, 1).values()
                 for row in run_batch(scenario.resolved_dict(), batch)]
    rows = table.drop_columns(list(WALL_CLOCK_COLUMNS)).to_pylist()
    for row, expected in zip(rows, reference, strict=True):
        for name in WALL_CLOCK_COLUMNS:
            expected.pop(name)
        assert row == expected
    sessions = [json.loads(line) for line in (out / "sessions.jsonl").read_text().splitlines()]
    assert [s["event"] for s in sessions] == ["start", "start", "end"]


def test_a_row_equals_run_start_seed_bit_for_bit(resumed, tmp_path, capsys):
    out = resumed[0]
    rows = read_results(out).to_pylist()
    row = next(r for r in rows if r["initial_mode"] == "kappa_1" and r["plans"])
    sample = Sample(row["sample"], (row["x"], row["y"], row["heading"], row["steer"]),
                    row["seed"])
    words = shlex.split(sample.command(str(out / "scenario.yaml"), str(tmp_path / "r")))
    assert main([*words[1:], "--no-figures", "--no-progress"]) in (0, 1)
    capsys.readouterr()
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    for name in set(Metrics.describe()) - set(WALL_CLOCK_COLUMNS):
        expected = metrics[name]
        if expected is None and name == "min_obstacle_clearance":
            expected = math.inf  # JSON has no inf
        value = row[name]
        assert value == expected or (value is None and expected is None), name


def test_the_report_counts_every_run_with_wilson_intervals(resumed):
    out = resumed[0]
    assert (out / "report.md").is_file() and (out / "start_map.png").stat().st_size > 0
    summary = summarize(out)
    assert summary["finished"] and summary["rows"] == SAMPLES
    assert sum(o["count"] for o in summary["outcomes"].values()) == SAMPLES
    # oracle: the Wilson score interval in closed form
    z = 1.959963984540054
    for k, n in ((0, 8), (3, 8), (8, 8), (412, 1000)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert wilson_interval(k, n) == pytest.approx((centre - half, centre + half),
                                                      abs=1e-12)
    for claim in summary["claims"].values():
        assert claim["held"] + claim["failed"] == claim["applies"] <= SAMPLES
    killed, finished = summary["sessions"]
    assert killed["killed"] and not finished["killed"]
    assert killed["ran"] == resumed[1] and finished["ran"] == SAMPLES - resumed[1]
    text = (out / "report.md").read_text()
    for name, entry in summary["outcomes"].items():
        assert f"`{name}`" in text and entry["examples"][0]["command"] in text


def test_report_refuses_a_folder_that_is_not_a_sweep(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "not a sweep folder (no sweep.json)" in capsys.readouterr().err


def test_sweep_refuses_another_sweep_in_its_folder(resumed, capsys):
    out = resumed[0]
    argv = [*COMMAND, "--out", str(out)]
    argv[argv.index("--seed") + 1] = "8"
    assert main(argv) == 2
    assert "holds another sweep" in capsys.readouterr().err
    assert write_report(out, figures=False)["rows"] == SAMPLES  # untouched
