"""The sampled-data kappa_0's held inputs for many runs at once (one start per entry).

:meth:`SampledLocalController._step` chooses the held inputs of one state by a
Broyden iteration over the car's own model (module :mod:`~pathinvariant.control.
sampled`). Here the same iteration runs for N states together on numpy, with the
controller's own formulas (its ``_speeds``, ``_predict``, ``_lie``, ``_reference``,
:func:`~pathinvariant.control.sampled.speed_floor_bound` and ``_broyden``, each written
once for floats and arrays): every start iterates until its own stopping rule holds
(a convergence mask), then its values are frozen, so each start gets what the one-state
step gives it (to rounding: numpy's tan and pow may differ from libm's in the last bit).
Only the loop's bookkeeping is written here a second time, with masks; the test that
compares the batched closed loop with the single runs (tests/supervisor/test_batch.py)
guards the two against drifting apart.

Not covered (the caller runs such controllers one state at a time): a steering servo
(``servo``), a latency (``latency > 0``).
"""

from __future__ import annotations

import numpy as np

from pathinvariant.control.sampled import (
    SampledLocalController,
    _broyden,
    _dot,
    speed_floor_bound,
)

__all__ = ["batch_supported", "held_inputs"]


def batch_supported(controller) -> bool:
    """Whether :func:`held_inputs` covers this controller (rate interface, the jerk, no
    latency)."""
    return (type(controller) is SampledLocalController and controller.servo is None
            and controller.speed_loop is None and controller.latency == 0.0)


def held_inputs(controller: SampledLocalController, x, u1: np.ndarray,
                u2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u1, u2) to hold, for the states x (6 arrays (N,)) where the continuous kappa_0
    gives (u1, u2) (arrays (N,), finite); what ``controller._step`` gives each state."""
    k = controller
    T, v_r = k.period, k._v_r
    u1 = k._tangential(u1, x)
    bound = speed_floor_bound(v_r + x[4], x[5], k.min_speed, k._barrier_rate, T)
    u1 = np.where(u1 < bound, bound, u1)
    lie = k._lie(x)
    xi1, xi2, xi3, d22 = lie[0], lie[1], lie[2], lie[5]
    count = len(u2)
    # w*(t_k + jT), j = 0..3 (the inner ones from the first two predictions only)
    needed = [-(lie[3] + lie[4] * u1) / d22] + [np.zeros(count) for _ in range(3)]
    fallback = u2
    plan = [u2.copy(), u2.copy(), u2.copy()]
    scale, tol, phi = k._scale, k.tolerance, k._phi
    (_, start_2, start_3), (_, end_2, end_3) = k._offset_rows
    inverse = [[h / d22 for h in row] for row in k._solve]
    residual = np.full(count, np.inf)
    start_used = [np.full(count, np.nan) for _ in range(3)]
    reached = [np.full(count, np.nan) for _ in range(3)]
    live = np.arange(count)  # the starts still iterating (all at the same iteration)
    step = previous = None
    iterations = 0
    while True:
        # the one-state loop body on the live starts (sampled.py, _step)
        u1_live = u1[live]
        state = [v[live] for v in x]
        speeds = k._speeds(state[4], state[5], u1_live)
        lies, _ = k._predict(state, u1_live, [w[live] for w in plan], speeds, iterations < 2)
        for j, q in enumerate(lies, 1):
            if q is not None:
                needed[j][live] = -(q[3] + q[4] * u1_live) / q[5]
        w_star = [values[live] for values in needed]
        d = d22[live]
        zero = np.zeros(len(live))
        start = (zero, d * _dot(start_2, w_star), d * _dot(start_3, w_star))
        end = (zero, q[5] * _dot(end_2, w_star), q[5] * _dot(end_3, w_star))
        change = [start[i] - start_used[i][live] for i in range(3)]
        again = ~(np.maximum(np.maximum(np.abs(change[0]) * scale[0],
                                        np.abs(change[1]) * scale[1]),
                             np.abs(change[2]) * scale[2]) <= tol)  # the reference again
        fresh = k._reference((xi1[live] - start[0], xi2[live] - start[1],
                              xi3[live] - start[2]))
        moved = []
        for i in range(3):
            kept = reached[i][live]
            moved.append(np.where(again, fresh[i], kept - (
                phi[i][0] * change[0] + phi[i][1] * change[1] + phi[i][2] * change[2])))
            reached[i][live] = np.where(again, fresh[i], kept)
            start_used[i][live] = np.where(again, start[i], start_used[i][live])
        target = [moved[i] + end[i] for i in range(3)]
        r = [q[i] - target[i] for i in range(3)]
        res = np.maximum(np.maximum(np.abs(r[0]), np.abs(r[1]) * scale[1]),
                         np.abs(r[2]) * scale[2])
        residual[live] = res
        done = (res <= tol) | ~np.isfinite(res)
        if iterations == k.max_iterations or done.all():
            break
        keep = ~done
        live, r = live[keep], [ri[keep] for ri in r]
        if previous is not None:  # Broyden's update of the inverse Jacobian
            previous = [pi[keep] for pi in previous]
            step = [si[keep] for si in step]
            inverse = _broyden([[h[keep] for h in row] for row in inverse], step,
                               [r[i] - previous[i] for i in range(3)])
        else:
            inverse = [[h[live] for h in row] for row in inverse]
        step = [-(row[0] * r[0] + row[1] * r[1] + row[2] * r[2]) for row in inverse]
        for i in range(3):
            plan[i][live] += step[i]
        previous = r
        iterations += 1
    u2 = plan[0]
    within = k._within_steer_limit(x[3], plan)
    u2 = np.where(within & (residual <= k.accept_residual), u2, fallback)
    limit = k._car.max_steer
    u2 = np.minimum(np.maximum(u2, (-limit - x[3]) / T), (limit - x[3]) / T)
    return u1, u2
