"""Overhead of the hybrid simulator per integrator step, against bare scipy / bare RK4.

Run:  PYTHONPATH=src python benchmarks/hybrid.py

Prints steps per second for
- a trivial flow (x' = -x, 6 states, no sets): bare ``RK45.step()`` loop, ``solve_ivp``,
  ``simulate`` (adaptive), and bare RK4 loop vs ``simulate`` (fixed step);
- the same flow with flow-set and jump-set indicators checked at every step;
- a right-hand side costing about 20 us (like the closed loop's);
- a bouncing ball with guards (jumps per second, event location included).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import RK45, solve_ivp

from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.hybrid.fixed_step import rk4_step

T_END = 20.0  # [s]
MAX_STEP = 0.01  # [s]
DT = 0.001  # [s]


def decay(t, x):
    return -x


class Decay(HybridSystem):
    """x' = -x, C = everything, D = empty (the defaults: no indicator calls)."""

    def flow_map(self, t, x):
        return -x


class DecayWithSets(Decay):
    """The same flow with (always true / always false) indicators evaluated per step."""

    def in_flow_set(self, t, x):
        return x[0] < 10.0

    def in_jump_set(self, t, x):
        return x[0] > 10.0


class Costly(Decay):
    """x' = -x plus about 20 us of work per evaluation."""

    def flow_map(self, t, x):
        y = x
        for _ in range(12):
            y = np.tanh(y)
        return -x + 0.0 * y


class Ball(HybridSystem):
    def flow_map(self, t, x):
        return np.array([x[1], -9.81])

    def jump_map(self, t, x):
        return np.array([0.0, -0.9 * x[1]])

    def in_flow_set(self, t, x):
        return x[0] >= 0.0

    def in_jump_set(self, t, x):
        return x[0] <= 0.0 and x[1] <= 0.0

    def jump_guards(self, t, x):
        return np.array([-x[0]])


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def bare_rk45(fun):
    solver = RK45(fun, 0.0, np.ones(6), T_END, max_step=MAX_STEP, rtol=1e-8, atol=1e-10)
    steps = 0
    while solver.status == "running":
        solver.step()
        steps += 1
    return steps


def bare_rk4(fun):
    x = np.ones(6)
    steps = round(T_END / DT)
    for k in range(steps):
        x, _ = rk4_step(fun, k * DT, x, DT)
    return steps


def line(label, seconds, steps, baseline=None):
    rate = steps / seconds
    text = f"  {label:<44s} {rate:10.0f} steps/s  {1e6 * seconds / steps:7.1f} us/step"
    if baseline is not None:
        text += f"  (overhead {1e6 * (seconds / steps - baseline):+6.1f} us/step)"
    print(text)
    return seconds / steps


def main():
    print(f"x' = -x, 6 states, t in [0, {T_END}] s")
    print(" adaptive RK45, rtol 1e-8, atol 1e-10, max_step", MAX_STEP)
    s, n = best_of(lambda: bare_rk45(decay))
    base = line("bare RK45.step() loop", s, n)
    s, r = best_of(lambda: solve_ivp(decay, (0, T_END), np.ones(6), max_step=MAX_STEP,
                                     rtol=1e-8, atol=1e-10))
    line("solve_ivp", s, len(r.t) - 1, base)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), max_step=MAX_STEP))
    line("simulate (no sets)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(DecayWithSets(), np.ones(6), (0, T_END),
                                      max_step=MAX_STEP))
    line("simulate (C and D indicators every step)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), max_step=MAX_STEP,
                                      output_dt=0.05))
    line("simulate (output_dt = 0.05)", s, sol.n_steps, base)

    print(" fixed-step RK4, dt", DT)
    s, n = best_of(lambda: bare_rk4(decay))
    base = line("bare rk4_step loop", s, n)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), integrator="fixed",
                                      dt=DT))
    line("simulate fixed (no sets)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(DecayWithSets(), np.ones(6), (0, T_END),
                                      integrator="fixed", dt=DT))
    line("simulate fixed (C and D indicators)", s, sol.n_steps, base)

    costly = Costly()
    start = time.perf_counter()
    for _ in range(2000):
        costly.flow_map(0.0, np.ones(6))
    cost = (time.perf_counter() - start) / 2000
    print(f" right-hand side costing {1e6 * cost:.1f} us per evaluation")
    s, n = best_of(lambda: bare_rk45(costly.flow_map), repeat=1)
    base = line("bare RK45.step() loop", s, n)
    s, sol = best_of(lambda: simulate(costly,
                                      np.ones(6), (0, T_END), max_step=MAX_STEP), repeat=1)
    line("simulate", s, sol.n_steps, base)

    print(" bouncing ball with guards, restitution 0.9, 300 jumps")
    s, sol = best_of(lambda: simulate(Ball(), [1.0, 0.0], (0, 100.0), max_jumps=300))
    print(f"  {sol.jump_count / s:10.0f} jumps/s  ({1e3 * s / sol.jump_count:.2f} ms/jump, "
          f"{sol.n_steps} steps, {sol.termination_cause.name})")


if __name__ == "__main__":
    main()
