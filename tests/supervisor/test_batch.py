"""The batched closed loop (supervisor/batch.py) gives each start the single run's result.

The comparison runs in a child process whose numpy evaluates tan, pow and atan2 with
libm, as the single run's math module does (``NPY_DISABLE_CPU_FEATURES``: numpy's
AVX-512 versions differ in the last bit, and kappa_0's Broyden stopping rule at 1e-12
turns such bits into different iteration counts). There the batch must equal the
single runs to 1e-12: solutions (t, j, z, u, jumps, steps) and metrics.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pathinvariant.control.sampled import _broyden, speed_floor_bound
from pathinvariant.pipeline import run_many
from pathinvariant.scenarios.overrides import apply_overrides, as_scenario, resolve
from pathinvariant.supervisor.batch import batch_supported

SRC = Path(__file__).resolve().parents[2] / "src"
#: numpy's dispatch targets whose tan / pow / atan2 are not libm's (numpy >= 2.0 names;
#: names a CPU or numpy lacks are ignored)
LIBM_ONLY = "X86_V4 AVX512_SKX AVX512_ICL AVX512_SPR"
#: wall-clock metrics, not results
TIMES = {"planner_time", "shortcut_time", "wall_time"}

CHILD = r"""
import json, math, sys
import numpy as np
x = np.random.default_rng(0).uniform(-1.5, 1.5, 20000)
if (np.tan(x) != [math.tan(v) for v in x]).any() or (
        np.abs(x) ** 0.6 != [abs(v) ** 0.6 for v in x]).any():
    print(json.dumps({"skip": "numpy's tan/pow are not libm's under " + sys.argv[1]}))
    raise SystemExit(0)
from pathinvariant.pipeline import _prepare, run, run_many
from pathinvariant.supervisor.batch import simulate_batch
from pathinvariant.sweep.sampling import Sample
from pathinvariant.sweep.worker import run_batch, run_batch_lockstep

starts = [
    dict(start=(0.0, 0.0, 0.0), seed=1),            # the centre: kappa_1, then a switch
    dict(start=(1.5, 0.0, 1.5707963267948966), seed=4),  # on the circle: kappa_0 only
    dict(start=(-1.0, -1.0, 0.5), seed=3),          # kappa_1, then a switch
    dict(start=(1.35, 0.2, 1.9), seed=2),           # in the tube, off the path: kappa_0
    dict(start=(0.0, 0.0, 0.0), seed=1,             # the switch is one jump too many:
         settings={"simulation.max_jumps": 0}),     # detached, run alone
    dict(start=(1.0, 0.05, 0.0), seed=1),           # inside box 0: refused
    dict(start=(-1.0, -1.0, 0.5), seed=3,           # 200 Hz: an output every 2 instants
         settings={"simulation.control_rate": 200}),
    dict(start=(0.0, 0.0, 0.0), seed=1,             # an output every 3 instants
         settings={"simulation.output_dt": 0.03}),
]
duration = 8.0
for s in starts:
    s["duration"] = duration
report = {"runs": []}
prepared = [_prepare("paper-circle-center", **s) for s in starts[:5]]
sim = prepared[0][0].simulation
options = dict(sim.simulate_options(), max_jumps=sim.max_jumps)
batch = simulate_batch([p[1].system for p in prepared[:4]], [p[1].z0 for p in prepared[:4]],
                       (0.0, duration), **options)
detached = simulate_batch([prepared[4][1].system], [prepared[4][1].z0], (0.0, duration),
                          **dict(options, max_jumps=0))
for other in (starts[6], starts[7]):  # groups of their own (another kappa_0 / output grid)
    p = _prepare("paper-circle-center", **other)
    o = dict(p[0].simulation.simulate_options(), max_jumps=sim.max_jumps)
    batch += simulate_batch([p[1].system], [p[1].z0], (0.0, duration), **o)
report["batched"] = [s is not None for s in batch]
report["detached"] = [s is None for s in detached]
many = run_many("paper-circle-center", starts)
for arguments, got in zip(starts, many):
    try:
        want = run("paper-circle-center", **arguments)
    except Exception as exc:
        report["runs"].append({"error": type(exc).__name__,
                               "same_error": type(got).__name__ == type(exc).__name__})
        continue
    a, b = got.solution, want.solution
    entry = {"jumps": int(len(b.jump_times)), "cause": b.termination_cause.name,
             "shape": list(b.x.shape) == list(a.x.shape)}
    if entry["shape"]:
        entry.update(
            dt=float(np.abs(a.t - b.t).max()), dj=int(np.abs(a.j - b.j).max()),
            dz=float(np.abs(a.x - b.x).max()), du=float(np.nanmax(np.abs(a.u - b.u))),
            jumps_equal=bool(np.array_equal(a.jump_times, b.jump_times)
                             and np.array_equal(a.jump_indices, b.jump_indices)
                             and np.array_equal(a.flow_lengths, b.flow_lengths)),
            steps=[int(a.n_steps), int(b.n_steps), int(a.nfev), int(b.nfev)],
            causes=[a.termination_cause.name, b.termination_cause.name])
    ma, mb = got.metrics.to_dict(), want.metrics.to_dict()
    entry["metrics"] = {k: [repr(ma[k]), repr(mb[k])] for k in mb if ma[k] != mb[k]}
    report["runs"].append(entry)
