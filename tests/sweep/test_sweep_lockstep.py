"""``pathinvariant sweep --lockstep``: the same samples and outcome classes as the
plain sweep's rows, one task per worker by default, the option kept in sweep.json.
(Rows equal to the last bit are checked in tests/supervisor/test_batch.py, where numpy's
tan and pow are libm's.)"""

from __future__ import annotations

import io
import json
from contextlib import redirect_stderr, redirect_stdout

from pathinvariant.cli import main
from pathinvariant.scenarios import load_scenario
from pathinvariant.scenarios.overrides import apply_overrides, resolve
from pathinvariant.sweep.sampling import cross, sample_starts
from pathinvariant.sweep.store import read_results
from pathinvariant.sweep.worker import run_batch

SAMPLES, DURATION = 4, 2.0


def test_lockstep_sweep_gives_the_plain_rows_classes(tmp_path):
    out = tmp_path / "out"
    command = ["sweep", "paper-circle-center", "--samples", str(SAMPLES), "--seed", "3",
               "--duration", str(DURATION), "--workers", "1", "--lockstep",
               "--no-progress", "--no-report", "--out", str(out)]
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        assert main(command) == 0
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["options"]["lockstep"] is True
    assert manifest["batch_size"] == SAMPLES  # one task for the one worker
    rows = read_results(out).to_pylist()
    scenario = resolve(apply_overrides(load_scenario("paper-circle-center"),
                                       duration=DURATION))
    samples = cross(sample_starts(scenario, SAMPLES, seed=3, clearance=0.1), seed=3)
    plain = run_batch(scenario.resolved_dict(), samples)
    assert [r["sample"] for r in rows] == [r["sample"] for r in plain]
    assert [(r["x"], r["y"], r["heading"], r["seed"]) for r in rows] == [
        (r["x"], r["y"], r["heading"], r["seed"]) for r in plain]
    assert [r["outcome"] for r in rows] == [r["outcome"] for r in plain]
