"""The sampled-data kappa_0's held inputs for many runs at once (one start per entry).

:meth:`SampledLocalController._step` chooses the held inputs of one state by a
Broyden iteration over the car's own model (module :mod:`~pathinvariant.control.
sampled`). Here the same iteration runs for N states together on numpy, with the
controller's own formulas (its ``_transverse``, ``_reference``, ``_motion``,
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

from pathinvariant.control.sampled import SampledLocalController, _broyden, speed_floor_bound

__all__ = ["batch_supported", "held_inputs"]


def batch_supported(controller) -> bool:
    """Whether :func:`held_inputs` covers this controller (rate interface, no latency)."""
    return (type(controller) is SampledLocalController and controller.servo is None
            and controller.latency == 0.0)


def held_inputs(controller: SampledLocalController, x, u1: np.ndarray,
                u2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u1, u2) to hold, for the states x (6 arrays (N,)) where the continuous kappa_0
    gives (u1, u2) (arrays (N,), finite); what ``controller._step`` gives each state."""
    k = controller
    T, n, v_r = k.period, k.substeps, k._v_r
    u1 = k._tangential(u1, x)
    bound = speed_floor_bound(v_r + x[4], x[5], k.min_speed, k._barrier_rate, T)
    u1 = np.where(u1 < bound, bound, u1)
    xi1, xi2, xi3, d22 = k._transverse(x)
    fallback = u2
    plan = [u2.copy(), u2.copy(), u2.copy()]
    scale, tol, fit, shift = k._scale, k.tolerance, k._fit, k._target_shift
    inverse = [[h / d22 for h in row] for row in k._solve]
    count = len(u2)
    residual = np.full(count, np.inf)
    hold_used = np.full(count, np.nan)
    target_used = [np.full(count, np.nan) for _ in range(3)]
    live = np.arange(count)  # the starts still iterating (all at the same iteration)
    step = previous = None
    iterations = 0
    while True:
        # the one-state loop body on the live starts (sampled.py, _step)
        p = [w[live] for w in plan]
        b = fit[1][0] * p[0] + fit[1][1] * p[1] + fit[1][2] * p[2]
        c = fit[2][0] * p[0] + fit[2][1] * p[1] + fit[2][2] * p[2]
        d = d22[live]
        hold = -d * (b * T * T + c * T * T * T) / 12.0 if k._uses_hold else np.zeros(len(live))
        used = hold_used[live]
        again = ~(np.abs(hold - used) * scale[2] <= tol)  # the reference chain again
        fresh = k._reference((xi1[live], xi2[live], xi3[live] - hold))
        fresh = (fresh[0], fresh[1], fresh[2] + hold)
        dh = hold - used
        target = [np.where(again, fresh[i], target_used[i][live] + shift[i] * dh)
                  for i in range(3)]
        for i in range(3):
            target_used[i][live] = np.where(again, fresh[i], target_used[i][live])
        hold_used[live] = np.where(again, hold, used)
        state = [v[live] for v in x]
        for w in p:
            state = k._motion(state, u1[live], w, v_r, T, n)
        q = k._transverse(state)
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