samples = [Sample(index=i, start=tuple(s["start"]) + (0.0,), seed=s["seed"],
                  settings=tuple(sorted((s.get("settings") or {}).items())))
           for i, s in enumerate(starts)]
scenario = prepared[0][0]
rows_alone = run_batch(scenario.resolved_dict(), samples)
rows_lockstep = run_batch_lockstep(scenario.resolved_dict(), samples)
report["rows"] = [{k: [repr(a[k]), repr(b[k])] for k in a if repr(a[k]) != repr(b[k])}
                  for a, b in zip(rows_lockstep, rows_alone)]
print(json.dumps(report))
"""


@pytest.fixture(scope="module")
def child_report():
    env = dict(os.environ, PYTHONPATH=str(SRC), NPY_DISABLE_CPU_FEATURES=LIBM_ONLY)
    done = subprocess.run([sys.executable, "-c", CHILD, LIBM_ONLY], env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    if "skip" in report:
        pytest.skip(report["skip"])
    return report


def test_batch_covers_the_common_case_and_detaches_the_rest(child_report):
    assert child_report["batched"] == [True] * 6
    assert child_report["detached"] == [True]


def test_batched_runs_equal_the_single_runs(child_report):
    runs = child_report["runs"]
    assert [r.get("jumps") for r in runs] == [1, 0, 1, 0, 0, None, 1, 1]
    assert runs[4]["cause"] == "MAX_JUMPS"  # the detached start
    assert runs[5] == {"error": "ScenarioError", "same_error": True}
    for r in runs[:5] + runs[6:]:
        assert r["shape"]
        assert r["dt"] <= 1e-12 and r["dj"] == 0 and r["jumps_equal"]
        assert r["dz"] <= 1e-12 and r["du"] <= 1e-12
        assert r["steps"][0] == r["steps"][1] and r["steps"][2] == r["steps"][3]
        assert r["causes"][0] == r["causes"][1]
        assert set(r["metrics"]) <= TIMES, r["metrics"]


def test_lockstep_sweep_rows_equal_the_rows_run_alone(child_report):
    for row in child_report["rows"]:
        assert set(row) <= TIMES, row


def test_speed_floor_bound_on_arrays_is_the_bound_of_each_entry():
    rng = np.random.default_rng(3)
    speed, accel = rng.uniform(-0.5, 1.0, 400), rng.uniform(-3.0, 3.0, 400)
    speed[:5], accel[:5] = 0.3, 0.0  # qa = 0: the bound at tau = T only
    for rate, period in ((2.0, 0.01), (20.0, 0.05)):
        bound = speed_floor_bound(speed, accel, 0.02, rate, period)
        expected = [speed_floor_bound(float(v), float(a), 0.02, rate, period)
                    for v, a in zip(speed, accel, strict=True)]
        assert np.array_equal(bound, expected)


def test_broyden_update_on_arrays_is_the_update_of_each_entry():
    rng = np.random.default_rng(4)
    n = 50
    inverse = [[rng.normal(size=n) for _ in range(3)] for _ in range(3)]
    dx, dr = [rng.normal(size=n) for _ in range(3)], [rng.normal(size=n) for _ in range(3)]
    dx[0][:3] = dx[1][:3] = dx[2][:3] = 0.0  # denominator 0: H kept
    dr[0][3] = math.nan  # not finite: H kept
    new = _broyden(inverse, dx, dr)
    for k in range(n):
        one = _broyden([[inverse[i][j][k] for j in range(3)] for i in range(3)],
                       [v[k] for v in dx], [v[k] for v in dr])
        assert [[new[i][j][k] for j in range(3)] for i in range(3)] == one
    assert [[new[i][j][0] for j in range(3)] for i in range(3)] == [
        [inverse[i][j][0] for j in range(3)] for i in range(3)]


@pytest.mark.parametrize(("settings", "reason"), [
    ({"noise.position": 0.01}, "measurement noise"),
    ({"simulation.integrator": "adaptive", "simulation.control_rate": None},
     "the adaptive integrator"),
    ({"simulation.output_dt": 0.015},
     "an output spacing that is not a whole number of control periods"),
])
def test_batch_refuses_what_it_does_not_cover(settings, reason):
    from pathinvariant.scenarios.assembly import build_closed_loop

    scenario = resolve(apply_overrides(as_scenario("paper-circle-center"), settings=settings))
    setup = build_closed_loop(scenario)
    sim = scenario.simulation
    assert batch_supported(setup.system, sim.simulate_options()) == reason


def test_run_many_runs_unsupported_scenarios_alone():
    settings = {"noise.position": 0.002}
    arguments = [dict(start=(1.5, 0.0, 1.5707963267948966), seed=0, duration=0.5,
                      settings=settings)]
    got, = run_many("paper-circle-center", arguments)
    want, = run_many("paper-circle-center", arguments, batch=False)
    assert np.array_equal(got.solution.x, want.solution.x)
