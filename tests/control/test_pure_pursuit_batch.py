"""kappa_1 over a batch (control/pure_pursuit_batch.py): every row gets what its own
tracker's PurePursuit.command gives, with the rows it leaves out marked."""

import math

import numpy as np
import pytest

from pathinvariant.car import Car
from pathinvariant.control.pure_pursuit import PurePursuit
from pathinvariant.control.pure_pursuit_batch import TrackerBatch

CAR = Car(0.3, 0.6)


def trackers():
    t = np.linspace(0.0, 1.0, 400)
    arc = np.column_stack([3.0 * np.cos(2.0 * t), 2.0 * np.sin(2.0 * t)])
    # forward, a cusp, then reverse, then forward again (three legs), uneven spacing
    s = np.sort(np.random.default_rng(2).uniform(0.0, 9.0, 900))
    legs = np.column_stack([np.where(s < 3, s, np.where(s < 6, 6 - s, s - 6)),
                            0.3 * np.sin(s)])
    speeds = np.where(s < 3, 0.8, np.where(s < 6, -0.5, 1.0)) * (1.0 + 0.3 * np.sin(5 * s))
    return [PurePursuit(CAR, arc, np.ones(len(arc))),
            PurePursuit(CAR, legs, speeds, speed_preview=0.4),
            PurePursuit(CAR, arc[::-1] * 0.5, 0.6 * np.ones(len(arc)), speed_preview=0.4,
                        lookahead_gain=1.2, min_lookahead=0.2, search_window=0.5)]


def random_rows(ts, seed):
    """(index, x, progress): 600 rows near random points of random trackers."""
    rng = np.random.default_rng(seed)
    rows = 600
    index = rng.integers(0, len(ts), rows)
    x, progress = np.empty((rows, 6)), np.empty(rows)
    for r, k in enumerate(index):
        t = ts[k]
        p = rng.uniform(0.0, t.length)
        i = min(int(np.searchsorted(t.arc, p)), len(t.points) - 1)
        x[r] = [*(t.points[i] + rng.normal(0.0, 0.1, 2)), rng.uniform(-math.pi, math.pi),
                rng.uniform(-CAR.max_steer, CAR.max_steer), 0.0, 0.0]
        progress[r] = max(p - abs(rng.normal(0.0, 0.05)), 0.0)
    return index, x, progress


@pytest.mark.parametrize("seed", [0, 1])
def test_each_row_is_its_trackers_command(seed):
    ts = trackers()
    index, x, progress = random_rows(ts, seed)
    rows = len(index)
    out = TrackerBatch(ts).commands(index, x, progress)
    kept = np.flatnonzero(~out["fallback"])
    assert len(kept) > rows // 2  # most rows are covered
    for r in kept:
        cmd = ts[index[r]].command(x[r], float(progress[r]))
        assert out["speed"][r] == cmd.speed
        assert out["progress"][r] == cmd.progress
        assert bool(out["final_leg"][r]) == cmd.final_leg
        # numpy's atan2 / atan / sin may differ from libm's in the last bit
        assert abs(out["steer_target"][r] - cmd.steer_target) <= 1e-12
        assert abs(out["steer_rate"][r] - cmd.steer_rate) <= 1e-12 * CAR.steer_stop_gain


def test_a_leg_done_at_the_carried_progress_is_left_to_the_tracker():
    """The car at the cusp of a multi-leg plan with the carried progress just before it:
    command() finds the leg done and moves on to the next one; that row is marked, not
    approximated (and a row past the cusp is covered)."""
    ts = trackers()
    t = ts[1]
    cusp = float(t.arc[t.leg_end[0]])
    i = int(t.leg_end[0])
    x = np.array([[*t.points[i], 0.0, 0.0, 0.0, 0.0]])
    progress = np.array([cusp - 2.0 * t.cusp_tolerance, cusp])
    out = TrackerBatch(ts).commands(np.array([1, 1]), np.repeat(x, 2, axis=0), progress)
    assert out["fallback"].tolist() == [True, False]
    assert out["progress"][1] == t.command(x[0], cusp).progress


@pytest.mark.parametrize("seed", [2, 3])
def test_each_rows_distance_to_its_plan_is_its_trackers_to_the_bit(seed):
    """The off-plan guard's distance (supervisor/off_plan.py): the batch's is the one
    command gives, exactly (both are the square root of the same least square)."""
    ts = trackers()
    index, x, progress = random_rows(ts, seed)
    x[::7, :2] += 0.5  # some rows farther from their plans
    out = TrackerBatch(ts).commands(index, x, progress)
    kept = np.flatnonzero(~out["fallback"])
    assert len(kept) > len(index) // 2
    for r in kept:
        assert out["distance"][r] == ts[index[r]].command(x[r], float(progress[r])
                                                          ).distance_to_plan
