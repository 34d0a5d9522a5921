"""Warm-started one-point projection: the same foot as a cold one, also where it could be
wrong (a curve that comes back near itself, a warm start from elsewhere)."""

import numpy as np
import pytest

from pathinvariant.paths import FootTracker, Spline

NAMES = ["circle", "sinusoid-paper", "sinusoid", "polynomial", "ellipse",
         "expression-implicit", "expression-open", "spline-open", "spline-closed"]


def _walk(path, rng, steps=120):
    """A point drifting along the path near it, with a few jumps across the plane."""
    lo, hi, _ = path.domain
    lam = np.linspace(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo), steps)
    reach = 0.3 / max(path.max_curvature, 1e-3)
    pts = path.point(lam) + rng.uniform(-reach, reach, (steps, 1)) * path.normal(lam)
    jumps = rng.choice(steps, 5, replace=False)
    pts[jumps] += rng.uniform(-3.0, 3.0, (5, 2))
    return pts


def _assert_same_foot(warm, cold):
    assert warm.lam == cold.lam
    assert warm.distance == cold.distance
    assert warm.parameter == cold.parameter
    np.testing.assert_array_equal(warm.point, cold.point)
    np.testing.assert_array_equal(warm.tangent, cold.tangent)


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_a_warm_chain_gives_the_cold_feet_and_s(all_paths, name, reverse):
    path = all_paths[name].reversed() if reverse else all_paths[name]
    near = None
    for y in _walk(path, np.random.default_rng(7)):
        warm = path.foot(y, near=near)
        cold = path.foot(y)
        _assert_same_foot(warm, cold)
        # s alone, projecting for itself warm from the previous point's foot: bit for bit
        # the jet of s at y's cold foot
        y1, y2 = y.tolist()
        s = path.jet_components(y1, y2, cold)[0]
        assert path.s_components(y1, y2) == s
        assert path.s_components(y1, y2, near) == s
        near = warm


def test_small_moves_reuse_the_window_and_large_ones_rescan(all_paths):
    path = all_paths["spline-open"]
    y = path.point(1.0) + 0.05 * path.normal(1.0)
    first = path.foot(y, near=path.foot(y))  # a full scan: records a clearance
    assert first.clearance is not None and first.clearance.distance > 0.05
    step = path.foot(y + 1e-3, near=first)  # proved by the bound: no rescan
    assert step.clearance is first.clearance
    far = path.point(3.0)
    moved = path.foot(far, near=first)  # beyond the bound: a new full scan
    assert moved.clearance is not first.clearance
    _assert_same_foot(moved, path.foot(far))


def _hairpin():
    """Out along y2 = 0 and back along y2 = 0.4: the curve comes back within 0.4 m."""
    return Spline([(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (5.0, 0.2), (4.0, 0.4), (2.0, 0.4),
                   (0.0, 0.4)])


def test_a_point_crossing_between_the_branches_of_a_hairpin():
    path = _hairpin()
    near, branches = None, []
    # from just above the lower branch to just below the upper one, at y1 = 2
    for y2 in np.linspace(0.02, 0.38, 73):
        y = np.array([2.0, y2])
        warm = path.foot(y, near=near)
        _assert_same_foot(warm, path.foot(y))
        branches.append(warm.point[1] > 0.2)
        near = warm
    # the foot jumped from the lower branch to the upper one, where the warm start from
    # the lower branch would have been wrong
    assert not branches[0] and branches[-1]
    assert sum(a != b for a, b in zip(branches, branches[1:], strict=False)) == 1


def test_a_wrong_warm_start_from_the_other_branch_is_caught():
    path = _hairpin()
    upper = np.array([2.0, 0.38])
    lower = np.array([2.0, 0.05])
    wrong = path.foot(upper, near=path.foot(upper))  # a warm foot on the upper branch
    assert wrong.point[1] == pytest.approx(0.4, abs=0.02)  # the upper branch
    got = path.foot(lower, near=wrong)
    assert got.point[1] == pytest.approx(0.0, abs=0.02)  # the lower branch, globally
    assert got.clearance is not wrong.clearance
    _assert_same_foot(got, path.foot(lower))
    # a warm start from a far point of the same curve, and from another curve's foot
    far = path.foot(np.array([0.1, 0.2]), near=path.foot(np.array([0.1, 0.2])))
    _assert_same_foot(path.foot(lower, near=far), path.foot(lower))
    # the foot of another curve: its bound says nothing about this one, it is ignored
    other = Spline([(0.0, 5.0), (2.0, 5.0), (4.0, 5.5)])
    foreign = other.foot(lower, near=other.foot(lower))
    got = path.foot(lower, near=foreign)
    assert got.clearance.samples is not foreign.clearance.samples
    _assert_same_foot(got, path.foot(lower))


def test_the_foot_tracker_projects_a_point_once_and_agrees_with_cold_feet(all_paths):
    path = all_paths["ellipse"]
    feet = FootTracker(path)
    for y in _walk(path, np.random.default_rng(3), 40):
        foot = feet(y)
        assert feet(y.copy()) is foot  # the same point again: the stored foot
        _assert_same_foot(foot, path.foot(y))
    with pytest.raises(ValueError, match=r"y has shape \(2, 2\): expected one position"):
        feet(np.zeros((2, 2)))
    with pytest.raises(TypeError, match="path = 3: expected a pathinvariant Path"):
        FootTracker(3)


def test_a_warm_start_is_for_one_point_only(all_paths):
    path = all_paths["spline-open"]
    near = path.foot(np.array([1.0, 0.5]))
    with pytest.raises(ValueError, match=r"a warm start is for one point; got y of shape "
                                         r"\(3, 2\)"):
        path.foot(np.zeros((3, 2)), near=near)


def test_warm_start_on_a_closed_curve_wraps_its_window(all_paths):
    path = all_paths["spline-closed"]
    lo, hi, _ = path.domain
    near, windows = None, []
    # across the seam lam = hi = lo of the periodic domain
    for lam in np.concatenate([np.linspace(hi - 0.3, hi, 30), np.linspace(lo, lo + 0.3, 30)]):
        y = path.point(lam) * 1.02
        warm = path.foot(y, near=near)
        _assert_same_foot(warm, path.foot(y))
        windows.append(warm.clearance)
        near = warm
    n = len(path._search_curve.grid)
    wrapped = [c for c in windows if c is not None and (c.first < 0 or c.stop > n)]
    assert wrapped  # some window ran over the seam and the feet still agree


def test_s_alone_between_the_branches_of_a_hairpin_takes_the_nearest_branch():
    # warm from the foot on the other branch: s is still that of the nearest branch
    path = _hairpin()
    upper = np.array([2.0, 0.38])
    wrong = path.foot(upper, near=path.foot(upper))
    for y2 in (0.05, 0.15, 0.19):
        s = path.s_components(2.0, y2, wrong)
        foot = path.foot(np.array([2.0, y2]))
        assert foot.point[1] < 0.1  # the lower branch
        assert s == path.jet_components(2.0, y2, foot)[0]
        assert s[0] == pytest.approx(foot.distance, abs=1e-12)  # left of travel: s > 0
        # grad s = the lower branch's unit normal there (to the left of travel)
        assert (s[1], s[2]) == pytest.approx((-foot.tangent[1], foot.tangent[0]), abs=1e-9)
