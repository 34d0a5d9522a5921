"""kappa_1 (pure pursuit) for many runs at once: each start with its own plan.

:meth:`PurePursuit.command <pathinvariant.control.pure_pursuit.PurePursuit.command>`
evaluates one tracker at one state. :class:`TrackerBatch` packs many trackers' plan
arrays end to end and evaluates ``command(x, progress)`` for one state per tracker with
numpy over the batch: the same formulas on the same floats, so each row gets what its
tracker's ``command`` gives (to rounding where numpy's atan2, atan and sin differ from
libm's in the last bit; bit for bit where they are libm's).

Every search of ``command`` here runs over ragged ranges: a per-tracker
``searchsorted`` is one ``searchsorted`` over keys ``tracker + 1j * value`` (complex
numbers compare by real part, then imaginary part, so each tracker's sorted block is
searched exactly), and a nearest point or a first vertex over a range of each tracker's
segments is one reduction over the concatenated ranges.

Rows this does not cover are marked (``fallback``) for the caller to evaluate with the
tracker's own ``command``: a leg found done at the carried progress (``command`` moves
on to the next leg), and a look-ahead point beyond the first search window (the rest of
the leg, or the leg's straight extension). Both are rare in a run.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TrackerBatch"]


def _keys(blocks) -> tuple[np.ndarray, np.ndarray]:
    """(keys, offsets): the sorted arrays ``blocks`` end to end as k + 1j * value, and
    where each block starts."""
    lengths = np.array([len(b) for b in blocks], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    tags = np.repeat(np.arange(len(blocks), dtype=float), lengths)
    values = np.concatenate([np.asarray(b, dtype=float) for b in blocks]) if len(
        lengths) else np.zeros(0)
    return tags + 1j * values, offsets


def _search(keys, offsets, tracker, value, side: str) -> np.ndarray:
    """np.searchsorted(block, value, side) of each row's tracker block."""
    found = np.searchsorted(keys, tracker + 1j * value, side=side)
    return found - offsets[tracker]


