"""The closed loop's one warm-started projection per step (FootTracker) changes costs,
not results: the same trajectory as projecting cold for the guards and for kappa_0."""

from pathlib import Path

import numpy as np

from pathinvariant.hybrid import simulate
from pathinvariant.scenarios import load_scenario
from pathinvariant.scenarios.assembly import build_closed_loop

SPLINE_SCENE = Path(__file__).parents[2] / "benchmarks" / "data" / "spline-scene.yaml"


class _ColdFeet:
    """A stand-in for the tracker: a cold projection on every call, counted."""

    def __init__(self, path):
        self.path, self.calls = path, 0

    def __call__(self, y):
        self.calls += 1
        return self.path.foot(np.asarray(y, dtype=float))


class _CountingPath:
    """The path behind the tracker, counting its projections."""

    def __init__(self, path):
        self.path, self.calls = path, 0

    def foot(self, y, near=None):
        self.calls += 1
        return self.path.foot(y, near)


def _run(setup, seconds):
    # every step a sample, so that the samples count the steps
    options = dict(setup.scenario.simulation.simulate_options(), output_dt=None)
    return simulate(setup.system, setup.z0, (0.0, seconds), max_jumps=4, **options)


def test_the_shared_warm_foot_gives_the_cold_trajectory():
    scenario = load_scenario(str(SPLINE_SCENE))
    shared = build_closed_loop(scenario)
    cold = build_closed_loop(scenario)
    cold.system._feet = _ColdFeet(cold.path)
    counting = shared.system._feet.path = _CountingPath(shared.path)
    # 14 s: kappa_1 brings the car to the path (its plan at v_r: the switch at 11 s),
    # then kappa_0 on the spline
    a, b = _run(shared, 14.0), _run(cold, 14.0)
    assert len(a.jump_times) == len(b.jump_times) == 1
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.t, b.t)
    # the guards ask for a foot at every control instant (sampled sets: not between
    # them), kappa_0 at every instant under kappa_0 (q = 0), at the same point as the
    # guards: cold, at least two projections there; shared, one per instant
    period = scenario.simulation.step  # the control period (plant steps are dt)
    assert period > scenario.simulation.dt  # several plant steps a period
    on_instant = np.abs(a.t / period - np.round(a.t / period)) < 1e-6
    instants = int(np.sum(on_instant))
    local_instants = int(np.sum((a.x[:, 6] == 0) & on_instant))
    assert local_instants > 250
    assert cold.system._feet.calls >= instants + local_instants
    # (plus a few where a guard is evaluated between instants, at the end or a jump)
    assert counting.calls < instants + 0.1 * local_instants