def _ranges(lo, hi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(flat, first, count): the indices lo[r] .. hi[r] - 1 of every row end to end,
    where each row's start in them, and their number (>= 0)."""
    count = np.maximum(hi - lo, 0)
    first = np.cumsum(count) - count
    flat = np.arange(int(count.sum())) - np.repeat(first - lo, count)
    return flat, first, count


class TrackerBatch:
    """Many :class:`~pathinvariant.control.pure_pursuit.PurePursuit` trackers, packed.

    Parameters
    ----------
    trackers : sequence of PurePursuit
        Row r of :meth:`commands` evaluates the tracker ``trackers[index[r]]``.
    """

    def __init__(self, trackers):
        self.trackers = list(trackers)
        ts = self.trackers
        sizes = np.array([len(t.points) for t in ts], dtype=np.int64)
        self._base = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        self._points = np.concatenate([t.points for t in ts])
        # seg[i] of a tracker at its point i (one padding row per tracker at the end)
        pad = np.zeros((1, 2))
        self._seg = np.concatenate([np.concatenate([t.seg, pad]) for t in ts])
        self._seg_length = np.concatenate([np.append(t.seg_length, 0.0) for t in ts])
        self._seg_length2 = np.concatenate([np.append(t.seg_length2, 1.0) for t in ts])
        self._arc = np.concatenate([t.arc for t in ts])
        self._time = np.concatenate([t.time for t in ts])
        self._speeds = np.concatenate([t.speeds for t in ts])
        self._arc_keys, _ = _keys([t.arc for t in ts])
        self._time_keys, _ = _keys([t.time for t in ts])
        self._ends, self._ends_base = _keys(
            [t.arc[t.leg_end[:-1]] - t.cusp_tolerance for t in ts])
        legs = np.array([len(t.leg_end) for t in ts], dtype=np.int64)
        self._legs = legs
        self._leg_base = np.concatenate([[0], np.cumsum(legs)[:-1]]).astype(np.int64)
        self._leg_start = np.concatenate([t.leg_start for t in ts]).astype(np.int64)
        self._leg_end = np.concatenate([t.leg_end for t in ts]).astype(np.int64)

        def column(name):
            return np.array([float(getattr(t, name)) for t in ts])

        self._gain = column("lookahead_gain")
        self._min_lookahead = column("min_lookahead")
        self._steer_gain = column("steer_gain")
        self._rate_limit = column("steer_rate_limit")
        self._window = column("search_window")
        self._cusp = column("cusp_tolerance")
        self._preview = column("speed_preview")
        # blocks of consecutive flat segments in bounding balls (a block may span two
        # trackers: a looser bound, never a wrong one), to prune the nearest-point search
        block = self._block = 16
        index = np.minimum(np.arange(-(-len(self._points) // block) * block),
                           len(self._points) - 1).reshape(-1, block)
        ends = np.concatenate([self._points[index], self._points[index] + self._seg[index]],
                              axis=1)
        self._centre = ends.mean(axis=1)
        self._radius = np.sqrt(np.max(np.sum((ends - self._centre[:, None]) ** 2, axis=-1),
                                      axis=1))
        self._wheelbase = np.array([t.car.wheelbase for t in ts])
        self._max_steer = np.array([t.car.max_steer for t in ts])
        self._stop_gain = np.array([t.car.steer_stop_gain for t in ts])

    def commands(self, index, x, progress) -> dict:
        """``trackers[index[r]].command(x[r], progress[r])`` for every row r, as arrays
        (x (R, >= 4), progress (R,)): ``speed``, ``steer_rate``, ``steer_target``,
        ``progress``, ``distance`` (``distance_to_plan``), ``final_leg`` and ``fallback``
        (rows to evaluate with the tracker's own ``command``; their other entries are
        meaningless)."""
        k = np.asarray(index, dtype=np.int64)
        base = self._base[k]
        px, py, heading, steer = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
        progress = np.asarray(progress, dtype=float)
        arc, points, seg = self._arc, self._points, self._seg
        # the first leg not yet done at the carried progress
        leg = _search(self._ends, self._ends_base, k, progress, "right")
        row_leg = self._leg_base[k] + leg
        lo, hi = self._leg_start[row_leg], self._leg_end[row_leg]
        floor = np.maximum(arc[base + lo], progress)
        lo = np.minimum(np.maximum(_search(self._arc_keys, self._base, k, floor, "right") - 1,
                                   lo), hi - 1)
        hi = np.minimum(np.maximum(_search(self._arc_keys, self._base, k,
                                           floor + self._window[k], "right"), lo + 1), hi)
        i, s_foot, dist2 = self._nearest(base, px, py, lo, hi)
        distance = np.sqrt(dist2)
        s_near = np.maximum(s_foot, floor)
        end = self._leg_end[row_leg]
        final = leg == self._legs[k] - 1
        fallback = ~final & ~(s_near < arc[base + end] - self._cusp[k])
        speed = self._speeds[base + i]
        preview = ~final & (self._preview[k] > 0)
        if preview.any():  # a servo lag ahead, within the leg
            now = self._time[base + i] + (s_near - arc[base + i]) / np.abs(speed)
            ahead = _search(self._time_keys, self._base, k, now + self._preview[k],
                            "right") - 1
            ahead = np.minimum(np.maximum(ahead, i), end - 1)
            speed = np.where(preview, self._speeds[base + ahead], speed)
        l_d = np.maximum(self._gain[k] * np.abs(speed), self._min_lookahead[k])
        window = np.minimum(_search(self._arc_keys, self._base, k,
                                    s_near + 2.0 * l_d + self._window[k], "left"), end)
        # a point j past the foot lies within arc[j] - s_foot + distance of the car, so
        # the points before arc length s_foot + l_d - distance are nearer than l_d (less
        # 1e-6 m for the rounding of arc); the first one at >= l_d is a few past that
        lo, hi = i + 1, window + 1
        near = _search(self._arc_keys, self._base, k, s_foot + l_d - distance - 1e-6, "left")
        lo = np.minimum(np.maximum(lo, near), hi)
        short = np.minimum(hi, lo + 16)
        j, found = self._first_far(base, px, py, lo, short, l_d)
        rest = np.flatnonzero(~found & (short < hi))
        if len(rest):
            j[rest], found[rest] = self._first_far(base[rest], px[rest], py[rest],
                                                   short[rest], hi[rest], l_d[rest])
        fallback |= ~found
        j = np.where(found, j, i + 1)
        ax, ay = points[base + j - 1, 0], points[base + j - 1, 1]
        dx, dy = seg[base + j - 1, 0], seg[base + j - 1, 1]
        # |a + s d - p| = l_d for the largest root s (the crossing ahead)
        wx, wy = ax - px, ay - py
        qa = dx * dx + dy * dy
        qb = wx * dx + wy * dy
        qc = wx * wx + wy * wy - l_d * l_d
        s = (-qb + np.sqrt(np.maximum(qb * qb - qa * qc, 0.0))) / qa
        s = np.minimum(np.maximum(s, 0.0), 1.0)
        xt, yt = ax + s * dx, ay + s * dy
        # the tracker's steering law (PurePursuit.command)
        alpha_p = heading - np.arctan2(yt - py, xt - px)
        alpha_p = (alpha_p + np.pi) % (2 * np.pi) - np.pi
        delta = -np.arctan(2.0 * self._wheelbase[k] * np.sin(alpha_p) / l_d)
        limit = self._max_steer[k]
        delta = np.minimum(np.maximum(delta, -limit), limit)
        omega = self._steer_gain[k] * (delta - steer)
        rate_limit = self._rate_limit[k]
        omega = np.minimum(np.maximum(omega, -rate_limit), rate_limit)
        gain = self._stop_gain[k]  # Car.saturated_steer_rate, per row
        omega = np.where(omega > 0, np.minimum(omega, gain * (limit - steer)),
                         np.where(omega < 0, np.maximum(omega, -gain * (limit + steer)),
                                  omega))
        return {"speed": speed, "steer_rate": omega, "steer_target": delta,
                "progress": s_near, "distance": distance, "final_leg": final,
                "fallback": fallback}

    def _nearest(self, base, px, py, lo, hi):
        """(segment i, arc length, squared distance) of each row's point of segments
        lo..hi-1 nearest to (px, py) (PurePursuit._nearest; the first of equal distances).

        Only the segments of blocks whose ball may hold a nearer point than another
        block's farthest bound are measured: the least distance, and every segment at
        it, are among them, in order, so the pick is the one of the whole range."""
        block, rows = self._block, np.arange(len(lo))
        start, stop = base + lo, base + hi  # flat segment indices
        blocks, first, count = _ranges(start // block, (stop - 1) // block + 1)
        row = np.repeat(rows, count)
        gap = np.sqrt((px[row] - self._centre[blocks, 0]) ** 2
                      + (py[row] - self._centre[blocks, 1]) ** 2)
        radius = self._radius[blocks]
        best = np.minimum.reduceat(gap + radius, first)
        near = gap - radius <= best[row] * (1.0 + 1e-9) + 1e-12  # room for rounding
        at = (blocks[near, None] * block + np.arange(block)).ravel()
        row = np.repeat(row[near], block)
        inside = (at >= start[row]) & (at < stop[row])
        at, row = at[inside], row[inside]
        first = np.searchsorted(row, rows)  # rows in order, each with a segment
        a, d = self._points[at], self._seg[at]
        rx, ry = px[row] - a[:, 0], py[row] - a[:, 1]
        u = np.clip((rx * d[:, 0] + ry * d[:, 1]) / self._seg_length2[at], 0.0, 1.0)
        dist2 = (rx - u * d[:, 0]) ** 2 + (ry - u * d[:, 1]) ** 2
        least = np.minimum.reduceat(dist2, first)
        hits = np.flatnonzero(dist2 == least[row])
        pick = hits[np.searchsorted(hits, first)]
        i = at[pick] - base
        return i, self._arc[at[pick]] + u[pick] * self._seg_length[at[pick]], least

    def _first_far(self, base, px, py, lo, hi, l_d):
        """(j, found): each row's first point j in lo..hi-1 at distance >= l_d from
        (px, py) (PurePursuit._lookahead_point's first window)."""
        flat, first, count = _ranges(lo, hi)
        row = np.repeat(np.arange(len(lo)), count)
        ahead = self._points[np.repeat(base, count) + flat]
        far = (ahead[:, 0] - px[row]) ** 2 + (ahead[:, 1] - py[row]) ** 2 >= (l_d * l_d)[row]
        hits = np.flatnonzero(far)
        pick = np.searchsorted(hits, first)
        found = pick < len(hits)
        pick = np.minimum(pick, max(len(hits) - 1, 0))
        found &= (count > 0) & (hits[pick] < first + count) if len(hits) else np.zeros(
            len(lo), dtype=bool)
        j = np.where(found, flat[hits[pick]] if len(hits) else 0, 0)
        return j, found
